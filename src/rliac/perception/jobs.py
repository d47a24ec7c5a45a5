"""One function per perception rule: read the stage's inputs, compute, write its output.

Each job works on one sequence of a dataset in the RGB-D Scenes v1 layout and is called
by the workflow scripts and by the ``rliac`` command alike.  Inputs and outputs are
files in the formats of :mod:`rliac.formats`; nothing here holds state between jobs.
"""

from __future__ import annotations

import logging
import zlib
from collections.abc import Iterator
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from rliac.errors import DataError
from rliac.formats.cache import MASK_ENCODING, SALIENT, UNKNOWN, FrameRecord, write_cache
from rliac.formats.frame_arrays import read_frame_arrays, write_frame_arrays
from rliac.formats.frames import (
    Intrinsics,
    Sequence,
    index_dataset,
    labels_path,
    read_depth,
    read_frame,
)
from rliac.formats.grid import FeatureGrid
from rliac.formats.ground_poses import read_ground_poses, write_ground_poses
from rliac.formats.groundtruth import info_path, mask_path, poses_path, read_info, read_mask
from rliac.formats.odometry_steps import (
    OdometrySteps,
    read_odometry_steps,
    write_odometry_steps,
)
from rliac.formats.regions import write_regions
from rliac.formats.trajectory import read_tum
from rliac.perception import evaluation_masks, trajectory_quality
from rliac.perception.evaluation_masks import (
    groundtruth_from_boxes,
    groundtruth_from_instance_mask,
)
from rliac.perception.features import FeatureExtractor, FeatureParams, feature_names
from rliac.perception.odometry import OdometryParams, ground_plane_poses, run_odometry
from rliac.perception.regions import RegionParams, split_regions
from rliac.perception.segmentation import SegmentationParams, segment
from rliac.progressbar import Progress

log = logging.getLogger(__name__)


def open_sequence(dataset_root: str | Path, sequence: str) -> Sequence:
    """The sequence ``sequence`` of the dataset at ``dataset_root`` (DataError if absent)."""
    index = index_dataset(dataset_root)
    if sequence not in index:
        raise DataError(
            f"sequence '{sequence}' is not in {dataset_root} (found: {', '.join(index)})"
        )
    return index[sequence]


def frame_seed(seed: int, sequence: str, frame: int) -> int:
    """A per-frame seed from the job seed, the sequence name and the frame number."""
    ss = np.random.SeedSequence([seed, zlib.crc32(sequence.encode()), frame])
    return int(ss.generate_state(1, np.uint32)[0])


def _feature_grid(grid: FeatureGrid | FeatureParams) -> FeatureGrid:
    """The grid of the masks: ``grid`` itself, or the grid of the feature parameters."""
    if isinstance(grid, FeatureParams):
        return grid.grid
    if not isinstance(grid, FeatureGrid):
        raise TypeError(f"grid must be a FeatureGrid or FeatureParams, got {type(grid).__name__}")
    return grid


def _segmentation_params(params: SegmentationParams, grid: FeatureGrid) -> SegmentationParams:
    """The segmentation parameters with the masks on the feature maps' grid."""
    d = params.to_dict()
    d["output_width"] = grid.width
    return SegmentationParams(**d)


def features_job(
    dataset_root: str | Path,
    sequence: str,
    params: FeatureParams,
    out_path: str | Path,
    *,
    logger: logging.Logger | None = None,
) -> None:
    """39 colour features of every frame -> ``out_path`` (``features`` (N, h, w, 39) uint8)."""
    logger = logger or log
    seq = open_sequence(dataset_root, sequence)
    extractor = FeatureExtractor(params)
    maps = []
    with Progress(len(seq), f"features {sequence}", logger=logger) as progress:
        for frame in seq.frames:
            rgb, _ = read_frame(frame)
            maps.append(extractor(rgb))
            progress.update()
    meta = {
        "kind": "features",
        "sequence": sequence,
        "feature_names": feature_names(params),
        "params": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(params).items()},
    }
    write_frame_arrays(out_path, [f.index for f in seq.frames], {"features": np.stack(maps)}, meta)


