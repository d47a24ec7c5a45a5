"""CPU time of the online forest's updates and predictions, against a baseline revision.

A learner as an exploration run uses it: ``--frames`` frames (default 1000) of 256
cells of 39 uint8 features (synthetic: per-region colours, about 20 % salient, as in
``bench_learn_step.py``), of which ``--labelled`` (default 16, about what the
segmentation labels in a frame of the default experiment) are learnt, one frame per
update, half of them frames learnt before (the robot grabs the same view again, as
the novelty and uncertainty motivations make it do), by the default forest
(:class:`~rliac.explore.learner.OnlineRandomForest` with the schema's defaults).  After
every update the saliency of six region histories (10 frames each) and of one
evaluation set (60 frames) is predicted, as the backward evaluation and the run's
error do.  The same schedule runs with this checkout's code and, in the same
invocation, with a baseline git revision's (``--baseline``, default ``HEAD``), each in
its own single-threaded process, ``--repeats`` times (default 3, alternating; the
minimum is printed).  It prints the CPU seconds of the updates (``fit``) and of the
predictions (``predict``), their ratios, and whether every prediction is identical
(a pure speed-up must say ``identical``).

    python benchmarks/bench_learner.py [--baseline REV] [--frames 1000] [--labelled 16]
        [--repeats 3]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_simulation import _export, run_worker  # noqa: E402

N_FEATURES = 39
SAMPLES = 256
REGIONS = 6


def _worker(frames: int, labelled: int) -> None:
    """Run the schedule with the ``rliac`` found first on ``sys.path``; print JSON."""
    import time

    import numpy as np

    from rliac.explore.learner import OnlineRandomForest

    rng = np.random.default_rng(0)
    background = rng.uniform(40, 215, size=(REGIONS, N_FEATURES))
    objects = rng.uniform(40, 215, size=(REGIONS, N_FEATURES))
    keep = rng.random((REGIONS, N_FEATURES)) < 0.8  # objects differ on a few channels
    objects[keep] = background[keep]

    def frame(region: int) -> tuple[np.ndarray, np.ndarray]:
        y = (rng.random(SAMPLES) < 0.2).astype(np.int64)
        mean = np.where(y[:, None] == 1, objects[region], background[region])
        X = mean + rng.normal(0.0, 30.0, size=(SAMPLES, N_FEATURES))
        return np.clip(X, 0, 255).astype(np.uint8), y

    learnt: list[tuple[np.ndarray, np.ndarray]] = []
    histories = [[frame(r) for _ in range(10)] for r in range(REGIONS)]
    pooled = [np.concatenate([X for X, _ in h]) for h in histories]
    evaluation = np.concatenate([frame(k % REGIONS)[0] for k in range(60)])
    forest = OnlineRandomForest(random_state=1)
    digest = hashlib.sha256()
    fit_s = predict_s = 0.0
    for k in range(frames):
        if learnt and rng.random() < 0.5:
            X, y = learnt[int(rng.integers(len(learnt)))]
        else:
            X, y = frame(k % REGIONS)
            cells = rng.choice(SAMPLES, labelled, replace=False)
            X, y = X[cells], y[cells]
            learnt.append((X, y))
        c0 = time.process_time()
        forest.partial_fit(X, y)
        c1 = time.process_time()
        for r in range(REGIONS):
            digest.update(forest.tree_votes(pooled[r]).tobytes())
        digest.update(forest.tree_votes(evaluation).tobytes())
        c2 = time.process_time()
        fit_s += c1 - c0
        predict_s += c2 - c1
        if k % 50 == 49:  # a region's history changes: one frame replaced
            r = (k // 50) % REGIONS
            histories[r][k % 10] = frame(r)
            pooled[r] = np.concatenate([X for X, _ in histories[r]])
    print(json.dumps({"fit_s": fit_s, "predict_s": predict_s, "votes": digest.hexdigest()}))


def _measure(src: Path | None, frames: int, labelled: int) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONHASHSEED="0")
    if src is not None:
        env["PYTHONPATH"] = str(src)
    cmd = [sys.executable, __file__, "--worker", "--frames", str(frames)]
    cmd += ["--labelled", str(labelled)]
    return run_worker(cmd, env, src)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--baseline", default="HEAD", help="git revision")
    ap.add_argument("--frames", type=int, default=1000, help="updates of the schedule")
    ap.add_argument("--labelled", type=int, default=16, help="samples learnt per frame")
    ap.add_argument("--repeats", type=int, default=3, help="runs of each version (the minimum)")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        _worker(args.frames, args.labelled)
        return
    runs: dict[str, list[dict]] = {"baseline": [], "now": []}
    with tempfile.TemporaryDirectory() as tmp:
        src = _export(args.baseline, Path(tmp))
        _measure(src, 5, args.labelled)  # compile both versions' kernels first
        _measure(None, 5, args.labelled)
        for _ in range(args.repeats):  # alternate, so that both see the same load
            runs["baseline"].append(_measure(src, args.frames, args.labelled))
            runs["now"].append(_measure(None, args.frames, args.labelled))
    best = {
        k: {key: min(r[key] for r in v) for key in ("fit_s", "predict_s")} for k, v in runs.items()
    }
    same = len({r["votes"] for v in runs.values() for r in v}) == 1
    print(
        f"{args.frames} updates, baseline {args.baseline}, CPU seconds (minimum of {args.repeats})"
    )
    print(f"{'':<10} {'baseline':>9} {'now':>9} {'ratio':>7}")
    for key in ("fit_s", "predict_s"):
        b, n = best["baseline"][key], best["now"][key]
        print(f"{key[:-2]:<10} {b:9.3f} {n:9.3f} {n / b:7.2f}")
    print(f"predictions: {'identical' if same else 'differ'}")


if __name__ == "__main__":
    main()
