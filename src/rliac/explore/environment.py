"""The robot's world: a building to explore, in the manner of a Gymnasium environment.

:class:`ExplorationEnv` holds everything a robot exploring the building meets: the
navigation graph (:mod:`rliac.formats.graph`) with its travel times, the frames of
every region (its *positions*), the clock, the learners of the rooms
(:class:`rliac.explore.learner.OnlineRandomForest`, one per room and one for the
corridor), the meta-learners of the regions (:class:`rliac.explore.progress.ProgressTracker`)
and the evaluation of the overall error.  ``reset(seed)`` starts a run, ``step(action)``
takes one action and says what it cost, and :meth:`ExplorationEnv.view` is all that a
strategy (:mod:`rliac.explore.strategies`) may look at: where the robot is, the graph,
and the regions' intrinsic motivation.

Actions (:data:`rliac.formats.actions.ACTIONS`): the moves ``up``, ``down``, ``left``,
``right``, ``stay`` (0-4; a move the graph does not allow is ``stay``) take the move's
travel time (``simulation.travel_times``, ``move_time_s`` and ``travel_scale``:
:mod:`rliac.explore.travel`) and bring the robot to the neighbouring region; ``learn`` (5) takes
``learn_time_s`` and trains the region's learner on a frame.

What a learn grabs (``learn_grabs``)
    ``"position"`` (default, the paper): the robot stands at a position of its region,
    one of the region's training frames; every move, ``stay`` included, draws a new
    position (a uniformly random frame) in the region it arrives in (Section III-E:
    "a new position within R_j is randomly chosen, and the robot moves to that
    location"), and ``learn`` grabs the frame of the current position.  Learning twice
    without moving grabs the same frame again: the learner is updated on it again, the
    meta-learners measure as usual (and see that nothing new was learnt), and a
    region's frame history does not store it twice.
    ``"fresh"``: every ``learn`` grabs a new uniformly random frame of the region, at
    the cost of the learn alone (moves draw nothing).
    ``"authors"``: the authors' code: every displacement is followed by a learn, and
    ``learn`` is not an action of its own: a move costs its travel time plus
    ``learn_time_s`` and learns the frame of the new position; a ``learn`` asked for is
    a ``stay`` followed by its learn.

Learning a frame (all rules)
    Every learn counts as a frame learnt (``frames``, what the paper's Fig. 8 counts),
    a frame learnt again included; ``distinct_frames`` counts the distinct frames of the
    dataset learnt so far.  The frame's cells labelled salient or not salient by the
    depth segmentation train the region's learner (a frame without any labelled cell
    trains nothing); the meta-learners see the whole frame (``before_update`` /
    ``after_update``, forward or backward: :mod:`rliac.explore.progress`); the learner's
    evaluation frames are evaluated again.

Overall error (:class:`Evaluator`)
    ``error`` (the authors' definition, what every figure and claim uses): for each
    evaluation region (the held-out frames of one region of a sequence), F1 of the
    learner's saliency (``>= 0.5``) against the ground truth, pooled over the region's
    evaluated pixels; regions whose ground truth holds no salient pixel (the
    corridor) are left out; ``error = 1 - mean F1`` over the remaining regions.
    ``error_all_frames`` (the paper's sentence read literally): the mean over every
    evaluation frame of the building, corridor included, of ``1 - F1`` of the frame,
    an undefined F1 counting as 0; it never falls below the corridor's share of the
    frames.  ``error_<learner>``: ``1 - mean F1`` over that learner's evaluation
    regions with a salient pixel (1 when it has none, as the corridor's).

Randomness: one :class:`numpy.random.SeedSequence` from ``(seed,)`` is split into four
independent streams: the environment (start region, positions), the learners, the
meta-learners and, fourth, the strategy (:func:`seed_streams`); two strategies run with
the same seed start in the same region with the same learner seeds.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from rliac.errors import ConfigError, DataError
from rliac.explore import progress as progress_mod
from rliac.explore import travel as travel_mod
from rliac.explore.learner import OnlineRandomForest
from rliac.formats.actions import ACTIONS, LEARN, STAY
from rliac.formats.cache import SALIENT, UNKNOWN
from rliac.formats.graph import NavigationGraph
from rliac.formats.regions import RegionTable
from rliac.formats.samples import Samples

LEARN_GRABS = ("position", "fresh", "authors")
"""Values of ``simulation.learn_grabs``: what a ``learn`` action grabs (module docs)."""

EPSILON_MOVES = ("action", "trip")
"""Values of ``simulation.epsilon_move``: RL-IAC's random choice (see strategies)."""


