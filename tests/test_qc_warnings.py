"""Warnings counted in QC (rliac.qc, rule qc_warnings): boxes outside the image, gaps in
the frame numbering and regions with another learner's frames are logged and counted in
qc/warnings.tsv, one row per kind and file checked."""

from __future__ import annotations

import json
import logging
import shutil

import numpy as np
import pandas as pd
import pytest

import rliac.config
from rliac.data.prepare import build_manifest
from rliac.errors import DataError
from rliac.formats.frames import Box, frame_paths, labels_path, read_boxes, write_boxes
from rliac.formats.manifest import write_manifest
from rliac.qc import KINDS, qc_warnings_job, read_warnings

W, H = 80, 60
CONFIG = {
    "experiment": "qc",
    "dataset": {"source": "synthetic"},
    "synthetic": {
        "rooms": 2,
        "frames_per_room": 5,
        "corridor_sequences": 1,
        "frames_per_corridor": 5,
        "width": W,
        "height": H,
    },
}


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    """A tiny synthetic building (2 rooms, 1 corridor, 5 frames each, 80x60)."""
    from rliac.data.synthetic import SyntheticSpec, render_sequence, sequence_names

    config = rliac.config.validate_config(CONFIG)
    spec = SyntheticSpec.from_config(config["synthetic"])
    root = tmp_path_factory.mktemp("building")
    for scene, seq in sequence_names(spec):
        render_sequence(spec, scene, seq, root / "data", root / "gt")
    return root, config


@pytest.fixture
def building(rendered, tmp_path):
    """A copy of the building, for one test to spoil."""
    root, config = rendered
    shutil.copytree(root, tmp_path / "b")
    return tmp_path / "b", config


def manifest_of(root, config):
    manifest = build_manifest(
        "synthetic",
        root / "data",
        root / "gt",
        rliac.config.intrinsics(config),
        rliac.config.sequences(config),
    )
    write_manifest(root / "dataset.json", manifest)
    return root / "dataset.json"


def _table(seq, xy, per=6, eval_frames=2):
    from rliac.formats.regions import RegionTable

    rows = [
        (seq, r * per + j + 1, r, "eval" if j < eval_frames else "train")
        for r in range(len(xy))
        for j in range(per)
    ]
    xy = np.asarray(xy, dtype=float)
    centroids = pd.DataFrame(
        {
            "sequence": seq,
            "region": range(len(xy)),
            "x_m": xy[:, 0],
            "y_m": xy[:, 1],
            "theta_rad": 0.0,
            "frames": per,
            "train_frames": per - eval_frames,
            "eval_frames": eval_frames,
        }
    )
    return RegionTable(
        pd.DataFrame(rows, columns=["sequence", "frame", "region", "role"]), centroids
    )


def graph_file(path, spoil=None):
    """The short-corridor graph of the building's sequences, as the rule writes it;
    ``spoil(obj)`` changes its JSON object first."""
    from rliac.building import build_graph, default_building
    from rliac.formats.graph import graph_to_dict

    tables = {
        "room1_1": _table("room1_1", [(0.1, -0.2), (0.4, -0.7), (0.7, -1.1)]),
        "room2_1": _table("room2_1", [(-0.1, -0.2), (-0.3, -0.6), (-0.4, -0.9)]),
        "background_1": _table("background_1", [(0.1, 0.0), (0.5, 0.0)]),
    }
    graph = build_graph(tables, default_building(["room1_1", "room2_1"], ["background_1"]), "short")
    obj = graph_to_dict(graph)
    if spoil is not None:
        spoil(obj)
    path.write_text(json.dumps(obj))
    return path


def run_job(root, config, graphs, caplog):
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="rliac"):
        manifest = manifest_of(root, config)
        table = qc_warnings_job(manifest, graphs, root / "warnings.tsv", root / "warnings.html")
    pd.testing.assert_frame_equal(read_warnings(root / "warnings.tsv"), table, check_dtype=False)
    return table


def row(table, kind, source_end):
    rows = table[(table["kind"] == kind) & table["source"].str.endswith(source_end)]
    assert len(rows) == 1, (kind, source_end, table)
    return rows.iloc[0]


def test_a_clean_building_has_a_row_of_zero_per_kind_and_file(building, caplog):
    root, config = building
    graphs = [graph_file(root / "short.json")]
    table = run_job(root, config, graphs, caplog)
    assert list(table.columns) == ["stage", "kind", "source", "count", "example"]
    assert list(table["kind"]) == ["box_outside_image"] * 2 + ["frame_numbering_gap"] * 3 + [
        "region_frames_of_another_learner"
    ]
    assert list(table["stage"]) == [KINDS[k][0] for k in table["kind"]]
    assert table["source"].iloc[0].endswith("room1/room1_1.mat")
    assert table["source"].iloc[4].endswith("background/background_1")
    assert table["source"].iloc[5] == str(graphs[0])
    assert (table["count"] == 0).all() and (table["example"] == "").all()
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]
    page = (root / "warnings.html").read_text()
    assert "No warnings." in page and page.count("<tr>") == len(table) + 1
    # the same inputs give the same bytes
    before = (root / "warnings.tsv").read_bytes()
    run_job(root, config, graphs, caplog)
    assert (root / "warnings.tsv").read_bytes() == before


