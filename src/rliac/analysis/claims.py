"""The paper's claims (Section IV, Figs. 6-9), as data, graded on a sweep.

Each claim is a :class:`Claim`: an id, the figure, the claim in words, how it is graded
(``rule`` and ``statistic``, in words), the graphs it is tested on and those on which the
paper states it, the runs it needs, and a test function that returns an
:class:`Outcome`. :func:`evaluate_claims` tests every claim of :data:`CLAIMS` on every
graph it applies to and returns the rows of ``claims.tsv`` (columns:
:mod:`rliac.formats.result_tables`), one per claim and graph. Nothing here is tuned to
make claims hold: a claim that is inconclusive or contradicted is a result.

Scope
-----
A row is ``paper`` when the paper states the claim for that figure and building:
Fig. 6 and Figs. 7-8 are about the building of Fig. 4 (the short corridor; the long
corridor appears only in Section IV-C, for Fig. 9), Fig. 9 is about both graphs, three of
its sentences about the long corridor only. The same statement tested on another graph
is an ``extension`` row. Every ``paper`` row is in the table, ``not tested`` when the
sweep lacks its runs.

Stand-ins
---------
``params.stand_in`` (``results.stand_in``), e.g. ``{rliac_backward: rliac_time_aware}``,
grades the claims with one strategy's runs in place of another's: every arm
``(rliac_backward, m)`` of every claim is read from ``(rliac_time_aware, m)``, and the
row's statistic ends with ``stand-in (results.stand_in): rliac_backward read from the
runs of rliac_time_aware``. An arm whose stand-in the sweep does not run (the
time-aware planner runs with progress only) makes the row ``not tested``, naming the
missing runs as the stand-in's; so does a claim that would compare a stand-in's runs
with themselves. This is how the ablation asks whether the claims about RL-IAC
backward still hold with the time-aware planner (scenario ``time_aware_planner`` of
config/ablation.yaml) without a configuration that makes ``rliac_backward`` time-aware.

Verdicts and effects
--------------------
Every effect is computed over seeds (one value per run) and comes with a bootstrap
confidence interval at level ``1 - 2 alpha`` (90 % for ``alpha = 0.05``):
``params.bootstrap`` resamples, seeds drawn with replacement, from a
numpy Generator seeded by (``params.seed``, claim id, graph), so equal inputs give
identical tables and one row does not depend on the others. The interval's bounds are the
one-sided tests at level ``alpha``: ``p_value`` is the share of resamples on the wrong
side of the claim's bound, expanded for small samples (below; the claim holds iff
``p_value < alpha``, iff the interval is on the claim's side of the bound) and
``p_contra`` the same for the opposite statement (contradicted iff ``p_contra <
alpha``). The groups a claim compares are resampled
together, paired by seed (``params.pairing == "seed"``, the default): their runs of one
seed share its random streams, so their values are correlated, and each resample draws
seed numbers and takes every group's value of them (:func:`paired_values`: the seeds all
of them have, with a defined value); ``"none"`` draws each group's seeds on its own.
Verdicts are three-way, plus ``not tested``:

``holds``
    the claim's test is significant (``p_value < alpha``);
``contradicted``
    the opposite is significant (``p_contra < alpha``);
``inconclusive``
    neither, or fewer than ``params.min_seeds`` seeds in a compared group (the
    bootstrap of two or three values is no evidence).

The p-values and intervals are those of the expanded percentile bootstrap
(``params.interval == "expanded"``, the default; :func:`expanded_p`): the plain
percentile bootstrap is liberal with few values (with no true difference, a ``better``
claim holds in about 7.5 % of experiments of 10 seeds per group, 6 % of 20 and 5 % of
30, for a nominal 5 %), because its spread is the plug-in standard error's and its tails
are normal; the expansion widens it by Student's t with ``n - 1`` degrees of freedom,
``n`` the seeds of the smallest compared sample, and for a mean of normal values gives
exactly the t-test. ``"percentile"`` keeps the plain percentile bootstrap
(``benchmarks/claims_calibration.py`` measures both). Claims over several pairs are
more conservative (every pair must hold).

Many claims at once
-------------------
A claims table makes one test per row, each at level ``alpha`` per direction. With no
true effect a row is significant one way or the other in about 15 % of experiments of
10 seeds, so two repetitions of the same experiment with other seeds disagree on it
about 1 time in 4 whatever the number of seeds (``benchmarks/claims_calibration.py``),
and a table with several such rows would almost never keep all its verdicts. The
verdicts are therefore corrected for the number of rows (``params.multiple_testing``,
``results.multiple_testing``):

``holm`` (default)
    Holm's step-down correction, within each scope of the table (the ``paper`` rows are
    one family, the ``extension`` rows another): a row's decisive p-value (the smaller
    of ``p_value`` and ``p_contra``) becomes ``p_adjusted``, and the row keeps its
    verdict only if ``p_adjusted < alpha``; otherwise it is ``inconclusive``, and its
    statistic says it was significant alone. The probability that any row of a family
    is significant where nothing is true stays about what one row's is alone.
``none``
    every row on its own (``p_adjusted`` is the decisive p-value itself).

Rows ``not tested``, or without a p-value (too few seeds), are not in any family. The
confidence intervals are those of each row alone, at ``1 - 2 alpha``: a row whose
interval excludes the bound can be inconclusive after the correction.

How the effect is compared depends on the claim's words (``rule``), with
``m = params.margin`` (``results.equivalence_margin``), the smallest relative difference
that matters:

``better`` ("does better", "slightly improves", "learns fastest")
    holds if the effect is significantly > 0, contradicted if significantly < 0;
``much_better`` ("much slower", "much more significant")
    holds if the effect is significantly > m, contradicted if significantly < 0 (an
    effect between is inconclusive: better, but not shown to be much better);
``equivalent`` ("not doing much better than", "as much ... as")
    two one-sided tests (TOST): holds if the effect is significantly inside (-m, m),
    contradicted if significantly outside it;
``differ`` (Fig. 6: rooms differ)
    a rank test across the rooms (``params.fig6_test``): Friedman's, blocked by seed, by
    default, since the rooms' errors of one seed come from the same run (Wilcoxon's
    signed-rank test for two rooms; the seeds with a value for every room), or
    Kruskal-Wallis on the rooms as independent groups; holds if p < alpha, never
    contradicted (the test cannot show that rooms learn alike).

Effects are relative, so that one margin fits errors and time shares alike: a comparison
"A is below B" has the effect ``1 - mean(A) / mean(B)`` (0.2: A's mean is 20 % below
B's). A claim made of several pairs ("A is below each of B, C, D") is an
intersection-union test: it holds when every pair holds (``p_value`` = the largest of
the pairs'), and it is contradicted when some pair is significantly reversed after a
Bonferroni correction (``p_contra`` = k x the smallest of the k pairs'). Its effect and
interval are those of the pair that decides: the weakest pair (the largest ``p_value``),
or the reversed pair when contradicted; the statistic names it.

The quantities compared (per run, up to the horizon ``H = params.horizon_s``):

* AUC vs time: the area under the error-vs-time curve over ``[0, H]`` divided by ``H``
  (the time-averaged overall error; lower = faster learning).
* AUC vs frames: the mean overall error over ``[0, F]`` frames learnt, ``F`` the smallest
  frame count reached by ``H`` among the runs of the claim (so every curve is defined).
* corridor share: the share of ``[0, H]`` spent in corridor regions; for the novelty
  claim compared with the corridor's share of the graph's regions
  (``params.corridor_region_share``, from the navigation graphs), the share a robot that
  does not tell corridor from rooms would spend there.

Adding a claim
--------------
Append a :class:`Claim` to :data:`CLAIMS` (or pass your own list to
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
            rule=BETTER,
            paper=(),  # not a claim of the paper: every row is an extension
        )
    )

Otherwise write a test function ``test(sweep, graph, params, rng) -> Outcome`` (a
:class:`Sweep` gives each combination's runs and per-seed quantities; :func:`bootstrap`
and :func:`graded` turn samples into an outcome; raise :class:`NotTested` when
something the test needs is missing) and give the runs it needs as
``runs(graph, params) -> [(graph, strategy, motivation), ...]``.
"""

from __future__ import annotations

import math
import warnings
import zlib
from collections import defaultdict
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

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

