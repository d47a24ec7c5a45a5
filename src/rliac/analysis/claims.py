"""The paper's claims (Section IV, Figs. 6-9), as data, tested on a sweep.

Each claim is a :class:`Claim`: an id, the figure, the claim in words, how it is tested
(in words), which graphs it is tested on, which runs it needs, and a test function that
returns an :class:`Outcome` (effect ``value``, ``p_value``, ``n``, holds or not).
:func:`evaluate_claims` tests every claim of :data:`CLAIMS` on every graph it applies to
and returns the rows of ``claims.tsv`` (columns: :mod:`rliac.formats.result_tables`).
A claim whose runs are not all in the sweep is ``not tested``; its ``statistic`` says
which runs are missing. A claim that does not hold on the data is a result: nothing here
is tuned to make claims hold.

Tests are over seeds (one value per run): one-sided Mann-Whitney U tests
(:func:`mwu_p`: exact p-values, or the normal approximation with tie correction when
values tie), Kruskal-Wallis for Fig. 6, a bootstrap for the one claim comparing the two
graphs. A claim made of several pairwise comparisons ("A is below each of B, C, D") is an
intersection-union test: it holds when every pairwise test is significant, i.e. when the
largest pairwise p is below ``alpha``, and that largest p is its ``p_value``. ``value`` is
signed so that it is positive when the data go the claim's way; each claim's
``statistic`` says what it is.

The quantities compared (per run, up to the horizon ``H = params.horizon_s``):

* AUC vs time: the area under the error-vs-time curve over ``[0, H]`` divided by ``H``
  (the time-averaged overall error; lower = faster learning).
* AUC vs frames: the mean overall error over ``[0, F]`` frames learnt, ``F`` the smallest
  frame count reached by ``H`` among the runs of the claim (so every curve is defined).
* corridor share: the share of ``[0, H]`` spent in corridor regions.

Adding a claim: append a :class:`Claim` to :data:`CLAIMS` (or pass your own list to
:func:`evaluate_claims`). For "A is below B" on one of the quantities above, use
:func:`ordering_claim`::

    CLAIMS.append(
        ordering_claim(
            "ext-time-aware-fastest", "fig7",
            "The time-aware planner learns faster than RL-IAC backward.",
            each_graph,
            lower=[("rliac_time_aware", "progress")],
            higher=[("rliac_backward", "progress")],
            metric=AUC_TIME,
        )
    )

Otherwise write a test function ``test(sweep, graph, params) -> Outcome`` (a
:class:`Sweep` gives each combination's runs and per-seed quantities) and give the
runs it needs as ``runs(graph, params) -> [(graph, strategy, motivation), ...]``.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import stats

from rliac.analysis.names import GRAPH_LABELS, motivation_label, strategy_label
from rliac.analysis.runs import (
    RunKey,
    area_under_curve,
    corridor_time_share,
    error_vs_frames,
    learner_names,
    step_values,
)
from rliac.analysis.summary import check_horizon
from rliac.errors import ConfigError, DataError
from rliac.formats.result_tables import CLAIMS_COLUMNS

Combo = tuple[str, str, str]  # (graph, strategy, motivation)
Arm = tuple[str, str]  # (strategy, motivation): a combo without its graph

HOLDS, DOES_NOT_HOLD, NOT_TESTED = "holds", "does not hold", "not tested"

# fig8-rliac-close-to-rnd: the largest relative per-frame gain of RL-IAC backward over
# RND that still counts as "not much better than random"
CLOSE_TO_RND_MAX_GAIN = 0.10


def _whole(x: object) -> bool:
    """Whether ``x`` is a whole number (an int, or a float without fraction; not a bool)."""
    if isinstance(x, bool):
        return False
    if isinstance(x, int | np.integer):
        return True
    return isinstance(x, float | np.floating) and float(x).is_integer()


@dataclass(frozen=True)
class ClaimParams:
    """How the claims are tested.

    ``horizon_s``: the simulated time (s) up to which runs are compared; ``alpha``: the
    significance level; ``fig6_combo``: the (graph, strategy, motivation) whose runs
    Fig. 6 shows; ``fig6_frames``: frames learnt per room at which rooms are compared
    (None: the largest count reached by every room in every seed by the horizon);
    ``bootstrap``: resamples of the bootstrap test; ``seed``: the seed of its numpy
    Generator (the only random choice, so equal inputs give identical tables)."""

    horizon_s: float
    alpha: float = 0.05
    fig6_combo: tuple[str, str, str] = ("short", "rnd_learn", "progress")
    fig6_frames: int | None = None
    bootstrap: int = 2000
    seed: int = 0

    def __post_init__(self) -> None:
        if not self.horizon_s > 0:
            raise ConfigError(f"claims: the horizon must be > 0 s, got {self.horizon_s}")
        if not 0 < self.alpha < 1:
            raise ConfigError(f"results.alpha: must be in (0, 1), got {self.alpha}")
        combo = tuple(self.fig6_combo)
        if len(combo) != 3 or not all(isinstance(c, str) for c in combo):
            raise ConfigError(
                f"results.fig6: expected (graph, strategy, motivation), got {self.fig6_combo}"
            )
        object.__setattr__(self, "fig6_combo", combo)
        if self.fig6_frames is not None and not (
            _whole(self.fig6_frames) and self.fig6_frames >= 1
        ):
            raise ConfigError(
                f"results.fig6.frames: must be a whole number >= 1 or null, got {self.fig6_frames}"
            )
        if not (_whole(self.bootstrap) and self.bootstrap >= 1):
            raise ConfigError(f"results.bootstrap: must be >= 1 resamples, got {self.bootstrap}")


@dataclass(frozen=True)
class Outcome:
    """The result of testing one claim on one graph.

    ``value``: the effect (positive when the data go the claim's way); ``p_value``;
    ``n``: seeds per compared group (the smallest group); ``holds``; ``note``: appended
    to the claim's statistic (e.g. the frame count at which curves were compared)."""

    value: float
    p_value: float
    n: int
    holds: bool
    note: str = ""


class Sweep:
    """The runs of a sweep grouped by (graph, strategy, motivation), seeds in order, with
    the per-seed quantities the claims compare (computed once, up to ``horizon_s``).

    :class:`DataError` if a run ends before ``horizon_s``."""

    def __init__(self, runs: Mapping[RunKey, pd.DataFrame], horizon_s: float) -> None:
        self.horizon_s = float(horizon_s)
        groups: dict[Combo, list[RunKey]] = defaultdict(list)
        for key, table in runs.items():
            check_horizon(key, table, self.horizon_s)
            groups[key.combo].append(key)
        self._keys = {combo: sorted(keys) for combo, keys in groups.items()}
        self._runs = runs
        self._cache: dict[tuple, np.ndarray] = {}

    @property
    def graphs(self) -> list[str]:
        """The graphs of the sweep: the paper's first (short, long), then others, sorted."""
        order = {g: i for i, g in enumerate(GRAPH_LABELS)}
        found = {combo[0] for combo in self._keys}
        return sorted(found, key=lambda g: (order.get(g, len(order)), g))

    def has(self, combo: Combo) -> bool:
        return combo in self._keys

    def seeds(self, combo: Combo) -> list[int]:
        return [k.seed for k in self._keys[combo]]

    def tables(self, combo: Combo) -> list[pd.DataFrame]:
        """The run tables of ``combo``, by seed, cut to the rows with ``time_s <=
        horizon_s``."""
        return [self._cut(self._runs[k]) for k in self._keys[combo]]

    def _cut(self, table: pd.DataFrame) -> pd.DataFrame:
        return table.loc[table["time_s"].to_numpy(float) <= self.horizon_s]

    def _per_seed(self, what: tuple, fn: Callable[[pd.DataFrame], float]) -> np.ndarray:
        combo = what[1]
        if what not in self._cache:
            self._cache[what] = np.array([fn(self._runs[k]) for k in self._keys[combo]], float)
        return self._cache[what]

    def auc_time(self, combo: Combo) -> np.ndarray:
        """(seeds,) time-averaged overall error over ``[0, horizon_s]``."""
        h = self.horizon_s
        return self._per_seed(
            ("auc_time", combo),
            lambda t: area_under_curve(t["time_s"].to_numpy(), t["error"].to_numpy(), h),
        )

    def corridor_share(self, combo: Combo) -> np.ndarray:
        """(seeds,) share of ``[0, horizon_s]`` spent in corridor regions."""
        return self._per_seed(("corridor", combo), lambda t: corridor_time_share(t, self.horizon_s))

    def final_frames(self, combo: Combo) -> np.ndarray:
        """(seeds,) frames learnt by ``horizon_s``."""
        at = np.array([self.horizon_s])
        return self._per_seed(
            ("frames", combo),
            lambda t: step_values(t["time_s"].to_numpy(), t["frames"].to_numpy(), at)[0],
        )

    def auc_frames(self, combo: Combo, frames: float) -> np.ndarray:
        """(seeds,) mean overall error over ``[0, frames]`` frames learnt (runs cut at
        ``horizon_s``); NaN where a run did not learn that many frames, all NaN if
        ``frames <= 0``."""

        def one(table: pd.DataFrame) -> float:
            t = self._cut(table)
            n = t["frames"].to_numpy(float)
            if frames <= n[0] or n[-1] < frames:
                return math.nan
            return area_under_curve(n, t["error"].to_numpy(float), frames)

        return self._per_seed(("auc_frames", combo, float(frames)), one)


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    ``graphs(sweep_graphs, params)``: the graphs it is tested on (one row each);
    ``runs(graph, params)``: the combinations it needs on that graph (missing ones make
    it ``not tested``); ``test(sweep, graph, params)``: the test."""

    id: str
    figure: str
    text: str
    statistic: str
    graphs: Callable[[Sequence[str], ClaimParams], list[str]]
    runs: Callable[[str, ClaimParams], list[Combo]]
    test: Callable[[Sweep, str, ClaimParams], Outcome] = field(repr=False)


def each_graph(graphs: Sequence[str], params: ClaimParams) -> list[str]:
    """Graph rule: every graph of the sweep."""
    return list(graphs)


def only(graph: str) -> Callable[[Sequence[str], ClaimParams], list[str]]:
    """Graph rule: one named graph (a row even if the sweep lacks it: ``not tested``)."""
    return lambda graphs, params: [graph]


# --- statistics -----------------------------------------------------------------------


def mwu_p(x: np.ndarray, y: np.ndarray, alternative: str) -> float:
    """One-sided Mann-Whitney U p-value of ``x`` (n,) against ``y`` (m,):
    ``alternative="less"`` tests x stochastically below y, ``"greater"`` above. Exact
    p-value unless values tie (then the normal approximation with tie and continuity
    corrections). NaNs are dropped; NaN if a sample is empty."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    x, y = x[~np.isnan(x)], y[~np.isnan(y)]
    if x.size == 0 or y.size == 0:
        return math.nan
    pooled = np.concatenate([x, y])
    method = "asymptotic" if np.unique(pooled).size < pooled.size else "exact"
    return float(stats.mannwhitneyu(x, y, alternative=alternative, method=method).pvalue)


def _median(v: np.ndarray) -> float:
    v = np.asarray(v, float)
    v = v[~np.isnan(v)]
    return float(np.median(v)) if v.size else math.nan


def _size(v: np.ndarray) -> int:
    return int(np.count_nonzero(~np.isnan(np.asarray(v, float))))


def _holds(p: float, alpha: float) -> bool:
    return bool(p < alpha) if not math.isnan(p) else False


@dataclass(frozen=True)
class Metric:
    """A per-seed quantity compared by :func:`ordering_claim`: ``name`` as it appears
    in the statistic, ``meaning`` in words, ``values(sweep, combos)`` -> ({combo: (seeds,)
    values}, note)."""

    name: str
    meaning: str
    values: Callable[[Sweep, Sequence[Combo]], tuple[dict[Combo, np.ndarray], str]]


def _auc_time(sweep: Sweep, combos: Sequence[Combo]):
    return {c: sweep.auc_time(c) for c in combos}, ""


def _corridor(sweep: Sweep, combos: Sequence[Combo]):
    return {c: sweep.corridor_share(c) for c in combos}, ""


def _auc_frames(sweep: Sweep, combos: Sequence[Combo]):
    f = float(min(np.min(sweep.final_frames(c)) for c in combos))
    note = f"F = {f:g} frames"
    if f <= 0:
        note += " (a run learnt no frame by the horizon: nothing to compare)"
    return {c: sweep.auc_frames(c, f) for c in combos}, note


AUC_TIME = Metric(
    "AUC", "AUC = area under the error-vs-time curve over [0, horizon] / horizon", _auc_time
)
AUC_FRAMES = Metric(
    "AUC_F",
    "AUC_F = mean error over [0, F] frames learnt, F = the smallest frame count reached by "
    "the horizon among the compared runs",
    _auc_frames,
)
CORRIDOR = Metric(
    "corridor share",
    "corridor share = share of [0, horizon] spent in corridor regions",
    _corridor,
)


def _labels(arms: Sequence[Arm]) -> dict[Arm, str]:
    """Display names of arms: by strategy if they share the motivation, by motivation
    if they share the strategy."""
    if len({m for _, m in arms}) == 1:
        return {a: strategy_label(a[0]) for a in arms}
    if len({s for s, _ in arms}) == 1:
        return {a: motivation_label(a[1]) for a in arms}
    return {a: f"{strategy_label(a[0])} ({motivation_label(a[1])})" for a in arms}


def _ordering_text(lower: Sequence[Arm], higher: Sequence[Arm], metric: Metric) -> str:
    lab = _labels([*lower, *higher])
    m = metric.name
    k = len(lower) * len(higher)
    if k == 1:
        lo, hi = lab[lower[0]], lab[higher[0]]
        test = f"{m}({lo}) < {m}({hi})"
        value = f"median {m}({hi}) - median {m}({lo})"
    else:
        if len(higher) == 1:
            others = ", ".join(lab[a] for a in lower)
            test = f"{m}({lab[higher[0]]}) > {m}(X) for every X of {others}"
            value = f"the smallest median {m}({lab[higher[0]]}) - median {m}(X)"
        elif len(lower) == 1:
            others = ", ".join(lab[a] for a in higher)
            test = f"{m}({lab[lower[0]]}) < {m}(X) for every X of {others}"
            value = f"the smallest median {m}(X) - median {m}({lab[lower[0]]})"
        else:
            los = ", ".join(lab[a] for a in lower)
            his = ", ".join(lab[a] for a in higher)
            test = f"{m}(A) < {m}(B) for every A of {los} and B of {his}"
            value = f"the smallest median {m}(B) - median {m}(A)"
        test += f"; p = largest of the {k} (intersection-union test)"
    return (
        f"one-sided Mann-Whitney U over seeds: {test}; value = {value}; holds if p < alpha; "
        f"{metric.meaning}"
    )


def ordering_claim(
    id: str,
    figure: str,
    text: str,
    graphs: Callable[[Sequence[str], ClaimParams], list[str]],
    lower: Sequence[Arm],
    higher: Sequence[Arm],
    metric: Metric,
) -> Claim:
    """The claim "``metric`` of every arm of ``lower`` is below that of every arm of
    ``higher``" (arms: (strategy, motivation)), on each graph of ``graphs``: one-sided
    Mann-Whitney U per pair, p = the largest, value = the smallest difference of
    medians (higher minus lower), holds if p < alpha."""
    lower, higher = list(lower), list(higher)

    def runs(graph: str, params: ClaimParams) -> list[Combo]:
        return [(graph, s, m) for s, m in [*lower, *higher]]

    def test(sweep: Sweep, graph: str, params: ClaimParams) -> Outcome:
        values, note = metric.values(sweep, runs(graph, params))
        ps, diffs = [], []
        for lo in lower:
            for hi in higher:
                x, y = values[(graph, *lo)], values[(graph, *hi)]
                ps.append(mwu_p(x, y, "less"))
                diffs.append(_median(y) - _median(x))
        p = math.nan if any(math.isnan(q) for q in ps) else max(ps)
        n = min(_size(v) for v in values.values())
        return Outcome(min(diffs), p, n, _holds(p, params.alpha), note)

    return Claim(id, figure, text, _ordering_text(lower, higher, metric), graphs, runs, test)


# --- the claims that are not orderings ------------------------------------------------


def _fig6_graph(graphs: Sequence[str], params: ClaimParams) -> list[str]:
    return [params.fig6_combo[0]]


def _fig6_runs(graph: str, params: ClaimParams) -> list[Combo]:
    return [params.fig6_combo]


def _fig6_test(sweep: Sweep, graph: str, params: ClaimParams) -> Outcome:
    combo = params.fig6_combo
    tables = sweep.tables(combo)
    rooms = [r for r in learner_names(tables[0]) if r != "corridor"]
    for table, seed in zip(tables, sweep.seeds(combo), strict=True):
        lacking = [r for r in rooms if f"frames_{r}" not in table.columns]
        if lacking or learner_names(table) != learner_names(tables[0]):
            raise DataError(
                f"run {'/'.join(combo)} seed {seed}: its learners differ from those of "
                f"seed {sweep.seeds(combo)[0]} (or a frames_<learner> column is missing)"
            )
    if params.fig6_frames is None:
        n_frames = int(min(t[f"frames_{r}"].iloc[-1] for t in tables for r in rooms))
        note = f"n = {n_frames} frames per room (the most reached by every room and seed)"
    else:
        n_frames = int(params.fig6_frames)
        note = f"n = {n_frames} frames per room"
    note = f"runs {'/'.join(combo)}; {note}"
    groups, dropped = [], []
    for room in rooms:
        v = np.array(
            [
                error_vs_frames(t, np.array([n_frames]), f"error_{room}", f"frames_{room}")[0]
                for t in tables
            ]
        )
        v = v[~np.isnan(v)]
        if v.size:
            groups.append(v)
        else:
            dropped.append(room)
    if dropped:
        note += f"; rooms without a run reaching n: {', '.join(dropped)}"
    note += f"; {len(groups)} rooms"
    if n_frames < 1 or len(groups) < 2:
        return Outcome(math.nan, math.nan, min((g.size for g in groups), default=0), False, note)
    if np.unique(np.concatenate(groups)).size < 2:  # all equal: no evidence rooms differ
        h, p = math.nan, math.nan
    else:
        h, p = stats.kruskal(*groups)
    return Outcome(float(h), float(p), min(g.size for g in groups), _holds(p, params.alpha), note)


def _close_to_rnd_test(sweep: Sweep, graph: str, params: ClaimParams) -> Outcome:
    rnd, bwd = (graph, "rnd", "progress"), (graph, "rliac_backward", "progress")
    values, note = _auc_frames(sweep, [rnd, bwd])
    p = mwu_p(values[bwd], values[rnd], "less")
    med_rnd, med_bwd = _median(values[rnd]), _median(values[bwd])
    gain = (med_rnd - med_bwd) / med_rnd if med_rnd else math.nan
    if math.isnan(p) or math.isnan(gain):
        holds = False
    else:
        holds = not (p < params.alpha and gain > CLOSE_TO_RND_MAX_GAIN)
    n = min(_size(values[rnd]), _size(values[bwd]))
    return Outcome(gain, p, n, holds, note)


MOTIVATIONS = ("progress", "error", "novelty", "uncertainty")
_GAP_GRAPHS = ("short", "long")


def _gap_runs(graph: str, params: ClaimParams) -> list[Combo]:
    return [(g, "rliac_backward", m) for g in _GAP_GRAPHS for m in MOTIVATIONS]


def _gap_test(sweep: Sweep, graph: str, params: ClaimParams) -> Outcome:
    combos = _gap_runs(graph, params)
    values = {}
    for c in combos:
        v = sweep.auc_time(c)
        values[c] = v[~np.isnan(v)]

    def gaps(med: Mapping[Combo, np.ndarray | float]):
        out = {}
        for g in _GAP_GRAPHS:
            others = np.min([med[(g, "rliac_backward", m)] for m in MOTIVATIONS[1:]], axis=0)
            out[g] = others - med[(g, "rliac_backward", "progress")]
        return out["long"] - out["short"]

    value = float(gaps({c: float(np.median(v)) for c, v in values.items()}))
    rng = np.random.default_rng(params.seed)
    b = int(params.bootstrap)
    boot = {}
    for c in combos:  # fixed order: same seed -> same resamples
        v = values[c]
        boot[c] = np.median(v[rng.integers(0, v.size, size=(b, v.size))], axis=1)
    p = float(np.mean(gaps(boot) <= 0))
    n = min(v.size for v in values.values())
    note = f"{b} resamples, numpy seed {params.seed}"
    return Outcome(value, p, n, _holds(p, params.alpha), note)


# --- the claims -----------------------------------------------------------------------

_RND, _IAC, _RNDL = ("rnd", "progress"), ("iac", "progress"), ("rnd_learn", "progress")
_FWD, _BWD = ("rliac_forward", "progress"), ("rliac_backward", "progress")
_FIVE = [_RND, _IAC, _RNDL, _FWD, _BWD]
_MOT = {m: ("rliac_backward", m) for m in MOTIVATIONS}

CLAIMS: list[Claim] = [
    Claim(
        "fig6-rooms-differ",
        "fig6",
        "Rooms learn at clearly different rates: after the same number of frames taken in "
        "a room, the rooms' errors differ.",
        "Kruskal-Wallis across room learners (not the corridor) of each seed's room error "
        "(error_<room>) after n frames learnt in that room (frames_<room>), in the runs "
        "named below; value = H statistic; holds if p < alpha",
        _fig6_graph,
        _fig6_runs,
        _fig6_test,
    ),
    ordering_claim(
        "fig7-rnd-slowest",
        "fig7",
        "Versus time, random exploration (RND) learns slowest.",
        each_graph,
        lower=[_IAC, _RNDL, _FWD, _BWD],
        higher=[_RND],
        metric=AUC_TIME,
    ),
    ordering_claim(
        "fig7-iac-beats-rnd",
        "fig7",
        "Versus time, IAC does (slightly) better than RND.",
        each_graph,
        lower=[_IAC],
        higher=[_RND],
        metric=AUC_TIME,
    ),
    ordering_claim(
        "fig7-rndlearn-beats-iac",
        "fig7",
        "Versus time, learning during displacement (RND+learn) is much better than IAC.",
        each_graph,
        lower=[_RNDL],
        higher=[_IAC],
        metric=AUC_TIME,
    ),
    ordering_claim(
        "fig7-rliac-fastest",
        "fig7",
        "Versus time, RL-IAC (forward and backward) learns fastest.",
        each_graph,
        lower=[_FWD, _BWD],
        higher=[_RND, _IAC, _RNDL],
        metric=AUC_TIME,
    ),
    ordering_claim(
        "fig7-backward-beats-forward",
        "fig7",
        "Versus time, backward estimation of the progress (slightly) improves over forward "
        "estimation.",
        each_graph,
        lower=[_BWD],
        higher=[_FWD],
        metric=AUC_TIME,
    ),
    ordering_claim(
        "fig8-iac-best-per-frame",
        "fig8",
        "Versus frames learnt, IAC is the most efficient strategy.",
        each_graph,
        lower=[_IAC],
        higher=[_RND, _RNDL, _FWD, _BWD],
        metric=AUC_FRAMES,
    ),
    Claim(
        "fig8-rliac-close-to-rnd",
        "fig8",
        "Versus frames learnt, RL-IAC (backward) is not doing much better than random "
        "exploration (RND).",
        "one-sided Mann-Whitney U over seeds: AUC_F(RL-IAC backward) < AUC_F(RND); value = "
        "relative improvement (median AUC_F(RND) - median AUC_F(RL-IAC backward)) / median "
        "AUC_F(RND); holds unless the test is significant (p < alpha) AND the relative "
        f"improvement exceeds {CLOSE_TO_RND_MAX_GAIN:g}; {AUC_FRAMES.meaning}",
        each_graph,
        lambda graph, params: [(graph, *_RND), (graph, *_BWD)],
        _close_to_rnd_test,
    ),
    ordering_claim(
        "fig9-progress-best",
        "fig9",
        "In RL-IAC backward, learning progress is the best intrinsic motivation (versus time).",
        each_graph,
        lower=[_MOT["progress"]],
        higher=[_MOT["error"], _MOT["novelty"], _MOT["uncertainty"]],
        metric=AUC_TIME,
    ),
    Claim(
        "fig9-progress-gap-larger-long",
        "fig9",
        "The advantage of progress over the other motivations is much larger with the long "
        "corridor than with the short one.",
        "bootstrap over seeds: gap(graph) = smallest median AUC among error, novelty, "
        "uncertainty minus median AUC of progress (RL-IAC backward); value = gap(long) - "
        "gap(short); p = share of bootstrap resamples (seeds resampled with replacement "
        "within each of the 8 graph x motivation groups) with value <= 0; holds if "
        f"p < alpha; {AUC_TIME.meaning}",
        only("both"),
        _gap_runs,
        _gap_test,
    ),
    ordering_claim(
        "fig9-error-fails-long",
        "fig9",
        "With the long corridor, error as motivation fails: it learns slower than progress.",
        only("long"),
        lower=[_MOT["progress"]],
        higher=[_MOT["error"]],
        metric=AUC_TIME,
    ),
    ordering_claim(
        "fig9-novelty-corridor",
        "fig9",
        "With the long corridor, novelty spends as much time in the corridor as in the "
        "rooms: more corridor time than progress.",
        only("long"),
        lower=[_MOT["progress"]],
        higher=[_MOT["novelty"]],
        metric=CORRIDOR,
    ),
    ordering_claim(
        "fig9-uncertainty-avoids-corridor",
        "fig9",
        "With the long corridor, uncertainty avoids the corridor: less corridor time than "
        "novelty and error.",
        only("long"),
        lower=[_MOT["uncertainty"]],
        higher=[_MOT["novelty"], _MOT["error"]],
        metric=CORRIDOR,
    ),
]


def evaluate_claims(
    runs: Mapping[RunKey, pd.DataFrame],
    params: ClaimParams,
    claims: Sequence[Claim] | None = None,
) -> pd.DataFrame:
    """Test ``claims`` (default :data:`CLAIMS`) on ``runs``: one row per claim and graph,
    in the claims' order, with the columns of
    :data:`rliac.formats.result_tables.CLAIMS_COLUMNS`. Deterministic: equal inputs give
    equal tables. :class:`DataError` if a run ends before ``params.horizon_s``."""
    claims = CLAIMS if claims is None else list(claims)
    ids = [c.id for c in claims]
    if len(set(ids)) != len(ids):
        raise ValueError(f"claims: duplicate id(s) {sorted({i for i in ids if ids.count(i) > 1})}")
    sweep = Sweep(runs, params.horizon_s)
    rows = []
    for claim in claims:
        for graph in claim.graphs(sweep.graphs, params):
            row = {"id": claim.id, "figure": claim.figure, "graph": graph, "claim": claim.text}
            missing = [c for c in claim.runs(graph, params) if not sweep.has(c)]
            if missing:
                row |= {
                    "statistic": f"{claim.statistic}; not tested, no runs for "
                    + ", ".join("/".join(c) for c in missing),
                    "value": math.nan,
                    "p_value": math.nan,
                    "n": 0,
                    "verdict": NOT_TESTED,
                }
            else:
                out = claim.test(sweep, graph, params)
                row |= {
                    "statistic": claim.statistic + (f"; {out.note}" if out.note else ""),
                    "value": float(out.value),
                    "p_value": float(out.p_value),
                    "n": int(out.n),
                    "verdict": HOLDS if out.holds else DOES_NOT_HOLD,
                }
            rows.append(row)
    return pd.DataFrame(rows, columns=CLAIMS_COLUMNS)
