"""The paper's result figures (Figs. 6-9) from the run tables of a sweep.

Each ``plot_*`` function draws one figure from loaded runs (:func:`rliac.analysis.runs.
load_runs`), writes it to every output (PNG, PDF, SVG by suffix; atomically and
byte-reproducibly, :func:`rliac.plotting.save_figure`) and returns the curves it drew as
data, so that what was drawn can be checked. The matching ``*_figure`` function builds
the same figure without saving it and returns ``(figure, curves)``.

Curves are means over seeds with a band of one standard deviation (the sample standard
deviation, ``ddof=1``; 0 for a single seed). All figures share their conventions:

* a strategy keeps its colour in every figure (:data:`STRATEGY_COLORS`), a motivation
  in Fig. 9 (:data:`MOTIVATION_COLORS`);
* strategies that are not the paper's (:func:`rliac.analysis.names.is_extension`, the
  time-aware planner) are drawn dashed and labelled "(ours)";
* the y axis ends at 1.02 (errors start at 1) and starts a little below the lowest
  band, rounded down to 0.05.

Figures are built on :class:`matplotlib.figure.Figure` with the Agg canvas, under
matplotlib's default style: no pyplot, no global state changed, and a user's
``matplotlibrc`` does not change the output.
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from rliac.analysis.names import graph_label, is_extension, motivation_label, strategy_label
from rliac.analysis.runs import RunKey, error_vs_frames, error_vs_time, learner_names
from rliac.errors import DataError
from rliac.plotting import save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

PathLike = str | os.PathLike[str]
Runs = Mapping[RunKey, pd.DataFrame]

DPI = 150
WIDTH_IN = 10.5  # two panels, ~1600 px at DPI: still readable shown ~900 px wide
FONT = {"title": 12, "label": 11, "tick": 10, "legend": 10, "note": 9}
Y_TOP = 1.02

# one colour per strategy in every figure; strategies not listed get the _SPARE colours
STRATEGY_COLORS: dict[str, str] = {
    "rnd": "tab:blue",
    "iac": "tab:orange",
    "rnd_learn": "tab:green",
    "rliac_forward": "tab:purple",
    "rliac_backward": "tab:red",
    "rliac_time_aware": "tab:brown",
}
# progress is RL-IAC backward's own curve (Fig. 7): the same colour
MOTIVATION_COLORS: dict[str, str] = {
    "progress": "tab:red",
    "error": "tab:olive",
    "novelty": "tab:pink",
    "uncertainty": "tab:cyan",
}
_SPARE = ["tab:gray", "black", "tab:cyan", "tab:olive", "tab:pink"]
_ROOM_COLORS = [f"C{i}" for i in range(10)]


@dataclass(frozen=True, eq=False)
class Curve:
    """One drawn curve: ``mean`` ± ``std`` over ``n`` runs at the abscissae ``x`` (arrays
    of one length; compare them with numpy, not ``==`` on curves)."""

    x: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    n: int


# -- helpers -------------------------------------------------------------------------


def _color(table: Mapping[str, str], name: str, order: Sequence[str]) -> str:
    """``table``'s colour of ``name``; names it lacks get the spare colours in ``order``."""
    if name in table:
        return table[name]
    unknown = [s for s in order if s not in table]
    return _SPARE[unknown.index(name) % len(_SPARE)]


def _curve(x: np.ndarray, values: list[np.ndarray]) -> Curve:
    stack = np.vstack(values)
    n = stack.shape[0]
    std = stack.std(axis=0, ddof=1) if n > 1 else np.zeros(stack.shape[1])
    return Curve(x=np.asarray(x, float), mean=stack.mean(axis=0), std=std, n=n)


