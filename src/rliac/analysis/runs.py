"""The run tables of a sweep as curves: error against simulated time or frames learnt.

A run table (:mod:`rliac.formats.runs`) has one row per action; row ``i`` gives the state
*after* action ``i`` (row 0 is the start, before any action). Every quantity of a row
holds from that row's ``time_s`` until the next row's, so a run is a right-continuous
step function of time::

    error(t) = error[i]   for time_s[i] <= t < time_s[i+1]

and the same of frames learnt. Curves are sampled on a common grid with
:func:`step_values`; areas under them are exact integrals of the step function
(:func:`area_under_curve`), not sums over the grid.

Runs are found by their path, which carries the sweep's coordinates::

    .../runs/<graph>/<strategy>/<motivation>/seed<k>.tsv

Which runs the sweep makes, and which of them each of the paper's figures reads, is
decided here once (:func:`sweep_runs`, :func:`figure_runs`), for the workflow's rules
and the ``rliac`` command alike.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from rliac import layout
from rliac.errors import DataError
from rliac.formats.runs import read_run_table

PathLike = str | os.PathLike[str]

_SEED = re.compile(r"seed(\d+)\.tsv$")


@dataclass(frozen=True, order=True)
class RunKey:
    """Where one run sits in the sweep."""

    graph: str
    strategy: str
    motivation: str
    seed: int

    @property
    def combo(self) -> tuple[str, str, str]:
        """(graph, strategy, motivation): the runs that differ only by their seed."""
        return (self.graph, self.strategy, self.motivation)


def parse_run_path(path: PathLike) -> RunKey:
    """The sweep coordinates of ``.../<graph>/<strategy>/<motivation>/seed<k>.tsv``."""
    p = Path(path)
    m = _SEED.search(p.name)
    if m is None or len(p.parts) < 4:
        raise DataError(
            f"{path}: not a run table path (expected .../<graph>/<strategy>/<motivation>/"
            "seed<k>.tsv)"
        )
    return RunKey(p.parts[-4], p.parts[-3], p.parts[-2], int(m.group(1)))


FIGURES = ("fig6", "fig7", "fig8", "fig9")
"""The paper's result figures (:data:`rliac.layout.FIGURE_STEMS`)."""


def _sweep_combos(simulation: Mapping) -> list[tuple[str, str]]:
    from rliac.config import sweep_combos

    return sweep_combos({"simulation": simulation})


def figure_combos(figure: str, simulation: Mapping, results: Mapping) -> list[tuple[str, str, str]]:
    """The (graph, strategy, motivation) combinations that ``figure`` draws, from the
    ``simulation`` and ``results`` sections: Fig. 6 the combination of
    ``results.fig6``; Figs. 7 and 8 every strategy with learning progress; Fig. 9 the
    motivation strategy with every motivation; on every graph of the sweep (Fig. 6: its
    own graph)."""
    if figure == "fig6":
        f6 = results["fig6"]
        return [(f6["graph"], f6["strategy"], f6["motivation"])]
    if figure in ("fig7", "fig8"):
        keep = [(s, m) for s, m in _sweep_combos(simulation) if m == "progress"]
    elif figure == "fig9":
        chosen = simulation["motivation_strategy"]
        keep = [(s, m) for s, m in _sweep_combos(simulation) if s == chosen]
    else:
        raise ValueError(f"unknown figure {figure!r} (one of {', '.join(FIGURES)})")
    return [(g, s, m) for g in simulation["graphs"] for s, m in keep]


def sweep_seeds(simulation: Mapping) -> range:
    """The seed numbers of the sweep of the ``simulation`` section: ``simulation.seeds``
    of them from ``simulation.first_seed`` (0 when missing)."""
    first = int(simulation.get("first_seed", 0))
    return range(first, first + int(simulation["seeds"]))


def figure_runs(figure: str, simulation: Mapping, results: Mapping) -> list[RunKey]:
    """Every run ``figure`` reads (:func:`figure_combos`, every seed of
    :func:`sweep_seeds`), in sweep order."""
    return [
        RunKey(g, s, m, k)
        for g, s, m in figure_combos(figure, simulation, results)
        for k in sweep_seeds(simulation)
    ]


def sweep_runs(simulation: Mapping) -> list[RunKey]:
    """Every run of the sweep: graphs x (strategy, motivation) pairs x seeds
    (:func:`sweep_seeds`), in order."""
    return [
        RunKey(g, s, m, k)
        for g in simulation["graphs"]
        for s, m in _sweep_combos(simulation)
        for k in sweep_seeds(simulation)
    ]


