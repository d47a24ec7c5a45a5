"""The ``rliac`` command: subcommands run steps on their own; bad input exits 2 with a
message naming the file or key."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from rliac.cli import main
from rliac.formats.frames import Box, frame_paths, labels_path, write_boxes, write_depth, write_rgb


def _tiny_dataset(root, frames=3, size=(12, 16), corridor=False):
    h, w = size
    sequences = [("desk", "desk_1")] + ([("background", "background_1")] if corridor else [])
    for i in range(1, frames + 1):
        for scene, seq in sequences:
            rgb_p, depth_p = frame_paths(root, scene, seq, i)
            write_rgb(rgb_p, np.full((h, w, 3), i, np.uint8))
            write_depth(depth_p, np.full((h, w), 1000 + i, np.uint16))
    write_boxes(
        labels_path(root, "desk", "desk_1"),
        [[Box("bowl", 1, 2, 5, 3, 7)]] + [[] for _ in range(frames - 1)],
    )


def _real_config(tmp_path, room_sequences):
    """A configuration of the real-dataset kind pointing at ``tmp_path / "ds"``."""
    cfg = {
        "experiment": "tiny",
        "dataset": {
            "source": "rgbd-scenes",
            "root": str(tmp_path / "ds"),
            "room_sequences": room_sequences,
            "corridor_sequences": ["background_1"],
        },
    }
    path = tmp_path / "tiny.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_config_check(capsys, repo):
    assert main(["config", "check", str(repo / "config/ci.yaml"), "--show"]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "frames_per_room" in out


def test_config_check_names_the_key(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiment: x\nsynthetic:\n  rooms: -1\n")
    assert main(["config", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "'synthetic.rooms'" in err and "bad.yaml" in err


@pytest.mark.parametrize(
    ("text", "key", "words"),
    [
        ("synthetic:\n  rooms: 3.0\n", "synthetic.rooms", "3.0 is not of type 'integer'"),
        (
            "synthetic:\n  corridor_sequences: 1.0\n",
            "synthetic.corridor_sequences",
            "1.0 is not of type 'integer'",
        ),
        ("simulation:\n  grid: 12.0\n", "simulation.grid", "12.0 is not of type 'integer'"),
        (f"experiment: {'e' * 300}\n", "experiment", "300 characters, more than the 100"),
    ],
)
def test_config_check_refuses_a_float_count_and_a_long_name(text, key, words, tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiment: x\n" + text if not text.startswith("experiment") else text)
    assert main(["config", "check", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: invalid value for '{key}': {words}" in err, err
    assert "Traceback" not in err and len(err.splitlines()) == 1


def test_dataset_index_and_check(tmp_path, capsys):
    _tiny_dataset(tmp_path / "ds")
    assert main(["dataset", "index", str(tmp_path / "ds"), "--json"]) == 0
    rows = yaml.safe_load(capsys.readouterr().out)
    assert rows == [
        {
            "scene": "desk",
            "sequence": "desk_1",
            "frames": 3,
            "labels": str(labels_path(tmp_path / "ds", "desk", "desk_1")),
        }
    ]
    assert main(["dataset", "check", str(tmp_path / "ds")]) == 0
    assert "desk_1: 3 frames, 1 boxes: ok" in capsys.readouterr().out


def test_dataset_check_names_a_corrupt_frame(tmp_path, capsys):
    _tiny_dataset(tmp_path / "ds")
    _, depth_p = frame_paths(tmp_path / "ds", "desk", "desk_1", 2)
    depth_p.write_bytes(b"\x89PNG\r\n\x1a\n not really")
    assert main(["dataset", "check", str(tmp_path / "ds")]) == 2
    assert str(depth_p) in capsys.readouterr().err


def test_missing_root_is_a_clear_error(tmp_path, capsys):
    assert main(["dataset", "index", str(tmp_path / "nope")]) == 2
    assert "nope" in capsys.readouterr().err


def test_prepare_on_a_real_layout_folder(tmp_path, capsys):
    _tiny_dataset(tmp_path / "ds", size=(480, 640), corridor=True)
    path = _real_config(tmp_path, ["desk_1"])
    out = tmp_path / "dataset.json"
    assert main(["prepare", "--config", str(path), "--out", str(out), "--all-frames"]) == 0
    from rliac.formats.manifest import read_manifest

    m = read_manifest(out)
    assert [s.sequence for s in m.sequences] == ["desk_1", "background_1"]
    assert m.sequences[0].frames == 3 and m.groundtruth_root is None


def test_prepare_refuses_a_missing_sequence(tmp_path, capsys):
    _tiny_dataset(tmp_path / "ds", size=(480, 640), corridor=True)
    path = _real_config(tmp_path, ["desk_1", "table_1"])
    assert main(["prepare", "--config", str(path), "--out", str(tmp_path / "m.json")]) == 2
    err = capsys.readouterr().err
    assert "table_1" in err and "desk_1" in err
    assert not (tmp_path / "m.json").exists()


def test_prepare_refuses_frames_that_do_not_match_the_camera(tmp_path, capsys):
    _tiny_dataset(tmp_path / "ds", size=(12, 16), corridor=True)
    path = _real_config(tmp_path, ["desk_1"])
    assert main(["prepare", "--config", str(path), "--out", str(tmp_path / "m.json")]) == 2
    assert "camera" in capsys.readouterr().err


def test_qc_warnings_names_a_missing_graph_and_writes_nothing(tmp_path, capsys):
    _tiny_dataset(tmp_path / "ds", size=(480, 640), corridor=True)
    path = _real_config(tmp_path, ["desk_1"])
    manifest = tmp_path / "dataset.json"
    assert main(["prepare", "--config", str(path), "--out", str(manifest)]) == 0
    capsys.readouterr()
    graph, out = tmp_path / "graphs" / "short.json", tmp_path / "qc"
    args = ["qc", "warnings", "--manifest", str(manifest), "--graph", str(graph)]
    assert main([*args, "--out-dir", str(out)]) == 2
    assert f"navigation graph not found: {graph}" in capsys.readouterr().err
    assert not (out / "warnings.tsv").exists() and not (out / "warnings.html").exists()
    assert (
        main(
            [
                "qc",
                "warnings",
                "--manifest",
                str(tmp_path / "no.json"),
                "--graph",
                str(graph),
                "--out-dir",
                str(out),
            ]
        )
        == 2
    )
    assert "no.json" in capsys.readouterr().err


def test_download_offline_says_what_to_do(tmp_path, capsys):
    import socket

    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    code = main(
        [
            "download",
            "--url",
            f"http://127.0.0.1:{port}/rgbd-scenes.tar",
            "--out",
            str(tmp_path / "out"),
            "--cache-dir",
            str(tmp_path / "cache"),
            "--timeout",
            "5",
        ]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert "rgbd-scenes.tar" in err and "dataset.root" in err
    assert not (tmp_path / "out").exists()


def test_unknown_subcommand_exits_nonzero():
    with pytest.raises(SystemExit) as e:
        main(["frobnicate"])
    assert e.value.code != 0


REGION_MAP = """# region = [up, down, left, right, stay], [times], [model]
0 = [0,1,0,0,0], [4,8,4,4,4], [0];
1 = [0,1,1,2,1], [8,4,4,8,4], [0];
2 = [2,2,1,2,2], [4,4,8,4,4], [1];
"""


def test_graph_region_map_import_and_export(tmp_path, capsys):
    import json

    src = tmp_path / "region_map.dat"
    src.write_text(REGION_MAP)
    out = tmp_path / "g.json"
    assert main(["graph", "import-region-map", str(src), "--out", str(out)]) == 0
    g = json.loads(out.read_text())
    assert len(g["regions"]) == 3
    r0 = g["regions"][0]
    assert r0["neighbours"]["up"] is None and r0["neighbours"]["down"] == 1
    assert r0["travel_time_s"]["down"] == 8
    back = tmp_path / "back.dat"
    assert main(["graph", "export-region-map", str(out), "--out", str(back)]) == 0
    lines = [ln for ln in back.read_text().splitlines() if not ln.startswith("#")]
    assert lines == [ln for ln in REGION_MAP.splitlines() if not ln.startswith("#")]


def test_graph_import_names_the_bad_line(tmp_path, capsys):
    src = tmp_path / "bad.dat"
    src.write_text(REGION_MAP + "3 = [3,3,3], [4,4,4,4,4], [1];\n")
    assert main(["graph", "import-region-map", str(src), "--out", str(tmp_path / "x.json")]) == 2
    assert "bad.dat:5" in capsys.readouterr().err
    assert not (tmp_path / "x.json").exists()


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ([], "default"),
        (["-n", "--cores", "1", "--configfile", "config/ci.yaml"], "ci"),
        (["--configfile", "config/ci.yaml", "--config", "experiment=mine", "seed=3"], "mine"),
        (
            ["results/ci/tables/claims.tsv", "--configfiles", "config/rgbd-scenes.yaml"],
            "rgbd-scenes",
        ),
    ],
)
def test_config_experiment_follows_snakemake_merging(repo, monkeypatch, capsys, args, name):
    monkeypatch.chdir(repo)
    assert main(["config", "experiment", "--", *args]) == 0
    assert capsys.readouterr().out.strip() == name


def test_results_commands_on_a_fake_sweep(tmp_path, capsys):
    from rliac.formats.result_tables import read_claims, read_summary

    from .fake_runs import write_fake_sweep

    combos = {
        ("short", "rnd", "progress"): {"speed": 0.3},
        ("short", "rnd_learn", "progress"): {"speed": 1.0},
    }
    write_fake_sweep(tmp_path, combos, seeds=3)
    cfg = tmp_path / "c.yaml"
    cfg.write_text(
        yaml.safe_dump(
            {
                "experiment": "t",
                "simulation": {
                    "graphs": ["short"],
                    "seeds": 3,
                    "time_budget_s": 300,
                    "strategies": ["rnd", "rnd_learn"],
                    "motivations": ["progress"],
                },
            }
        )
    )
    out = tmp_path / "out"
    for what in ("summary", "claims", "fig6", "fig7"):
        args = ["results", what, "--runs", str(tmp_path / "runs"), "--config", str(cfg)]
        assert main([*args, "--out", str(out)]) == 0
    assert len(read_summary(out / "summary.tsv")) == 2
    claims = read_claims(out / "claims.tsv")
    assert "not tested" in set(claims.verdict)  # IAC and RL-IAC are not in this sweep
    assert (out / "fig7_error_vs_time.png").stat().st_size > 0
    assert main(["results", "summary", "--runs", str(tmp_path / "none"), "--out", str(out)]) == 2
    assert "no run tables" in capsys.readouterr().err


def test_results_blocks_grades_the_claims_on_blocks_of_seeds(tmp_path, capsys):
    import pandas as pd

    from rliac.analysis.claims import CLAIMS, ClaimParams, evaluate_claims
    from rliac.analysis.runs import load_runs

    from .fake_runs import write_fake_sweep

    combos = {
        ("short", "rnd", "progress"): {"speed": 0.3},
        ("short", "rnd_learn", "progress"): {"speed": 1.0},
        ("short", "iac", "progress"): {"speed": 0.3},
    }
    paths = write_fake_sweep(tmp_path, combos, seeds=6)
    cfg = tmp_path / "c.yaml"
    sim = {"graphs": ["short"], "seeds": 6, "time_budget_s": 300}
    cfg.write_text(yaml.safe_dump({"experiment": "t", "simulation": sim}))
    args = ["results", "blocks", "--runs", str(tmp_path / "runs"), "--config", str(cfg)]
    claim = "fig7-rndlearn-beats-iac"
    out = tmp_path / "out"
    assert main([*args, "--block", "3", "--claim", claim, "--out", str(out)]) == 0
    log = capsys.readouterr().err
    table = pd.read_csv(out / "claims_by_seed_block.tsv", sep="\t")
    assert list(table.block) == ["0-2", "3-5", "all"] and set(table.id) == {claim}
    # every seed: the claims table's own row
    params = ClaimParams(horizon_s=300.0, seed=0)
    full = evaluate_claims(load_runs(paths), params, CLAIMS)
    (expected,) = full[(full.id == claim) & (full.graph == "short")].itertuples()
    (got,) = table[table.block == "all"].itertuples()
    assert (got.verdict, got.n) == (expected.verdict, 6)
    assert got.effect == pytest.approx(expected.effect)
    assert f"{claim} (short):" in log and "over 2 blocks of 3 seeds" in log
    # an unknown claim or block: refused, naming it, nothing written
    bad = tmp_path / "bad"
    assert main([*args, "--claim", "fig7-nope", "--out", str(bad)]) == 2
    assert "fig7-nope" in capsys.readouterr().err
    assert main([*args, "--block", "0", "--out", str(bad)]) == 2
    assert "--block" in capsys.readouterr().err
    assert not bad.exists()


def test_results_claims_reads_the_navigation_graphs(tmp_path, capsys):
    from rliac.formats.graph import write_graph
    from rliac.formats.result_tables import read_claims

    from .fake_runs import write_fake_sweep
    from .test_analysis import fake_graph

    combos = {("long", "rliac_backward", "novelty"): {"corridor_share": 0.5}}
    write_fake_sweep(tmp_path, combos, seeds=5)
    cfg = tmp_path / "c.yaml"
    sim = {"graphs": ["long"], "seeds": 5, "time_budget_s": 300, "motivations": ["novelty"]}
    res = {"fig6": {"graph": "long", "strategy": "rliac_backward", "motivation": "novelty"}}
    cfg.write_text(yaml.safe_dump({"experiment": "t", "simulation": sim, "results": res}))
    args = ["results", "claims", "--runs", str(tmp_path / "runs"), "--config", str(cfg)]

    def novelty(out):
        claims = read_claims(out / "claims.tsv")
        (row,) = claims[claims.id == "fig9-novelty-corridor"].itertuples()
        return row

    # no graphs beside the runs: the novelty claim is not tested, saying why
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert novelty(tmp_path / "a").verdict == "not tested"
    assert "navigation graph" in novelty(tmp_path / "a").statistic
    assert (tmp_path / "a" / "claims_verdicts.rst").read_text().startswith("**Claims as")
    # the graphs in the runs' sibling folder (the workflow's layout) are found
    (tmp_path / "graphs").mkdir()
    write_graph(tmp_path / "graphs" / "long.json", fake_graph([False, True]))  # half corridor
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    row = novelty(tmp_path / "b")
    assert row.verdict != "not tested" and "regions of graph long: 0.5" in row.statistic
    # an explicit folder without the graph: refused, naming the file
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main([*args, "--graphs", str(empty), "--out", str(tmp_path / "c")]) == 2
    assert str(empty / "long.json") in capsys.readouterr().err
    assert not (tmp_path / "c" / "claims.tsv").exists()


def test_samples_grid_defaults_to_the_schemas(tmp_path, monkeypatch):
    """``rliac samples`` without ``--grid`` samples on the schema's ``simulation.grid``
    (one source of truth with the workflow), and ``--grid`` overrides it."""
    import rliac.explore.jobs as jobs
    from rliac.config import section_values

    seen = []

    def record(cache, grid, out, logger=None):
        seen.append(grid)

    monkeypatch.setattr(jobs, "samples_job", record)
    cache, out = tmp_path / "c.mcap", tmp_path / "s.npz"
    assert main(["samples", "--cache", str(cache), "--out", str(out)]) == 0
    assert main(["samples", "--cache", str(cache), "--grid", "7", "--out", str(out)]) == 0
    assert seen == [section_values("simulation", {})["grid"], 7]
    assert seen[0] == 12  # the authors' R on RGB-D Scenes
