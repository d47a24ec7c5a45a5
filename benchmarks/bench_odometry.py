"""Frames per second and trajectory error of the odometry, against Open3D's legacy odometry.

Synthetic sequences (``--rooms`` rooms, one corridor) are rendered at 640x480 into a temporary
directory and read into memory; then, on the same frames:

``legacy``   the baseline: ``open3d.pipelines.odometry.compute_rgbd_odometry`` with the
             hybrid Jacobian and default ``OdometryOption``, identity initialisation,
             chained frame to frame (RGBD images built from the frames inside the timed
             loop, depth truncated at 4 m as in the default parameters);
``default``  :func:`rliac.perception.odometry.estimate_trajectory` with
             ``OdometryParams()`` (tensor pipeline at 320x240, checks and recovery);
``full``     the same at full resolution (``scale=1.0``).

Each run is printed with its frames/s, its speed as a multiple of the baseline's, the
ATE before and after rigid alignment (:mod:`rliac.perception.trajectory_quality`) and
its failed steps (for ``legacy``: steps whose ``success`` flag is false).  Run as
``python benchmarks/bench_odometry.py [--rooms N] [--room-frames N] [--corridor-frames N]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rliac._open3d import import_open3d
from rliac.data.synthetic import SyntheticSpec, render_sequence, sequence_names
from rliac.formats.frames import index_dataset, read_frame
from rliac.formats.groundtruth import poses_path
from rliac.formats.trajectory import read_tum
from rliac.perception.odometry import OdometryParams, estimate_trajectory
from rliac.perception.trajectory_quality import absolute_trajectory_error


def legacy_odometry(frames, intrinsics, depth_max_m: float = 4.0):
    """Chained legacy hybrid odometry: (poses (N, 4, 4), seconds, unsuccessful steps)."""
    o3d = import_open3d()
    pinhole = o3d.camera.PinholeCameraIntrinsic(
        intrinsics.width,
        intrinsics.height,
        intrinsics.fx,
        intrinsics.fy,
        intrinsics.cx,
        intrinsics.cy,
    )
    jacobian = o3d.pipelines.odometry.RGBDOdometryJacobianFromHybridTerm()
    option = o3d.pipelines.odometry.OdometryOption()
    t0 = time.perf_counter()
    images = []
    poses = [np.eye(4)]
    unsuccessful = 0
    for rgb, depth in frames:
        image = o3d.geometry.RGBDImage.create_from_color_and_depth(
            o3d.geometry.Image(np.ascontiguousarray(rgb)),
            o3d.geometry.Image(np.ascontiguousarray(depth)),
            depth_scale=1000.0,
            depth_trunc=depth_max_m,
            convert_rgb_to_intensity=True,
        )
        if images:
            ok, T, _ = o3d.pipelines.odometry.compute_rgbd_odometry(
                image, images[-1], pinhole, np.eye(4), jacobian, option
            )
            unsuccessful += not ok
            poses.append(poses[-1] @ T)
        images = [image]
    return np.array(poses), time.perf_counter() - t0, unsuccessful


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--rooms",
        type=int,
        default=1,
        help="rooms of the building (room 1 the plainest, the last the busiest)",
    )
    ap.add_argument("--room-frames", type=int, default=60)
    ap.add_argument("--corridor-frames", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    spec = SyntheticSpec(
        seed=args.seed,
        rooms=args.rooms,
        frames_per_room=args.room_frames,
        corridor_sequences=1,
        frames_per_corridor=args.corridor_frames,
    )
    intrinsics = spec.intrinsics
    with tempfile.TemporaryDirectory() as tmp:
        ds, gt = Path(tmp) / "dataset", Path(tmp) / "groundtruth"
        t0 = time.perf_counter()
        data = {}
        for scene, name in sequence_names(spec):
            render_sequence(spec, scene, name, ds, gt)
        index = index_dataset(ds)
        for scene, name in sequence_names(spec):
            frames = [read_frame(f) for f in index[name].frames]
            data[name] = (frames, read_tum(poses_path(gt, scene, name))[1])
        print(
            f"odometry benchmark: {spec.width}x{spec.height}, rendered "
            f"{sum(len(f) for f, _ in data.values())} frames in "
            f"{time.perf_counter() - t0:.1f} s"
        )

    totals: dict[str, list[float]] = {}
    for name, (frames, truth) in data.items():
        runs = {}
        poses, seconds, bad = legacy_odometry(frames, intrinsics)
        runs["legacy"] = (poses, seconds, bad)
        for label, params in (("default", OdometryParams()), ("full", OdometryParams(scale=1.0))):
            res = estimate_trajectory(frames, intrinsics, params)
            runs[label] = (res.poses, res.seconds, res.n_failed)
        base_fps = len(frames) / runs["legacy"][1]
        print(f"{name} ({len(frames)} frames)")
        for label, (poses, seconds, bad) in runs.items():
            fps = len(frames) / seconds
            ate, ate_aligned = absolute_trajectory_error(poses, truth)
            totals.setdefault(label, [0.0, 0.0])
            totals[label][0] += len(frames)
            totals[label][1] += seconds
            print(
                f"  {label:8s} {fps:7.1f} frames/s  {fps / base_fps:5.2f} x legacy  "
                f"ATE {100 * ate:6.2f} cm (aligned {100 * ate_aligned:5.2f} cm)  "
                f"failed {bad}"
            )
    base = totals["legacy"][0] / totals["legacy"][1]
    print("all sequences")
    for label, (n, seconds) in totals.items():
        print(f"  {label:8s} {n / seconds:7.1f} frames/s  {n / seconds / base:5.2f} x legacy")


if __name__ == "__main__":
    main()