@dataclass(frozen=True)
class SimulationParams:
    """Parameters of one run (configuration section ``simulation``, run-level keys).

    Attributes
    ----------
    time_budget_s : float
        Simulated time of a run, seconds.
    epsilon : float
        RL-IAC's epsilon-greedy probability (the paper: 10 %).
    epsilon_move : {"action", "trip"}
        What RL-IAC's random choice is: ``"action"`` (default) a uniformly random
        displacement action (up/down/left/right/stay; a disallowed one is stay), the
        usual epsilon-greedy reading of the paper's "move to a random region";
        ``"trip"`` a shortest-path trip to a uniformly random region of the building,
        then learn.
    iac_epsilon : float
        IAC's probability of a random target region instead of the one of highest
        progress (the paper: none, 0; the authors' code: 0.3).
    learn_time_s : float
        Duration of ``learn`` (the paper: 1 s).
    learn_grabs : {"position", "fresh", "authors"}
        What a ``learn`` grabs, see the module documentation.
    max_actions : int
        Cap on the actions of one run.
    travel_times : {"kinds", "distance"}
        What the moves cost: a time per kind of move (``move_time_s``, the authors'
        building) or the graph's geometric times (:mod:`rliac.explore.travel`).
    move_time_s : mapping
        Seconds per kind of move (``room``, ``door``, ``corridor``, ``stay``) with
        ``"kinds"``.
    travel_scale : float
        Every move's time is multiplied by it (the travel-cost sweep).
    """

    time_budget_s: float = 3000.0
    epsilon: float = 0.1
    epsilon_move: str = "action"
    iac_epsilon: float = 0.0
    learn_time_s: float = 1.0
    learn_grabs: str = "position"
    max_actions: int = 200000
    travel_times: str = "kinds"
    move_time_s: dict[str, float] = field(
        default_factory=lambda: dict(travel_mod.AUTHORS_MOVE_TIME_S)
    )
    travel_scale: float = 1.0

    def __post_init__(self) -> None:
        def number(key: str, low: float, high: float, *, open_low: bool = False) -> None:
            v = getattr(self, key)
            if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
                raise ConfigError(f"simulation.{key}: expected a number, got {v!r}")
            if not math.isfinite(v) or v < low or v > high or (open_low and v == low):
                lo = "(" if open_low else "["
                raise ConfigError(f"simulation.{key}: must be in {lo}{low}, {high}], got {v!r}")

        number("time_budget_s", 0.0, math.inf, open_low=True)
        number("epsilon", 0.0, 1.0)
        number("iac_epsilon", 0.0, 1.0)
        number("learn_time_s", 0.0, math.inf, open_low=True)
        number("travel_scale", 0.0, math.inf, open_low=True)
        if self.travel_times not in travel_mod.TRAVEL_TIMES:
            raise ConfigError(
                f"simulation.travel_times: expected one of {', '.join(travel_mod.TRAVEL_TIMES)}, "
                f"got {self.travel_times!r}"
            )
        object.__setattr__(self, "move_time_s", travel_mod.check_move_times(self.move_time_s))
        if self.epsilon_move not in EPSILON_MOVES:
            raise ConfigError(
                f"simulation.epsilon_move: expected one of {', '.join(EPSILON_MOVES)}, "
                f"got {self.epsilon_move!r}"
            )
        if self.learn_grabs not in LEARN_GRABS:
            raise ConfigError(
                f"simulation.learn_grabs: expected one of {', '.join(LEARN_GRABS)}, "
                f"got {self.learn_grabs!r}"
            )
        v = self.max_actions
        if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
            raise ConfigError(f"simulation.max_actions: expected an integer >= 1, got {v!r}")

    @classmethod
    def from_config(cls, d: Mapping[str, Any] | None) -> SimulationParams:
        """The run-level keys of the ``simulation`` section (the sweep's keys are checked,
        then ignored); missing keys take the schema's defaults
        (:func:`rliac.config.section_values`), errors name ``simulation.<key>``."""
        from rliac.config import section_values

        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in section_values("simulation", d).items() if k in names})


