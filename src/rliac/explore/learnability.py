"""How learnable each room is: the teacher, the ceiling and the learning curve.

A room's error in the exploration runs (Fig. 6) levels off somewhere; three numbers per
room say why, measured on the learning samples (:mod:`rliac.formats.samples`) and the
region table (:mod:`rliac.formats.regions`) of its sequence:

``teacher``
    The depth segmentation's salient / not-salient labels, which the learner is trained
    on, against the ground truth, on the room's training frames: precision, recall and
    F1 of the *salient* label over the cells both label (the segmentation not unknown,
    the truth evaluated), the share of cells the segmentation labels at all, and the
    share of the truly salient cells it labels salient (``teacher_coverage``).  A learner
    cannot be better than its teacher on what the teacher labels; it may generalise to
    what the teacher leaves unknown.
``ceiling``
    The error of a forest (:class:`rliac.explore.learner.OnlineRandomForest`, the
    ``learner`` configuration) trained at once on every training frame of the room, on
    the room's evaluation frames: the best the room's learner does with everything its
    sequence offers.
``learning curve``
    The error after each of the room's training frames, given to a fresh forest one at
    a time in a random order, as in the simulation (a frame without labelled cells
    teaches nothing); mean and spread over ``seeds`` orders.  ``halfway_frames`` is the
    number of frames the mean curve needs to get halfway from its first error (after
    one frame) to its final one (after all of them): a room's *rate*.

Errors are ``1 - F1`` of the forest's saliency (salient when at least half the trees
vote salient) against the ground truth, pooled over all evaluated cells of the room's
evaluation frames; an undefined F1 (nothing salient in the truth nor in the prediction)
is an error of 1.

Randomness: for room ``sequence`` and seed number ``k`` the frame order and the forest's
``random_state`` come from ``numpy.random.SeedSequence([seed, crc32(sequence), k])``;
the same inputs and seed give the same tables.

Outputs (:func:`learnability_job`): ``qc/learnability.tsv`` (one row per room, columns
:data:`TABLE_COLUMNS`), ``qc/learnability_curves.tsv`` (one row per room and number of
frames, :data:`CURVE_COLUMNS`) and the figure ``qc/learnability.png``.
"""

from __future__ import annotations

import logging
import math
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from rliac.errors import DataError
from rliac.explore.learner import OnlineRandomForest
from rliac.formats.cache import SALIENT, UNKNOWN
from rliac.formats.regions import RegionTable, read_regions
from rliac.formats.samples import Samples, read_samples
from rliac.formats.tsv import write_tsv

log = logging.getLogger(__name__)

TABLE_COLUMNS = [
    "sequence",
    "train_frames",
    "eval_frames",
    "truth_salient_fraction",
    "labelled_fraction",
    "teacher_precision",
    "teacher_recall",
    "teacher_f1",
    "teacher_coverage",
    "ceiling_error",
    "ceiling_error_std",
    "first_error",
    "final_error",
    "final_error_std",
    "halfway_frames",
    "seeds",
]
"""Columns of ``learnability.tsv``, in order."""

CURVE_COLUMNS = ["sequence", "frames", "error_mean", "error_std", "error_min", "error_max"]
"""Columns of ``learnability_curves.tsv``, in order."""


@dataclass
class RoomMaterial:
    """What one room offers its learner.

    Attributes
    ----------
    sequence : str
    train : list of (X (n, C) uint8, y (n,) uint8)
        Per training frame, the cells the segmentation labels and their labels (1 =
        salient).
    train_segmentation, train_truth : ndarray, (T, R*R) uint8
        Segmentation labels and ground truth of the training frames (255 / 0 / 128).
    eval_features : ndarray, (F, R*R, C) uint8
    eval_truth : ndarray, (F, R*R) uint8
        The evaluation frames' features and ground truth.
    """

    sequence: str
    train: list[tuple[np.ndarray, np.ndarray]]
    train_segmentation: np.ndarray
    train_truth: np.ndarray
    eval_features: np.ndarray
    eval_truth: np.ndarray