HOLDS, INCONCLUSIVE, CONTRADICTED, NOT_TESTED = (
    "holds",
    "inconclusive",
    "contradicted",
    "not tested",
)
PAPER, EXTENSION = "paper", "extension"
BETTER, MUCH_BETTER, EQUIVALENT, DIFFER = "better", "much_better", "equivalent", "differ"
RULES = (BETTER, MUCH_BETTER, EQUIVALENT, DIFFER)
HOLM, NO_CORRECTION = "holm", "none"
CORRECTIONS = (HOLM, NO_CORRECTION)
#: how the bootstrap resamples compared groups (``results.pairing``): ``seed`` draws the
#: same seeds for every group (the groups' runs of one seed share its random streams),
#: ``none`` resamples each group on its own
BY_SEED, UNPAIRED = "seed", "none"
PAIRINGS = (BY_SEED, UNPAIRED)
#: how the bootstrap distribution gives p-values and intervals (``results.interval``):
#: ``expanded``, the percentile bootstrap widened for small samples (:func:`expanded_p`),
#: or ``percentile``, the plain percentile bootstrap
EXPANDED, PERCENTILE = "expanded", "percentile"
INTERVALS = (EXPANDED, PERCENTILE)
#: Fig. 6's test of whether rooms differ (``results.fig6.test``): ``friedman``, blocked by
#: seed (the rooms' errors of one seed come from the same run; Wilcoxon's signed-rank
#: test for two rooms), or ``kruskal``, Kruskal-Wallis on the rooms as independent groups
FRIEDMAN, KRUSKAL = "friedman", "kruskal"
FIG6_TESTS = (FRIEDMAN, KRUSKAL)


def _whole(x: object) -> bool:
    """Whether ``x`` is a whole number (an int, or a float without fraction; not a bool)."""
    if isinstance(x, bool):
        return False
    if isinstance(x, int | np.integer):
        return True
    return isinstance(x, float | np.floating) and float(x).is_integer()


ANY_GRAPH = "*"
"""The graph of a ``claim_seeds`` entry given as a number: every graph of the claim."""


def _claim_seed_triples(value: Any) -> tuple[tuple[str, str, int], ...]:
    """``results.claim_seeds`` as sorted ``(claim id, graph, seeds)`` triples (graph
    :data:`ANY_GRAPH` for a bare number); :class:`ConfigError` naming the key of a value
    that is not a whole number >= 2 (:func:`check_claim_seeds` checks the ids and
    graphs)."""
    if isinstance(value, tuple):
        items = [(cid, {g: n}) for cid, g, n in value]
    elif isinstance(value, Mapping):
        items = list(value.items())
    else:
        raise ConfigError(
            f"results.claim_seeds: expected a mapping claim id -> seeds, got {value!r}"
        )
    out = {}
    for cid, spec in items:
        per_graph = spec if isinstance(spec, Mapping) else {ANY_GRAPH: spec}
        if not per_graph:
            raise ConfigError(f"results.claim_seeds.{cid}: names no graph")
        for graph, n in per_graph.items():
            key = f"results.claim_seeds.{cid}" + ("" if graph == ANY_GRAPH else f".{graph}")
            if not (_whole(n) and n >= 2):
                raise ConfigError(f"{key}: must be a whole number >= 2 seeds, got {n!r}")
            out[(str(cid), str(graph))] = int(n)
    return tuple(sorted((cid, g, n) for (cid, g), n in out.items()))


@dataclass(frozen=True)
class ClaimParams:
    """How the claims are tested.

    ``horizon_s``: the simulated time (s) up to which runs are compared; ``alpha``: the
    level of each one-sided test (the confidence intervals are at ``1 - 2 alpha``);
    ``margin``: the smallest relative difference that matters (``much_better`` and
    ``equivalent`` claims); ``min_seeds``: the fewest seeds per compared group for a
    verdict other than inconclusive; ``fig6_combo``: the (graph, strategy, motivation)
    whose runs Fig. 6 shows; ``fig6_frames``: frames learnt per room at which rooms are
    compared (None: the largest count reached by every room in every seed by the
    horizon); ``bootstrap``: resamples of every bootstrap; ``seed``: the seed of their
    numpy Generators (the only random choice, so equal inputs give identical tables);
    ``corridor_region_share``: per graph, the share of its regions that are corridor
    (a mapping, stored as sorted ``(graph, share)`` pairs; a graph not in it makes the
    novelty claim ``not tested`` there); ``stand_in``: strategy -> the strategy whose
    runs the claims read in its place (``results.stand_in``: every arm ``(strategy, m)``
    of a claim is read from ``(stand-in, m)``; a mapping, stored as sorted pairs);
    ``multiple_testing``: the correction of the verdicts for the number of rows of a
    scope (:data:`CORRECTIONS`: ``holm``, or ``none``); ``seeds``: the seeds a row is
    graded on, those numbered ``first_seed .. first_seed + seeds - 1`` of each compared
    group (``simulation.seeds``; None: every run given); ``first_seed``: the number of
    the first of them (``simulation.first_seed``); ``claim_seeds``: the rows graded on
    a number of seeds of their own (``results.claim_seeds``, also from ``first_seed``):
    ``(claim id, graph, seeds)`` triples, from a mapping claim id -> seeds (every graph
    of the claim) or claim id -> {graph: seeds}; ``pairing``: how a comparison of
    groups is resampled (:data:`PAIRINGS`): ``seed``, the seeds the groups share drawn
    together (a paired bootstrap: the runs of one seed share their random streams,
    so their errors are correlated), or ``none``, each group on its own; ``interval``:
    how p-values and intervals come from the bootstrap distribution
    (:data:`INTERVALS`): ``expanded`` (:func:`expanded_p`) or ``percentile``;
    ``fig6_test``: Fig. 6's test (:data:`FIG6_TESTS`): ``friedman`` (blocked by seed) or
    ``kruskal``."""

    horizon_s: float
    alpha: float = 0.05
    margin: float = 0.1
    min_seeds: int = 5
    fig6_combo: tuple[str, str, str] = ("short", "rnd_learn", "progress")
    fig6_frames: int | None = None
    bootstrap: int = 10000
    seed: int = 0
    corridor_region_share: Mapping[str, float] | tuple[tuple[str, float], ...] = ()
    stand_in: Mapping[str, str] | tuple[tuple[str, str], ...] = ()
    multiple_testing: str = HOLM
    seeds: int | None = None
    claim_seeds: Mapping[str, Any] | tuple[tuple[str, str, int], ...] = ()
    first_seed: int = 0
    pairing: str = BY_SEED
    interval: str = EXPANDED
    fig6_test: str = FRIEDMAN

    def __post_init__(self) -> None:
        for key, value, choices in (
            ("results.fig6.test", self.fig6_test, FIG6_TESTS),
            ("results.interval", self.interval, INTERVALS),
            ("results.pairing", self.pairing, PAIRINGS),
            ("results.multiple_testing", self.multiple_testing, CORRECTIONS),
        ):
            if value not in choices:
                raise ConfigError(f"{key}: expected one of {', '.join(choices)}, got {value!r}")
        if not self.horizon_s > 0:
            raise ConfigError(f"claims: the horizon must be > 0 s, got {self.horizon_s}")
        if not 0 < self.alpha < 0.5:
            raise ConfigError(f"results.alpha: must be in (0, 0.5), got {self.alpha}")
        if not 0 < self.margin < 1:
            raise ConfigError(
                f"results.equivalence_margin: must be in (0, 1) (a relative difference), "
                f"got {self.margin}"
            )
        if not (_whole(self.min_seeds) and self.min_seeds >= 2):
            raise ConfigError(
                f"results.min_seeds: must be a whole number >= 2, got {self.min_seeds}"
            )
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
        shares = self.corridor_region_share
        pairs = shares.items() if isinstance(shares, Mapping) else shares
        checked = []
        for graph, share in pairs:
            share = float(share)
            if not 0 <= share <= 1:
                raise ConfigError(
                    f"claims: corridor share of the regions of graph {graph} must be in "
                    f"[0, 1], got {share}"
                )
            checked.append((str(graph), share))
        object.__setattr__(self, "corridor_region_share", tuple(sorted(checked)))
        pairs = self.stand_in.items() if isinstance(self.stand_in, Mapping) else self.stand_in
        stand_in = []
        for named, read in pairs:
            if not (isinstance(named, str) and isinstance(read, str) and named and read):
                raise ConfigError(
                    f"results.stand_in: expected strategy -> strategy names, got "
                    f"{named!r}: {read!r}"
                )
            if named == read:
                raise ConfigError(
                    f"results.stand_in.{named}: a strategy cannot stand in for itself"
                )
            stand_in.append((named, read))
        object.__setattr__(self, "stand_in", tuple(sorted(stand_in)))
        if self.seeds is not None and not (_whole(self.seeds) and self.seeds >= 1):
            raise ConfigError(f"simulation.seeds: must be a whole number >= 1, got {self.seeds}")
        if not (_whole(self.first_seed) and self.first_seed >= 0):
            raise ConfigError(
                f"simulation.first_seed: must be a whole number >= 0, got {self.first_seed}"
            )
        object.__setattr__(self, "first_seed", int(self.first_seed))
        object.__setattr__(self, "claim_seeds", _claim_seed_triples(self.claim_seeds))

    @classmethod
    def from_config(
        cls,
        simulation: Mapping,
        results: Mapping,
        seed: int,
        corridor_region_share: Mapping[str, float] | None = None,
    ) -> ClaimParams:
        """The parameters of the configuration's ``simulation`` and ``results``
        sections (schema defaults filled in) and its ``seed``; ``corridor_region_share``
        comes from the navigation graphs (:func:`rliac.analysis.jobs.claim_params`)."""
        fig6 = results["fig6"]
        return cls(
            horizon_s=float(simulation["time_budget_s"]),
            alpha=float(results["alpha"]),
            margin=float(results.get("equivalence_margin", cls.margin)),
            min_seeds=int(results.get("min_seeds", cls.min_seeds)),
            fig6_combo=(fig6["graph"], fig6["strategy"], fig6["motivation"]),
            fig6_frames=fig6["frames"],
            bootstrap=int(results["bootstrap"]),
            seed=int(seed),
            corridor_region_share=dict(corridor_region_share or {}),
            stand_in=dict(results.get("stand_in") or {}),
            multiple_testing=str(results.get("multiple_testing", cls.multiple_testing)),
            seeds=None if simulation.get("seeds") is None else int(simulation["seeds"]),
            claim_seeds=results.get("claim_seeds") or {},
            first_seed=int(simulation.get("first_seed", cls.first_seed)),
            pairing=str(results.get("pairing", cls.pairing)),
            interval=str(results.get("interval", cls.interval)),
            fig6_test=str(fig6.get("test", cls.fig6_test)),
        )

    def read_as(self, strategy: str) -> str:
        """The strategy whose runs the claims read for ``strategy``: its stand-in
        (``stand_in``), or itself."""
        return dict(self.stand_in).get(strategy, strategy)

    def row_seeds(self, claim_id: str, graph: str) -> int | None:
        """How many seeds the row of ``claim_id`` on ``graph`` is graded on: its own
        (``claim_seeds``), else ``seeds`` (None: every run given); they are the seeds
        numbered from ``first_seed`` (:meth:`seed_range`)."""
        own = {g: n for cid, g, n in self.claim_seeds if cid == claim_id}
        return own.get(graph, own.get(ANY_GRAPH, self.seeds))

    def seed_range(self, n: int) -> range:
        """The seed numbers of a row graded on ``n`` seeds (:meth:`row_seeds`):
        ``first_seed .. first_seed + n - 1``."""
        return range(self.first_seed, self.first_seed + n)

    def every_run(self) -> ClaimParams:
        """These parameters grading every row on every run given (no ``seeds``, no
        ``claim_seeds``, seeds from 0): for tables of a chosen set of runs
        (:func:`claims_by_seed_block`)."""
        return replace(self, seeds=None, claim_seeds=(), first_seed=0)

    def region_share(self, graph: str) -> float | None:
        """The corridor's share of the regions of ``graph``, None if unknown."""
        return dict(self.corridor_region_share).get(graph)

    @property
    def confidence(self) -> float:
        """The level of the confidence intervals, ``1 - 2 alpha``."""
        return 1 - 2 * self.alpha