def segmentation_job(
    dataset_root: str | Path,
    sequence: str,
    intrinsics: Intrinsics,
    params: SegmentationParams,
    grid: FeatureGrid | FeatureParams,
    out_path: str | Path,
    *,
    seed: int = 0,
    logger: logging.Logger | None = None,
) -> None:
    """Three-state masks of every frame -> ``out_path`` (``segmentation`` (N, h, w) uint8).

    The masks lie on ``grid``, the feature maps' grid (of the feature parameters, when
    those are given): only its width matters, none of the other feature settings.
    """
    logger = logger or log
    seq = open_sequence(dataset_root, sequence)
    params = _segmentation_params(params, _feature_grid(grid))
    masks = []
    with Progress(len(seq), f"segmentation {sequence}", logger=logger) as progress:
        for frame in seq.frames:
            depth = read_depth(frame.depth_path)
            try:
                masks.append(
                    segment(depth, intrinsics, params, seed=frame_seed(seed, sequence, frame.index))
                )
            except ValueError as exc:
                raise DataError(f"{frame.depth_path}: {exc}") from None
            progress.update()
    stack = np.stack(masks)
    frac = {k: float(np.mean(stack == v)) for k, v in MASK_ENCODING.items()}
    logger.info(
        "%s: salient %.1f%%, not salient %.1f%%, unknown %.1f%% of the pixels",
        sequence,
        100 * frac["salient"],
        100 * frac["not_salient"],
        100 * frac["unknown"],
    )
    meta = {
        "kind": "segmentation",
        "sequence": sequence,
        "encoding": MASK_ENCODING,
        "params": params.to_dict(),
        "seed": seed,
    }
    write_frame_arrays(out_path, [f.index for f in seq.frames], {"segmentation": stack}, meta)


MASK_SOURCES = {
    "exact": "exact object masks",
    "boxes": "boxes intersected with depth above the support plane (approximation)",
    "segmentation": "depth segmentation of the frames (no labels: the learner is evaluated "
    "against the labels it learns from, on the held-out frames)",
}
"""The ``source`` recorded in the metadata of an evaluation-mask file, by kind."""


def groundtruth_job(
    dataset_root: str | Path,
    groundtruth_root: str | Path | None,
    sequence: str,
    intrinsics: Intrinsics,
    params: SegmentationParams,
    grid: FeatureGrid | FeatureParams,
    out_path: str | Path,
    *,
    seed: int = 0,
    source: str = "labels",
    segmentation_path: str | Path | None = None,
    require_labels: bool = False,
    logger: logging.Logger | None = None,
) -> None:
    """Evaluation masks of every frame -> ``out_path`` (``groundtruth`` (N, h, w) uint8).

    With ``source`` ``"labels"`` (configuration key ``groundtruth.source``): exact
    object masks where the dataset has them (the synthetic building, under
    ``groundtruth_root``); otherwise the ``.mat`` boxes intersected with the depth
    standing above the support plane -- an automatic approximation of the paper's
    hand-made masks.  A sequence without a labels file (the corridor's ``background``)
    has nothing salient; with ``require_labels`` (a room) it is refused instead, since
    its masks would say that nothing in the room is salient.

    With ``source`` ``"segmentation"``: the three-state masks of the depth segmentation
    (salient / not salient / unknown = not evaluated), read from ``segmentation_path``
    (the segmentation job's output) or, without it, made again with the same
    parameters and seeds.  The simulation evaluates on held-out frames only, so the
    learner is scored against its teacher's labels on frames it never trained on: an
    approximation for recordings without labels, said so in the report.

    The masks lie on ``grid``, the feature maps' grid (of the feature parameters, when
    those are given): only its width matters, none of the other feature settings.

    Raises
    ------
    DataError
        If a frame, a mask or the labels file is unreadable, a required labels file is
        missing, or the segmentation file does not match the sequence's frames.
    """
    logger = logger or log
    if source not in ("labels", "segmentation"):
        raise ValueError(f"source must be 'labels' or 'segmentation', got {source!r}")
    seq = open_sequence(dataset_root, sequence)
    grid = _feature_grid(grid)
    params = _segmentation_params(params, grid)
    if source == "segmentation":
        kind = "segmentation"
        stack = _segmentation_masks(
            seq, intrinsics, params, grid, segmentation_path, seed=seed, logger=logger
        )
    else:
        kind = "exact" if groundtruth_root is not None else "boxes"
        stack = _label_masks(
            dataset_root,
            groundtruth_root,
            seq,
            intrinsics,
            params,
            grid,
            seed=seed,
            require_labels=require_labels,
            logger=logger,
        )
    meta = {
        "kind": "groundtruth",
        "sequence": sequence,
        "encoding": MASK_ENCODING,
        "source": MASK_SOURCES[kind],
    }
    write_frame_arrays(out_path, [f.index for f in seq.frames], {"groundtruth": stack}, meta)