def room_material(samples: Samples, table: RegionTable, sequence: str) -> RoomMaterial:
    """The training and evaluation frames of one room from its samples and region table.

    Raises
    ------
    DataError
        If a frame of the region table has no samples, or the room has no training or
        no evaluation frame.
    """
    f = table.frames
    train_ids = f.loc[f.role == "train", "frame"].astype(int).tolist()
    eval_ids = f.loc[f.role == "eval", "frame"].astype(int).tolist()
    if not train_ids or not eval_ids:
        raise DataError(
            f"{sequence}: the region table has {len(train_ids)} training and "
            f"{len(eval_ids)} evaluation frames; both must be > 0"
        )
    try:
        tr = [samples.index_of(k) for k in train_ids]
        ev = [samples.index_of(k) for k in eval_ids]
    except KeyError as exc:
        raise DataError(
            f"{sequence}: frame {exc.args[0]} of the region table has no samples"
        ) from None
    train = []
    for k in tr:
        keep = samples.segmentation[k] != UNKNOWN
        train.append(
            (
                np.ascontiguousarray(samples.features[k][keep]),
                (samples.segmentation[k][keep] == SALIENT).astype(np.uint8),
            )
        )
    return RoomMaterial(
        sequence=sequence,
        train=train,
        train_segmentation=samples.segmentation[tr],
        train_truth=samples.groundtruth[tr],
        eval_features=samples.features[ev],
        eval_truth=samples.groundtruth[ev],
    )


def pooled_error(salient: np.ndarray, truth: np.ndarray) -> float:
    """``1 - F1`` pooled over every evaluated cell.

    Parameters
    ----------
    salient : ndarray, bool, any shape
        Predicted salient cells.
    truth : ndarray, uint8, same shape
        255 salient, 0 not salient, 128 not evaluated.

    Returns
    -------
    float
        In [0, 1]; 1 when F1 is undefined (no salient cell in the truth nor predicted).
    """
    ev = truth != UNKNOWN
    pos = truth == SALIENT
    tp = int(np.sum(salient & pos))
    fp = int(np.sum(salient & ~pos & ev))
    fn = int(np.sum(~salient & pos))
    den = 2 * tp + fp + fn
    return 1.0 - (2 * tp / den if den else 0.0)


def _ratio(num: int, den: int) -> float:
    return num / den if den else math.nan


def teacher_scores(segmentation: np.ndarray, truth: np.ndarray) -> dict[str, float]:
    """How good the segmentation's labels are as a teacher.

    Parameters
    ----------
    segmentation, truth : ndarray, (N, n) uint8
        Labels and ground truth (255 / 0 / 128) of the same cells.

    Returns
    -------
    dict
        ``labelled_fraction`` (cells the segmentation labels, of the evaluated ones),
        ``teacher_precision``, ``teacher_recall``, ``teacher_f1`` of the salient label
        over the cells both label, ``teacher_coverage`` (truly salient cells labelled
        salient, of all truly salient cells); NaN where undefined.
    """
    ev = truth != UNKNOWN
    lab = (segmentation != UNKNOWN) & ev
    pred = (segmentation == SALIENT) & lab
    pos = truth == SALIENT
    tp = int(np.sum(pred & pos))
    n_pred = int(pred.sum())
    n_pos_lab = int(np.sum(pos & lab))
    precision = _ratio(tp, n_pred)
    recall = _ratio(tp, n_pos_lab)
    f1 = _ratio(2 * tp, n_pred + n_pos_lab)
    return {
        "labelled_fraction": _ratio(int(lab.sum()), int(ev.sum())),
        "teacher_precision": precision,
        "teacher_recall": recall,
        "teacher_f1": f1,
        "teacher_coverage": _ratio(tp, int(pos.sum())),
    }


def _forest_error(forest: OnlineRandomForest | None, room: RoomMaterial) -> float:
    f, n, c = room.eval_features.shape
    if forest is None:
        return pooled_error(np.zeros((f, n), bool), room.eval_truth)
    sal = forest.predict_proba(room.eval_features.reshape(f * n, c))[:, 1].reshape(f, n)
    return pooled_error(sal >= 0.5, room.eval_truth)


def _seed_sequence(seed: int, sequence: str, k: int) -> np.random.SeedSequence:
    return np.random.SeedSequence([int(seed), zlib.crc32(sequence.encode("utf-8")), int(k)])