def time_grid(horizon_s: float, grid_s: float) -> np.ndarray:
    """``0, grid_s, 2 grid_s, ...`` up to and including ``horizon_s``."""
    if not (horizon_s > 0 and grid_s > 0):
        raise ValueError(f"horizon_s ({horizon_s}) and grid_s ({grid_s}) must be positive")
    k = int(math.floor(horizon_s / grid_s + 1e-9))
    grid = np.arange(k + 1, dtype=float) * grid_s
    if horizon_s - grid[-1] > 1e-9 * horizon_s:
        grid = np.append(grid, horizon_s)
    return grid


def _select(runs: Runs, graph: str, strategy: str, motivation: str) -> list[pd.DataFrame]:
    return [t for k, t in runs.items() if k.combo == (graph, strategy, motivation)]


def _check_horizon(runs: Runs, combo: tuple[str, str, str], horizon_s: float) -> None:
    for key, table in runs.items():
        if key.combo == combo and float(table["time_s"].iloc[-1]) < horizon_s:
            raise DataError(
                f"run {'/'.join(key.combo)}/seed{key.seed} ends at "
                f"{float(table['time_s'].iloc[-1]):g} s, before the horizon {horizon_s:g} s"
            )


def _style() -> contextlib.AbstractContextManager:
    import matplotlib.style

    return matplotlib.style.context("default")


