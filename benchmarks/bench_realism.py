"""Real RGB-D Scenes frames against the synthetic building: the statistics side by side.

The real side is a folder in the RGB-D Scenes v1 layout (by default the sample of
``meeting_small_1``, frames 1-40, in ``../shared/data/rgbd-scenes-v1-sample``, read in
place); the synthetic side is the building of a configuration (``config/config.yaml``
by default), ``--frames-per-room`` frames spread evenly over each room sequence,
rendered in memory.  Per frame, at the resolution of the masks (320x240):

``median depth``     median of the measured depths (m);
``with depth``       share of the pixels with a depth measurement;
``salient (segm.)``  share labelled salient by the depth segmentation
                     (:func:`rliac.perception.segmentation.segment`, default parameters);
``on supports``      share of the pixels *standing on a support plane*: 1.5-40 cm above
                     a support found by the segmentation (not the floor), 3 cm inside
                     its footprint (the convex hull of a connected part of the
                     segmentation's inliers of it, seen along its normal), in
                     image-connected blobs that come down to within the plane distance
                     + 3 cm of it.  It needs no labels, so it
                     estimates the share of object pixels on the real frames, which have
                     no per-pixel ground truth; on the synthetic frames it is checked
                     against the exact masks (precision and recall printed);
``salient (exact)``  share of object pixels of the exact masks (synthetic only);
``plane noise``      robust standard deviation (1.4826 x MAD) of the height above the
                     first support plane of the pixels within 3 cm of it, in mm, and
                     their median depth: the depth noise at table distance.

Each statistic is the mean over frames; printed for the real frames, the synthetic
frames of all rooms and of each room, with the synthetic / real ratio and whether it
is within +-30 %.  The real frames' share of object pixels (no exact masks) is
estimated as their ``on supports`` share divided by the recall of ``on supports``
against the exact masks of the synthetic frames.  Run as ``python
benchmarks/bench_realism.py [--real DIR] [--sequence NAME] [--config FILE]
[--frames-per-room 12] [--width 640 --height 480]``; threads are limited to one (set
before the imports unless already set).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import yaml  # noqa: E402
from scipy import ndimage  # noqa: E402
from scipy.spatial import ConvexHull, QhullError  # noqa: E402

from rliac.data.synthetic import SyntheticSpec, build_sequence_scene, sequence_names  # noqa: E402
from rliac.formats.cache import SALIENT  # noqa: E402
from rliac.formats.frames import Intrinsics, index_dataset, read_depth  # noqa: E402
from rliac.formats.grid import nearest_indices  # noqa: E402
from rliac.perception.evaluation_masks import groundtruth_from_instance_mask  # noqa: E402
from rliac.perception.segmentation import (  # noqa: E402
    KIND_SUPPORT,
    SegmentationParams,
    segment_with_planes,
)

ROOT = Path(__file__).resolve().parents[1]
REAL_DEFAULT = ROOT.parent / "shared" / "data" / "rgbd-scenes-v1-sample"
TOLERANCE = 0.30
LIFT_M = 0.015  # a pixel stands on a support from this height above it
FOOTPRINT_MARGIN_M = 0.03  # and this far inside the footprint of its support
TOP_M = 0.4  # and up to this height (the dataset's tallest objects, cereal boxes: 0.33 m)
GAP_M = 0.03  # its blob must come down to within the plane distance + this
NEAR_PLANE_M = 0.03  # pixels this close to the first support measure the noise

STATS = [
    ("median_depth_m", "median depth per frame (m)", 1.0, "{:.2f}"),
    ("with_depth", "pixels with depth (%)", 100.0, "{:.1f}"),
    ("salient_segmentation", "salient, segmentation (%)", 100.0, "{:.2f}"),
    ("on_supports", "standing on supports (%)", 100.0, "{:.2f}"),
    ("salient_exact", "salient, exact masks (%)", 100.0, "{:.2f}"),
    ("plane_noise_mm", "support-plane noise (mm)", 1.0, "{:.2f}"),
    ("plane_depth_m", "  at the plane's depth (m)", 1.0, "{:.2f}"),
]


def frame_statistics(
    depth_mm: np.ndarray,
    intrinsics: Intrinsics,
    params: SegmentationParams,
    instance_mask: np.ndarray | None = None,
    masks: dict[str, np.ndarray] | None = None,
) -> dict[str, float]:
    """The statistics of one frame (see the module docstring).

    ``depth_mm`` (H, W) uint16; ``instance_mask`` (H, W) uint8 (0 = no object) or None.
    Shares are fractions of the output pixels (``params.output_width`` wide).  A dict
    given as ``masks`` receives the segmentation and the ``on supports`` masks.
    """
    res = segment_with_planes(depth_mm, intrinsics, params)
    h, w = res.mask.shape
    big_h, big_w = depth_mm.shape
    rows, cols = nearest_indices(big_h, h), nearest_indices(big_w, w)
    z = depth_mm[rows[:, None], cols[None, :]].astype(np.float64) * 1e-3
    valid_all = depth_mm > 0
    out = {
        "median_depth_m": float(np.median(depth_mm[valid_all])) * 1e-3
        if valid_all.any()
        else np.nan,
        "with_depth": float(valid_all.mean()),
        "salient_segmentation": float((res.mask == SALIENT).mean()),
    }
    valid = (z >= params.min_depth_m) & (z <= params.max_depth_m)
    pts = np.stack(
        np.broadcast_arrays(
            (cols[None, :] - intrinsics.cx) / intrinsics.fx * z,
            (rows[:, None] - intrinsics.cy) / intrinsics.fy * z,
            z,
        ),
        axis=-1,
    )
    dist = params.plane_distance_m + params.plane_distance_quadratic * z * z
    on = np.zeros((h, w), bool)
    noise, plane_z = np.nan, np.nan
    prow = nearest_indices(res.plane_index.shape[0], h)
    pcol = nearest_indices(res.plane_index.shape[1], w)
    plane_of = res.plane_index[prow[:, None], pcol[None, :]]  # the segmentation's inliers
    first = True
    for k, plane in enumerate(res.planes):
        if plane.kind != KIND_SUPPORT:
            continue
        height = plane.height(pts)
        inl = valid & (plane_of == k) & (np.abs(height) <= dist)
        if inl.sum() < 20:
            continue
        if first:
            first = False
            near = valid & (np.abs(height) <= NEAR_PLANE_M)
            r = height[near]
            noise = 1e3 * 1.4826 * float(np.median(np.abs(r - np.median(r))))
            plane_z = float(np.median(z[near]))
        n = np.asarray(plane.normal)
        e1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
        uv = np.stack([pts @ e1, pts @ e2, np.ones((h, w))], axis=-1)
        # one footprint per connected part of the plane (two tables of the same height
        # are two footprints), shrunk by FOOTPRINT_MARGIN_M
        parts, n_parts = ndimage.label(inl, structure=np.ones((3, 3), bool))
        sizes = np.bincount(parts.ravel(), minlength=n_parts + 1)
        inside = np.zeros((h, w), bool)
        for p in np.flatnonzero(sizes >= 20):
            if p == 0:
                continue
            try:
                hull = ConvexHull(uv[parts == p][:, :2])
            except QhullError:
                continue
            inside |= (uv @ hull.equations.T <= -FOOTPRINT_MARGIN_M).all(axis=-1)
        above = valid & inside & (height > LIFT_M) & (height <= TOP_M) & ~on
        lab, count = ndimage.label(above, structure=np.ones((3, 3), bool))
        if not count:
            continue
        low = ndimage.minimum(height - dist, lab, index=np.arange(1, count + 1))
        keep = np.concatenate([[False], np.asarray(low) <= GAP_M])
        on |= keep[lab]
    if masks is not None:
        masks.update(segmentation=res.mask, on_supports=on)
    out["on_supports"] = float(on.mean())
    out["plane_noise_mm"] = noise
    out["plane_depth_m"] = plane_z
    if instance_mask is not None:
        exact = groundtruth_from_instance_mask(instance_mask, (h, w)) == SALIENT
        out["salient_exact"] = float(exact.mean())
        out["_tp"] = float((exact & on).sum())
        out["_on"] = float(on.sum())
        out["_exact"] = float(exact.sum())
    return out


def real_frames(root: Path, sequence: str | None):
    """``(name, [(depth_mm, None), ...])`` of one real sequence, read in place."""
    index = index_dataset(root)
    if not index:
        sys.exit(f"no RGB-D Scenes v1 sequence found in {root}")
    name = sequence or sorted(index)[0]
    if name not in index:
        sys.exit(f"sequence {name} is not in {root} (found: {', '.join(index)})")
    return name, [(read_depth(f.depth_path), None) for f in index[name].frames]


def synthetic_frames(spec: SyntheticSpec, per_room: int):
    """``{room: [(depth_mm, mask), ...]}``: ``per_room`` frames spread over each room."""
    out = {}
    for scene, sequence in sequence_names(spec):
        if not scene.startswith("room"):
            continue
        seq = build_sequence_scene(spec, scene, sequence)
        picks = np.linspace(0, seq.n_frames - 1, min(per_room, seq.n_frames)).round()
        frames = []
        for i in picks.astype(int):
            fr = seq.render(int(i))
            frames.append((fr.depth_mm, fr.mask))
        out[sequence] = frames
    return out


def summarise(frames, intrinsics: Intrinsics, params: SegmentationParams) -> dict[str, float]:
    """Mean over frames of every statistic, and the pooled precision and recall of
    ``on supports`` against the exact masks (where there are masks)."""
    stats = [frame_statistics(d, intrinsics, params, m) for d, m in frames]
    keys = {k for s in stats for k in s}
    mean = {k: float(np.nanmean([s.get(k, np.nan) for s in stats])) for k in keys}
    if "_tp" in keys:
        tp = sum(s["_tp"] for s in stats)
        mean["on_supports_precision"] = tp / max(1.0, sum(s["_on"] for s in stats))
        mean["on_supports_recall"] = tp / max(1.0, sum(s["_exact"] for s in stats))
    return mean


def _fmt(value: float, scale: float, pattern: str) -> str:
    return "-" if value is None or not np.isfinite(value) else pattern.format(value * scale)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--real", type=Path, default=REAL_DEFAULT, help="real frames (v1 layout)")
    ap.add_argument("--sequence", default=None, help="real sequence (default: the first)")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    ap.add_argument("--frames-per-room", type=int, default=12, help="synthetic frames per room")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    args = ap.parse_args(argv)

    if not args.real.is_dir():
        sys.exit(f"real frames not found: {args.real} (give --real DIR)")
    cfg = yaml.safe_load(args.config.read_text(encoding="utf-8")) or {}
    spec = SyntheticSpec.from_config(
        {**(cfg.get("synthetic") or {}), "width": args.width, "height": args.height}
    )
    params = SegmentationParams.from_config(cfg.get("segmentation"))
    t0 = time.perf_counter()
    name, real = real_frames(args.real, args.sequence)
    h, w = real[0][0].shape
    real_stats = summarise(real, Intrinsics.rgbd_scenes().scaled(w, h), params)
    t1 = time.perf_counter()
    rooms = synthetic_frames(spec, args.frames_per_room)
    room_stats = {r: summarise(f, spec.intrinsics, params) for r, f in rooms.items()}
    every = summarise([fr for f in rooms.values() for fr in f], spec.intrinsics, params)
    t2 = time.perf_counter()
    print(
        f"real: {name}, {len(real)} frames of {w}x{h} ({t1 - t0:.1f} s); synthetic: "
        f"{args.config.name}, {len(rooms)} rooms x {args.frames_per_room} frames of "
        f"{spec.width}x{spec.height} ({t2 - t1:.1f} s)"
    )
    head = f"{'statistic':28s} {'real':>7s} {'synth.':>7s} {'ratio':>6s} {'+-30%':>5s}"
    print(head + "".join(f" {r:>8s}" for r in rooms))
    # the real frames' share of object pixels, estimated: 'on supports' over its recall
    # against the exact masks of the synthetic frames
    recall = every["on_supports_recall"]
    real_stats["salient_exact"] = real_stats["on_supports"] / recall if recall else np.nan
    ok_all = True
    for key, label, scale, pattern in STATS:
        real_v, syn_v = real_stats.get(key, np.nan), every.get(key, np.nan)
        ratio = syn_v / real_v if np.isfinite(real_v) and real_v else np.nan
        ok = bool(np.isfinite(ratio) and abs(ratio - 1) <= TOLERANCE)
        if key not in ("plane_depth_m",):
            ok_all &= ok
        print(
            f"{label:28s} {_fmt(real_v, scale, pattern):>7s} {_fmt(syn_v, scale, pattern):>7s} "
            f"{_fmt(ratio, 1, '{:.2f}'):>6s} {'yes' if ok else 'NO':>5s}"
            + "".join(
                f" {_fmt(s.get(key, np.nan), scale, pattern):>8s}" for s in room_stats.values()
            )
        )
    print(
        "'on supports' against the exact masks (synthetic): precision "
        f"{every['on_supports_precision']:.2f}, recall {recall:.2f}; the real frames' "
        "exact share is estimated as their 'on supports' share / that recall"
    )
    print(f"every statistic within +-30 % of the real frames: {'yes' if ok_all else 'no'}")
    return 0


if __name__ == "__main__":
    main()