def _segmentation_masks(
    seq: Sequence,
    intrinsics: Intrinsics,
    params: SegmentationParams,
    grid: FeatureGrid,
    segmentation_path: str | Path | None,
    *,
    seed: int,
    logger: logging.Logger,
) -> np.ndarray:
    """The evaluation masks of ``groundtruth.source: segmentation``: (N, h, w) uint8, the
    three-state masks of ``segmentation_path`` or, without it, made again (same
    parameters and seeds as the segmentation job)."""
    sequence = seq.name
    if segmentation_path is not None:
        seg = read_frame_arrays(segmentation_path, ["segmentation"])
        if not np.array_equal(seg.frames, np.array([f.index for f in seq.frames])):
            raise DataError(
                f"{segmentation_path}: frame numbers differ from the dataset's for "
                f"{sequence}; rerun the segmentation"
            )
        stack = seg.arrays["segmentation"]
    else:
        masks = []
        for frame in seq.frames:
            depth = read_depth(frame.depth_path)
            s = frame_seed(seed, sequence, frame.index)
            try:
                masks.append(segment(depth, intrinsics, params, seed=s))
            except ValueError as exc:
                raise DataError(f"{frame.depth_path}: {exc}") from None
        stack = np.stack(masks)
    depth = read_depth(seq.frames[0].depth_path)
    shape = grid.shape(depth.shape[0], depth.shape[1])
    if stack.shape[1:] != shape:
        raise DataError(
            f"{segmentation_path}: masks of {stack.shape[2]}x{stack.shape[1]} pixels, "
            f"the features' grid is {shape[1]}x{shape[0]}; rerun the segmentation"
        )
    logger.info(
        "%s: evaluation masks from the depth segmentation (groundtruth.source: "
        "segmentation), %.1f%% of the pixels salient, %.1f%% not evaluated",
        sequence,
        100 * float(np.mean(stack == SALIENT)),
        100 * float(np.mean(stack == UNKNOWN)),
    )
    return stack


def _label_masks(
    dataset_root: str | Path,
    groundtruth_root: str | Path | None,
    seq: Sequence,
    intrinsics: Intrinsics,
    params: SegmentationParams,
    grid: FeatureGrid,
    *,
    seed: int,
    require_labels: bool,
    logger: logging.Logger,
) -> np.ndarray:
    """The evaluation masks of ``groundtruth.source: labels``: (N, h, w) uint8, from the
    exact object masks under ``groundtruth_root``, or without it from the ``.mat``
    boxes and the depth standing above the support plane."""
    sequence = seq.name
    exact = groundtruth_root is not None
    if not exact and require_labels and seq.labels_path is None:
        raise DataError(
            f"{labels_path(dataset_root, seq.scene, sequence)}: labels file of room "
            f"sequence '{sequence}' does not exist; without it every evaluation mask "
            f"would hold nothing salient (set groundtruth.source: segmentation to "
            f"evaluate against the depth segmentation instead)"
        )
    boxes = None if exact else seq.boxes()
    truths = []
    with Progress(len(seq), f"groundtruth {sequence}", logger=logger) as progress:
        for k, frame in enumerate(seq.frames):
            depth = read_depth(frame.depth_path)
            shape = grid.shape(depth.shape[0], depth.shape[1])
            if exact:
                path = mask_path(groundtruth_root, seq.scene, sequence, frame.index)
                inst = read_mask(path)
                if inst.shape != depth.shape:
                    raise DataError(f"{path}: mask is {inst.shape}, frame is {depth.shape}")
                truths.append(groundtruth_from_instance_mask(inst, shape))
            else:
                truths.append(
                    groundtruth_from_boxes(
                        depth,
                        boxes[k],
                        intrinsics,
                        params,
                        shape,
                        seed=frame_seed(seed, sequence, frame.index),
                    )
                )
            progress.update()
    return np.stack(truths)


def regions_job(
    sequence: str,
    role: str,
    ground_poses: tuple[np.ndarray, np.ndarray],
    params: RegionParams,
    out_frames: str | Path,
    out_centroids: str | Path,
    *,
    logger: logging.Logger | None = None,
) -> None:
    """Split a sequence into regions from its ground-plane poses ``(frames, xytheta)``."""
    logger = logger or log
    frames, xytheta = ground_poses
    k = params.per_room if role == "room" else params.per_corridor
    table = split_regions(sequence, frames, xytheta, k, params)
    for row in table.centroids.itertuples():
        logger.info(
            "%s region %d: %d frames (%d train, %d eval), centroid (%.2f m, %.2f m, %.0f deg)",
            sequence,
            row.region,
            row.frames,
            row.train_frames,
            row.eval_frames,
            row.x_m,
            row.y_m,
            np.degrees(row.theta_rad),
        )
    write_regions(out_frames, out_centroids, table)


