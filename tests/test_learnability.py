"""Learnability of a room: teacher scores, ceiling, learning curves, the job and its CLI twin."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from rliac.cli import main as cli_main
from rliac.errors import DataError
from rliac.explore.learnability import (
    CURVE_COLUMNS,
    TABLE_COLUMNS,
    halfway_frames,
    learnability_job,
    learning_curve,
    pooled_error,
    room_learnability,
    room_material,
    teacher_scores,
)
from rliac.formats.regions import RegionTable, write_regions
from rliac.formats.samples import Samples, write_samples

LEARNER = {"n_estimators": 10, "max_depth": 6, "trees_per_update": 3}


def _room(
    sequence: str,
    rng: np.random.Generator,
    *,
    n_frames: int = 24,
    cells: int = 64,
    separable: bool = True,
    teacher_noise: float = 0.0,
):
    """Samples and a region table of a made-up room.

    Each cell is salient with probability 0.15; its 6 uint8 features are noise, except
    that feature 0 is high on salient cells when ``separable``.  The segmentation labels
    a random 60 % of the cells (the rest unknown), with a fraction ``teacher_noise`` of
    its labels flipped.  Every 4th frame is held out for evaluation.
    """
    truth = np.where(rng.random((n_frames, cells)) < 0.15, 255, 0).astype(np.uint8)
    feats = rng.integers(0, 256, size=(n_frames, cells, 6), dtype=np.uint8)
    if separable:
        feats[..., 0] = np.where(truth == 255, rng.integers(160, 256, truth.shape), 0).astype(
            np.uint8
        ) + np.where(truth == 0, rng.integers(0, 120, truth.shape), 0).astype(np.uint8)
    seg = truth.copy()
    flip = rng.random(truth.shape) < teacher_noise
    seg[flip] = 255 - seg[flip]
    seg[rng.random(truth.shape) >= 0.6] = 128
    frames = np.arange(1, n_frames + 1)
    samples = Samples(
        frames=frames,
        features=feats,
        segmentation=seg,
        groundtruth=truth,
        meta={"sequence": sequence, "role": "room", "grid": 8},
    )
    region = (frames - 1) * 2 // n_frames  # two regions
    roles = np.where(frames % 4 == 0, "eval", "train")
    table = RegionTable(
        frames=pd.DataFrame(
            {"sequence": sequence, "frame": frames, "region": region, "role": roles}
        ),
        centroids=pd.DataFrame(
            {
                "sequence": sequence,
                "region": [0, 1],
                "x_m": [0.0, 1.0],
                "y_m": [0.0, 0.0],
                "theta_rad": [0.0, 0.0],
                "frames": [n_frames // 2] * 2,
                "train_frames": [(roles[region == r] == "train").sum() for r in (0, 1)],
                "eval_frames": [(roles[region == r] == "eval").sum() for r in (0, 1)],
            }
        ),
    )
    return samples, table


def _write(tmp_path, rooms):
    """Write the rooms' samples and region tables; return the job's path lists."""
    sp, fp, cp = [], [], []
    for name, (samples, table) in rooms.items():
        sp.append(tmp_path / "samples" / f"{name}.npz")
        fp.append(tmp_path / "regions" / f"{name}_regions.tsv")
        cp.append(tmp_path / "regions" / f"{name}_centroids.tsv")
        sp[-1].parent.mkdir(exist_ok=True)
        fp[-1].parent.mkdir(exist_ok=True)
        write_samples(sp[-1], samples)
        write_regions(fp[-1], cp[-1], table)
    return sp, fp, cp


# --------------------------------------------------------------------------- scores


def test_pooled_error_hand_made():
    truth = np.array([[255, 255, 0, 0, 128], [0, 255, 0, 128, 0]], np.uint8)
    pred = np.array([[1, 0, 1, 0, 1], [0, 1, 0, 1, 0]], bool)
    # evaluated: 8 cells; tp = 2 ((0,0), (1,1)), fp = 1 ((0,2)), fn = 1 ((0,1))
    assert pooled_error(pred, truth) == pytest.approx(1 - 4 / 6)
    assert pooled_error(truth == 255, truth) == 0.0
    # nothing salient anywhere: F1 undefined, error 1
    assert pooled_error(np.zeros((2, 5), bool), np.zeros((2, 5), np.uint8)) == 1.0
    # predicting salient only where the truth is not evaluated costs nothing
    assert pooled_error(truth == 128, np.where(truth == 128, 128, 0).astype(np.uint8)) == 1.0


def test_teacher_scores_hand_made():
    truth = np.array([[255, 255, 255, 0, 0, 0, 128, 255]], np.uint8)
    seg = np.array([[255, 128, 0, 255, 0, 128, 255, 128]], np.uint8)
    s = teacher_scores(seg, truth)
    # labelled and evaluated: cells 0, 2, 3, 4 of 7 evaluated
    assert s["labelled_fraction"] == pytest.approx(4 / 7)
    assert s["teacher_precision"] == pytest.approx(1 / 2)  # cells 0 (right), 3 (wrong)
    assert s["teacher_recall"] == pytest.approx(1 / 2)  # salient labelled: 0, 2
    assert s["teacher_f1"] == pytest.approx(1 / 2)
    assert s["teacher_coverage"] == pytest.approx(1 / 4)  # 4 truly salient cells
    none = teacher_scores(np.full((1, 3), 128, np.uint8), np.zeros((1, 3), np.uint8))
    assert none["labelled_fraction"] == 0.0 and math.isnan(none["teacher_f1"])


def test_halfway_frames():
    assert halfway_frames(np.array([1.0, 0.9, 0.6, 0.55, 0.2])) == 3  # target 0.6
    assert halfway_frames(np.array([0.8, 0.3, 0.3])) == 2
    assert halfway_frames(np.array([0.5])) == 1
    assert halfway_frames(np.array([0.4, 0.4, 0.4])) == 1  # flat: reached at once


# --------------------------------------------------------------------------- a room


def test_learnable_room_reaches_a_low_ceiling_and_its_curve_falls():
    samples, table = _room("room1_1", np.random.default_rng(1))
    room = room_material(samples, table, "room1_1")
    assert len(room.train) == 18 and room.eval_truth.shape == (6, 64)
    row, curve = room_learnability(room, LEARNER, seed=0, seeds=3)
    assert list(row) == TABLE_COLUMNS and list(curve.columns) == CURVE_COLUMNS
    assert (row["train_frames"], row["eval_frames"], row["seeds"]) == (18, 6, 3)
    # the teacher is the truth on what it labels
    assert row["teacher_precision"] == row["teacher_recall"] == row["teacher_f1"] == 1.0
    assert 0.5 < row["labelled_fraction"] < 0.7
    assert 0.5 < row["teacher_coverage"] < 0.7
    assert row["ceiling_error"] < 0.1
    assert row["final_error"] < 0.15 and row["first_error"] > row["final_error"]
    assert 1 <= row["halfway_frames"] <= 18
    assert curve.frames.tolist() == list(range(1, 19))
    assert (curve.error_min <= curve.error_mean + 1e-12).all()
    assert (curve.error_mean <= curve.error_max + 1e-12).all()
    assert row["final_error"] == pytest.approx(curve.error_mean.iloc[-1])


def test_unlearnable_room_stays_high_and_a_noisy_teacher_shows():
    rng = np.random.default_rng(2)
    noise_room = room_material(*_room("room2_1", rng, separable=False), "room2_1")
    row, _ = room_learnability(noise_room, LEARNER, seed=0, seeds=2)
    assert row["ceiling_error"] > 0.6  # features say nothing about saliency
    noisy = room_material(*_room("room3_1", rng, teacher_noise=0.2), "room3_1")
    row, _ = room_learnability(noisy, LEARNER, seed=0, seeds=2)
    assert row["teacher_precision"] < 0.6  # 20 % of the many not-salient labels flipped
    assert row["teacher_recall"] == pytest.approx(0.8, abs=0.1)


def test_curves_are_reproducible_and_seed_dependent():
    samples, table = _room("room1_1", np.random.default_rng(3))
    room = room_material(samples, table, "room1_1")
    a = learning_curve(room, LEARNER, 0, 0)
    b = learning_curve(room, LEARNER, 0, 0)
    assert a.tobytes() == b.tobytes()
    others = [learning_curve(room, LEARNER, 0, k) for k in (1, 2)] + [
        learning_curve(room, LEARNER, 5, 0)
    ]
    assert any(not np.array_equal(a, o) for o in others)  # other orders, other forests


def test_room_without_evaluation_frames_is_refused():
    samples, table = _room("room1_1", np.random.default_rng(4))
    table.frames["role"] = "train"
    with pytest.raises(DataError, match="room1_1.*0 evaluation frames"):
        room_material(samples, table, "room1_1")
    samples, table = _room("room1_1", np.random.default_rng(4))
    table.frames.loc[0, "frame"] = 99
    with pytest.raises(DataError, match="frame 99 .* no samples"):
        room_material(samples, table, "room1_1")


# --------------------------------------------------------------------------- job and CLI


def test_job_writes_table_curves_and_figure_and_cli_is_its_twin(tmp_path):
    rng = np.random.default_rng(5)
    rooms = {
        "room1_1": _room("room1_1", rng),
        "room2_1": _room("room2_1", rng, separable=False),
    }
    sp, fp, cp = _write(tmp_path, rooms)
    out = tmp_path / "qc"
    names = list(rooms)
    learnability_job(
        names,
        sp,
        fp,
        cp,
        LEARNER,
        0,
        2,
        out / "learnability.tsv",
        out / "learnability_curves.tsv",
        out / "learnability.png",
    )
    table = pd.read_csv(out / "learnability.tsv", sep="\t")
    assert list(table.columns) == TABLE_COLUMNS
    assert table.sequence.tolist() == names
    assert table.ceiling_error[0] < 0.1 < 0.6 < table.ceiling_error[1]
    curves = pd.read_csv(out / "learnability_curves.tsv", sep="\t")
    assert list(curves.columns) == CURVE_COLUMNS
    assert curves.groupby("sequence").frames.max().tolist() == [18, 18]
    png = (out / "learnability.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    # the rliac twin, from the folders and a configuration file
    cfg = tmp_path / "x.yaml"
    cfg.write_text(
        "experiment: x\nlearner:\n  n_estimators: 10\n  max_depth: 6\n  trees_per_update: 3\n"
    )
    args = ["learnability", "--regions-dir", str(tmp_path / "regions")]
    args += ["--samples-dir", str(tmp_path / "samples"), "--config", str(cfg)]
    args += ["--sequence", "room1_1", "--sequence", "room2_1", "--seeds", "2"]
    assert cli_main([*args, "--out-dir", str(tmp_path / "cli")]) == 0
    for name in ("learnability.tsv", "learnability_curves.tsv", "learnability.png"):
        assert (tmp_path / "cli" / name).read_bytes() == (out / name).read_bytes(), name


def test_job_refuses_mismatched_inputs_and_leaves_nothing(tmp_path):
    rng = np.random.default_rng(6)
    sp, fp, cp = _write(tmp_path, {"room1_1": _room("room1_1", rng)})
    outs = [tmp_path / "qc" / n for n in ("t.tsv", "c.tsv", "f.png")]
    with pytest.raises(DataError, match="1 rooms, 1 sample files, 0 region tables"):
        learnability_job(["room1_1"], sp, [], cp, LEARNER, 0, 1, *outs)
    with pytest.raises(DataError, match="samples of room1_1, expected room9_1"):
        learnability_job(["room9_1"], sp, fp, cp, LEARNER, 0, 1, *outs)
    assert not (tmp_path / "qc").exists()
    # a missing file is named
    with pytest.raises(DataError, match="nowhere.npz"):
        learnability_job(["room1_1"], [tmp_path / "nowhere.npz"], fp, cp, LEARNER, 0, 1, *outs)
