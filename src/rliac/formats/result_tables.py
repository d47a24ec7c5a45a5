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
    frames learnt by time ``H`` (count).

``claims.tsv``: one row per claim of the paper and graph (see :mod:`rliac.analysis.claims`
for the claims and how each is tested).

``id``
    the claim's id, e.g. ``fig7-rnd-slowest``.
``figure``
    the paper's figure the claim is about (``fig6`` ... ``fig9``).
``graph``
    the navigation graph the claim was tested on (``short``, ``long``, or ``both`` for a
    claim comparing the two).
``claim``
    the claim in words.
``statistic``
    how it is tested, in words: the test, the p-value, what ``value`` is, and the
    parameters used (e.g. the frame count at which curves are compared); for a claim
    that is not tested, which runs were missing.
``value``
    the claim's effect size, in the unit documented in ``statistic`` (AUC differences
    are dimensionless, corridor-share differences too); signed so that it is positive
    when the data go in the claim's direction. Empty when not tested.
``p_value``
    the p-value of the test (empty when not tested or undefined).
``n``
    seeds per compared group (the smallest group); 0 when not tested.
``verdict``
    ``holds``, ``does not hold``, or ``not tested`` (the runs the claim needs are not in
    the sweep).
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
]

CLAIMS_COLUMNS = [
    "id",
    "figure",
    "graph",
    "claim",
    "statistic",
    "value",
    "p_value",
    "n",
    "verdict",
]

VERDICTS = ("holds", "does not hold", "not tested")

# string columns: read as strings even when a value looks like a number
_SUMMARY_STR = {"graph": str, "strategy": str, "motivation": str}
_CLAIMS_STR = {c: str for c in ("id", "figure", "graph", "claim", "statistic", "verdict")}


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


def write_claims(path: PathLike, df: pd.DataFrame) -> None:
    """Write ``claims.tsv`` atomically: the columns of the module docstring, in that
    order. ``ValueError`` if a verdict is not one of :data:`VERDICTS`."""
    if "verdict" in df.columns:
        bad = sorted(set(df["verdict"]) - set(VERDICTS))
        if bad:
            raise ValueError(f"claims table: unknown verdict(s) {bad} (expected {VERDICTS})")
    _write(path, df, CLAIMS_COLUMNS, "claims table")


def read_claims(path: PathLike) -> pd.DataFrame:
    """Read ``claims.tsv``; :class:`DataError` naming the file if it is missing,
    malformed, lacks a column or has an unknown verdict."""
    df = _read(path, CLAIMS_COLUMNS, "claims table", _CLAIMS_STR)
    bad = sorted(set(df["verdict"]) - set(VERDICTS))
    if bad:
        raise DataError(f"{path}: unknown verdict(s) {bad} (expected one of {VERDICTS})")
    return df
