"""Frames per second of the synthetic renderer, against the bare ray cast of the same run.

Three stages are timed on the same camera poses of one sequence:

``raycast``  one primary ray per pixel (Open3D ``RaycastingScene.cast_rays``), the baseline;
``render``   the whole frame in memory: ray cast, shadows, textures, shading, Kinect depth
             model, colour noise, mask (what :meth:`SequenceScene.render` does);
``write``    ``render`` plus the three PNG files of the frame (RGB, depth, mask).

Each stage is printed with its frames/s and its time per frame as a multiple of the
baseline's.  Run as ``python benchmarks/bench_synthetic.py [--frames N] [--width W
--height H] [--sequence room1_1]``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from rliac.data.synthetic import SyntheticSpec, build_sequence_scene, sequence_names
from rliac.formats.frames import write_depth, write_rgb
from rliac.formats.groundtruth import write_mask


def _time(fn, n: int) -> float:
    """Seconds per call of ``fn(i)`` over ``i = 0..n-1``."""
    t0 = time.perf_counter()
    for i in range(n):
        fn(i)
    return (time.perf_counter() - t0) / n


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20, help="frames per stage (default 20)")
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=480)
    ap.add_argument("--sequence", default="room3_1", help="sequence to render (default room3_1)")
    args = ap.parse_args(argv)

    spec = SyntheticSpec(width=args.width, height=args.height)
    scene = {q: s for s, q in sequence_names(spec)}[args.sequence]
    t0 = time.perf_counter()
    seq = build_sequence_scene(spec, scene, args.sequence)
    build_s = time.perf_counter() - t0
    n = min(args.frames, seq.n_frames)
    step = max(1, seq.n_frames // n)
    poses = [seq.world_from_camera[(i * step) % seq.n_frames] for i in range(n)]
    seq.render(0)  # warm-up: ray tables and noise fields

    def raycast(i: int) -> None:
        seq.model.raycast(poses[i], seq.intrinsics)

    def render(i: int) -> None:
        seq.render((i * step) % seq.n_frames)

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)

        def write(i: int) -> None:
            fr = seq.render((i * step) % seq.n_frames)
            write_rgb(out / f"f_{i}.png", fr.rgb)
            write_depth(out / f"f_{i}_depth.png", fr.depth_mm)
            write_mask(out / f"f_{i}_mask.png", fr.mask)

        times = {"raycast": _time(raycast, n), "render": _time(render, n), "write": _time(write, n)}

    print(
        f"synthetic renderer, {args.sequence}, {args.width}x{args.height}, {n} frames, "
        f"{len(seq.model.parts)} parts; scene built in {build_s:.2f} s"
    )
    base = times["raycast"]
    for name, s in times.items():
        print(
            f"  {name:8s} {1.0 / s:7.1f} frames/s  {1000 * s:8.1f} ms/frame  "
            f"{s / base:5.2f} x raycast"
        )


if __name__ == "__main__":
    main()