def learning_curve(
    room: RoomMaterial, learner: Mapping[str, Any] | None, seed: int, k: int
) -> np.ndarray:
    """Errors (T,) float64 after 1..T training frames in the random order of seed ``k``."""
    order_ss, forest_ss = _seed_sequence(seed, room.sequence, k).spawn(2)
    order = np.random.default_rng(order_ss).permutation(len(room.train))
    forest_seed = int(forest_ss.generate_state(1)[0])
    forest = OnlineRandomForest.from_config(learner or {}, random_state=forest_seed)
    fitted = False
    errors = np.empty(len(order))
    for i, j in enumerate(order):
        X, y = room.train[int(j)]
        if len(y):  # a frame without labelled cells teaches nothing
            forest.partial_fit(X, y)
            fitted = True
        errors[i] = _forest_error(forest if fitted else None, room)
    return errors


def ceiling_error(
    room: RoomMaterial, learner: Mapping[str, Any] | None, seed: int, k: int
) -> float:
    """Error of a forest trained at once on every training frame (seed number ``k``)."""
    X = np.concatenate([x for x, _ in room.train])
    y = np.concatenate([t for _, t in room.train])
    if not len(y):
        return _forest_error(None, room)
    forest_ss = _seed_sequence(seed, room.sequence, k).spawn(3)[2]
    forest = OnlineRandomForest.from_config(
        learner or {}, random_state=int(forest_ss.generate_state(1)[0])
    )
    return _forest_error(forest.partial_fit(X, y), room)


def halfway_frames(curve: np.ndarray) -> int:
    """Frames (1-based) the curve (T,) needs to reach halfway from its first value to its
    last: the first ``i`` with ``curve[i - 1] <= (curve[0] + curve[-1]) / 2``."""
    curve = np.asarray(curve, float)
    target = 0.5 * (curve[0] + curve[-1])
    return int(np.flatnonzero(curve <= target + 1e-12)[0]) + 1


def room_learnability(
    room: RoomMaterial,
    learner: Mapping[str, Any] | None,
    seed: int,
    seeds: int,
) -> tuple[dict[str, Any], pd.DataFrame]:
    """One room's row of the table (:data:`TABLE_COLUMNS`) and its curve
    (:data:`CURVE_COLUMNS`) over ``seeds`` random orders."""
    if seeds < 1:
        raise ValueError(f"seeds must be >= 1, got {seeds}")
    curves = np.stack([learning_curve(room, learner, seed, k) for k in range(seeds)])
    ceilings = np.array([ceiling_error(room, learner, seed, k) for k in range(seeds)])
    mean = curves.mean(axis=0)
    ev = room.eval_truth != UNKNOWN
    row: dict[str, Any] = {
        "sequence": room.sequence,
        "train_frames": len(room.train),
        "eval_frames": len(room.eval_truth),
        "truth_salient_fraction": _ratio(int((room.eval_truth == SALIENT).sum()), int(ev.sum())),
        **teacher_scores(room.train_segmentation, room.train_truth),
        "ceiling_error": float(ceilings.mean()),
        "ceiling_error_std": float(ceilings.std()),
        "first_error": float(mean[0]),
        "final_error": float(mean[-1]),
        "final_error_std": float(curves[:, -1].std()),
        "halfway_frames": halfway_frames(mean),
        "seeds": int(seeds),
    }
    curve = pd.DataFrame(
        {
            "sequence": room.sequence,
            "frames": np.arange(1, curves.shape[1] + 1),
            "error_mean": mean,
            "error_std": curves.std(axis=0),
            "error_min": curves.min(axis=0),
            "error_max": curves.max(axis=0),
        }
    )
    return {c: row[c] for c in TABLE_COLUMNS}, curve[CURVE_COLUMNS]