def test_boxes_outside_the_image_are_logged_and_counted(building, caplog):
    root, config = building
    mat = labels_path(root / "data", "room2", "room2_1")
    boxes = read_boxes(mat)
    boxes[1] = [*boxes[1], Box("cap", 7, 40, H + 9, 10, 20)]  # bottom past the image
    boxes[3] = [*boxes[3], Box("bowl", 3, 5, 20, -4, 30)]  # left of the image
    write_boxes(mat, boxes)
    table = run_job(root, config, [graph_file(root / "short.json")], caplog)
    hit = row(table, "box_outside_image", "room2_1.mat")
    words = f"2 box(es) reach outside the {W}x{H} image, e.g. frame cell 2: cap 7"
    assert hit["count"] == 2 and words in hit["example"]
    assert row(table, "box_outside_image", "room1_1.mat")["count"] == 0
    assert table["count"].sum() == 2
    # logged where the labels are checked (the manifest) and by the QC job
    logged = [r for r in caplog.records if words in r.getMessage()]
    assert {r.name for r in logged} == {"rliac.data.prepare", "rliac.qc"}
    assert "2 warning(s): 2 box_outside_image." in (root / "warnings.html").read_text()


def test_gaps_in_the_frame_numbering_are_logged_and_counted(building, caplog):
    root, config = building
    for i in (2, 3):
        for path in frame_paths(root / "data", "background", "background_1", i):
            path.unlink()
    table = run_job(root, config, [graph_file(root / "short.json")], caplog)
    hit = row(table, "frame_numbering_gap", "background/background_1")
    assert hit["count"] == 2
    assert "frame(s) 2-3 of 1..5 are missing (background_1_2.png" in hit["example"]
    assert table["count"].sum() == 2
    assert any(hit["example"] == r.getMessage() for r in caplog.records)


def _give_learner(obj, sequence, learner_name):
    names = [lr["name"] for lr in obj["learners"]]
    region = next(r for r in obj["regions"] if r["frames"]["sequence"] == sequence)
    region["learner"] = names.index(learner_name)
    return region["id"]


def _give_frames(obj, corridor, frames):
    region = next(r for r in obj["regions"] if r["corridor"] is corridor)
    region["frames"] = frames
    return region["id"]


@pytest.mark.parametrize(
    ("spoil", "words"),
    [
        (
            lambda obj: _give_learner(obj, "room1_1", "room2_1"),
            "belongs to learner 'room2_1' (sequence 'room2_1') but takes its frames from "
            "'room1_1', the sequence of learner 'room1_1'",
        ),
        (
            lambda obj: _give_frames(obj, False, {"sequence": "background_1", "region": 1}),
            "takes its frames from 'background_1', a corridor sequence",
        ),
        (
            lambda obj: _give_frames(obj, True, {"sequence": "room2_1", "region": 0}),
            "takes its frames from 'room2_1', the sequence of room learner 'room2_1'",
        ),
    ],
    ids=["another room's learner", "room region with corridor frames", "corridor with room's"],
)
def test_regions_with_another_learners_frames_are_logged_and_counted(
    building, caplog, spoil, words
):
    root, config = building
    clean = graph_file(root / "long.json")
    spoiled = graph_file(root / "short.json", spoil)
    table = run_job(root, config, [spoiled, clean], caplog)
    hit = row(table, "region_frames_of_another_learner", "short.json")
    assert hit["count"] == 1 and words in hit["example"], hit["example"]
    assert not hit["example"].startswith(str(spoiled))  # the file is in `source`
    assert row(table, "region_frames_of_another_learner", "long.json")["count"] == 0
    assert table["count"].sum() == 1
    assert any(words in r.getMessage() and r.name == "rliac.formats.graph" for r in caplog.records)


def test_a_bad_warnings_table_names_file_line_and_column(tmp_path):
    path = tmp_path / "warnings.tsv"
    path.write_text("stage\tkind\tsource\tcount\texample\ndata\tframe_numbering_gap\tx\t-1\t\n")
    with pytest.raises(DataError, match=r"warnings\.tsv:2:4: .*count"):
        read_warnings(path)


def test_the_ci_workflow_writes_the_table(ci_data):
    table = read_warnings(ci_data / "results/ci/qc/warnings.tsv")
    config = rliac.config.load_config(rliac.config.default_config_path().parent / "ci.yaml")
    names = [seq for _, seq, _ in rliac.config.sequences(config)]
    gaps = table[table["kind"] == "frame_numbering_gap"]
    assert [s.rsplit("/", 1)[1] for s in gaps["source"]] == names
    graphs = table[table["kind"] == "region_frames_of_another_learner"]["source"]
    assert [s.rsplit("/", 1)[1] for s in graphs] == [
        f"{g}.json" for g in config["simulation"]["graphs"]
    ]
    # the synthetic building is clean
    assert (table["count"] == 0).all()