@dataclass
class View:
    """What a strategy may look at when it decides.

    ``motivation`` and ``progress`` are measured only for a strategy that says it
    reads them (:attr:`rliac.explore.strategies.Strategy.reads`, both by default);
    otherwise they hold their unmeasured values (e.g. ``rmax_lp`` for progress).
    """

    region: int  # where the robot is
    neighbours: np.ndarray  # (S, 5) int: next region per move (itself if not allowed)
    travel_time_s: np.ndarray  # (S, 5) float
    next_hop: np.ndarray  # (S, S) int: first region on the shortest path s -> t
    motivation: np.ndarray  # (S,) float: intrinsic motivation of each region
    progress: np.ndarray  # (S,) float: learning progress of each region (progress.sign)
    rng: np.random.Generator  # the strategy's own random stream
    learn_grabs: str = "position"  # the world's rule: what a learn grabs (see the module)
    time_s: float = math.nan  # the simulated time so far (the robot's clock)


@dataclass
class RegionFrames:
    """The learning material of one graph region: its positions.

    ``frames[k]`` is ``(X (n, C) uint8, labels (n,) uint8)``: the feature vectors of
    all ``n = R * R`` cells of training frame ``k`` and their segmentation labels
    (255 / 0 / 128); ``train[k]`` the same frame's labelled cells ``(X (m, C), y (m,)
    {0, 1})``, what the learner is trained on.
    """

    learner: int
    frames: list[tuple[np.ndarray, np.ndarray]]
    train: list[tuple[np.ndarray, np.ndarray]]
    eval_key: tuple[str, int]  # (sequence, region): its evaluation set


