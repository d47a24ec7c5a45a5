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
from rliac.formats.result_tables import LEARNING_STOPS_COLUMNS, SUMMARY_COLUMNS

STOPPED_SHARE = 0.2
"""A run *stopped learning* when it spent more than this share of the horizon after its
last learn (:func:`learning_stops`)."""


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
    ``[0, horizon_s]``), ``final_error``, ``frames`` and ``distinct_frames`` (at ``horizon_s``),
    ``time_to_threshold_s`` (NaN if the error is not at most ``threshold`` by
    ``horizon_s``) and ``corridor_share`` (of ``[0, horizon_s]``)."""
    t_s = table["time_s"].to_numpy(float)
    at_end = np.array([horizon_s])
    tt_s = time_to_threshold(table, threshold)
    return {
        "auc": area_under_curve(t_s, table["error"].to_numpy(float), horizon_s),
        "final_error": float(step_values(t_s, table["error"].to_numpy(float), at_end)[0]),
        "frames": float(step_values(t_s, table["frames"].to_numpy(float), at_end)[0]),
        "distinct_frames": float(
            step_values(t_s, table["distinct_frames"].to_numpy(float), at_end)[0]
        ),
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
        for name in ("auc", "final_error", "corridor_share", "frames", "distinct_frames"):
            row[f"{name}_mean"], row[f"{name}_std"] = mean_std(col[name])
        row["time_to_threshold_mean"], row["time_to_threshold_std"] = mean_std(reached)
        rows.append(row)
    return pd.DataFrame(rows, columns=SUMMARY_COLUMNS)


def after_last_learn(table: pd.DataFrame, horizon_s: float) -> float:
    """Share of ``[0, horizon_s]`` after the run's last learn, in [0, 1] (1 if it never
    learnt): the time from the end of the last action that learnt a frame (``frames``
    grew) to the horizon, over the horizon."""
    t_s = table["time_s"].to_numpy(float)
    frames = table["frames"].to_numpy(float)
    grew = np.flatnonzero(np.diff(frames) > 0) + 1
    grew = grew[t_s[grew] <= horizon_s]
    if grew.size == 0:
        return 1.0
    return float(max(0.0, horizon_s - t_s[grew[-1]]) / horizon_s)


def learning_stops(
    runs: Mapping[RunKey, pd.DataFrame], horizon_s: float, stopped: float = STOPPED_SHARE
) -> pd.DataFrame:
    """Whether runs stop learning for good, per (graph, strategy, motivation).

    Columns (:data:`~rliac.formats.result_tables.LEARNING_STOPS_COLUMNS`): ``seeds``;
    ``stopped_runs``, the runs that spent more than ``stopped`` (a share of the horizon,
    default 0.2) after their last learn, and their share ``stopped_share``;
    ``after_last_learn_median`` and ``_max``, the share of the horizon after the last
    learn (:func:`after_last_learn`) over the seeds; ``up_share_of_moves``, the share of
    ``up`` among the moves (``up`` / ``down`` / ``left`` / ``right`` / ``stay``, with or
    without a learn after them) up to the horizon, pooled over the seeds: a fixed
    tie-break shows as a large share of ``up``.  Every run must reach ``horizon_s``.
    """
    if not horizon_s > 0:
        raise ConfigError(f"learning stops: the horizon must be > 0 s, got {horizon_s}")
    moves = ("up", "down", "left", "right", "stay")
    groups: dict[tuple[str, str, str], list[RunKey]] = defaultdict(list)
    for key in runs:
        groups[key.combo].append(key)
    rows = []
    for combo in sorted(groups):
        shares, n_up, n_moves = [], 0, 0
        for key in sorted(groups[combo]):
            table = runs[key]
            check_horizon(key, table, horizon_s)
            shares.append(after_last_learn(table, horizon_s))
            before = table["time_s"].to_numpy(float) <= horizon_s
            names = table["action"].astype(str).str.replace("+learn", "", regex=False)[before]
            n_up += int((names == "up").sum())
            n_moves += int(names.isin(moves).sum())
        v = np.array(shares)
        rows.append(
            {
                "graph": combo[0],
                "strategy": combo[1],
                "motivation": combo[2],
                "seeds": len(v),
                "stopped_runs": int((v > stopped).sum()),
                "stopped_share": float((v > stopped).mean()),
                "after_last_learn_median": float(np.median(v)),
                "after_last_learn_max": float(v.max()),
                "up_share_of_moves": n_up / n_moves if n_moves else math.nan,
            }
        )
    return pd.DataFrame(rows, columns=LEARNING_STOPS_COLUMNS)
