"""Time of one learning step of the online saliency forest with backward evaluation.

One *learn step* is what the simulation does for every ``learn`` action: one
:meth:`~rliac.explore.learner.OnlineRandomForest.partial_fit` on the new frame's
samples, framed by :meth:`~rliac.explore.progress.ProgressTracker.before_update` and
:meth:`~rliac.explore.progress.ProgressTracker.after_update`, which measures the error
of every region sharing the learner on its stored frames (backward evaluation, at most
10 frames per region).

Synthetic frames stand in for the cache: ``--regions`` regions (default 6) share one
learner; each region has its own background and object colours; a frame is
``--samples`` labelled samples (default 400) of 39 uint8 features, about 20 % salient.
``--frames`` frames (default 50, round robin over the regions, so a buffer of about
20 000 samples) are learnt first; then ``--steps`` learn steps (default 30) are timed,
each one from a copy of that same state with a different new frame, and the median is
printed for each tree kind (``hist``, the default, ``extra`` and ``random``).

The baseline, timed in the same run on the same states, retrains a scikit-learn
``RandomForestClassifier(n_estimators=30, max_depth=10, max_features=4,
min_samples_split=10)`` from scratch on the whole buffer plus the new frame (what an
offline learner would do) and then runs the same backward evaluation with it.  The
region error (1 - F1) on held-out frames after the warm-up is printed as a check of
quality.  Threads are limited to one (``OMP_NUM_THREADS=1`` and friends, set before
the imports unless already set).  Run as ``python benchmarks/bench_learn_step.py
[--frames 50] [--steps 30] [--regions 6] [--samples 400]``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import copy  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from sklearn.ensemble import RandomForestClassifier  # noqa: E402

from rliac.explore.learner import OnlineRandomForest  # noqa: E402
from rliac.explore.progress import ProgressTracker, f1_error  # noqa: E402

N_FEATURES = 39


class _Frames:
    """Synthetic labelled frames: per-region background and object colours."""

    def __init__(self, regions: int, samples: int, seed: int = 0) -> None:
        self.rng = np.random.default_rng(seed)
        self.samples = samples
        self.background = self.rng.uniform(40, 215, size=(regions, N_FEATURES))
        self.objects = self.rng.uniform(40, 215, size=(regions, N_FEATURES))
        # Objects differ from the background on a few channels only.
        keep = self.rng.random((regions, N_FEATURES)) < 0.8
        self.objects[keep] = self.background[keep]

    def frame(self, region: int) -> tuple[np.ndarray, np.ndarray]:
        y = (self.rng.random(self.samples) < 0.2).astype(np.int64)
        mean = np.where(y[:, None] == 1, self.objects[region], self.background[region])
        X = mean + self.rng.normal(0.0, 30.0, size=(self.samples, N_FEATURES))
        return np.clip(X, 0, 255).astype(np.uint8), y


class _Refit:
    """The baseline: a scikit-learn random forest retrained from scratch on the buffer."""

    def __init__(self, seed: int) -> None:
        self.seed = seed
        self.X: list[np.ndarray] = []
        self.y: list[np.ndarray] = []
        self.forest: RandomForestClassifier | None = None

    def partial_fit(self, X: np.ndarray, y: np.ndarray) -> _Refit:
        self.X.append(X)
        self.y.append(y)
        self.forest = RandomForestClassifier(
            n_estimators=30,
            max_depth=10,
            max_features=4,
            min_samples_split=10,
            n_jobs=1,
            random_state=self.seed,
        ).fit(np.concatenate(self.X), np.concatenate(self.y))
        return self

    def predict_proba(self, X: np.ndarray) -> np.ndarray:
        if self.forest is None:
            return np.zeros((len(X), 2))
        return self.forest.predict_proba(X)


def _learn(tracker: ProgressTracker, learner, region: int, X: np.ndarray, y: np.ndarray):
    tracker.before_update(region, X, y, learner)
    learner.partial_fit(X, y)
    tracker.after_update(region, learner)


def _time_steps(learner, tracker, new_frames) -> tuple[np.ndarray, np.ndarray]:
    """Time learn steps from copies of the same state: (fit seconds, total seconds)."""
    fit_s, total_s = [], []
    for region, X, y in new_frames:
        lrn, trk = copy.deepcopy(learner), copy.deepcopy(tracker)
        t0 = time.perf_counter()
        trk.before_update(region, X, y, lrn)
        t1 = time.perf_counter()
        lrn.partial_fit(X, y)
        t2 = time.perf_counter()
        trk.after_update(region, lrn)
        t3 = time.perf_counter()
        fit_s.append(t2 - t1)
        total_s.append(t3 - t0)
    return np.array(fit_s), np.array(total_s)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=50, help="frames learnt first (default 50)")
    ap.add_argument("--steps", type=int, default=30, help="learn steps timed (default 30)")
    ap.add_argument("--regions", type=int, default=6, help="regions sharing the learner (6)")
    ap.add_argument("--samples", type=int, default=400, help="samples per frame (default 400)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    data = _Frames(args.regions, args.samples, args.seed)
    warm = [(i % args.regions, *data.frame(i % args.regions)) for i in range(args.frames)]
    new = [(i % args.regions, *data.frame(i % args.regions)) for i in range(args.steps)]
    held_out = [data.frame(r) for r in range(args.regions) for _ in range(3)]
    X_test = np.concatenate([X for X, _ in held_out])
    y_test = np.concatenate([y for _, y in held_out])

    learners = {
        f"online {kind}": lambda kind=kind: OnlineRandomForest(tree=kind, random_state=args.seed)
        for kind in ("hist", "extra", "random")
    }
    learners["sklearn RF refit (baseline)"] = lambda: _Refit(args.seed)

    # Compile numba kernels and load the code paths before any timing.
    _learn(ProgressTracker([0]), OnlineRandomForest(random_state=0), 0, *data.frame(0))

    results = {}
    for name, make in learners.items():
        learner = make()
        tracker = ProgressTracker([0] * args.regions, mode="backward", random_state=args.seed)
        t0 = time.perf_counter()
        for region, X, y in warm:
            _learn(tracker, learner, region, X, y)
        warm_s = time.perf_counter() - t0
        stored = sum(len(m.frames) for m in tracker.monitors.values())
        err = f1_error(learner.predict_proba(X_test)[:, 1], np.where(y_test == 1, 255, 0))
        fit_s, total_s = _time_steps(learner, tracker, new)
        results[name] = (np.median(fit_s), np.median(total_s), err, warm_s, stored)

    buffer = args.frames * args.samples
    print(
        f"{args.regions} regions sharing one learner, {args.frames} frames of {args.samples} "
        f"samples learnt (buffer {buffer}), {args.steps} learn steps timed"
    )
    print(f"backward evaluation of {results[name][4]} stored frames per step")
    base = results["sklearn RF refit (baseline)"][1]
    print(
        f"{'learner':28s} {'step ms':>8s} {'fit ms':>7s} {'eval ms':>8s} "
        f"{'x baseline':>10s} {'held-out 1-F1':>13s} {'warm-up s':>9s}"
    )
    for name, (fit, total, err, warm_s, _) in results.items():
        print(
            f"{name:28s} {1e3 * total:8.1f} {1e3 * fit:7.1f} {1e3 * (total - fit):8.1f} "
            f"{total / base:10.3f} {err:13.3f} {warm_s:9.2f}"
        )
    hist = results["online hist"][1]
    print(f"default (hist) learn step: median {1e3 * hist:.1f} ms (goal <= 50 ms)")


if __name__ == "__main__":
    main()