@dataclass(frozen=True)
class Outcome:
    """The result of testing one claim on one graph.

    ``effect``: the effect size (positive when the data go the claim's way), with its
    bootstrap confidence interval ``ci_low``-``ci_high``; ``p_value``: the claim's test
    (holds iff < alpha); ``p_contra``: the opposite's (contradicted iff < alpha; NaN
    when the claim cannot be contradicted); ``n``: seeds per compared group (the
    smallest group); ``verdict``; ``note``: appended to the claim's statistic (the
    interval's level, the deciding pair, the frame count at which curves were
    compared...); ``weakest``: for a claim over several pairs that is contradicted, the
    ``(effect, ci_low, ci_high, note)`` of its weakest pair (the largest ``p_value``;
    mostly the reversed pair itself), which the row shows, as an inconclusive one does,
    if the correction for many claims makes it inconclusive (None otherwise)."""

    effect: float
    ci_low: float
    ci_high: float
    p_value: float
    p_contra: float
    n: int
    verdict: str
    note: str = ""
    weakest: tuple[float, float, float, str] | None = None

    @property
    def decisive_p(self) -> float:
        """The smaller of ``p_value`` and ``p_contra`` (NaN ones left out; NaN if both
        are): the p-value of the direction the verdict goes, or would go."""
        ps = [p for p in (self.p_value, self.p_contra) if math.isfinite(p)]
        return min(ps) if ps else math.nan


class NotTested(Exception):
    """Raised by a claim's test when something it needs is not there; the row is then
    ``not tested`` and the message goes into its statistic."""


class Sweep:
    """The runs of a sweep grouped by (graph, strategy, motivation), seeds in order, with
    the per-seed quantities the claims compare (computed once, up to ``horizon_s``).

    ``stand_in``: strategy -> the strategy whose runs are read in its place
    (:attr:`ClaimParams.stand_in`): every combination of the first is answered with the
    runs of the second (:meth:`read`), so that a claim's test runs unchanged.
    :class:`DataError` if a run ends before ``horizon_s``."""

    def __init__(
        self,
        runs: Mapping[RunKey, pd.DataFrame],
        horizon_s: float,
        stand_in: Mapping[str, str] | Sequence[tuple[str, str]] = (),
    ) -> None:
        self.horizon_s = float(horizon_s)
        groups: dict[Combo, list[RunKey]] = defaultdict(list)
        for key, table in runs.items():
            check_horizon(key, table, self.horizon_s)
            groups[key.combo].append(key)
        self._keys = {combo: sorted(keys) for combo, keys in groups.items()}
        self._runs = runs
        self._stand_in = dict(stand_in)
        self._cache: dict[tuple, np.ndarray] = {}

    @property
    def graphs(self) -> list[str]:
        """The graphs of the sweep: the paper's first (short, long), then others, sorted."""
        return graph_order({combo[0] for combo in self._keys})

    def read(self, combo: Combo) -> Combo:
        """The combination whose runs answer for ``combo``: its strategy's stand-in's,
        or ``combo`` itself."""
        graph, strategy, motivation = combo
        return (graph, self._stand_in.get(strategy, strategy), motivation)

    def has(self, combo: Combo) -> bool:
        return self.read(combo) in self._keys

    def seeds(self, combo: Combo) -> list[int]:
        return [k.seed for k in self._keys[self.read(combo)]]

    def tables(self, combo: Combo) -> list[pd.DataFrame]:
        """The run tables of ``combo``, by seed, cut to the rows with ``time_s <=
        horizon_s``."""
        return [self._cut(self._runs[k]) for k in self._keys[self.read(combo)]]

    def _cut(self, table: pd.DataFrame) -> pd.DataFrame:
        return table.loc[table["time_s"].to_numpy(float) <= self.horizon_s]

    def _per_seed(self, what: tuple, fn: Callable[[pd.DataFrame], float]) -> np.ndarray:
        combo = self.read(what[1])
        what = (what[0], combo, *what[2:])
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


