"""Frames per second of the colour features on 640x480 input, against a reference of the same run.

Timed on the same synthetic 640x480 RGB frames (coloured rectangles and discs on a smooth
textured background with pixel noise), at the default feature resolution (320x240):

``reference``       :func:`rliac.perception.features.reference_features`, the baseline: the
                    same downscaling, colour conversion and SEEDS (a new SEEDS object per
                    frame), superpixel means by a Python loop over the labels, neighbours by
                    clamped index arrays;
``seeds``           :class:`FeatureExtractor` with the default parameters (SEEDS, 3 levels,
                    4 iterations), the one the pipeline uses;
``seeds-levels4``   the same with 4 SEEDS levels (the setting of OpenCV's SEEDS sample);
``grid``            ``method="grid"``: regular cells instead of SEEDS.

The variants are timed in interleaved passes over the frames.  Each is printed with
its frames/s, from wall-clock time and from the process's CPU time (best pass and median
pass), and its speed as a multiple of the baseline's; the default is then split into
its stages (downscaling + colour conversion, SEEDS, means + neighbours).  OpenCV runs
with one thread (``cv2.setNumThreads(1)``; ``--threads`` to change it) and the
per-pixel kernels are single-threaded, so the CPU-time figures are those of one core;
on a loaded machine the wall-clock figures are lower (the load average is printed).
The goal of 100 frames/s is judged on the CPU time.  Run as
``python benchmarks/bench_features.py [--frames N] [--passes P] [--threads T]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import cv2
import numpy as np

from rliac.perception.features import (
    FeatureExtractor,
    FeatureParams,
    features_from_labels,
    reference_features,
    to_feature_image,
)

GOAL_FPS = 100.0


def synthetic_frame(seed: int, h: int = 480, w: int = 640) -> np.ndarray:
    """A ``(h, w, 3) uint8`` test frame: rectangles and a disc on a textured background."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float64)
    img = np.empty((h, w, 3))
    for c in range(3):
        fx, fy, ph = rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.05), rng.uniform(0, 6)
        img[..., c] = 110 + 40 * np.sin(fx * xx + ph) * np.cos(fy * yy)
    for _ in range(8):
        y0, x0 = rng.integers(0, h - h // 5), rng.integers(0, w - w // 5)
        dy, dx = rng.integers(h // 12, h // 4), rng.integers(w // 12, w // 4)
        img[y0 : y0 + dy, x0 : x0 + dx] = rng.uniform(0, 255, 3)
    cy, cx, r = rng.uniform(0.2, 0.8) * h, rng.uniform(0.2, 0.8) * w, min(h, w) * 0.1
    img[(yy - cy) ** 2 + (xx - cx) ** 2 < r * r] = rng.uniform(0, 255, 3)
    img += rng.normal(0, 4, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def _one_pass(fn, items: list) -> tuple[float, float]:
    """Wall-clock and CPU seconds per item of ``fn(item)`` over ``items``."""
    w0, c0 = time.perf_counter(), time.process_time()
    for item in items:
        fn(item)
    n = len(items)
    return (time.perf_counter() - w0) / n, (time.process_time() - c0) / n


def _measure(fns: dict, items: list, passes: int, limited: dict | None = None) -> dict:
    """Passes of every ``fns[name]`` over ``items``, interleaved so that the load of the
    machine affects all of them alike: ``{name: [(wall, cpu), ...]}``.  ``limited``
    caps the number of passes of some names."""
    limited = limited or {}
    out: dict[str, list] = {name: [] for name in fns}
    for i in range(passes):
        for name, fn in fns.items():
            if i < limited.get(name, passes):
                out[name].append(_one_pass(fn, items))
    return out


def _best(ts: list, which: int) -> float:
    return min(t[which] for t in ts)


def _median(ts: list, which: int) -> float:
    return statistics.median(t[which] for t in ts)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10, help="distinct frames (default 10)")
    ap.add_argument("--passes", type=int, default=10, help="passes per variant (default 10)")
    ap.add_argument("--threads", type=int, default=1, help="cv2.setNumThreads (default 1)")
    args = ap.parse_args(argv)
    cv2.setNumThreads(args.threads)

    frames = [synthetic_frame(i) for i in range(args.frames)]
    default = FeatureParams()
    variants = {
        "seeds": default,
        "seeds-levels4": FeatureParams(seeds_levels=4),
        "grid": FeatureParams(method="grid"),
    }
    # warm-up: compiles (or loads) the numba kernels, creates the SEEDS objects, and
    # checks that every variant equals the reference
    extractors = {name: FeatureExtractor(p) for name, p in variants.items()}
    for name, ext in extractors.items():
        for f in frames[:2]:
            assert np.array_equal(ext(f), reference_features(f, variants[name])), name

    print(
        f"colour features: {args.frames} frames of 640x480 -> 320x240x39, "
        f"cv2 threads {cv2.getNumThreads()}, load average {os.getloadavg()[0]:.2f} "
        f"on {os.cpu_count()} CPUs"
    )
    fns = {"reference": lambda f: reference_features(f, default), **extractors}
    timings = _measure(fns, frames, args.passes, limited={"reference": min(3, args.passes)})
    ref = timings["reference"]
    print("frames/s from the best pass (and the median pass); 'x ref' = speed / reference's")
    header = ("variant", "wall fps", "(median)", "cpu fps", "(median)", "x ref wall", "x ref cpu")
    print("{:<15}{:>9}{:>10}{:>9}{:>10}{:>12}{:>11}".format(*header))
    for name, ts in timings.items():
        print(
            f"{name:<15}{1 / _best(ts, 0):>9.1f}{1 / _median(ts, 0):>10.1f}"
            f"{1 / _best(ts, 1):>9.1f}{1 / _median(ts, 1):>10.1f}"
            f"{_best(ref, 0) / _best(ts, 0):>12.1f}{_best(ref, 1) / _best(ts, 1):>11.1f}"
        )

    # stages of the default pipeline
    images = [to_feature_image(f, default) for f in frames]
    seeds = FeatureExtractor(default)
    pairs = [(img, seeds.segment(img)) for img in images]
    stages = _measure(
        {
            "downscale + Lab": lambda i: to_feature_image(frames[i], default),
            "SEEDS": lambda i: seeds.segment(images[i]),
            "means + neighbours": lambda i: features_from_labels(*pairs[i], default),
        },
        list(range(len(frames))),
        args.passes,
    )
    total = sum(_best(ts, 1) for ts in stages.values())
    print("stages of 'seeds' (CPU ms per frame, best pass):")
    for name, ts in stages.items():
        t = _best(ts, 1)
        print(f"  {name:<20}{t * 1e3:>7.2f} ms {100 * t / total:>4.0f} %")

    fps_wall, fps_cpu = 1 / _best(timings["seeds"], 0), 1 / _best(timings["seeds"], 1)
    verdict = "reached" if fps_cpu >= GOAL_FPS else "NOT reached"
    print(
        f"goal {GOAL_FPS:.0f} frames/s on one core with the default SEEDS: {verdict} "
        f"({fps_cpu:.1f} frames/s of CPU time, {fps_wall:.1f} wall-clock; SEEDS alone "
        f"allows {1 / _best(stages['SEEDS'], 1):.0f})"
    )
    fps4 = 1 / _best(timings["seeds-levels4"], 1)
    if fps4 < GOAL_FPS:
        print(f"SEEDS with 4 levels (OpenCV's sample setting) does not reach it: {fps4:.1f}")
    print(f"method='grid' (no SEEDS): {1 / _best(timings['grid'], 1):.1f} frames/s of CPU time")


if __name__ == "__main__":
    main()