def plot_learnability(table: pd.DataFrame, curves: pd.DataFrame, out_paths: Sequence[str | Path]):
    """Learning curves (mean +- std over orders, the ceiling dashed) and, per room, the
    teacher's F1, the share of object cells it labels salient and the ceiling's F1;
    written with :func:`rliac.plotting.save_figure`."""
    import matplotlib.style
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from rliac.plotting import save_figure

    with matplotlib.style.context("default"):
        fig = Figure(figsize=(11.0, 4.2), dpi=100, layout="constrained")
        FigureCanvasAgg(fig)
        ax, bx = fig.subplots(1, 2, width_ratios=[1.6, 1.0])
        colours = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
        for i, row in enumerate(table.itertuples(index=False)):
            c = colours[i % len(colours)]
            cv = curves[curves.sequence == row.sequence]
            x = cv.frames.to_numpy()
            m, s = cv.error_mean.to_numpy(), cv.error_std.to_numpy()
            ax.plot(x, m, color=c, label=f"{row.sequence} (halfway: {row.halfway_frames})")
            ax.fill_between(x, np.clip(m - s, 0, 1), np.clip(m + s, 0, 1), color=c, alpha=0.2)
            ax.axhline(row.ceiling_error, color=c, ls="--", lw=1)
            ax.plot([row.halfway_frames], [m[row.halfway_frames - 1]], "o", color=c, ms=5)
        ax.set_xlabel("training frames learnt (random order)")
        ax.set_ylabel("error (1 - F1, pooled over evaluation frames)")
        ax.set_ylim(0, 1.02)
        ax.set_title("(a) learning curves; dashed: forest trained on all frames")
        ax.legend(fontsize=8)
        idx = np.arange(len(table))
        bx.bar(idx - 0.27, table.teacher_f1, 0.27, label="teacher F1 (on its labels)")
        bx.bar(idx, table.teacher_coverage, 0.27, label="object cells the teacher labels")
        bx.bar(idx + 0.27, 1 - table.ceiling_error, 0.27, label="ceiling F1 (all frames)")
        bx.set_xticks(idx, table.sequence, rotation=30, ha="right")
        bx.set_ylim(0, 1.3)
        bx.set_yticks(np.linspace(0, 1, 6))
        bx.set_ylabel("F1, share")
        bx.set_title("(b) teacher and ceiling")
        bx.legend(fontsize=7, loc="upper center", ncols=2)
        save_figure(fig, out_paths)


def learnability_job(
    sequences: Sequence[str],
    samples_paths: Sequence[str | Path],
    frames_paths: Sequence[str | Path],
    centroids_paths: Sequence[str | Path],
    learner: Mapping[str, Any] | None,
    seed: int,
    seeds: int,
    out_table: str | Path,
    out_curves: str | Path,
    out_figure: str | Path,
    *,
    logger: logging.Logger | None = None,
) -> None:
    """Learnability of every room -> the table, the curves and the figure.

    ``sequences[i]`` is the room whose samples are ``samples_paths[i]`` and whose region
    table is ``frames_paths[i]`` / ``centroids_paths[i]``.

    Raises
    ------
    DataError
        If the lists differ in length, a file names another sequence, or a room has no
        training or evaluation frame.
    """
    logger = logger or log
    n = len(sequences)
    if not (len(samples_paths) == len(frames_paths) == len(centroids_paths) == n) or not n:
        raise DataError(
            f"learnability: {n} rooms, {len(samples_paths)} sample files, "
            f"{len(frames_paths)} region tables and {len(centroids_paths)} centroid "
            "tables; expected the same number, at least one"
        )
    rows, curves = [], []
    for seq, sp, fp, cp in zip(
        sequences, samples_paths, frames_paths, centroids_paths, strict=True
    ):
        s = read_samples(sp)
        if s.meta.get("sequence") not in (None, seq):
            raise DataError(f"{sp}: samples of {s.meta.get('sequence')}, expected {seq}")
        t = read_regions(fp, cp)
        if set(t.frames.sequence.astype(str)) != {seq}:
            raise DataError(f"{fp}: a region table of {seq} expected")
        row, curve = room_learnability(room_material(s, t, seq), learner, seed, seeds)
        logger.info(
            "%s: teacher F1 %.3f (labels %.0f%% of cells), ceiling error %.3f, "
            "curve %.3f -> %.3f, halfway after %d of %d frames",
            seq,
            row["teacher_f1"],
            100 * row["labelled_fraction"],
            row["ceiling_error"],
            row["first_error"],
            row["final_error"],
            row["halfway_frames"],
            row["train_frames"],
        )
        rows.append(row)
        curves.append(curve)
    table = pd.DataFrame(rows, columns=TABLE_COLUMNS)
    curve_table = pd.concat(curves, ignore_index=True)
    write_tsv(table, out_table, float_format="%.4f")
    write_tsv(curve_table, out_curves, float_format="%.4f")
    plot_learnability(table, curve_table, [out_figure])
