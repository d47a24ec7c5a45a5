"""The odometry steps file and the odometry QC job that reads it (table and top views)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image

from rliac.data.synthetic import SyntheticSpec, render_building
from rliac.errors import DataError
from rliac.formats.ground_poses import write_ground_poses
from rliac.formats.groundtruth import poses_path
from rliac.formats.odometry_steps import (
    OdometrySteps,
    read_odometry_steps,
    write_odometry_steps,
)
from rliac.formats.trajectory import read_tum, write_tum
from rliac.perception import trajectory_quality as tq
from rliac.perception.jobs import odometry_qc_job


def _steps(sequence="room1_1"):
    return OdometrySteps(
        sequence,
        ("ok", "failed", "recovered", "ok", "failed"),
        np.array([0.912345678, np.nan, 0.5, 1.0, 0.25]),
        np.array([0.0123456789, np.nan, 0.02, 0.0, 0.1]),
        np.array([0.05, np.nan, 0.07, 0.01, 1 / 3]),
    )


def test_steps_round_trip_and_layout(tmp_path):
    path = tmp_path / "room1_1_steps.json"
    write_odometry_steps(path, _steps())
    text = path.read_text()
    assert text.endswith("}\n") and text.startswith('{\n "sequence": "room1_1",\n "counts"')
    record = json.loads(text)
    assert list(record) == [
        "sequence",
        "counts",
        "status",
        "fitness",
        "inlier_rmse_m",
        "intensity_residual",
    ]
    assert record["counts"] == {"ok": 2, "recovered": 1, "failed": 2}
    assert record["fitness"][0] == 0.912346 and record["intensity_residual"][4] == 0.333333
    back = read_odometry_steps(path)
    assert back.sequence == "room1_1" and back.status == _steps().status
    assert (back.n_failed, back.n_recovered) == (2, 1)
    assert math.isnan(back.fitness[1]) and back.inlier_rmse_m[0] == 0.012346


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda r: r.pop("status"), "lack status"),
        (lambda r: r["status"].__setitem__(0, "lost"), "'status' must be a list of"),
        (lambda r: r["fitness"].pop(), "'fitness' must be a list of 5 numbers"),
        (lambda r: r["counts"].__setitem__("failed", 0), "disagree with the statuses"),
    ],
)
def test_bad_steps_files_name_the_file(tmp_path, edit, message):
    path = tmp_path / "s_steps.json"
    write_odometry_steps(path, _steps())
    record = json.loads(path.read_text())
    edit(record)
    path.write_text(json.dumps(record))
    with pytest.raises(DataError, match=f"s_steps.json: .*{message}"):
        read_odometry_steps(path)


def test_missing_or_broken_steps_file(tmp_path):
    with pytest.raises(DataError, match="none.json: odometry steps file does not exist"):
        read_odometry_steps(tmp_path / "none.json")
    (tmp_path / "b.json").write_text("{ not json")
    with pytest.raises(DataError, match="b.json: not a JSON file"):
        read_odometry_steps(tmp_path / "b.json")


def test_top_views_lay_out_panels_in_rows_of_four(tmp_path):
    rng = np.random.default_rng(0)
    views = [
        tq.TopView(f"s{k}", np.cumsum(rng.normal(size=(12, 3)), axis=0), None) for k in range(5)
    ]
    tq.plot_top_views(views, tmp_path / "five.png")
    assert Image.open(tmp_path / "five.png").size == (1600, 800)  # 4 x 2 panels of 4 in
    tq.plot_top_views(views[:2], tmp_path / "two.png")
    assert Image.open(tmp_path / "two.png").size == (800, 400)
    with pytest.raises(ValueError, match="no trajectories"):
        tq.plot_top_views([], tmp_path / "none.png")
    with pytest.raises(ValueError, match=r"estimated_xytheta must be \(N, 3\)"):
        tq.plot_top_views([tq.TopView("bad", np.zeros((4, 2)))], tmp_path / "bad.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["five.png", "two.png"]


def test_odometry_qc_job_reads_the_steps(tmp_path):
    """Perfect odometry (the true poses) has no error; the table's step counts are the
    steps files'; without ground truth the table keeps the estimate's facts only."""
    spec = SyntheticSpec(
        seed=1,
        rooms=1,
        frames_per_room=5,
        corridor_sequences=1,
        frames_per_corridor=5,
        width=64,
        height=48,
    )
    render_building(spec, tmp_path / "ds", tmp_path / "gt")
    seqs = [("room1", "room1_1"), ("background", "background_1")]
    tums, grounds, steps = [], [], []
    for k, (scene, sequence) in enumerate(seqs):
        ts, poses = read_tum(poses_path(tmp_path / "gt", scene, sequence))
        tums.append(tmp_path / f"{sequence}.tum")
        write_tum(tums[-1], ts, poses)
        grounds.append(tmp_path / f"{sequence}_ground.tsv")
        write_ground_poses(grounds[-1], np.arange(1, 6), ts, np.cumsum(np.ones((5, 3)), axis=0))
        steps.append(tmp_path / f"{sequence}_steps.json")
        status = ("ok", "failed", "ok", "recovered") if k == 0 else ("ok",) * 4
        write_odometry_steps(steps[-1], OdometrySteps(sequence, status, *np.ones((3, 4))))
    out = tmp_path / "qc"
    odometry_qc_job(tmp_path / "gt", seqs, tums, grounds, out / "t.tsv", out / "t.png", steps)
    lines = [line.split("\t") for line in (out / "t.tsv").read_text().splitlines()]
    assert lines[0] == list(tq.QC_COLUMNS)
    assert [r[0] for r in lines[1:]] == ["room1_1", "background_1"]
    assert [float(v) for v in lines[1][2:6]] == pytest.approx([0, 0, 0, 0], abs=1e-9)
    assert [r[6:] for r in lines[1:]] == [["1", "1"], ["0", "0"]]
    assert Image.open(out / "t.png").size == (800, 400)
    odometry_qc_job(None, seqs, tums, grounds, out / "r.tsv", out / "r.png")
    assert (out / "r.tsv").read_text().splitlines() == [
        "sequence\tframes\tfailed\trecovered",
        "room1_1\t5\t0\t0",
        "background_1\t5\t0\t0",
    ]