def graph_order(graphs) -> list[str]:
    """Graph ids in display order: the paper's (short, long) first, then others, sorted."""
    order = {g: i for i, g in enumerate(GRAPH_LABELS)}
    return sorted(set(graphs), key=lambda g: (order.get(g, len(order)), g))


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    ``rule``: how the effect is graded (:data:`RULES`); ``graphs(sweep_graphs,
    params)``: the graphs it is tested on (one row each); ``paper``: the graphs on which
    the paper states it (rows of scope ``paper``, always in the table; the others are
    ``extension``); ``runs(graph, params)``: the combinations it needs on that graph
    (missing ones make it ``not tested``); ``test(sweep, graph, params, rng)``: the test,
    ``rng`` a numpy Generator seeded for this claim and graph."""

    id: str
    figure: str
    text: str
    rule: str
    statistic: str
    graphs: Callable[[Sequence[str], ClaimParams], list[str]]
    runs: Callable[[str, ClaimParams], list[Combo]]
    test: Callable[[Sweep, str, ClaimParams, np.random.Generator], Outcome] = field(repr=False)
    paper: tuple[str, ...] = ("short",)

    def __post_init__(self) -> None:
        if self.rule not in RULES:
            raise ValueError(f"claim {self.id}: unknown rule {self.rule!r} (one of {RULES})")


def each_graph(graphs: Sequence[str], params: ClaimParams) -> list[str]:
    """Graph rule: every graph of the sweep."""
    return list(graphs)


def only(graph: str) -> Callable[[Sequence[str], ClaimParams], list[str]]:
    """Graph rule: one named graph (a row even if the sweep lacks it: ``not tested``)."""
    return lambda graphs, params: [graph]


# --- statistics -----------------------------------------------------------------------


def expanded_p(q: float, n: int) -> float:
    """The one-sided p-value of the expanded percentile bootstrap (Hesterberg, "What
    teachers should know about the bootstrap", The American Statistician 69, 2015) from
    the plain percentile bootstrap's ``q`` (the share of resamples on the wrong side of
    a bound) on samples of ``n`` values: ``T(n - 1)(Phi^-1(q) sqrt((n - 1) / n))``, with
    ``T(n - 1)`` Student's t distribution function and ``Phi`` the normal one.

    The percentile bootstrap of a mean spreads as the plug-in standard error, too
    narrow by ``sqrt((n - 1) / n)``, and its tails are normal where Student's t's are
    heavier, so with few seeds it is liberal (a 5 % test rejects a true null about 7.5 %
    of the time at 10 values). The expansion undoes both: for the mean of normal values
    it is exactly the one-sample t-test, and it keeps the bootstrap's shape otherwise.
    It is monotone in ``q``; ``q = 0`` stays 0 and ``q = 1`` stays 1."""
    from scipy import special

    if n < 2 or not 0 < q < 1:
        return float(q)
    return float(special.stdtr(n - 1, special.ndtri(q) * math.sqrt((n - 1) / n)))


def expanded_level(alpha: float, n: int) -> float:
    """The share ``q`` of resamples at which :func:`expanded_p` is ``alpha``: the
    quantile level of the expanded percentile interval's bound at ``1 - 2 alpha``,
    ``Phi(T(n - 1)^-1(alpha) sqrt(n / (n - 1)))`` (``alpha`` itself when ``n < 2``)."""
    from scipy import special

    if n < 2:
        return float(alpha)
    return float(special.ndtr(special.stdtrit(n - 1, alpha) * math.sqrt(n / (n - 1))))


@dataclass(frozen=True)
class Estimate:
    """An effect and its bootstrap distribution: ``effect`` (the statistic on the data),
    ``boot`` (B,) float64 (the statistic on each resample; NaN where undefined), ``n``:
    the seeds of the smallest sample when p-values and intervals are expanded for small
    samples (:func:`expanded_p`, ``results.interval: expanded``), None for the plain
    percentile bootstrap."""

    effect: float
    boot: np.ndarray
    n: int | None = None

    def _p(self, q: float) -> float:
        return q if self.n is None else expanded_p(q, self.n)

    def p_at_most(self, bound: float) -> float:
        """The one-sided p-value of "effect > bound": the share of resamples with effect
        <= ``bound`` (undefined ones included), expanded if ``n`` is set."""
        b = self.boot
        return self._p(float(np.mean(np.isnan(b) | (b <= bound))))

    def p_at_least(self, bound: float) -> float:
        """The one-sided p-value of "effect < bound": the share of resamples with effect
        >= ``bound`` (undefined ones included), expanded if ``n`` is set."""
        b = self.boot
        return self._p(float(np.mean(np.isnan(b) | (b >= bound))))

    def interval(self, alpha: float) -> tuple[float, float]:
        """The (expanded) percentile interval at level ``1 - 2 alpha``, its bounds the
        one-sided tests: ``low > t`` iff ``p_at_most(t) < alpha`` and ``high < t`` iff
        ``p_at_least(t) < alpha``. Undefined resamples count against either bound; a
        bound they decide is NaN."""
        b = self.boot
        level = alpha if self.n is None else expanded_level(alpha, self.n)
        low = np.quantile(np.where(np.isnan(b), -np.inf, b), level, method="inverted_cdf")
        high = -np.quantile(np.where(np.isnan(b), -np.inf, -b), level, method="inverted_cdf")
        return (
            float(low) if np.isfinite(low) else math.nan,
            float(high) if np.isfinite(high) else math.nan,
        )


def claim_rng(params: ClaimParams, claim_id: str, graph: str) -> np.random.Generator:
    """The Generator of one claim's row: seeded by ``params.seed``, the claim id and the
    graph (CRC-32 of the names), so a row's resamples do not depend on other rows."""
    entropy = [int(params.seed), zlib.crc32(claim_id.encode()), zlib.crc32(graph.encode())]
    return np.random.default_rng(entropy)


def bootstrap(
    samples: Sequence[np.ndarray],
    statistic: Callable[..., np.ndarray],
    params: ClaimParams,
    rng: np.random.Generator,
    paired: bool = False,
) -> Estimate:
    """The statistic of ``samples`` (each (n_i,) float, n_i >= 2, no NaN) and its
    bootstrap distribution: ``params.bootstrap`` resamples, each sample resampled with
    replacement on its own (``scipy.stats.bootstrap``), or with ``paired`` (samples of
    equal length, element i of each from the same seed: :func:`paired_values`) the
    same elements drawn from every sample. ``statistic(*samples, axis)`` must be
    vectorised along ``axis``."""
    samples = tuple(np.asarray(s, float) for s in samples)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        effect = float(statistic(*samples, axis=-1))
        from scipy import stats  # here: importing the claims stays cheap (the DAG reads them)

        res = stats.bootstrap(
            samples,
            statistic,
            n_resamples=int(params.bootstrap),
            vectorized=True,
            paired=paired,
            method="percentile",
            rng=rng,
        )
    boot = np.asarray(res.bootstrap_distribution, float)
    boot[~np.isfinite(boot)] = math.nan
    n = min(len(s) for s in samples) if params.interval == EXPANDED else None
    return Estimate(effect if math.isfinite(effect) else math.nan, boot, n)


def paired_values(
    sweep: Sweep, values: Mapping[Combo, np.ndarray], combos: Sequence[Combo]
) -> list[np.ndarray]:
    """The per-seed ``values`` of ``combos`` (each in the order of ``sweep.seeds``)
    restricted to the seeds that every one of them has, with a finite value in each,
    in increasing seed order: element i of every array comes from the same seed, as a
    paired bootstrap needs."""
    seeds = [sweep.seeds(c) for c in combos]
    common = sorted(set(seeds[0]).intersection(*seeds[1:]))
    arrays = []
    for combo, own in zip(combos, seeds, strict=True):
        at = {seed: i for i, seed in enumerate(own)}
        v = np.asarray(values[combo], float)
        arrays.append(v[np.array([at[seed] for seed in common], dtype=np.intp)])
    keep = np.logical_and.reduce([np.isfinite(a) for a in arrays])
    return [a[keep] for a in arrays]


def compared_samples(
    sweep: Sweep,
    values: Mapping[Combo, np.ndarray],
    combos: Sequence[Combo],
    params: ClaimParams,
) -> tuple[list[np.ndarray], bool]:
    """The samples a bootstrap compares for ``combos`` and whether they are paired:
    by seed (:func:`paired_values`) under ``params.pairing == "seed"``, else each
    combination's finite values on their own."""
    if params.pairing == BY_SEED and len(combos) > 1:
        return paired_values(sweep, values, combos), True
    return [_finite(values[c]) for c in combos], False


def reduction(lower: np.ndarray, higher: np.ndarray, axis: int = -1) -> np.ndarray:
    """``1 - mean(lower) / mean(higher)`` along ``axis``: how much lower the first mean
    is, relative to the second (NaN where the second is not > 0)."""
    lo, hi = np.mean(lower, axis=axis), np.mean(higher, axis=axis)
    with np.errstate(all="ignore"):
        return np.where(hi > 0, 1 - lo / np.where(hi > 0, hi, 1.0), np.nan)


def _tests(rule: str, est: Estimate, margin: float) -> tuple[float, float]:
    """(p of the claim, p of its opposite) for one estimate under ``rule``."""
    if rule == BETTER:
        return est.p_at_most(0.0), est.p_at_least(0.0)
    if rule == MUCH_BETTER:
        return est.p_at_most(margin), est.p_at_least(0.0)
    if rule == EQUIVALENT:
        tost = max(est.p_at_most(-margin), est.p_at_least(margin))
        outside = min(est.p_at_most(margin), est.p_at_least(-margin))
        return tost, outside
    raise ValueError(f"rule {rule!r} is not graded by bootstrap")


