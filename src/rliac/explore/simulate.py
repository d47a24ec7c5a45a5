"""One simulated exploration run: a robot in the navigation graph, learning saliency.

The building is a navigation graph (:mod:`rliac.formats.graph`) whose regions hold the
frames of a region of one sequence (:mod:`rliac.formats.regions`), as learning samples
on an R x R grid (:mod:`rliac.formats.samples`).  The robot starts in a random region;
a strategy (:mod:`rliac.explore.strategies`) plans its actions:

* a move (``up``, ``down``, ``left``, ``right``, ``stay``) takes the move's travel time
  and brings the robot to the neighbouring region (or keeps it where it is);
* ``learn`` takes ``learn_time_s`` (1 s): a random training frame of the current region
  is taken, its cells labelled salient / not salient by the depth segmentation train
  the learner of the region's room (:class:`rliac.explore.learner.OnlineRandomForest`,
  one per room and one for the corridor), and the meta-learners update the regions'
  learning progress (:mod:`rliac.explore.progress`, forward or backward).

After every action the *overall error* is recorded: the mean over the whole evaluation
set (the held-out frames of every region) of ``1 - F1`` of the learners' saliency
against the ground truth; only the updated learner's frames are re-evaluated.  The run
ends when the simulated time reaches the budget.

Randomness: one :class:`numpy.random.SeedSequence` from ``(seed,)`` is split into
independent streams for the environment (start region, frame choices), the learners,
the meta-learners and the strategy, so that two strategies run with the same seed
start in the same region and with the same learner seeds (common random numbers).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import pandas as pd

from rliac.errors import ConfigError, DataError
from rliac.explore import progress as progress_mod
from rliac.explore.learner import OnlineRandomForest
from rliac.explore.plugins import load_plugins
from rliac.explore.strategies import ACTION_NAMES, STRATEGIES, View
from rliac.formats.graph import NavigationGraph
from rliac.formats.regions import RegionTable
from rliac.formats.samples import Samples

log = logging.getLogger(__name__)

LEARN = 5


@dataclass(frozen=True)
class SimulationParams:
    """Parameters of one run (config section ``simulation``, run-level keys)."""

    time_budget_s: float = 3000.0
    epsilon: float = 0.1
    learn_time_s: float = 1.0
    max_actions: int = 200000

    @classmethod
    def from_config(cls, d: dict[str, Any]) -> SimulationParams:
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})


@dataclass
class RegionFrames:
    """The learning material of one graph region."""

    learner: int
    train: list[tuple[np.ndarray, np.ndarray]]  # (X (n, C) uint8, y (n,) {0,1})
    eval_key: tuple[str, int]  # (sequence, region): its evaluation set


def _labelled(features: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    keep = labels != 128
    return np.ascontiguousarray(features[keep]), (labels[keep] == 255).astype(np.uint8)


def prepare(
    graph: NavigationGraph,
    tables: dict[str, RegionTable],
    samples: dict[str, Samples],
) -> tuple[list[RegionFrames], dict[tuple[str, int], tuple[int, np.ndarray, np.ndarray]]]:
    """Training frames of every graph region and the evaluation sets.

    Returns ``(regions, evaluation)`` where ``evaluation`` maps each distinct
    ``(sequence, region)`` used by the graph to ``(learner, X (F, R*R, C), truth (F,
    R*R))`` of its held-out frames.
    """
    regions: list[RegionFrames] = []
    evaluation: dict[tuple[str, int], tuple[int, np.ndarray, np.ndarray]] = {}
    for node in graph.regions:
        if node.frames is None:
            raise DataError(f"graph region {node.id} has no frames")
        seq, reg = node.frames
        if seq not in tables or seq not in samples:
            raise DataError(f"graph region {node.id} uses sequence {seq}, which has no samples")
        t, s = tables[seq], samples[seq]
        train_ids = t.train_frames(reg)
        if not train_ids:
            raise DataError(f"graph region {node.id} ({seq} region {reg}) has no training frames")
        train = []
        for f in train_ids:
            k = s.index_of(f)
            X, y = _labelled(s.features[k], s.segmentation[k])
            train.append((X, y))
        regions.append(RegionFrames(learner=node.learner, train=train, eval_key=(seq, reg)))
        if (seq, reg) not in evaluation:
            ev = [s.index_of(f) for f in t.eval_frames(reg)]
            evaluation[(seq, reg)] = (node.learner, s.features[ev], s.groundtruth[ev])
    return regions, evaluation


def frame_errors(saliency: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """``1 - F1`` of each frame: saliency (F, n) in [0, 1], truth (F, n) {0, 128, 255}.

    Pixels whose truth is 128 are not evaluated; an undefined F1 (nothing salient in the
    truth nor in the prediction) counts as F1 = 0 (paper, footnote 2).
    """
    pred = saliency >= 0.5
    ev = truth != 128
    pos = truth == 255
    tp = np.sum(pred & pos & ev, axis=1)
    fp = np.sum(pred & ~pos & ev, axis=1)
    fn = np.sum(~pred & pos & ev, axis=1)
    den = 2 * tp + fp + fn
    f1 = np.where(den > 0, 2 * tp / np.maximum(den, 1), 0.0)
    return 1.0 - f1


class _Evaluator:
    """Overall error over the evaluation set, re-evaluating one learner at a time."""

    def __init__(self, evaluation, n_learners: int) -> None:
        self.by_learner: list[tuple[np.ndarray, np.ndarray]] = []
        for L in range(n_learners):
            Xs = [X for (lrn, X, _) in evaluation.values() if lrn == L]
            Ts = [T for (lrn, _, T) in evaluation.values() if lrn == L]
            if Xs:
                X = np.concatenate(Xs)
                T = np.concatenate(Ts)
            else:
                X = np.zeros((0, 1, 1), np.uint8)
                T = np.zeros((0, 1), np.uint8)
            self.by_learner.append((X, T))
        self.counts = np.array([len(T) for _, T in self.by_learner], float)
        self.errors = np.ones(n_learners)  # before learning, nothing is salient: error 1

    def update(self, L: int, learner: OnlineRandomForest) -> None:
        X, T = self.by_learner[L]
        if len(T) == 0:
            return
        f, n, c = X.shape
        sal = learner.predict_proba(X.reshape(f * n, c))[:, 1].reshape(f, n)
        self.errors[L] = float(frame_errors(sal, T).mean())

    @property
    def overall(self) -> float:
        return float(np.dot(self.errors, self.counts) / self.counts.sum())


def simulate(
    graph: NavigationGraph,
    regions: list[RegionFrames],
    evaluation: dict,
    strategy: str,
    motivation: str,
    seed: int,
    params: SimulationParams,
    *,
    learner_config: dict[str, Any] | None = None,
    progress_config: dict[str, Any] | None = None,
    planner_config: dict[str, Any] | None = None,
    logger: logging.Logger | None = None,
) -> tuple[pd.DataFrame, list[dict[str, Any]]]:
    """Run one exploration; return the run table and per-action records for the log."""
    logger = logger or log
    load_plugins()
    if strategy not in STRATEGIES:
        raise ConfigError(f"unknown strategy '{strategy}' (known: {', '.join(sorted(STRATEGIES))})")
    if motivation not in progress_mod.MOTIVATIONS:
        raise ConfigError(
            f"unknown motivation '{motivation}' "
            f"(known: {', '.join(sorted(progress_mod.MOTIVATIONS))})"
        )
    nb = graph.neighbour_array()
    tt = graph.travel_time_array()
    _, next_hop = graph.shortest_paths()
    learner_of = graph.learner_array()
    n_learners = len(graph.learners)
    names = [lr["name"] if isinstance(lr, dict) else lr.name for lr in graph.learners]
    corridor = np.array([r.corridor for r in graph.regions])
    S = len(regions)

    env_ss, learn_ss, meta_ss, strat_ss = np.random.SeedSequence([seed]).spawn(4)
    env_rng = np.random.default_rng(env_ss)
    strat_rng = np.random.default_rng(strat_ss)
    learner_seeds = learn_ss.generate_state(n_learners)
    learners = [
        OnlineRandomForest.from_config(learner_config or {}, random_state=int(learner_seeds[L]))
        for L in range(n_learners)
    ]
    cls = STRATEGIES[strategy]
    tracker = progress_mod.ProgressTracker.from_config(
        progress_config or {},
        [int(v) for v in learner_of],
        mode=cls.progress_mode,
        random_state=np.random.default_rng(meta_ss),
    )
    policy = cls(
        nb,
        tt,
        epsilon=params.epsilon,
        planner=planner_config,
        seed=int(strat_ss.generate_state(1)[0]),
    )
    evaluator = _Evaluator(evaluation, n_learners)

    state = int(env_rng.integers(S))
    time_s = 0.0
    frames = 0
    frames_by = np.zeros(n_learners, np.int64)
    rows: list[dict[str, Any]] = []
    records: list[dict[str, Any]] = []

    def record(step: int, action: str) -> None:
        row = {
            "step": step,
            "time_s": time_s,
            "frames": frames,
            "action": action,
            "region": state,
            "learner": int(learner_of[state]),
            "corridor": int(corridor[state]),
            "error": evaluator.overall,
        }
        for L, name in enumerate(names):
            row[f"error_{name}"] = float(evaluator.errors[L])
        for L, name in enumerate(names):
            row[f"frames_{name}"] = int(frames_by[L])
        rows.append(row)

    record(0, "start")
    step = 0
    plan: list[int] = []
    while time_s < params.time_budget_s and step < params.max_actions:
        if not plan:
            lp = np.array([tracker.lp(r) for r in range(S)])
            mot = tracker.motivation_values(motivation)
            view = View(
                region=state,
                neighbours=nb,
                travel_time_s=tt,
                next_hop=next_hop,
                motivation=mot,
                progress=lp,
                rng=strat_rng,
            )
            plan = list(policy.plan(view))
            if not plan:
                raise RuntimeError(f"strategy {strategy} returned an empty plan")
            if records is not None:
                records.append(
                    {
                        "time_s": time_s,
                        "region": state,
                        "lp": lp.tolist(),
                        "motivation": mot.tolist(),
                    }
                )
        action = plan.pop(0)
        step += 1
        if action == LEARN:
            rf = regions[state]
            X, y = rf.train[int(env_rng.integers(len(rf.train)))]
            L = rf.learner
            tracker.before_update(state, X, y, learners[L])
            if len(y):  # a frame without any labelled cell teaches nothing
                learners[L].partial_fit(X, y)
            tracker.after_update(state, learners[L])
            if len(y):
                evaluator.update(L, learners[L])
            frames += 1
            frames_by[L] += 1
            time_s += params.learn_time_s
        else:
            time_s += float(tt[state, action])
            state = int(nb[state, action])
        record(step, ACTION_NAMES[action])
    logger.info(
        "%s/%s seed %d: %d actions, %d frames learnt, %.0f s, final error %.4f",
        strategy,
        motivation,
        seed,
        step,
        frames,
        time_s,
        evaluator.overall,
    )
    return pd.DataFrame(rows), records