def _new_figure(n_panels: int, height_in: float = 4.3) -> tuple[Figure, list[Axes]]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    width = WIDTH_IN if n_panels > 1 else 7.0
    fig = Figure(figsize=(width, height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, n_panels, sharey=True, squeeze=False)[0]
    return fig, list(axes)


def _draw(ax: Axes, curve: Curve, label: str, color: str, dashed: bool) -> None:
    # every band below every line, so that no band dims another curve's line
    ax.fill_between(
        curve.x,
        curve.mean - curve.std,
        curve.mean + curve.std,
        color=color,
        alpha=0.15,
        lw=0,
        zorder=1,
    )
    ax.plot(curve.x, curve.mean, color=color, ls="--" if dashed else "-", lw=1.8, label=label)


def _finish(axes: Sequence[Axes], curves: list[Curve], xlabel: str) -> None:
    lo = min(float(np.min(c.mean - c.std)) for c in curves)
    bottom = max(0.0, math.floor((lo - 0.02) * 20) / 20)
    for ax in axes:
        ax.set_ylim(bottom, Y_TOP)
        ax.set_xlabel(xlabel, fontsize=FONT["label"])
        ax.tick_params(labelsize=FONT["tick"])
        ax.grid(True, color="0.9", lw=0.8)
        ax.set_axisbelow(True)
        ax.margins(x=0.01)
    axes[0].set_ylabel("overall error (1 − F1)", fontsize=FONT["label"])


def _seeds_note(curves: list[Curve]) -> str:
    ns = sorted({c.n for c in curves})
    seeds = f"{ns[0]}" if len(ns) == 1 else f"{ns[0]}–{ns[-1]}"
    return f"mean ± 1 std over {seeds} seed{'s' if ns[-1] > 1 else ''}"


def _panel_title(i: int, graph: str) -> str:
    return f"({chr(ord('a') + i)}) {graph_label(graph)}"


# -- Fig. 6 --------------------------------------------------------------------------


def error_per_room_figure(
    runs: Runs, combo: tuple[str, str, str]
) -> tuple[Figure, dict[str, Curve]]:
    """Fig. 6 built but not saved: see :func:`plot_error_per_room`."""
    tables = _select(runs, *combo)
    if not tables:
        raise DataError(f"Fig. 6: no runs for {'/'.join(combo)} (graph/strategy/motivation)")
    rooms = [n for n in learner_names(tables[0]) if n != "corridor"]
    curves: dict[str, Curve] = {}
    skipped: list[str] = []
    for room in rooms:
        col_e, col_f = f"error_{room}", f"frames_{room}"
        if any(col_e not in t.columns or col_f not in t.columns for t in tables):
            raise DataError(f"Fig. 6: a run of {'/'.join(combo)} has no column {col_f}")
        reach = min(int(t[col_f].iloc[-1]) for t in tables)
        if reach < 1:
            skipped.append(room)
            continue
        grid = np.arange(reach + 1, dtype=float)
        values = [error_vs_frames(t, grid, column=col_e, frames=col_f) for t in tables]
        curves[room] = _curve(grid, values)
    if not curves:
        raise DataError(
            f"Fig. 6: no room learnt a frame in every run of {'/'.join(combo)} "
            f"(rooms {', '.join(rooms) or 'none'})"
        )
    with _style():
        fig, (ax,) = _new_figure(1, height_in=4.6)
        for i, (room, curve) in enumerate(curves.items()):
            _draw(ax, curve, room, _ROOM_COLORS[i % 10], dashed=False)
        _finish([ax], list(curves.values()), "frames learnt in the room")
        ax.legend(fontsize=FONT["legend"], loc="upper right", framealpha=0.9)
        ax.set_ylabel("room error (1 − F1)", fontsize=FONT["label"])
        graph, strategy, motivation = combo
        sub = (
            f"{graph_label(graph)}, {strategy_label(strategy)}, motivation "
            f"{motivation_label(motivation)}; {_seeds_note(list(curves.values()))}"
        )
        ax.set_title(f"Error per room vs frames learnt in that room\n{sub}", fontsize=FONT["title"])
        if skipped:
            ax.text(
                0.01,
                0.02,
                f"not drawn (no frame learnt in some run): {', '.join(skipped)}",
                transform=ax.transAxes,
                fontsize=FONT["note"],
                color="0.35",
            )
    return fig, curves


def plot_error_per_room(
    runs: Runs, combo: tuple[str, str, str], outputs: Sequence[PathLike]
) -> dict[str, Curve]:
    """Fig. 6: the error of each room against the frames learnt in that room.

    For the runs of ``combo`` = (graph, strategy, motivation), one line per room learner
    (not ``corridor``): x = frames learnt in the room (``frames_<room>``), y = the room's
    error (``error_<room>``), mean ± std over seeds, drawn up to the largest count every
    seed reached. Rooms some seed never learnt in are not drawn (a note says which).

    Returns ``{room: Curve}``. Raises :class:`DataError` if no run has that combo."""
    with _style():
        fig, curves = error_per_room_figure(runs, combo)
        save_figure(fig, outputs, dpi=DPI)
    return curves


# -- Figs. 7 and 9: against simulated time -------------------------------------------


def _time_panels(
    runs: Runs,
    lines: Sequence[tuple[str, str]],
    graphs: Sequence[str],
    horizon_s: float,
    grid_s: float,
    what: str,
) -> dict[str, dict[tuple[str, str], Curve]]:
    grid = time_grid(horizon_s, grid_s)
    panels: dict[str, dict[tuple[str, str], Curve]] = {}
    for graph in graphs:
        panel: dict[tuple[str, str], Curve] = {}
        for strategy, motivation in lines:
            tables = _select(runs, graph, strategy, motivation)
            if tables:
                _check_horizon(runs, (graph, strategy, motivation), horizon_s)
                panel[(strategy, motivation)] = _curve(
                    grid, [error_vs_time(t, grid) for t in tables]
                )
        if not panel:
            raise DataError(f"{what}: no runs on graph {graph!r} for {_describe(lines)}")
        panels[graph] = panel
    return panels


def _describe(lines: Sequence[tuple[str, str]]) -> str:
    strategies = list(dict.fromkeys(s for s, _ in lines))
    motivations = list(dict.fromkeys(m for _, m in lines))
    return (
        f"strateg{'y' if len(strategies) == 1 else 'ies'} {', '.join(strategies)} with "
        f"motivation{'' if len(motivations) == 1 else 's'} {', '.join(motivations)}"
    )


def _draw_panels(
    panels: dict[str, dict[tuple[str, str], Curve]],
    style: Mapping[tuple[str, str], tuple[str, str, bool]],
    xlabel: str,
    title: str,
) -> Figure:
    fig, axes = _new_figure(len(panels))
    drawn: list[Curve] = []
    for i, (ax, (graph, panel)) in enumerate(zip(axes, panels.items(), strict=True)):
        for line, curve in panel.items():
            label, color, dashed = style[line]
            _draw(ax, curve, label, color, dashed)
            drawn.append(curve)
        ax.set_title(_panel_title(i, graph), fontsize=FONT["title"])
    _finish(axes, drawn, xlabel)
    # one legend below the panels (it hides no data), every line drawn in any panel, in
    # the order asked for
    handles = {}
    for ax in axes:
        for line in ax.get_lines():
            handles.setdefault(line.get_label(), line)
    order = [label for label, _, _ in style.values() if label in handles]
    fig.legend(
        [handles[label] for label in order],
        order,
        loc="outside lower center",
        ncols=min(len(order), 6),
        fontsize=FONT["legend"],
        frameon=False,
        handlelength=3.0,  # long enough to show a dashed line as dashed
    )
    fig.suptitle(f"{title} ({_seeds_note(drawn)})", fontsize=FONT["title"])
    return fig


def _strategy_style(
    strategies: Sequence[str], motivation: str
) -> dict[tuple[str, str], tuple[str, str, bool]]:
    return {
        (s, motivation): (
            strategy_label(s),
            _color(STRATEGY_COLORS, s, strategies),
            is_extension(s),
        )
        for s in strategies
    }


def _relabel(
    panels: dict[str, dict[tuple[str, str], Curve]],
    style: Mapping[tuple[str, str], tuple[str, str, bool]],
) -> dict[str, dict[str, Curve]]:
    return {g: {style[line][0]: c for line, c in p.items()} for g, p in panels.items()}


def error_vs_time_figure(
    runs: Runs,
    strategies: Sequence[str],
    graphs: Sequence[str],
    horizon_s: float,
    grid_s: float,
    motivation: str = "progress",
) -> tuple[Figure, dict[str, dict[str, Curve]]]:
    """Fig. 7 built but not saved: see :func:`plot_error_vs_time`."""
    lines = [(s, motivation) for s in strategies]
    panels = _time_panels(runs, lines, graphs, horizon_s, grid_s, "Fig. 7")
    style = _strategy_style(strategies, motivation)
    with _style():
        fig = _draw_panels(panels, style, "simulated time (s)", "Overall error vs simulated time")
    return fig, _relabel(panels, style)


def plot_error_vs_time(
    runs: Runs,
    strategies: Sequence[str],
    graphs: Sequence[str],
    horizon_s: float,
    grid_s: float,
    outputs: Sequence[PathLike],
    motivation: str = "progress",
) -> dict[str, dict[str, Curve]]:
    """Fig. 7: the overall error against simulated time, one panel per graph.

    One line per strategy (in the order given; strategies without runs are skipped),
    mean ± std over seeds of the error sampled every ``grid_s`` seconds from 0 to
    ``horizon_s``; the panels share their y axis.

    Returns ``{graph: {strategy label: Curve}}``. Raises :class:`DataError` naming the
    graph if it has no run of any of the strategies, or naming a run that ends before
    ``horizon_s``."""
    with _style():
        fig, curves = error_vs_time_figure(runs, strategies, graphs, horizon_s, grid_s, motivation)
        save_figure(fig, outputs, dpi=DPI)
    return curves


def motivations_figure(
    runs: Runs,
    strategy: str,
    motivations: Sequence[str],
    graphs: Sequence[str],
    horizon_s: float,
    grid_s: float,
) -> tuple[Figure, dict[str, dict[str, Curve]]]:
    """Fig. 9 built but not saved: see :func:`plot_motivations`."""
    lines = [(strategy, m) for m in motivations]
    panels = _time_panels(runs, lines, graphs, horizon_s, grid_s, "Fig. 9")
    style = {
        (strategy, m): (
            motivation_label(m),
            _color(MOTIVATION_COLORS, m, motivations),
            is_extension(strategy),
        )
        for m in motivations
    }
    with _style():
        fig = _draw_panels(
            panels,
            style,
            "simulated time (s)",
            f"{strategy_label(strategy)} with several intrinsic motivations",
        )
    return fig, _relabel(panels, style)


def plot_motivations(
    runs: Runs,
    strategy: str,
    motivations: Sequence[str],
    graphs: Sequence[str],
    horizon_s: float,
    grid_s: float,
    outputs: Sequence[PathLike],
) -> dict[str, dict[str, Curve]]:
    """Fig. 9: ``strategy`` (the paper's is ``rliac_backward``) with each intrinsic
    motivation: the overall error against simulated time, one panel per graph
    ((a) short corridor, (b) long corridor), one line per motivation (skipped if it has
    no runs).

    Returns ``{graph: {motivation label: Curve}}``. Raises :class:`DataError` naming the
    strategy and graph if a graph has no run of the strategy with any motivation."""
    with _style():
        fig, curves = motivations_figure(runs, strategy, motivations, graphs, horizon_s, grid_s)
        save_figure(fig, outputs, dpi=DPI)
    return curves


# -- Fig. 8: against frames learnt ---------------------------------------------------


def error_vs_frames_figure(
    runs: Runs,
    strategies: Sequence[str],
    graphs: Sequence[str],
    motivation: str = "progress",
) -> tuple[Figure, dict[str, dict[str, Curve]]]:
    """Fig. 8 built but not saved: see :func:`plot_error_vs_frames`."""
    lines = [(s, motivation) for s in strategies]
    panels: dict[str, dict[tuple[str, str], Curve]] = {}
    for graph in graphs:
        panel: dict[tuple[str, str], Curve] = {}
        for line in lines:
            tables = _select(runs, graph, *line)
            if not tables:
                continue
            reach = min(int(t["frames"].iloc[-1]) for t in tables)
            grid = np.arange(reach + 1, dtype=float)
            panel[line] = _curve(grid, [error_vs_frames(t, grid) for t in tables])
        if not panel:
            raise DataError(f"Fig. 8: no runs on graph {graph!r} for {_describe(lines)}")
        panels[graph] = panel
    style = _strategy_style(strategies, motivation)
    with _style():
        fig = _draw_panels(panels, style, "frames learnt", "Overall error vs frames learnt")
    return fig, _relabel(panels, style)


def plot_error_vs_frames(
    runs: Runs,
    strategies: Sequence[str],
    graphs: Sequence[str],
    outputs: Sequence[PathLike],
    motivation: str = "progress",
) -> dict[str, dict[str, Curve]]:
    """Fig. 8: the runs of Fig. 7 against the number of frames learnt (displacement time
    not shown), one panel per graph.

    At each frame count the mean and std are over the seeds that learnt that many
    frames; a curve is drawn only where every seed is defined, i.e. from 0 up to the
    fewest frames any seed of the strategy learnt within its run, so no point of a
    curve averages fewer seeds than another.

    Returns ``{graph: {strategy label: Curve}}``. Raises :class:`DataError` naming the
    graph if it has no run of any of the strategies."""
    with _style():
        fig, curves = error_vs_frames_figure(runs, strategies, graphs, motivation)
        save_figure(fig, outputs, dpi=DPI)
    return curves


__all__ = [
    "Curve",
    "MOTIVATION_COLORS",
    "STRATEGY_COLORS",
    "error_per_room_figure",
    "error_vs_frames_figure",
    "error_vs_time_figure",
    "motivations_figure",
    "plot_error_per_room",
    "plot_error_vs_frames",
    "plot_error_vs_time",
    "plot_motivations",
    "time_grid",
]