def graded(
    rule: str,
    estimates: Sequence[Estimate],
    names: Sequence[str],
    n: int,
    params: ClaimParams,
    note: str = "",
    paired: bool = False,
) -> Outcome:
    """The outcome of a claim made of one or more comparisons (``estimates``, named by
    ``names``) under ``rule``: holds when every comparison holds (p = the largest),
    contradicted when one is significantly the opposite after Bonferroni (p_contra = k x
    the smallest), inconclusive otherwise; effect and interval of the comparison that
    decides; ``paired``: the estimates' resamples were paired by seed (said in the
    note)."""
    tests = [_tests(rule, e, params.margin) for e in estimates]
    k = len(tests)
    p = max(t[0] for t in tests)
    p_contra = min(1.0, k * min(t[1] for t in tests))

    def effect(i: int) -> float:
        e = estimates[i].effect
        return -math.inf if math.isnan(e) else e

    # the deciding pair: the weakest (largest p; ties: the smallest effect), or the most
    # reversed (smallest p_contra; ties: the most negative effect)
    weakest = min(range(k), key=lambda i: (-tests[i][0], effect(i)))
    if p < params.alpha:
        verdict, at = HOLDS, weakest
    elif p_contra < params.alpha:
        verdict, at = CONTRADICTED, min(range(k), key=lambda i: (tests[i][1], effect(i)))
    else:
        verdict, at = INCONCLUSIVE, weakest

    def shown(i: int, which: str) -> tuple[float, float, float, str]:
        low, high = estimates[i].interval(params.alpha)
        parts = [_level(params, rule, paired)]
        if k > 1:
            parts.append(f"{which} of {k} pairs: {names[i]}")
        if note:
            parts.append(note)
        return estimates[i].effect, low, high, "; ".join(parts)

    effect_, low, high, text = shown(at, "reversed" if verdict == CONTRADICTED else "weakest")
    alt = shown(weakest, "weakest") if verdict == CONTRADICTED and k > 1 else None
    return Outcome(effect_, low, high, p, p_contra, n, verdict, text, alt)


def _level(params: ClaimParams, rule: str, paired: bool = False) -> str:
    method = "expanded percentile" if params.interval == EXPANDED else "percentile"
    text = f"{100 * params.confidence:g} % {method} CI, {params.bootstrap} resamples"
    if paired:
        text += ", paired by seed"
    if rule in (MUCH_BETTER, EQUIVALENT):
        text += f", margin {params.margin:g}"
    return text


def too_few(n: int, effect: float, params: ClaimParams, note: str = "") -> Outcome:
    """The outcome when a compared group has fewer than ``params.min_seeds`` seeds:
    inconclusive, the observed effect without interval."""
    text = f"n = {n} < results.min_seeds = {params.min_seeds} seeds in a group: inconclusive"
    return Outcome(
        effect,
        math.nan,
        math.nan,
        math.nan,
        math.nan,
        n,
        INCONCLUSIVE,
        "; ".join([text, note] if note else [text]),
    )


def _finite(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, float)
    return v[np.isfinite(v)]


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

_RULE_TEXT = {
    BETTER: "holds if the effect is significantly > 0 (p_value: share of resamples <= 0), "
    "contradicted if significantly < 0",
    MUCH_BETTER: "a 'much' claim: holds if the effect is significantly > margin (p_value: "
    "share of resamples <= margin), contradicted if significantly < 0",
    EQUIVALENT: "a 'close to' claim, two one-sided tests (TOST): holds if the effect is "
    "significantly inside (-margin, margin), contradicted if significantly outside it",
}


def _labels(arms: Sequence[Arm]) -> dict[Arm, str]:
    """Display names of arms: by strategy if they share the motivation, by motivation
    if they share the strategy."""
    if len({m for _, m in arms}) == 1:
        return {a: strategy_label(a[0]) for a in arms}
    if len({s for s, _ in arms}) == 1:
        return {a: motivation_label(a[1]) for a in arms}
    return {a: f"{strategy_label(a[0])} ({motivation_label(a[1])})" for a in arms}


def _ordering_text(lower: Sequence[Arm], higher: Sequence[Arm], metric: Metric, rule: str) -> str:
    lab = _labels([*lower, *higher])
    m = metric.name
    k = len(lower) * len(higher)
    if k == 1:
        effect = f"effect = 1 - mean {m}({lab[lower[0]]}) / mean {m}({lab[higher[0]]})"
    else:
        los = ", ".join(lab[a] for a in lower)
        his = ", ".join(lab[a] for a in higher)
        effect = (
            f"for each of the {k} pairs (A of {los}; B of {his}): effect = 1 - mean {m}(A) / "
            f"mean {m}(B); holds if every pair holds (p_value = the largest), contradicted "
            f"if a pair is significantly reversed (p_contra = {k} x the smallest, "
            "Bonferroni); effect and CI of the deciding pair"
        )
    return f"{effect}; {_RULE_TEXT[rule]}; bootstrap over seeds; {metric.meaning}"


def ordering_claim(
    id: str,
    figure: str,
    text: str,
    graphs: Callable[[Sequence[str], ClaimParams], list[str]],
    lower: Sequence[Arm],
    higher: Sequence[Arm],
    metric: Metric,
    rule: str = BETTER,
    paper: tuple[str, ...] = ("short",),
) -> Claim:
    """The claim "``metric`` of every arm of ``lower`` is below that of every arm of
    ``higher``" (arms: (strategy, motivation)), on each graph of ``graphs``, graded by
    ``rule`` (:data:`BETTER`, :data:`MUCH_BETTER`; :data:`EQUIVALENT` for "close to")
    on the effect ``1 - mean(lower) / mean(higher)`` of every pair; ``paper``: the graphs
    on which the paper states it."""
    lower, higher = list(lower), list(higher)
    if rule not in (BETTER, MUCH_BETTER, EQUIVALENT):
        raise ValueError(
            f"claim {id}: unknown rule {rule!r} for an ordering (better, much_better or equivalent)"
        )
    lab = _labels([*lower, *higher])

    def runs(graph: str, params: ClaimParams) -> list[Combo]:
        return [(graph, s, m) for s, m in [*lower, *higher]]

    def test(sweep: Sweep, graph: str, params: ClaimParams, rng: np.random.Generator) -> Outcome:
        raw, note = metric.values(sweep, runs(graph, params))
        pairs = [(lo, hi) for lo in lower for hi in higher]
        compared = [
            compared_samples(sweep, raw, [(graph, *lo), (graph, *hi)], params) for lo, hi in pairs
        ]
        n = min(s.size for samples, _ in compared for s in samples)
        if n < params.min_seeds:
            observed = [float(reduction(*samples)) if n else math.nan for samples, _ in compared]
            effect = math.nan if any(math.isnan(e) for e in observed) else min(observed)
            return too_few(n, effect, params, note)
        estimates = [
            bootstrap(samples, reduction, params, rng, paired=paired)
            for samples, paired in compared
        ]
        names = [f"{lab[lo]} vs {lab[hi]}" for lo, hi in pairs]
        paired = all(p for _, p in compared)
        return graded(rule, estimates, names, n, params, note, paired=paired)

    statistic = _ordering_text(lower, higher, metric, rule)
    return Claim(id, figure, text, rule, statistic, graphs, runs, test, tuple(paper))


# --- the claims that are not orderings ------------------------------------------------


def _fig6_graph(graphs: Sequence[str], params: ClaimParams) -> list[str]:
    return [params.fig6_combo[0]]


def _fig6_runs(graph: str, params: ClaimParams) -> list[Combo]:
    return [(graph, *params.fig6_combo[1:])]


def _room_spread(*groups: np.ndarray, axis: int = -1) -> np.ndarray:
    """``1 - min / max`` of the groups' means along ``axis``: how much lower the easiest
    room's mean error is than the hardest room's (0: all equal)."""
    means = np.stack([np.mean(g, axis=axis) for g in groups])
    top = means.max(axis=0)
    with np.errstate(all="ignore"):
        return np.where(top > 0, 1 - means.min(axis=0) / np.where(top > 0, top, 1.0), np.nan)


