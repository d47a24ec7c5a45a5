"""The summary table of a sweep: per (graph, strategy, motivation), statistics over seeds.

Every statistic is of the run up to the horizon ``horizon_s`` (the simulated time
budget): a run is a step function of time (:mod:`rliac.analysis.runs`), and its last
action may end after the horizon; what happens after ``horizon_s`` is ignored. The
columns, their units and meaning are documented in :mod:`rliac.formats.result_tables`.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from rliac.analysis.runs import (
    RunKey,
    area_under_curve,
    corridor_time_share,
    step_values,
    time_to_threshold,
)
from rliac.errors import ConfigError, DataError
from rliac.formats.result_tables import SUMMARY_COLUMNS


def mean_std(values: Sequence[float] | np.ndarray) -> tuple[float, float]:
    """Mean and sample standard deviation (``ddof = 1``) of ``values`` (n,); the std is
    NaN with fewer than two values, both are NaN with none."""
    v = np.asarray(values, float)
    if v.size == 0:
        return math.nan, math.nan
    mean = float(np.mean(v))
    return mean, float(np.std(v, ddof=1)) if v.size > 1 else math.nan


def check_horizon(key: RunKey, table: pd.DataFrame, horizon_s: float) -> None:
    """:class:`DataError` if the run ``key`` ends before ``horizon_s`` (its values at the
    horizon would be made up)."""
    end_s = float(table["time_s"].iloc[-1])
    if end_s < horizon_s:
        raise DataError(
            f"run {'/'.join(key.combo)} seed {key.seed} ends at {end_s:g} s, before the "
            f"horizon of {horizon_s:g} s"
        )


def run_statistics(table: pd.DataFrame, horizon_s: float, threshold: float) -> dict[str, float]:
    """The per-run statistics of the summary: ``auc`` (time-averaged error over
    ``[0, horizon_s]``), ``final_error`` and ``frames`` (at ``horizon_s``),
    ``time_to_threshold_s`` (NaN if the error is not at most ``threshold`` by
    ``horizon_s``) and ``corridor_share`` (of ``[0, horizon_s]``)."""
    t_s = table["time_s"].to_numpy(float)
    at_end = np.array([horizon_s])
    tt_s = time_to_threshold(table, threshold)
    return {
        "auc": area_under_curve(t_s, table["error"].to_numpy(float), horizon_s),
        "final_error": float(step_values(t_s, table["error"].to_numpy(float), at_end)[0]),
        "frames": float(step_values(t_s, table["frames"].to_numpy(float), at_end)[0]),
        "time_to_threshold_s": tt_s if tt_s <= horizon_s else math.nan,
        "corridor_share": corridor_time_share(table, horizon_s),
    }


def summarize(
    runs: Mapping[RunKey, pd.DataFrame], horizon_s: float, thresholds: Mapping[str, float]
) -> pd.DataFrame:
    """One row per (graph, strategy, motivation) of ``runs``, sorted by those; the columns
    of :data:`rliac.formats.result_tables.SUMMARY_COLUMNS`.

    ``horizon_s``: the time (s) up to which runs are summarised; every run must reach it
    (:class:`DataError` otherwise). ``thresholds``: the error threshold of each graph
    (dimensionless); :class:`ConfigError` if a graph of ``runs`` has none."""
    if not horizon_s > 0:
        raise ConfigError(f"summary: the horizon must be > 0 s, got {horizon_s}")
    missing = sorted({k.graph for k in runs} - set(thresholds))
    if missing:
        raise ConfigError(
            f"results.error_threshold: no error threshold for graph(s) {', '.join(missing)} "
            f"(thresholds given for: {', '.join(sorted(thresholds)) or 'none'})"
        )
    groups: dict[tuple[str, str, str], list[RunKey]] = defaultdict(list)
    for key in runs:
        groups[key.combo].append(key)
    rows = []
    for combo in sorted(groups):
        threshold = float(thresholds[combo[0]])
        stats = []
        for key in sorted(groups[combo]):
            check_horizon(key, runs[key], horizon_s)
            stats.append(run_statistics(runs[key], horizon_s, threshold))
        col = {name: np.array([s[name] for s in stats]) for name in stats[0]}
        tt_s = col["time_to_threshold_s"]
        reached = tt_s[~np.isnan(tt_s)]
        row = {
            "graph": combo[0],
            "strategy": combo[1],
            "motivation": combo[2],
            "seeds": len(stats),
            "error_threshold": threshold,
            "threshold_reached": int(reached.size),
        }
        for name in ("auc", "final_error", "corridor_share", "frames"):
            row[f"{name}_mean"], row[f"{name}_std"] = mean_std(col[name])
        row["time_to_threshold_mean"], row["time_to_threshold_std"] = mean_std(reached)
        rows.append(row)
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)
