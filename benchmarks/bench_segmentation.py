"""Frames per second and precision / recall of the depth segmentation on synthetic frames.

Three methods segment the same 640x480 synthetic frames (rendered in memory, a few per
room of the default building) into 320x240 three-state masks:

``segment``      :func:`rliac.perception.segmentation.segment` with its defaults
                 (geometry on a 160-pixel-wide grid);
``full-res``     the same pipeline with ``processing_width=640`` (geometry on every
                 pixel), the baseline;
``open3d``       Open3D ``segment_plane`` (up to 3 planes of >= 5% of the points, any
                 orientation) then ``cluster_dbscan`` on the rest, clusters of 0.05-0.85 m
                 diagonal (the authors' range) not touching the border salient, on the
                 same 160-wide grid of points (sampled by nearest neighbour), with
                 ``open3d.utility.random.seed``.

Each method is printed with its frames/s, its time per frame as a multiple of the
baseline's, and the pooled salient / not-salient precision and recall against the exact
masks; ``segment`` also per room.  Threads are limited to one (``OMP_NUM_THREADS=1`` and
friends, set before the imports unless already set).  Run as ``python
benchmarks/bench_segmentation.py [--rooms 5] [--frames-per-room 4] [--repeat 2]``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from rliac._open3d import import_open3d  # noqa: E402
from rliac.data.synthetic import SyntheticSpec, build_sequence_scene, sequence_names  # noqa: E402
from rliac.formats.cache import NOT_SALIENT, SALIENT, UNKNOWN  # noqa: E402
from rliac.formats.frames import Intrinsics  # noqa: E402
from rliac.formats.grid import nearest_indices  # noqa: E402
from rliac.perception.evaluation_masks import (  # noqa: E402
    accumulate,
    groundtruth_from_instance_mask,
    precision_recall,
)
from rliac.perception.segmentation import (  # noqa: E402
    SegmentationParams,
    output_shape,
    segment,
)


def open3d_segment(
    depth_mm: np.ndarray,
    intrinsics: Intrinsics,
    *,
    seed: int = 0,
    width: int = 160,
    out_width: int = 320,
    max_depth_m: float = 3.5,
) -> np.ndarray:
    """Plane removal + DBSCAN with Open3D on a ``width``-wide point grid; (h, w) uint8 mask."""
    o3d = import_open3d()
    o3d.utility.random.seed(seed)
    big_h, big_w = depth_mm.shape
    hp, wp = output_shape(big_h, big_w, SegmentationParams(output_width=width))
    rows, cols = nearest_indices(big_h, hp), nearest_indices(big_w, wp)
    z = depth_mm[rows[:, None], cols[None, :]] * 1e-3
    valid = (z >= 0.4) & (z <= max_depth_m)
    x = (cols[None, :] - intrinsics.cx) / intrinsics.fx * z
    y = (rows[:, None] - intrinsics.cy) / intrinsics.fy * z
    pts = np.stack([x, y, z], -1)[valid]
    flat = np.flatnonzero(valid)
    labels = np.full(hp * wp, UNKNOWN, np.uint8)
    rest = np.arange(len(pts))
    for _ in range(3):
        if len(rest) < 0.05 * len(pts) or len(rest) < 3:
            break
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts[rest]))
        _, inl = pc.segment_plane(distance_threshold=0.02, ransac_n=3, num_iterations=150)
        inl = np.asarray(inl, np.int64)
        if len(inl) < 0.05 * len(pts):
            break
        labels[flat[rest[inl]]] = NOT_SALIENT
        rest = np.delete(rest, inl)
    if len(rest) >= 5:
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts[rest]))
        cl = np.asarray(pc.cluster_dbscan(eps=0.04, min_points=5), np.int64)
        r_img, c_img = np.divmod(flat[rest], wp)
        border = (r_img <= 1) | (c_img <= 1) | (r_img >= hp - 2) | (c_img >= wp - 2)
        for c in range(cl.max() + 1 if len(cl) else 0):
            m = cl == c
            q = pts[rest[m]]
            diag = float(np.linalg.norm(q.max(0) - q.min(0)))
            if 0.05 <= diag <= 0.85 and not border[m].any():
                labels[flat[rest[m]]] = SALIENT
    labels = labels.reshape(hp, wp)
    ho, wo = output_shape(big_h, big_w, SegmentationParams(output_width=out_width))
    out = labels[nearest_indices(hp, ho)[:, None], nearest_indices(wp, wo)[None, :]]
    d_out = depth_mm[nearest_indices(big_h, ho)[:, None], nearest_indices(big_w, wo)[None, :]]
    out = out.copy()
    out[(d_out == 0) | (d_out > max_depth_m * 1000)] = UNKNOWN
    return out


def _frames(rooms: int, per_room: int) -> list[tuple[str, np.ndarray, np.ndarray]]:
    spec = SyntheticSpec(rooms=rooms, width=640, height=480)
    out = []
    for scene, sequence in sequence_names(spec):
        if not scene.startswith("room"):
            continue
        seq = build_sequence_scene(spec, scene, sequence)
        for i in np.linspace(0, seq.n_frames - 1, per_room).round().astype(int):
            fr = seq.render(int(i))
            out.append((sequence, fr.depth_mm, fr.mask))
    return out


def _run(name, fn, frames, repeat: int):
    fn(frames[0][1])  # warm-up (numba compilation, Open3D initialisation)
    best = np.inf
    preds = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        preds = [fn(depth) for _, depth, _ in frames]
        best = min(best, (time.perf_counter() - t0) / len(frames))
    stats = [
        precision_recall(p, groundtruth_from_instance_mask(m, p.shape))
        for p, (_, _, m) in zip(preds, frames, strict=True)
    ]
    return best, stats


def _fmt(a) -> str:
    return (
        f"salient P={a['salient_precision']:.3f} R={a['salient_recall']:.3f}  "
        f"not-salient P={a['not_salient_precision']:.3f} R={a['not_salient_recall']:.3f}  "
        f"unknown={a['unknown_fraction']:.2f}"
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rooms", type=int, default=5, help="rooms of the building (default 5)")
    ap.add_argument("--frames-per-room", type=int, default=4, help="frames per room (default 4)")
    ap.add_argument("--repeat", type=int, default=2, help="timing repeats, best kept (default 2)")
    ap.add_argument("--no-open3d", action="store_true", help="skip the Open3D baseline")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    frames = _frames(args.rooms, args.frames_per_room)
    print(f"{len(frames)} frames of 640x480 rendered in {time.perf_counter() - t0:.1f} s")
    k = Intrinsics.rgbd_scenes()
    full = SegmentationParams(processing_width=640)
    methods = {
        "segment": lambda d: segment(d, k),
        "full-res": lambda d: segment(d, k, full),
    }
    if not args.no_open3d:
        methods["open3d"] = lambda d: open3d_segment(d, k)
    results = {name: _run(name, fn, frames, args.repeat) for name, fn in methods.items()}
    base = results["full-res"][0]
    print(f"{'method':10s} {'frames/s':>9s} {'x baseline':>10s}  quality (pooled)")
    for name, (sec, stats) in results.items():
        print(f"{name:10s} {1 / sec:9.1f} {base / sec:10.2f}  {_fmt(accumulate(stats))}")
    print("segment per room:")
    stats = results["segment"][1]
    for room in dict.fromkeys(s for s, _, _ in frames):
        a = accumulate(st for st, (s, _, _) in zip(stats, frames, strict=True) if s == room)
        print(f"  {room:10s} {_fmt(a)}")


if __name__ == "__main__":
    main()