def _records(
    seq: Sequence,
    timestamps_s: np.ndarray,
    poses: np.ndarray,
    segmentation: np.ndarray,
    groundtruth: np.ndarray,
    features: np.ndarray,
) -> Iterator[FrameRecord]:
    for k, frame in enumerate(seq.frames):
        rgb, depth = read_frame(frame)
        yield FrameRecord(
            index=frame.index,
            timestamp_s=float(timestamps_s[k]),
            rgb=rgb,
            depth_mm=depth,
            segmentation=segmentation[k],
            groundtruth=groundtruth[k],
            pose=poses[k],
            features=features[k],
        )


def cache_job(
    dataset_root: str | Path,
    sequence: str,
    role: str,
    intrinsics: Intrinsics,
    trajectory_path: str | Path,
    segmentation_path: str | Path,
    groundtruth_path: str | Path,
    features_path: str | Path,
    out_path: str | Path,
    *,
    format: str | None = None,
    logger: logging.Logger | None = None,
) -> None:
    """Gather frames, poses, masks and features of a sequence into one cache file."""
    logger = logger or log
    seq = open_sequence(dataset_root, sequence)
    timestamps_s, poses = read_tum(trajectory_path)
    seg = read_frame_arrays(segmentation_path, ["segmentation"])
    gt = read_frame_arrays(groundtruth_path, ["groundtruth"])
    feats = read_frame_arrays(features_path, ["features"])
    want = np.array([f.index for f in seq.frames])
    for name, path, n in (
        ("trajectory", trajectory_path, len(poses)),
        ("segmentation", segmentation_path, len(seg)),
        ("ground truth", groundtruth_path, len(gt)),
        ("features", features_path, len(feats)),
    ):
        if n != len(want):
            raise DataError(
                f"{path}: {name} of {n} frames for the {len(want)} frames of {sequence}; "
                f"rerun the rule that makes it"
            )
    for fa, path in ((seg, segmentation_path), (gt, groundtruth_path), (feats, features_path)):
        if not np.array_equal(fa.frames, want):
            raise DataError(f"{path}: frame numbers differ from the dataset's for {sequence}")
    meta: dict[str, Any] = {
        "scene": seq.scene,
        "sequence": sequence,
        "role": role,
        "intrinsics": intrinsics.to_dict(),
        "feature_names": feats.meta.get("feature_names"),
        "groundtruth_source": gt.meta.get("source"),
    }
    with Progress(len(seq), f"cache {sequence}", logger=logger) as progress:

        def frames() -> Iterator[FrameRecord]:
            for rec in _records(
                seq,
                timestamps_s,
                poses,
                seg.arrays["segmentation"],
                gt.arrays["groundtruth"],
                feats.arrays["features"],
            ):
                yield rec
                progress.update()

        write_cache(out_path, meta, frames(), format=format)
    logger.info("wrote %s", out_path)


def odometry_job(
    dataset_root: str | Path,
    sequence: str,
    intrinsics: Intrinsics,
    params: OdometryParams,
    out_tum: str | Path,
    out_ground: str | Path,
    out_steps: str | Path | None = None,
    *,
    fps: float | None = None,
    up_frames: int = 3,
    logger: logging.Logger | None = None,
) -> None:
    """Camera trajectory (TUM) and the robot's ground-plane poses (TSV) of a sequence.

    ``out_steps`` (optional) gets the record of every odometry step: its status
    (``ok`` / ``recovered`` / ``failed``), fitness, inlier RMSE and intensity residual,
    and the counts (:mod:`rliac.formats.odometry_steps`).
    """
    logger = logger or log
    result = run_odometry(
        dataset_root, sequence, out_tum, intrinsics, params, fps=fps, logger=logger
    )
    timestamps_s, poses = read_tum(out_tum)
    seq = open_sequence(dataset_root, sequence)
    first = (read_frame(f) for f in seq.frames[:up_frames])
    xytheta = ground_plane_poses(poses, frames=first, intrinsics=intrinsics)
    write_ground_poses(out_ground, [f.index for f in seq.frames], timestamps_s, xytheta)
    steps = OdometrySteps(
        sequence,
        tuple(result.status),
        result.fitness,
        result.inlier_rmse_m,
        result.intensity_residual,
    )
    counts = steps.counts
    if out_steps is not None:
        write_odometry_steps(out_steps, steps)
    logger.info(
        "%s: %d frames, steps ok %d, recovered %d, failed %d; path length %.2f m",
        sequence,
        len(seq),
        counts["ok"],
        counts["recovered"],
        counts["failed"],
        float(np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1).sum()),
    )