def claim_runs(config: Mapping) -> list[RunKey]:
    """Every run the claims table of the (validated) configuration ``config`` reads
    that the sweep (:func:`sweep_runs`) does not make: the further seeds of the rows
    graded on seeds of their own (``results.claim_seeds``;
    :func:`rliac.analysis.claims.claim_seed_runs`), in order. ``[]`` when there are
    none."""
    from rliac.analysis.claims import ClaimParams, claim_seed_runs

    sim = config["simulation"]
    if not (config.get("results") or {}).get("claim_seeds"):
        return []
    params = ClaimParams.from_config(sim, config["results"], config["seed"])
    return claim_seed_runs(list(sim["graphs"]), params)


def run_path(root: PathLike, key: RunKey) -> str:
    """``<root>/<graph>/<strategy>/<motivation>/seed<k>.tsv`` (:func:`parse_run_path`'s
    inverse; ``root`` is a ``runs`` folder; :func:`rliac.layout.run_path`)."""
    return str(layout.run_path(root, key.graph, key.strategy, key.motivation, key.seed))


def load_runs(paths: Iterable[PathLike]) -> dict[RunKey, pd.DataFrame]:
    """Read run tables, keyed and sorted by their sweep coordinates.

    Raises :class:`DataError` naming the file if a table is missing or malformed, or if
    two paths have the same coordinates."""
    runs: dict[RunKey, pd.DataFrame] = {}
    for path in paths:
        key = parse_run_path(path)
        if key in runs:
            raise DataError(f"{path}: a second run table for {key}")
        table = read_run_table(path)
        if len(table) == 0:
            raise DataError(f"{path}: run table has no rows")
        t = table["time_s"].to_numpy(float)
        if t[0] != 0 or np.any(np.diff(t) < 0):
            raise DataError(f"{path}: time_s must start at 0 and never decrease")
        runs[key] = table
    return dict(sorted(runs.items()))


def learner_names(table: pd.DataFrame) -> list[str]:
    """The learners of a run table, in column order (the ``frames_<name>`` columns)."""
    return [c[len("frames_") :] for c in table.columns if c.startswith("frames_")]


def step_values(x: np.ndarray, y: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Values of the right-continuous step function ``y(x)`` at ``grid``.

    ``x`` (n,) is non-decreasing; ``y[i]`` holds from ``x[i]`` until ``x[i+1]`` (where
    several rows share an ``x``, the last one wins). Grid points before ``x[0]`` get NaN.
    Returns float64 (len(grid),)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    grid = np.asarray(grid, float)
    idx = np.searchsorted(x, grid, side="right") - 1
    out = y[np.clip(idx, 0, None)]
    return np.where(idx >= 0, out, np.nan)


def area_under_curve(x: np.ndarray, y: np.ndarray, end: float) -> float:
    """Mean of the step function ``y(x)`` over ``[x[0], end]``: its exact integral
    divided by the length. The last value holds until ``end``; rows after ``end`` are
    ignored. With ``y`` the error and ``x`` the time, this is the area under the
    error-vs-time curve normalised by the horizon (1 = never learnt anything)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if end <= x[0]:
        raise ValueError(f"end {end} is not after the start {x[0]}")
    edges = np.minimum(np.append(x, end), end)
    widths = np.diff(edges)
    return float(np.sum(widths * y) / (end - x[0]))


def error_vs_time(table: pd.DataFrame, grid_s: np.ndarray, column: str = "error") -> np.ndarray:
    """``column`` (default the overall error) at the simulated times ``grid_s``."""
    return step_values(table["time_s"].to_numpy(), table[column].to_numpy(), grid_s)


def error_vs_frames(
    table: pd.DataFrame, grid: np.ndarray, column: str = "error", frames: str = "frames"
) -> np.ndarray:
    """``column`` after ``grid`` frames have been learnt (``frames`` counts them: the
    run's total, or ``frames_<learner>`` for one learner). NaN where the run never
    learnt that many frames."""
    n = table[frames].to_numpy(float)
    out = step_values(n, table[column].to_numpy(), grid)
    return np.where(np.asarray(grid, float) <= n[-1], out, np.nan)


def time_to_threshold(table: pd.DataFrame, threshold: float, column: str = "error") -> float:
    """The first simulated time (s) at which ``column`` is at most ``threshold``; NaN if
    the run never gets there."""
    hit = np.flatnonzero(table[column].to_numpy(float) <= threshold)
    return float(table["time_s"].iloc[hit[0]]) if hit.size else math.nan


def corridor_time_share(table: pd.DataFrame, end: float) -> float:
    """The share of ``[0, end]`` spent in corridor regions. The duration of action ``i``
    (from ``time_s[i-1]`` to ``time_s[i]``) counts for the region it ends in: the
    robot learns there, or travels there."""
    t = np.minimum(table["time_s"].to_numpy(float), end)
    dt = np.diff(t)
    in_corridor = table["corridor"].to_numpy()[1:] != 0
    total = t[-1] - t[0]
    return float(dt[in_corridor].sum() / total) if total > 0 else math.nan
