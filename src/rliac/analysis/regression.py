"""Regression values: a summary table's key numbers, with tolerances, kept under version
control and compared with a fresh run of the same configuration.

The expected file (``tests/regression/ci_summary.tsv`` for ``config/ci.yaml``) has one row
per graph x strategy x motivation with, for each checked quantity ``q`` of the summary
(:data:`CHECKED`), the expected ``q`` and its tolerance ``q_tol``. The tolerance comes from
the run-to-run spread over seeds: ``TOL_SE`` standard errors of the mean, the standard
deviation pooled over every strategy and motivation of the same graph (with 2 seeds per
row, one row's own standard deviation is too noisy to use alone), and never less than
the quantity's floor in :data:`CHECKED`. A change of a mean by more than that is a change
of behaviour, not the luck of the seeds; runs are deterministic, so an unchanged program
gives exactly the expected values.

Refresh the expected values after an intended change of behaviour::

    snakemake --cores 2 results/ci/tables/summary.tsv --configfile config/ci.yaml
    rliac regression refresh results/ci/tables/summary.tsv
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from rliac.errors import DataError
from rliac.formats.tsv import read_tsv, write_tsv

KEYS = ["graph", "strategy", "motivation"]
# checked quantity -> the smallest tolerance (same unit as the quantity)
CHECKED: dict[str, float] = {
    "auc": 0.02,  # mean error over the run
    "final_error": 0.03,
    "corridor_share": 0.05,
    "frames": 5.0,
}
TOL_SE = 2.0

DEFAULT_EXPECTED = Path("tests/regression/ci_summary.tsv")


def expected_from_summary(summary: pd.DataFrame) -> pd.DataFrame:
    """Expected values and tolerances from a summary table (:mod:`rliac.analysis.summary`)."""
    out = summary[KEYS + ["seeds"]].copy()
    n = summary["seeds"].to_numpy(float)
    for q, floor in CHECKED.items():
        var = summary[f"{q}_std"].astype(float) ** 2
        pooled = var.groupby(summary["graph"]).transform("mean").to_numpy(float)
        se = np.sqrt(pooled / n)
        out[q] = summary[f"{q}_mean"]
        out[f"{q}_tol"] = np.fmax(np.nan_to_num(TOL_SE * se, nan=floor), floor)
    return out


def write_expected(path: str | Path, expected: pd.DataFrame) -> None:
    write_tsv(expected, path, float_format="%.6g")


def read_expected(path: str | Path) -> pd.DataFrame:
    cols = KEYS + ["seeds"] + [c for q in CHECKED for c in (q, f"{q}_tol")]
    return read_tsv(path, cols, "regression table")


def compare(summary: pd.DataFrame, expected: pd.DataFrame) -> list[str]:
    """Every difference between a summary and the expected values, one line each (empty
    when everything is within tolerance)."""
    problems = []
    got = summary.set_index(KEYS)
    want = expected.set_index(KEYS)
    for key in want.index.difference(got.index):
        problems.append(f"{'/'.join(key)}: expected in the summary, missing")
    for key in got.index.difference(want.index):
        problems.append(f"{'/'.join(key)}: in the summary, not in the expected values")
    for key in want.index.intersection(got.index):
        w, g = want.loc[key], got.loc[key]
        name = "/".join(key)
        if int(g["seeds"]) != int(w["seeds"]):
            problems.append(f"{name}: {int(g['seeds'])} seeds, expected {int(w['seeds'])}")
        for q in CHECKED:
            value, ref, tol = float(g[f"{q}_mean"]), float(w[q]), float(w[f"{q}_tol"])
            if math.isnan(value) != math.isnan(ref) or abs(value - ref) > tol:
                problems.append(f"{name}: {q} = {value:.4g}, expected {ref:.4g} +- {tol:.2g}")
    return problems


def check_files(summary_path: str | Path, expected_path: str | Path) -> list[str]:
    """:func:`compare` of two files (the summary written by the workflow)."""
    from rliac.formats.result_tables import read_summary

    summary = read_summary(summary_path)
    try:
        expected = read_expected(expected_path)
    except DataError as exc:
        raise DataError(f"{exc} (make it with: rliac regression refresh {summary_path})") from None
    return compare(summary, expected)
