"""The result tables of a sweep: ``summary.tsv`` and ``claims.tsv``.

Both are tab-separated with a header line, ``\\n`` line ends, no index column, floats
with 6 significant digits (``%.6g``), so equal inputs give byte-identical files. An
undefined number (NaN) is an empty cell. Times are simulated seconds; errors are the
overall error of :mod:`rliac.formats.runs` (mean of ``1 - F1``, between 0 and 1).

``summary.tsv``: one row per (graph, strategy, motivation), sorted by those; statistics
over the seeds of that combination, each at or up to the horizon ``H`` (the simulated
time budget of the runs). ``_std`` columns are sample standard deviations
(``ddof = 1``): empty with a single value.

``graph``, ``strategy``, ``motivation``
    the sweep coordinates (ids, as in the run paths).
``seeds``
    number of runs (seeds) of that combination.
``auc_mean``, ``auc_std``
    area under the error-vs-time curve over ``[0, H]`` divided by ``H``: the time-averaged
    overall error, dimensionless in [0, 1]; lower = faster learning.
``final_error_mean``, ``final_error_std``
    the overall error at time ``H``, dimensionless.
``error_threshold``
    the error threshold of that graph (from the configuration), dimensionless.
``threshold_reached``
    number of seeds whose overall error got at most ``error_threshold`` by time ``H``.
``time_to_threshold_mean``, ``time_to_threshold_std``
    seconds: the first simulated time at which the error is at most the threshold, over
    the ``threshold_reached`` seeds that got there (empty if none).
``corridor_share_mean``, ``corridor_share_std``
    share of ``[0, H]`` spent in corridor regions (learning there or travelling there),
    dimensionless in [0, 1].
``frames_mean``, ``frames_std``
    frames learnt by time ``H`` (count): every learn, a frame learnt again included
    (the run tables' ``frames``, Fig. 8's axis).
``distinct_frames_mean``, ``distinct_frames_std``
    distinct frames of the dataset learnt by time ``H`` (count; at most ``frames``).

``claims.tsv``: one row per claim of the paper and graph (see :mod:`rliac.analysis.claims`
for the claims and how each is graded).

``id``
    the claim's id, e.g. ``fig7-rnd-slowest``.
``figure``
    the paper's figure the claim is about (``fig6`` ... ``fig9``).
``graph``
    the navigation graph the claim was tested on (``short``, ``long``, or ``both`` for a
    claim comparing the two).
``scope``
    ``paper``: the paper states the claim for this figure and graph (Figs. 6-8: the
    short corridor, the building of Fig. 4; Fig. 9: both, or the one its sentence
    names); ``extension``: the same statement tested on another graph.
``verdict``
    ``holds`` (the claim's test is significant: ``p_value < alpha``, and still after
    the correction for many claims: ``p_adjusted < alpha``), ``contradicted`` (the
    opposite is significant: ``p_contra < alpha`` and ``p_adjusted < alpha``),
    ``inconclusive`` (neither, or too few seeds), or ``not tested`` (the runs, or the
    graph, the claim needs are not there).
``effect``
    the claim's effect size, signed so that it is positive when the data go the claim's
    way, in the unit the statistic states (mostly a relative difference of means over
    seeds: 0.2 = 20 % lower; dimensionless). Empty when not tested.
``ci_low``, ``ci_high``
    its bootstrap confidence interval over seeds (``results.interval``: expanded or plain
    percentile), at level ``1 - 2 alpha`` (each bound a one-sided test at level
    ``alpha``); empty when not computed.
``p_value``
    the p-value of the claim's test (for ``equivalent`` claims the larger of the two
    one-sided tests; for a claim over several pairs the largest of theirs).
``p_contra``
    the p-value of the opposite statement (for a claim over several pairs, Bonferroni:
    k x the smallest); empty for claims that cannot be contradicted.
``p_adjusted``
    the row's decisive p-value (the smaller of ``p_value`` and ``p_contra``) corrected
    for the number of rows of its scope (``results.multiple_testing``: Holm's step-down
    correction by default, the paper rows one family and the extension rows another;
    with ``none``, the decisive p-value itself). A row holds or is contradicted only if
    this is < ``alpha``. Empty when not computed.
``n``
    seeds per compared group (the smallest group): ``simulation.seeds``, or the row's
    own number of seeds (``results.claim_seeds``, which its statistic then names); 0
    when not tested.
``rule``
    how the effect is graded: ``better`` (> 0), ``much_better`` (> the margin),
    ``equivalent`` (inside (-margin, margin), two one-sided tests) or ``differ``
    (a rank test across rooms: Friedman's, blocked by seed, or Kruskal-Wallis,
    ``results.fig6.test``).
``claim``
    the claim in words.
``statistic``
    how it is tested, in words: what ``effect`` is, the rule, the interval's level, the
    bootstrap resamples and margin, the pair that decides a claim over several pairs,
    other parameters (e.g. the frame count at which curves are compared); for a claim
    that is not tested, what was missing.
"""