def odometry_qc_job(
    groundtruth_root: str | Path | None,
    sequences: list[tuple[str, str]],
    trajectories: list[str | Path],
    ground_poses: list[str | Path],
    out_table: str | Path,
    out_figure: str | Path,
    steps: list[str | Path] | None = None,
) -> None:
    """ATE / RPE per sequence against the true poses (synthetic data) and a top view.

    Without ground truth (real data) the table has the estimated path only and the
    figure shows the estimated trajectories.
    """
    rows = []
    views = []
    counts = [read_odometry_steps(p) if p else None for p in steps or [None] * len(sequences)]
    for (scene, sequence), tum, gp, count in zip(
        sequences, trajectories, ground_poses, counts, strict=True
    ):
        _, est = read_tum(tum)
        truth_xyt = None
        if groundtruth_root is not None:
            _, truth = read_tum(poses_path(groundtruth_root, scene, sequence))
            info = read_info(info_path(groundtruth_root, scene, sequence))
            truth_xyt = trajectory_quality.truth_ground_plane(
                truth, np.asarray(info["world_from_first_camera"], float)
            )
            rows.append(trajectory_quality.qc_row(sequence, est, truth, count))
        else:
            rows.append(
                {
                    "sequence": sequence,
                    "frames": len(est),
                    "failed": count.n_failed if count else 0,
                    "recovered": count.n_recovered if count else 0,
                }
            )
        views.append(
            trajectory_quality.TopView(sequence, read_ground_poses(gp).xy_theta, truth_xyt)
        )
    trajectory_quality.plot_top_views(views, out_figure)
    if groundtruth_root is not None:
        trajectory_quality.write_qc_table(rows, out_table)
    else:
        import pandas as pd

        from rliac.formats.tsv import write_tsv

        write_tsv(pd.DataFrame(rows), out_table)


def segmentation_qc_job(
    sequences: list[str],
    segmentations: list[str | Path],
    groundtruths: list[str | Path],
    out_table: str | Path,
) -> None:
    """Precision and recall of the salient / not-salient labels against the evaluation
    masks, pooled over every frame of each sequence, one row per sequence."""
    rows = []
    for sequence, seg_p, gt_p in zip(sequences, segmentations, groundtruths, strict=True):
        seg = read_frame_arrays(seg_p, ["segmentation"]).arrays["segmentation"]
        gt = read_frame_arrays(gt_p, ["groundtruth"]).arrays["groundtruth"]
        stats = evaluation_masks.accumulate(
            evaluation_masks.precision_recall(p, t) for p, t in zip(seg, gt, strict=True)
        )
        rows.append({"sequence": sequence, "frames": len(seg), **stats})
    evaluation_masks.write_qc_table(rows, out_table)


def masks_figure_job(
    dataset_root: str | Path,
    sequence: str,
    segmentation_path: str | Path,
    groundtruth_path: str | Path,
    out_figure: str | Path,
    *,
    examples: int = 4,
) -> None:
    """A figure of a few frames of a sequence: RGB, segmentation, evaluation mask."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rliac.atomic import atomic_path

    seq = open_sequence(dataset_root, sequence)
    seg = read_frame_arrays(segmentation_path, ["segmentation"]).arrays["segmentation"]
    gt = read_frame_arrays(groundtruth_path, ["groundtruth"]).arrays["groundtruth"]
    picks = np.unique(np.linspace(0, len(seq) - 1, min(examples, len(seq))).astype(int))
    fig, axes = plt.subplots(len(picks), 3, figsize=(9, 2.4 * len(picks)), squeeze=False)
    for row, k in zip(axes, picks, strict=True):
        rgb, _ = read_frame(seq.frames[k])
        for ax, img, title in (
            (row[0], rgb, f"frame {seq.frames[k].index}"),
            (row[1], seg[k], "segmentation"),
            (row[2], gt[k], "evaluation mask"),
        ):
            if img.ndim == 2:
                ax.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
            else:
                ax.imshow(img)
            ax.set_title(title, fontsize=9)
            ax.axis("off")
    fig.suptitle(f"{sequence}: white = salient, black = not salient, grey = unknown", fontsize=10)
    fig.tight_layout()
    with atomic_path(out_figure) as tmp:
        fig.savefig(tmp, dpi=90)
    plt.close(fig)