def _labelled(features: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    keep = labels != UNKNOWN
    return np.ascontiguousarray(features[keep]), (labels[keep] == SALIENT).astype(np.uint8)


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
        frames, train = [], []
        for f in train_ids:
            k = s.index_of(f)
            X = np.ascontiguousarray(s.features[k])
            labels = np.ascontiguousarray(s.segmentation[k], dtype=np.uint8)
            frames.append((X, labels))
            train.append(_labelled(X, labels))
        regions.append(
            RegionFrames(learner=node.learner, frames=frames, train=train, eval_key=(seq, reg))
        )
        if (seq, reg) not in evaluation:
            ev = [s.index_of(f) for f in t.eval_frames(reg)]
            evaluation[(seq, reg)] = (node.learner, s.features[ev], s.groundtruth[ev])
    return regions, evaluation


def _counts(pred: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-frame ``tp, fp, fn`` (each (F,) int64) of predictions against a truth mask."""
    ev = truth != UNKNOWN
    pos = truth == SALIENT
    tp = np.sum(pred & pos, axis=1)
    fp = np.sum(pred & ~pos & ev, axis=1)
    fn = np.sum(~pred & pos, axis=1)
    return tp, fp, fn


def _f1(tp: np.ndarray, fp: np.ndarray, fn: np.ndarray) -> np.ndarray:
    """F1 = 2 tp / (2 tp + fp + fn); an undefined F1 (denominator 0) counts as 0."""
    den = 2 * tp + fp + fn
    return np.where(den > 0, 2 * tp / np.maximum(den, 1), 0.0)


def frame_errors(saliency: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """``1 - F1`` of each frame: saliency (F, n) in [0, 1], truth (F, n) {0, 128, 255}.

    Pixels whose truth is 128 are not evaluated; an undefined F1 (nothing salient in the
    truth nor in the prediction) counts as F1 = 0 (paper, footnote 2).
    """
    return 1.0 - _f1(*_counts(saliency >= 0.5, truth))


class Evaluator:
    """The overall error over the evaluation set, re-evaluating one learner at a time.

    Parameters
    ----------
    evaluation : dict (sequence, region) -> (learner, X (F, n, C) uint8, truth (F, n) uint8)
        The held-out frames of every evaluation region (:func:`prepare`).
    n_learners : int

    Attributes
    ----------
    region_learner : (E,) int array
        The learner of each evaluation region.
    evaluable : (E,) bool array
        Regions whose ground truth holds a salient pixel (those ``error`` averages).
    region_f1 : (E,) float array
        F1 of each region, pooled over its frames (0 before learning).
    frame_error : list of (F_L,) float arrays
        ``1 - F1`` of each evaluation frame, per learner (1 before learning).
    """

    def __init__(self, evaluation: Mapping, n_learners: int) -> None:
        keys = list(evaluation)
        self.region_learner = np.array([evaluation[k][0] for k in keys], dtype=np.int64)
        self.evaluable = np.array([bool(np.any(evaluation[k][2] == SALIENT)) for k in keys])
        self.region_f1 = np.zeros(len(keys))
        self.by_learner: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        for L in range(n_learners):
            mine = [e for e, k in enumerate(keys) if evaluation[k][0] == L]
            if mine:
                X = np.concatenate([evaluation[keys[e]][1] for e in mine])
                T = np.concatenate([evaluation[keys[e]][2] for e in mine])
                owner = np.concatenate(
                    [np.full(len(evaluation[keys[e]][2]), e, np.int64) for e in mine]
                )
            else:
                X = np.zeros((0, 1, 1), np.uint8)
                T = np.zeros((0, 1), np.uint8)
                owner = np.zeros(0, np.int64)
            self.by_learner.append((X, T, owner))
        self.frame_error = [np.ones(len(T)) for _, T, _ in self.by_learner]
        self._summary: tuple[float, float, list[float]] | None = None
        n_frames = sum(len(T) for _, T, _ in self.by_learner)
        if n_frames == 0:
            raise DataError("the evaluation set is empty: no region has evaluation frames")

    def update(self, L: int, learner: Any) -> None:
        """Evaluate learner ``L`` again on its evaluation frames."""
        X, T, owner = self.by_learner[L]
        if len(T) == 0:
            return
        f, n, c = X.shape
        sal = progress_mod.learner_saliency(learner, X.reshape(f * n, c)).reshape(f, n)
        tp, fp, fn = _counts(sal >= 0.5, T)
        self.frame_error[L] = 1.0 - _f1(tp, fp, fn)
        regions = np.unique(owner)
        sums = [np.bincount(owner, weights=v, minlength=len(self.region_f1)) for v in (tp, fp, fn)]
        self.region_f1[regions] = _f1(*(v[regions] for v in sums))
        self._summary = None

    def summary(self) -> tuple[float, float, list[float]]:
        """``(error, error_all_frames, [learner_error(L) for every L])``, cached until
        the next :meth:`update`."""
        if self._summary is None:
            n = len(self.by_learner)
            self._summary = (
                self.error,
                self.error_all_frames,
                [self.learner_error(L) for L in range(n)],
            )
        return self._summary

    @property
    def error(self) -> float:
        """``1 - `` the mean F1 over the evaluable regions (1.0 if there is none)."""
        if not self.evaluable.any():
            return 1.0
        return float(1.0 - self.region_f1[self.evaluable].mean())

    @property
    def error_all_frames(self) -> float:
        """The mean of ``1 - F1`` over every evaluation frame, corridor included."""
        return float(np.concatenate(self.frame_error).mean())

    def learner_error(self, L: int) -> float:
        """``1 - `` the mean F1 over learner ``L``'s evaluable regions (1.0 if none)."""
        mine = self.evaluable & (self.region_learner == L)
        if not mine.any():
            return 1.0
        return float(1.0 - self.region_f1[mine].mean())


def seed_streams(seed: int) -> list[np.random.SeedSequence]:
    """The four independent streams of a run: environment, learners, meta-learners, strategy."""
    return np.random.SeedSequence([int(seed)]).spawn(4)


@dataclass(frozen=True)
class Step:
    """What one :meth:`ExplorationEnv.step` did."""

    action: str  # the action's name; "<move>+learn" when a move was followed by a learn
    cost_s: float  # simulated seconds it took
    learnt: bool  # whether a frame was learnt
    region: int  # where the robot is afterwards


class ExplorationEnv:
    """The building, the robot in it and what it learns (see the module documentation).

    Parameters
    ----------
    graph : NavigationGraph
    regions : list of RegionFrames
        One per graph region, in the graph's order (:func:`prepare`).
    evaluation : dict
        The evaluation sets (:func:`prepare`).
    params : SimulationParams
    learner_config : mapping or None
        The ``learner`` configuration section (:meth:`OnlineRandomForest.from_config`).
    progress_config : mapping or None
        The ``progress`` configuration section (:meth:`ProgressTracker.from_config`).
    progress_mode : {"backward", "forward"}
        How the meta-learners measure progress (the strategy's choice).
    motivation : str
        The intrinsic motivation the strategies see (:data:`rliac.explore.progress.MOTIVATIONS`).
    reads : collection of str
        What the strategy reads of the meta-learners (its
        :attr:`~rliac.explore.strategies.Strategy.reads`): they measure what the
        motivation reads (:attr:`rliac.explore.motivations.Motivation.measures`) if it
        holds ``"motivation"``, the errors if it holds ``"progress"``, nothing else
        (:attr:`measures`).
    """

    def __init__(
        self,
        graph: NavigationGraph,
        regions: list[RegionFrames],
        evaluation: Mapping,
        params: SimulationParams,
        *,
        learner_config: Mapping[str, Any] | None = None,
        progress_config: Mapping[str, Any] | None = None,
        progress_mode: str = "backward",
        motivation: str = "progress",
        reads: Collection[str] = frozenset({"motivation", "progress"}),
    ) -> None:
        if len(regions) != graph.n_regions():
            raise DataError(
                f"{len(regions)} regions of frames for a graph of {graph.n_regions()} regions"
            )
        # the moves cost what the run's travel says (rliac.explore.travel)
        tt = travel_mod.travel_time_array(
            graph, params.travel_times, params.move_time_s, params.travel_scale
        )
        graph = travel_mod.with_travel_times(graph, tt)
        self.graph = graph
        self.regions = regions
        self.evaluation = evaluation
        self.params = params
        self.learner_config = dict(learner_config or {})
        self.progress_config = dict(progress_config or {})
        self.progress_mode = progress_mode
        self.motivation = progress_mod.get_motivation(motivation)
        self.reads = frozenset(reads)
        self.measures = (
            self.motivation.measures if "motivation" in self.reads else frozenset()
        ) | (frozenset({"error"}) if "progress" in self.reads else frozenset())
        self.neighbours = graph.neighbour_array()
        self.travel_time_s = graph.travel_time_array()
        _, self.next_hop = graph.shortest_paths()
        self.learner_of = graph.learner_array()
        self.corridor = np.array([r.corridor for r in graph.regions], dtype=np.int64)
        self.learner_names = [
            lr["name"] if isinstance(lr, dict) else lr.name for lr in graph.learners
        ]
        self.n_learners = len(graph.learners)
        self.n_regions = len(regions)
        # A first use before reset() fails clearly.
        self.time_s = math.nan

    # ----------------------------------------------------------------- run
    def reset(self, seed: int) -> int:
        """Start a run: new learners and meta-learners, a random start region and position.

        Returns
        -------
        int
            The start region.
        """
        env_ss, learn_ss, meta_ss, _ = seed_streams(seed)
        self.rng = np.random.default_rng(env_ss)
        learner_seeds = learn_ss.generate_state(self.n_learners)
        self.learners = [
            OnlineRandomForest.from_config(self.learner_config, random_state=int(learner_seeds[L]))
            for L in range(self.n_learners)
        ]
        self.tracker = progress_mod.ProgressTracker.from_config(
            self.progress_config,
            [int(v) for v in self.learner_of],
            mode=self.progress_mode,
            random_state=np.random.default_rng(meta_ss),
            measures=self.measures,
        )
        self.evaluator = Evaluator(self.evaluation, self.n_learners)
        self.region = int(self.rng.integers(self.n_regions))
        self.position = self._draw_position() if self.params.learn_grabs != "fresh" else -1
        self.time_s = 0.0
        self.frames = 0
        self.learnt: set[tuple[tuple[str, int], int]] = set()  # (eval_key, position) learnt
        self.frames_by = np.zeros(self.n_learners, np.int64)
        self.steps = 0
        return self.region

    @property
    def done(self) -> bool:
        """True once the time budget or the action cap is reached."""
        return self.time_s >= self.params.time_budget_s or self.steps >= self.params.max_actions

    def view(self, rng: np.random.Generator) -> View:
        """What a strategy may see now (``rng``: the strategy's own stream)."""
        progress = np.array([self.tracker.progress(r) for r in range(self.n_regions)])
        return View(
            region=self.region,
            neighbours=self.neighbours,
            travel_time_s=self.travel_time_s,
            next_hop=self.next_hop,
            motivation=self.tracker.motivation_values(self.motivation),
            progress=progress,
            rng=rng,
            learn_grabs=self.params.learn_grabs,
            time_s=self.time_s,
        )

    def step(self, action: int) -> Step:
        """Take one action (0-4 a move, 5 learn); see the module documentation."""
        if math.isnan(self.time_s):
            raise RuntimeError("call reset(seed) before step()")
        a = int(action)
        if not 0 <= a <= LEARN:
            raise ValueError(f"action {action!r} is not one of 0..{LEARN} ({', '.join(ACTIONS)})")
        self.steps += 1
        grabs = self.params.learn_grabs
        if a == LEARN and grabs != "authors":
            if grabs == "fresh":
                self.position = self._draw_position()
            self._learn()
            self.time_s += self.params.learn_time_s
            return Step("learn", self.params.learn_time_s, True, self.region)
        move = STAY if a == LEARN else a
        cost = float(self.travel_time_s[self.region, move])
        self.region = int(self.neighbours[self.region, move])
        if grabs != "fresh":
            self.position = self._draw_position()
        name = ACTIONS[move]
        if grabs == "authors":
            self._learn()
            cost += self.params.learn_time_s
            name += "+learn"
        self.time_s += cost
        return Step(name, cost, grabs == "authors", self.region)

    # ------------------------------------------------------------- helpers
    def _draw_position(self) -> int:
        return int(self.rng.integers(len(self.regions[self.region].frames)))

    def _learn(self) -> None:
        """Learn the frame at the current position of the current region."""
        rf = self.regions[self.region]
        X, labels = rf.frames[self.position]
        Xl, yl = rf.train[self.position]
        L = rf.learner
        learner = self.learners[L]
        self.tracker.before_update(self.region, X, labels, learner, frame_id=self.position)
        if len(yl):  # a frame without any labelled cell teaches nothing
            learner.partial_fit(Xl, yl)
        self.tracker.after_update(self.region, learner)
        if len(yl):
            self.evaluator.update(L, learner)
        self.frames += 1
        self.learnt.add((rf.eval_key, self.position))
        self.frames_by[L] += 1

    def record(self, step: int, action: str) -> dict[str, Any]:
        """One row of the run table: the state after ``action`` (``rliac.formats.runs``)."""
        error, error_all_frames, learner_errors = self.evaluator.summary()
        row: dict[str, Any] = {
            "step": step,
            "time_s": self.time_s,
            "frames": self.frames,
            "distinct_frames": len(self.learnt),
            "action": action,
            "region": self.region,
            "learner": int(self.learner_of[self.region]),
            "corridor": int(self.corridor[self.region]),
            "error": error,
            "error_all_frames": error_all_frames,
        }
        for L, name in enumerate(self.learner_names):
            row[f"error_{name}"] = learner_errors[L]
        for L, name in enumerate(self.learner_names):
            row[f"frames_{name}"] = int(self.frames_by[L])
        return row

    def decided_choices(self) -> dict[str, bool]:
        """Whether each configuration choice that a run reads only under a condition
        has decided anything so far (:data:`rliac.scenarios.CONDITIONAL`).

        ``learner.one_class_start`` decides something only when a learner's first
        salient sample comes after its first update, or in a first update without class
        0 (:attr:`OnlineRandomForest.one_class_start_decided_`; before, both values
        predict 0 everywhere); ``progress.undefined_f1`` only when an F1 is undefined
        where the region's previous error is not 1.  Both conditions are checked
        whatever the values, so a key that is False here would have left this run
        exactly as it is with any other value.
        """
        return {
            "learner.one_class_start": any(
                getattr(lr, "one_class_start_decided_", False) for lr in self.learners
            ),
            "progress.undefined_f1": bool(self.tracker.undefined_f1_decided),
        }


__all__ = [
    "EPSILON_MOVES",
    "LEARN_GRABS",
    "Evaluator",
    "ExplorationEnv",
    "RegionFrames",
    "SimulationParams",
    "Step",
    "View",
    "frame_errors",
    "prepare",
    "seed_streams",
]