from __future__ import annotations

import os

import pandas as pd

from rliac.errors import DataError
from rliac.formats.tsv import read_tsv, write_tsv

PathLike = str | os.PathLike[str]

FLOAT_FORMAT = "%.6g"

SUMMARY_COLUMNS = [
    "graph",
    "strategy",
    "motivation",
    "seeds",
    "auc_mean",
    "auc_std",
    "final_error_mean",
    "final_error_std",
    "error_threshold",
    "threshold_reached",
    "time_to_threshold_mean",
    "time_to_threshold_std",
    "corridor_share_mean",
    "corridor_share_std",
    "frames_mean",
    "frames_std",
    "distinct_frames_mean",
    "distinct_frames_std",
]

LEARNING_STOPS_COLUMNS = [
    "graph",
    "strategy",
    "motivation",
    "seeds",
    "stopped_runs",
    "stopped_share",
    "after_last_learn_median",
    "after_last_learn_max",
    "up_share_of_moves",
]
"""Columns of ``learning_stops.tsv`` (:func:`rliac.analysis.summary.learning_stops`)."""

CLAIMS_COLUMNS = [
    "id",
    "figure",
    "graph",
    "scope",
    "verdict",
    "effect",
    "ci_low",
    "ci_high",
    "p_value",
    "p_contra",
    "p_adjusted",
    "n",
    "rule",
    "claim",
    "statistic",
]

VERDICTS = ("holds", "inconclusive", "contradicted", "not tested")
SCOPES = ("paper", "extension")

# string columns: read as strings even when a value looks like a number
_SUMMARY_STR = {"graph": str, "strategy": str, "motivation": str}
_CLAIMS_STR = {
    c: str for c in ("id", "figure", "graph", "scope", "verdict", "rule", "claim", "statistic")
}


def _write(path: PathLike, df: pd.DataFrame, columns: list[str], what: str) -> None:
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ValueError(f"{what} lacks column(s) {', '.join(missing)}")
    write_tsv(df[columns], path, float_format=FLOAT_FORMAT)


def _read(path: PathLike, columns: list[str], what: str, dtypes: dict) -> pd.DataFrame:
    df = read_tsv(path, columns, what)
    for col in dtypes:
        # an all-empty string column is read as float NaN: keep it a string column
        df[col] = df[col].astype(object).where(df[col].notna(), "").astype(str)
    return df


def write_summary(path: PathLike, df: pd.DataFrame) -> None:
    """Write ``summary.tsv`` atomically: the columns of the module docstring, in that
    order (other columns of ``df`` are not written)."""
    _write(path, df, SUMMARY_COLUMNS, "summary table")


def read_summary(path: PathLike) -> pd.DataFrame:
    """Read ``summary.tsv``; :class:`DataError` naming the file if it is missing,
    malformed or lacks a column."""
    return _read(path, SUMMARY_COLUMNS, "summary table", _SUMMARY_STR)


def _unknown(df: pd.DataFrame) -> str:
    """What is wrong with the verdict and scope columns of a claims table ("" if
    nothing)."""
    problems = []
    for col, allowed in (("verdict", VERDICTS), ("scope", SCOPES)):
        if col in df.columns:
            bad = sorted(set(df[col]) - set(allowed))
            if bad:
                problems.append(f"unknown {col}(s) {bad} (expected one of {allowed})")
    return "; ".join(problems)


def write_claims(path: PathLike, df: pd.DataFrame) -> None:
    """Write ``claims.tsv`` atomically: the columns of the module docstring, in that
    order. ``ValueError`` if a verdict is not one of :data:`VERDICTS` or a scope not
    one of :data:`SCOPES`."""
    problem = _unknown(df)
    if problem:
        raise ValueError(f"claims table: {problem}")
    _write(path, df, CLAIMS_COLUMNS, "claims table")


def read_claims(path: PathLike) -> pd.DataFrame:
    """Read ``claims.tsv``; :class:`DataError` naming the file if it is missing,
    malformed, lacks a column or has an unknown verdict or scope."""
    df = _read(path, CLAIMS_COLUMNS, "claims table", _CLAIMS_STR)
    problem = _unknown(df)
    if problem:
        raise DataError(f"{path}: {problem}")
    return df