def _fig6_test(sweep: Sweep, graph: str, params: ClaimParams, rng: np.random.Generator):
    (combo,) = _fig6_runs(graph, params)
    tables = sweep.tables(combo)
    rooms = [r for r in learner_names(tables[0]) if r != "corridor"]
    for table, seed in zip(tables, sweep.seeds(combo), strict=True):
        lacking = [r for r in rooms if f"error_{r}" not in table.columns]
        if lacking or learner_names(table) != learner_names(tables[0]):
            raise DataError(
                f"run {'/'.join(combo)} seed {seed}: its learners differ from those of "
                f"seed {sweep.seeds(combo)[0]} (or an error_<learner> column is missing)"
            )
    if params.fig6_frames is None:
        n_frames = int(min(t[f"frames_{r}"].iloc[-1] for t in tables for r in rooms))
        note = f"n = {n_frames} frames per room (the most reached by every room and seed)"
    else:
        n_frames = int(params.fig6_frames)
        note = f"n = {n_frames} frames per room"
    note = f"runs {'/'.join(combo)}; {note}"
    columns, dropped = [], []
    for room in rooms:
        v = np.array(
            [
                error_vs_frames(t, np.array([n_frames]), f"error_{room}", f"frames_{room}")[0]
                for t in tables
            ]
        )
        if np.isfinite(v).any():
            columns.append(v)
        else:
            dropped.append(room)
    if dropped:
        note += f"; rooms without a run reaching n: {', '.join(dropped)}"
    note += f"; {len(columns)} rooms"
    blocked = params.fig6_test == FRIEDMAN
    if blocked:  # the seeds with a value for every room: one block each
        values = np.column_stack(columns) if columns else np.empty((len(tables), 0))
        values = values[np.isfinite(values).all(axis=1)]
        groups = [values[:, j] for j in range(values.shape[1])]
        test = "Friedman's test" if len(groups) > 2 else "Wilcoxon's signed-rank test"
        note += f"; {test}, blocked by seed ({len(values)} seeds with every room)"
    else:
        groups = [c[np.isfinite(c)] for c in columns]
        note += "; Kruskal-Wallis test"
    n = min((g.size for g in groups), default=0)
    nan = math.nan
    if n_frames < 1 or len(groups) < 2:
        return Outcome(nan, nan, nan, nan, nan, n, INCONCLUSIVE, note + ": nothing to compare")
    if n < params.min_seeds:
        return too_few(n, nan, params, note)
    if np.unique(np.concatenate(groups)).size < 2:  # all equal: no evidence rooms differ
        return Outcome(0.0, nan, nan, nan, nan, n, INCONCLUSIVE, note + "; all errors equal")
    from scipy import stats

    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if not blocked:
            p = float(stats.kruskal(*groups).pvalue)
        elif len(groups) > 2:
            p = float(stats.friedmanchisquare(*groups).pvalue)
        else:
            p = float(stats.wilcoxon(*groups).pvalue)
    paired = blocked and params.pairing == BY_SEED
    est = bootstrap(groups, _room_spread, params, rng, paired=paired)
    low, high = est.interval(params.alpha)
    if math.isnan(p):  # no evidence either way (e.g. every block tied)
        p = 1.0
    verdict = HOLDS if p < params.alpha else INCONCLUSIVE
    note = f"{_level(params, DIFFER, paired)}; {note}"
    return Outcome(est.effect, low, high, p, nan, n, verdict, note)


MOTIVATIONS = ("progress", "error", "novelty", "uncertainty")
_GAP_GRAPHS = ("short", "long")


def _gap_runs(graph: str, params: ClaimParams) -> list[Combo]:
    return [(g, "rliac_backward", m) for g in _GAP_GRAPHS for m in MOTIVATIONS]


def _gap(*samples: np.ndarray, axis: int = -1) -> np.ndarray:
    """gap(long) - gap(short) of the 8 groups of :func:`_gap_runs` (in that order),
    gap(graph) = 1 - mean AUC(progress) / the smallest mean AUC of the others (NaN where
    that is not > 0)."""
    means = [np.mean(s, axis=axis) for s in samples]
    gaps = []
    for i in range(len(_GAP_GRAPHS)):
        progress, *others = means[4 * i : 4 * i + 4]
        best = np.minimum.reduce(others)
        with np.errstate(all="ignore"):
            gaps.append(np.where(best > 0, 1 - progress / np.where(best > 0, best, 1.0), np.nan))
    return gaps[1] - gaps[0]


def _gap_test(sweep: Sweep, graph: str, params: ClaimParams, rng: np.random.Generator):
    combos = _gap_runs(graph, params)
    values, paired = compared_samples(sweep, {c: sweep.auc_time(c) for c in combos}, combos, params)
    n = min(v.size for v in values)
    if n < params.min_seeds:
        return too_few(n, float(_gap(*values)) if n else math.nan, params)
    est = bootstrap(values, _gap, params, rng, paired=paired)
    return graded(MUCH_BETTER, [est], ["long vs short"], n, params, paired=paired)


def _novelty_test(sweep: Sweep, graph: str, params: ClaimParams, rng: np.random.Generator):
    share = params.region_share(graph)
    if share is None:
        raise NotTested(
            f"the corridor's share of the regions of graph {graph} is not known (its "
            "navigation graph was not given)"
        )
    if share <= 0:
        raise NotTested(f"graph {graph} has no corridor region")
    values = _finite(sweep.corridor_share((graph, "rliac_backward", "novelty")))
    note = f"corridor's share of the regions of graph {graph}: {share:.4g}"

    def relative(x: np.ndarray, axis: int = -1) -> np.ndarray:
        return np.mean(x, axis=axis) / share - 1

    if values.size < params.min_seeds:
        effect = float(relative(values)) if values.size else math.nan
        return too_few(values.size, effect, params, note)
    est = bootstrap([values], relative, params, rng)
    return graded(EQUIVALENT, [est], ["novelty"], values.size, params, note)


# --- the claims -----------------------------------------------------------------------

_RND, _IAC, _RNDL = ("rnd", "progress"), ("iac", "progress"), ("rnd_learn", "progress")
_FWD, _BWD = ("rliac_forward", "progress"), ("rliac_backward", "progress")
_MOT = {m: ("rliac_backward", m) for m in MOTIVATIONS}
_BOTH = ("short", "long")

