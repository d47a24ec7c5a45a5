"""Accuracy and speed of the odometry: the default against Open3D's own odometry.

Two parts, each measured in the same run:

**Real frames** (the RGB-D Scenes v1 sample, frames 1-40 of ``meeting_small_1`` at
640x480, read in place from ``$RLIAC_REAL_SAMPLE`` or ``<checkout>/../shared/data/
rgbd-scenes-v1-sample``; skipped with a note when absent).  They have no ground truth,
so every estimate is compared, frame pair by frame pair, with a reference:

``reference``  Open3D's ``open3d.t.pipelines.odometry.rgbd_odometry_multi_scale``,
               hybrid, at full resolution with Open3D's own 4-level pyramid (640x480 to
               80x60: the sample's camera moves up to 14 cm per frame, beyond the
               reach of the default 3 levels) and generous iterations (30 per level,
               Open3D's convergence test), started from the identity and from its own
               previous motion; of the two, the estimate with the larger Open3D
               fitness is kept.  Frame pairs are independent: nothing is chained.
``default``    :func:`rliac.perception.odometry.estimate_trajectory` with
               ``OdometryParams()``;
``half``       the same pipeline at 320x240 with Open3D's default iterations (10, 5, 3),
               the setting of the default before the reference was measured.

For each, the per-pair differences with the reference (translation in mm, rotation in
degrees: RMS, median, largest, and the share of pairs within 2 mm and 0.1 degrees), over
all pairs and over the pairs where the reference is trusted: where its own alignment
passes the check that the default applies before it retries a step
(:func:`rliac.perception.odometry.check_alignment`: fitness >= ``retry_fitness``,
inlier RMSE <= ``max_inlier_rmse_m``, intensity residual <=
``retry_intensity_residual``).  Then the steps declared failed or recovered and the
frame rate, of wall-clock time and of CPU time (one thread: the frame rate on one
core, whatever else runs on the machine).  The pairs where an estimate and the
reference disagree by more than 1 cm are listed with the check of both, which says
which of the two is the alignment.

**Synthetic frames** (``--rooms`` rooms and one corridor, 640x480, rendered into a
temporary folder), with ground truth: ``legacy`` (Open3D's legacy
``compute_rgbd_odometry``, hybrid, default options, chained), ``default``, ``half`` and
``reference`` (chained), each with its frame rate, its speed as a multiple of the
legacy baseline, its ATE before and after rigid alignment and its RPE
(:mod:`rliac.perception.trajectory_quality`), and its failed steps.

Run as ``python benchmarks/bench_odometry.py [--real DIR | --no-real] [--rooms N]
[--room-frames N] [--corridor-frames N] [--no-synthetic]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from rliac._open3d import import_open3d
from rliac.data.synthetic import SyntheticSpec, render_sequence, sequence_names
from rliac.formats.frames import Intrinsics, index_dataset, read_frame
from rliac.formats.groundtruth import poses_path
from rliac.formats.trajectory import read_tum
from rliac.perception.odometry import OdometryParams, check_alignment, estimate_trajectory
from rliac.perception.trajectory_quality import absolute_trajectory_error, relative_pose_error

REPO = Path(__file__).resolve().parents[1]
REAL_SEQUENCE = "meeting_small_1"
HALF = OdometryParams(scale=0.5, iterations=(10, 5, 3))
REFERENCE_ITERATIONS = (30, 30, 30, 30)


def real_sample_path(given: str | None) -> Path:
    """The real sample: ``--real``, else ``$RLIAC_REAL_SAMPLE``, else ../shared/data/..."""
    if given:
        return Path(given)
    env = os.environ.get("RLIAC_REAL_SAMPLE")
    return Path(env) if env else REPO.parent / "shared" / "data" / "rgbd-scenes-v1-sample"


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


def reference_odometry(frames, intrinsics, depth_max_m: float = 4.0):
    """Open3D's multi-scale odometry per frame pair (see the module docstring).

    Returns (motions (N-1, 4, 4) source-to-target, seconds, CPU seconds).
    """
    o3d = import_open3d()
    od = o3d.t.pipelines.odometry
    previous = o3d.utility.get_max_threads()
    o3d.utility.set_max_threads(1)
    K = o3d.core.Tensor(intrinsics.matrix())
    criteria = [od.OdometryConvergenceCriteria(n) for n in REFERENCE_ITERATIONS]
    t0, c0 = time.perf_counter(), time.process_time()
    images = [
        o3d.t.geometry.RGBDImage(
            o3d.t.geometry.Image(np.ascontiguousarray(rgb)),
            o3d.t.geometry.Image(np.ascontiguousarray(depth)),
        )
        for rgb, depth in frames
    ]
    motions = []
    last = np.eye(4)
    try:
        for k in range(1, len(images)):
            best = None
            for init in (np.eye(4), last):
                r = od.rgbd_odometry_multi_scale(
                    images[k],
                    images[k - 1],
                    K,
                    o3d.core.Tensor(init),
                    1000.0,
                    depth_max_m,
                    criteria,
                    od.Method.Hybrid,
                )
                if best is None or r.fitness > best[0]:
                    best = (r.fitness, r.transformation.numpy())
            last = best[1]
            motions.append(last)
    finally:
        o3d.utility.set_max_threads(previous)
    return np.array(motions), time.perf_counter() - t0, time.process_time() - c0


def motions_of(poses: np.ndarray) -> np.ndarray:
    """Frame-to-frame motions (N-1, 4, 4) ``poses[k-1]^-1 poses[k]`` of a trajectory."""
    return np.linalg.inv(poses[:-1]) @ poses[1:]


def differences(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N, 2) translation (mm) and rotation (deg) of ``a_i^-1 b_i`` for two motion sets."""
    d = np.linalg.inv(a) @ b
    trans = 1000.0 * np.linalg.norm(d[:, :3, 3], axis=1)
    cos = np.clip((np.trace(d[:, :3, :3], axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return np.column_stack([trans, np.degrees(np.arccos(cos))])


def _stats(d: np.ndarray) -> str:
    rms = np.sqrt(np.mean(d**2, axis=0))
    within = np.mean((d[:, 0] <= 2.0) & (d[:, 1] <= 0.1))
    return (
        f"{rms[0]:5.2f} / {np.median(d[:, 0]):5.2f} / {d[:, 0].max():6.1f} mm   "
        f"{rms[1]:5.3f} / {np.median(d[:, 1]):5.3f} / {d[:, 1].max():5.2f} deg   "
        f"{100 * within:5.1f} % within 2 mm and 0.1 deg"
    )


def run_real(path: Path) -> None:
    seq = index_dataset(path).get(REAL_SEQUENCE)
    if seq is None:
        raise SystemExit(f"{path}: no sequence {REAL_SEQUENCE}")
    frames = [read_frame(f) for f in seq.frames]
    h, w = frames[0][1].shape
    intrinsics = Intrinsics.rgbd_scenes().scaled(w, h)
    n = len(frames)
    print(f"real frames: {REAL_SEQUENCE} from {path}, {n} frames {w}x{h}, {n - 1} pairs")
    ref, ref_s, ref_cpu = reference_odometry(frames, intrinsics)
    print(
        f"  reference  {n / ref_s:5.1f} frames/s ({n / ref_cpu:4.1f} of CPU time): Open3D "
        f"multi-scale, full resolution, {len(REFERENCE_ITERATIONS)} levels x "
        f"{REFERENCE_ITERATIONS[0]} iterations, best of 2 starts"
    )
    # The reference is trusted where its own alignment passes the check the default
    # applies before it retries a step (plausible, fitness and intensity residual).
    params = OdometryParams()
    ref_checks = [
        check_alignment(frames[k + 1], frames[k], ref[k], intrinsics) for k in range(n - 1)
    ]
    trusted = np.array(
        [
            f >= max(params.min_fitness, params.retry_fitness)
            and r <= params.max_inlier_rmse_m
            and i <= params.retry_intensity_residual
            for f, r, i in ref_checks
        ]
    )
    bad = ", ".join(f"{k + 1}-{k + 2}" for k in np.flatnonzero(~trusted)) or "none"
    print(
        f"  the reference fails the check on {np.count_nonzero(~trusted)} pair(s) "
        f"(frames {bad}); per-pair differences with it, RMS / median / max:"
    )
    disagreements = []
    for label, p in (("default", params), ("half", HALF)):
        c0 = time.process_time()
        res = estimate_trajectory(frames, intrinsics, p)
        cpu = time.process_time() - c0
        motions = motions_of(res.poses)
        d = differences(motions, ref)
        print(
            f"  {label:8s} {res.frames_per_s:5.1f} frames/s ({n / cpu:5.1f} of CPU time, "
            f"{ref_cpu / cpu:4.1f} x the reference); steps failed {res.n_failed}, "
            f"recovered {res.n_recovered}"
        )
        print(f"    all {n - 1} pairs:      {_stats(d)}")
        print(f"    {np.count_nonzero(trusted)} trusted pairs:  {_stats(d[trusted])}")
        for k in np.flatnonzero(d[:, 0] > 10.0):
            disagreements.append((label, k, d[k], motions[k]))
    if disagreements:
        print("  pairs where an estimate and the reference differ by more than 1 cm, with the")
        print("  check (fitness, inlier RMSE m, intensity residual) of the estimate | reference:")
    for label, k, d, T in disagreements:
        mine = check_alignment(frames[k + 1], frames[k], T, intrinsics)
        theirs = ref_checks[k]
        print(
            f"    {label:8s} frames {k + 1}-{k + 2}: {d[0]:5.1f} mm {d[1]:5.2f} deg apart; "
            f"{mine[0]:.3f} {mine[1]:.4f} {mine[2]:.4f} | "
            f"{theirs[0]:.3f} {theirs[1]:.4f} {theirs[2]:.4f}"
        )


def run_synthetic(args) -> None:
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
            f"synthetic frames: {spec.width}x{spec.height}, rendered "
            f"{sum(len(f) for f, _ in data.values())} frames in "
            f"{time.perf_counter() - t0:.1f} s"
        )

    totals: dict[str, list[float]] = {}
    for name, (frames, truth) in data.items():
        runs = {}
        poses, seconds, bad = legacy_odometry(frames, intrinsics)
        runs["legacy"] = (poses, seconds, bad)
        for label, params in (("default", OdometryParams()), ("half", HALF)):
            res = estimate_trajectory(frames, intrinsics, params)
            runs[label] = (res.poses, res.seconds, res.n_failed)
        motions, seconds, _ = reference_odometry(frames, intrinsics)
        chained = [np.eye(4)]
        for T in motions:
            chained.append(chained[-1] @ T)
        runs["reference"] = (np.array(chained), seconds, 0)
        base_fps = len(frames) / runs["legacy"][1]
        print(f"  {name} ({len(frames)} frames)")
        for label, (poses, seconds, bad) in runs.items():
            fps = len(frames) / seconds
            ate, ate_aligned = absolute_trajectory_error(poses, truth)
            rpe_t, rpe_r = relative_pose_error(poses, truth)
            totals.setdefault(label, [0.0, 0.0])
            totals[label][0] += len(frames)
            totals[label][1] += seconds
            print(
                f"    {label:9s} {fps:6.1f} frames/s  {fps / base_fps:5.2f} x legacy  "
                f"ATE {100 * ate:5.2f} cm (aligned {100 * ate_aligned:5.2f} cm)  "
                f"RPE {1000 * rpe_t:5.2f} mm {rpe_r:5.3f} deg  failed {bad}"
            )
    base = totals["legacy"][0] / totals["legacy"][1]
    print("  all synthetic sequences")
    for label, (n, seconds) in totals.items():
        print(f"    {label:9s} {n / seconds:6.1f} frames/s  {n / seconds / base:5.2f} x legacy")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--real", help="folder of the real sample (RGB-D Scenes v1 layout)")
    ap.add_argument("--no-real", action="store_true", help="skip the real frames")
    ap.add_argument("--no-synthetic", action="store_true", help="skip the synthetic frames")
    ap.add_argument(
        "--rooms",
        type=int,
        default=1,
        help="rooms of the synthetic building (room 1 the plainest, the last the busiest)",
    )
    ap.add_argument("--room-frames", type=int, default=60)
    ap.add_argument("--corridor-frames", type=int, default=40)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    if not args.no_real:
        path = real_sample_path(args.real)
        if path.is_dir():
            run_real(path)
        else:
            print(f"real frames: skipped, {path} does not exist (set RLIAC_REAL_SAMPLE)")
    if not args.no_synthetic:
        run_synthetic(args)


if __name__ == "__main__":
    main()