CLAIMS: list[Claim] = [
    Claim(
        "fig6-rooms-differ",
        "fig6",
        "Rooms learn at clearly different rates: after the same number of frames taken in "
        "a room, the rooms' errors differ.",
        DIFFER,
        "a rank test across room learners (not the corridor) of each seed's room error "
        "(error_<room>) after n frames learnt in that room (frames_<room>), in the runs "
        "named below (results.fig6.test: Friedman's, blocked by seed, or Kruskal-Wallis); "
        "holds if p_value < alpha, never contradicted (the test cannot show "
        "that rooms learn alike); effect = 1 - the smallest / the largest of the rooms' "
        "mean errors (how much lower the easiest room's error is than the hardest's), CI by "
        "bootstrap over seeds (a spread is never negative: its CI is no test)",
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
        "Versus time, IAC does slightly better than RND.",
        each_graph,
        lower=[_IAC],
        higher=[_RND],
        metric=AUC_TIME,
    ),
    ordering_claim(
        "fig7-iac-much-slower-than-rliac",
        "fig7",
        "Versus time, IAC remains much slower than RL-IAC (forward and backward).",
        each_graph,
        lower=[_FWD, _BWD],
        higher=[_IAC],
        metric=AUC_TIME,
        rule=MUCH_BETTER,
    ),
    ordering_claim(
        "fig7-rndlearn-beats-iac",
        "fig7",
        "Versus time, learning during displacement (RND+learn) significantly speeds up "
        "learning over the strategies that waste time moving (RND and IAC).",
        each_graph,
        lower=[_RNDL],
        higher=[_RND, _IAC],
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
        "Versus time, backward estimation of the progress slightly improves over forward "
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
    ordering_claim(
        "fig8-rliac-close-to-rnd",
        "fig8",
        "Versus frames learnt, RL-IAC (backward) is not doing much better than random "
        "exploration (RND): their errors per frame learnt are close.",
        each_graph,
        lower=[_BWD],
        higher=[_RND],
        metric=AUC_FRAMES,
        rule=EQUIVALENT,
    ),
    ordering_claim(
        "fig9-progress-best",
        "fig9",
        "In RL-IAC backward, learning progress is the best intrinsic motivation (versus time).",
        each_graph,
        lower=[_MOT["progress"]],
        higher=[_MOT["error"], _MOT["novelty"], _MOT["uncertainty"]],
        metric=AUC_TIME,
        paper=_BOTH,
    ),
    Claim(
        "fig9-progress-gap-larger-long",
        "fig9",
        "The advantage of progress over the other motivations is much larger with the long "
        "corridor than with the short one.",
        MUCH_BETTER,
        "gap(graph) = 1 - mean AUC(progress) / the smallest mean AUC among error, novelty, "
        "uncertainty (RL-IAC backward), the relative advantage of progress; effect = "
        f"gap(long) - gap(short); {_RULE_TEXT[MUCH_BETTER]}; bootstrap over "
        "seeds of the 8 graph x motivation groups; "
        f"{AUC_TIME.meaning}",
        only("both"),
        _gap_runs,
        _gap_test,
        paper=("both",),
    ),
    ordering_claim(
        "fig9-error-fails-long",
        "fig9",
        "With the long corridor, error as motivation fails: it learns slower than progress.",
        only("long"),
        lower=[_MOT["progress"]],
        higher=[_MOT["error"]],
        metric=AUC_TIME,
        paper=("long",),
    ),
    Claim(
        "fig9-novelty-corridor",
        "fig9",
        "With the long corridor, novelty spends as much time in the corridor as in the "
        "rooms: its share of time in the corridor is close to the corridor's share of the "
        "regions.",
        EQUIVALENT,
        "effect = mean corridor share(novelty) / the corridor's share of the graph's "
        f"regions - 1 (RL-IAC backward); {_RULE_TEXT[EQUIVALENT]}; bootstrap "
        f"over seeds; {CORRIDOR.meaning}",
        only("long"),
        lambda graph, params: [(graph, *_MOT["novelty"])],
        _novelty_test,
        paper=("long",),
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
        paper=("long",),
    ),
]


def _row(claim: Claim, graph: str, scope: str, **values) -> dict:
    return {
        "id": claim.id,
        "figure": claim.figure,
        "graph": graph,
        "scope": scope,
        "rule": claim.rule,
        "claim": claim.text,
        **values,
    }


def _missing(sweep: Sweep, combos: Sequence[Combo]) -> str:
    """Why the runs ``combos`` cannot be compared ("" if they can): the runs the sweep
    lacks (those of the stand-in named, where one reads for a strategy), or two
    combinations that one stand-in would make the same runs."""
    lacking = []
    for combo in combos:
        if not sweep.has(combo):
            read = sweep.read(combo)
            text = "/".join(read)
            if read != combo:
                text += f" (the stand-in for {combo[1]})"
            lacking.append(text)
    if lacking:
        return "no runs for " + ", ".join(dict.fromkeys(lacking))
    seen: dict[Combo, Combo] = {}
    for combo in combos:
        first = seen.setdefault(sweep.read(combo), combo)
        if first != combo:
            return (
                f"{'/'.join(first)} and {'/'.join(combo)} would both be the runs of "
                f"{'/'.join(sweep.read(combo))} (results.stand_in): a comparison of runs with "
                "themselves"
            )
    return ""


def _stand_in_note(combos: Sequence[Combo], params: ClaimParams) -> str:
    """What the claim read in place of which runs (results.stand_in), "" if nothing."""
    pairs = dict.fromkeys((s, params.read_as(s)) for _, s, _ in combos if params.read_as(s) != s)
    if not pairs:
        return ""
    read = _join_and([f"{s} read from the runs of {t}" for s, t in pairs])
    return f"stand-in (results.stand_in): {read}"


def _join_and(items: Sequence[str]) -> str:
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def holm(p: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values of ``p``: sorted ascending, the i-th smallest
    (from 0) of the ``m`` finite ones becomes ``max over j <= i of min(1, (m - j) p_j)``.
    NaN entries stay NaN and do not count in ``m``. Rejecting where the adjusted value
    is < alpha controls the family-wise error rate at alpha (Holm 1979)."""
    p = np.asarray(p, float)
    out = np.full(p.shape, math.nan)
    finite = np.flatnonzero(np.isfinite(p))
    m = finite.size
    if m:
        order = finite[np.argsort(p[finite], kind="stable")]
        steps = np.minimum(1.0, (m - np.arange(m)) * p[order])
        out[order] = np.maximum.accumulate(steps)
    return out


def corrected(
    outcomes: Sequence[Outcome | None], scopes: Sequence[str], params: ClaimParams
) -> tuple[list[float], dict[str, int]]:
    """Each outcome's ``p_adjusted`` under ``params.multiple_testing`` (NaN for a
    missing outcome or one without a p-value), the families being the outcomes of each
    scope; and the size of each scope's family."""
    adjusted = [math.nan] * len(outcomes)
    family = {}
    for scope in dict.fromkeys(scopes):
        at = [
            i
            for i, (o, s) in enumerate(zip(outcomes, scopes, strict=True))
            if s == scope and o is not None and math.isfinite(o.decisive_p)
        ]
        raw = [outcomes[i].decisive_p for i in at]
        values = holm(raw) if params.multiple_testing == HOLM else np.asarray(raw, float)
        for i, value in zip(at, values, strict=True):
            adjusted[i] = float(value)
        family[scope] = len(at)
    return adjusted, family


def after_correction(
    out: Outcome, p_adjusted: float, m: int, scope: str, params: ClaimParams
) -> Outcome:
    """``out`` as the table shows it after the correction for many claims: a row
    significant alone (holds or contradicted) stays so only if ``p_adjusted < alpha``;
    otherwise it is inconclusive, shows its weakest pair (:attr:`Outcome.weakest`) and
    says why in its note."""
    if out.verdict not in (HOLDS, CONTRADICTED) or p_adjusted < params.alpha:
        return out
    effect, low, high, note = out.weakest or (out.effect, out.ci_low, out.ci_high, out.note)
    why = (
        f"{out.verdict} alone (p = {out.decisive_p:.3g}), inconclusive after Holm's "
        f"correction over the {m} {scope} rows (p_adjusted = {p_adjusted:.3g})"
    )
    return Outcome(
        effect,
        low,
        high,
        out.p_value,
        out.p_contra,
        out.n,
        INCONCLUSIVE,
        "; ".join(x for x in (note, why) if x),
    )


def evaluate_claims(
    runs: Mapping[RunKey, pd.DataFrame],
    params: ClaimParams,
    claims: Sequence[Claim] | None = None,
) -> pd.DataFrame:
    """Test ``claims`` (default :data:`CLAIMS`) on ``runs``: one row per claim and graph
    (the graphs of its rule, and those of its ``paper`` scope even if the sweep lacks
    them), in the claims' order, with the columns of
    :data:`rliac.formats.result_tables.CLAIMS_COLUMNS`. With ``params.stand_in``, every
    arm of a strategy that has a stand-in is read from the stand-in's runs with the
    same motivation, and the row's statistic says so; an arm whose stand-in's runs
    the sweep lacks makes the row ``not tested``, naming them. A row is graded on the
    runs of seeds ``f .. f + n - 1``, ``f`` the first seed (``params.first_seed``) and
    ``n`` its own number of seeds (:meth:`ClaimParams.row_seeds`: ``params.claim_seeds``,
    else ``params.seeds``; every run when None); a row with seeds of its own says so in
    its statistic. Deterministic: equal inputs give equal tables. :class:`DataError` if
    a run ends before ``params.horizon_s``."""
    claims = CLAIMS if claims is None else list(claims)
    ids = [c.id for c in claims]
    if len(set(ids)) != len(ids):
        raise ValueError(f"claims: duplicate id(s) {sorted({i for i in ids if ids.count(i) > 1})}")
    every = Sweep(runs, params.horizon_s, params.stand_in)
    sweeps: dict[int | None, Sweep] = {None: every}

    def sweep_of(n: int | None) -> Sweep:
        if n not in sweeps:
            seeds = params.seed_range(n)
            chosen = {k: v for k, v in runs.items() if k.seed in seeds}
            sweeps[n] = Sweep(chosen, params.horizon_s, params.stand_in)
        return sweeps[n]

    tested: list[tuple[Claim, str, str, Outcome | None, str, str]] = []
    for claim in claims:
        graphs = graph_order([*claim.graphs(every.graphs, params), *claim.paper])
        for graph in graphs:
            scope = PAPER if graph in claim.paper else EXTENSION
            needed = claim.runs(graph, params)
            n = params.row_seeds(claim.id, graph)
            sweep = sweep_of(n)
            reason = _missing(sweep, needed)
            out = None
            if not reason:
                try:
                    out = claim.test(sweep, graph, params, claim_rng(params, claim.id, graph))
                except NotTested as e:
                    reason, out = str(e), None
            notes = [_stand_in_note(needed, params)]
            if n != params.seeds:
                seeds = params.seed_range(n)
                notes.append(f"graded on seeds {seeds[0]}-{seeds[-1]} (results.claim_seeds)")
            tested.append((claim, graph, scope, out, reason, "; ".join(x for x in notes if x)))
    adjusted, family = corrected([t[3] for t in tested], [t[2] for t in tested], params)
    rows = []
    for (claim, graph, scope, out, reason, read), p_adj in zip(tested, adjusted, strict=True):
        if out is None:
            rows.append(
                _row(
                    claim,
                    graph,
                    scope,
                    statistic=f"{claim.statistic}; not tested, {reason}"
                    + (f"; {read}" if read else ""),
                    effect=math.nan,
                    ci_low=math.nan,
                    ci_high=math.nan,
                    p_value=math.nan,
                    p_contra=math.nan,
                    p_adjusted=math.nan,
                    n=0,
                    verdict=NOT_TESTED,
                )
            )
            continue
        out = after_correction(out, p_adj, family[scope], scope, params)
        rows.append(
            _row(
                claim,
                graph,
                scope,
                statistic="; ".join(x for x in (claim.statistic, out.note, read) if x),
                effect=float(out.effect),
                ci_low=float(out.ci_low),
                ci_high=float(out.ci_high),
                p_value=float(out.p_value),
                p_contra=float(out.p_contra),
                p_adjusted=float(p_adj),
                n=int(out.n),
                verdict=out.verdict,
            )
        )
    return pd.DataFrame(rows, columns=CLAIMS_COLUMNS)


def combos_read(
    graphs: Sequence[str], params: ClaimParams, claims: Sequence[Claim] | None = None
) -> list[Combo]:
    """The runs :func:`evaluate_claims` reads from a sweep over ``graphs``: every
    (graph, strategy, motivation) that one of ``claims`` (default :data:`CLAIMS`) needs
    on a graph it is tested on, read through ``params.stand_in`` (the stand-in's runs,
    not the named strategy's), in the order the claims first need them. A sweep's other
    runs change nothing in the claims table, so a scenario makes only these
    (:func:`rliac.scenarios.scenario_runs`)."""
    claims = CLAIMS if claims is None else list(claims)
    ordered = graph_order(graphs)
    present = set(ordered)
    stand_in = dict(params.stand_in)
    out: dict[Combo, None] = {}
    for claim in claims:
        for graph in graph_order([*claim.graphs(ordered, params), *claim.paper]):
            if graph not in present:
                continue  # a paper-scope row the sweep cannot test: no runs to read
            for g, strategy, motivation in claim.runs(graph, params):
                if g in present:
                    out[(g, stand_in.get(strategy, strategy), motivation)] = None
    return list(out)


def check_claim_seeds(
    params: ClaimParams, graphs: Sequence[str], claims: Sequence[Claim] | None = None
) -> None:
    """:class:`ConfigError` naming ``results.claim_seeds.<id>[.<graph>]`` when an entry
    of ``params.claim_seeds`` is not a claim of ``claims`` (default :data:`CLAIMS`), or
    names a graph on which the claim has no row in a sweep over ``graphs``."""
    claims = CLAIMS if claims is None else list(claims)
    by_id = {c.id: c for c in claims}
    for cid, graph, _ in params.claim_seeds:
        key = f"results.claim_seeds.{cid}"
        if cid not in by_id:
            raise ConfigError(f"{key}: unknown claim (known: {', '.join(by_id)})")
        rows = graph_order([*by_id[cid].graphs(graph_order(graphs), params), *by_id[cid].paper])
        if graph != ANY_GRAPH and graph not in rows:
            raise ConfigError(
                f"{key}.{graph}: the claim has no row on graph {graph!r} (its rows: "
                f"{', '.join(rows)})"
            )


def claim_seed_runs(
    graphs: Sequence[str], params: ClaimParams, claims: Sequence[Claim] | None = None
) -> list[RunKey]:
    """The runs that the rows with seeds of their own (``params.claim_seeds``) read
    beyond the ``params.seeds`` seeds of a sweep over ``graphs``: for each such row
    with ``n`` seeds, the seeds ``f + params.seeds .. f + n - 1`` (``f``:
    ``params.first_seed``) of every combination it compares (read through
    ``params.stand_in``), in the order of :func:`combos_read`, each once. ``[]``
    without ``params.seeds`` or ``params.claim_seeds``."""
    if params.seeds is None or not params.claim_seeds:
        return []
    claims = CLAIMS if claims is None else list(claims)
    present = set(graphs)
    stand_in = dict(params.stand_in)
    most: dict[Combo, int] = {}
    for claim in claims:
        for graph in graph_order([*claim.graphs(graph_order(graphs), params), *claim.paper]):
            n = params.row_seeds(claim.id, graph)
            if n is None or n <= params.seeds:
                continue
            for g, strategy, motivation in claim.runs(graph, params):
                if g in present:
                    combo = (g, stand_in.get(strategy, strategy), motivation)
                    most[combo] = max(n, most.get(combo, 0))
    return [
        RunKey(*combo, k)
        for combo in combos_read(graphs, params, claims)
        if combo in most
        for k in range(params.first_seed + params.seeds, params.first_seed + most[combo])
    ]


def claims_by_seed_block(
    runs: Mapping[RunKey, pd.DataFrame],
    params: ClaimParams,
    block: int,
    claims: Sequence[Claim] | None = None,
    ids: Sequence[str] | None = None,
) -> pd.DataFrame:
    """The claims graded on consecutive blocks of ``block`` seeds, and on every seed:
    whether the seeds resolve a verdict. Block ``b`` holds the runs whose seed number is
    in ``[b * block, (b + 1) * block)`` (a group may lack some of them: the row's ``n``
    says how many it had); the last block is ``all``, every run. Each block is graded
    as :func:`evaluate_claims` grades a table (with its correction for the number of
    rows, over every claim of ``claims``; every row on every run of the block, whatever
    ``params.seeds`` and ``params.claim_seeds`` say), then only the rows of ``ids`` (default:
    every claim) are kept. Columns: ``block`` (``0-19``, ..., ``all``), then those of
    the claims table. :class:`ValueError` if ``block`` < 1 or an id is unknown."""
    if isinstance(block, bool) or not isinstance(block, int) or block < 1:
        raise ValueError(f"a block of seeds must be an integer >= 1, got {block!r}")
    claims = CLAIMS if claims is None else list(claims)
    known = [c.id for c in claims]
    wanted = list(known if ids is None else ids)
    unknown = [i for i in wanted if i not in known]
    if unknown:
        raise ValueError(f"unknown claim id(s) {', '.join(unknown)} (known: {', '.join(known)})")
    if not runs:
        raise ValueError("no runs to grade")
    last = max(int(k.seed) for k in runs)
    blocks = [(f"{b}-{b + block - 1}", range(b, b + block)) for b in range(0, last + 1, block)]
    tables = []
    for label, seeds in [*blocks, ("all", None)]:
        chosen = runs if seeds is None else {k: v for k, v in runs.items() if k.seed in seeds}
        if not chosen:
            continue
        table = evaluate_claims(chosen, params.every_run(), claims)
        table = table[table["id"].isin(wanted)]
        tables.append(table.assign(block=label)[["block", *CLAIMS_COLUMNS]])
    return pd.concat(tables, ignore_index=True)


VERDICT_ORDER = (HOLDS, INCONCLUSIVE, CONTRADICTED, NOT_TESTED)


def verdict_counts(table: pd.DataFrame) -> dict[str, dict[str, int]]:
    """{scope: {verdict: rows}} of a claims table, every scope and verdict present
    (zeros included), in the orders ``paper, extension`` and :data:`VERDICT_ORDER`."""
    return {
        scope: {
            v: int(((table["scope"] == scope) & (table["verdict"] == v)).sum())
            for v in VERDICT_ORDER
        }
        for scope in (PAPER, EXTENSION)
    }


def verdict_sentences(table: pd.DataFrame, correction: str | None = None) -> list[str]:
    """The verdict counts in two sentences: the ``paper`` rows, then the extensions; with
    ``correction`` (``params.multiple_testing``), a third that says how the verdicts
    were corrected for the number of rows."""
    counts = verdict_counts(table)
    words = {HOLDS: "hold", INCONCLUSIVE: "inconclusive", CONTRADICTED: "contradicted"}

    def listing(c: dict[str, int]) -> str:
        text = ", ".join(f"{c[v]} {words[v]}" for v in (HOLDS, INCONCLUSIVE, CONTRADICTED))
        return text + (f", {c[NOT_TESTED]} not tested" if c[NOT_TESTED] else "")

    paper, ext = counts[PAPER], counts[EXTENSION]
    return [
        f"Claims as the paper states them (scope paper, {sum(paper.values())} rows): "
        f"{listing(paper)}.",
        f"The same statements on another graph (scope extension, {sum(ext.values())} rows): "
        f"{listing(ext)}.",
    ] + ([CORRECTION_SENTENCES[correction]] if correction else [])


CORRECTION_SENTENCES = {
    HOLM: "Each scope's verdicts are corrected for its number of rows (Holm's step-down "
    "method, results.multiple_testing: holm): a row holds or is contradicted only if its "
    "p_adjusted is below alpha.",
    NO_CORRECTION: "Every row is graded on its own, without a correction for the number of "
    "rows (results.multiple_testing: none).",
}
"""The sentence of :func:`verdict_sentences` for each correction."""


def verdicts_rst(sentences: Sequence[str]) -> str:
    """:func:`verdict_sentences` as one reStructuredText paragraph, the ``paper`` rows
    in bold."""
    first, *rest = sentences
    return " ".join([f"**{first}**", *rest]) + "\n"
