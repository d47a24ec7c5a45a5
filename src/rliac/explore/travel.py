"""The travel times of the runs: what each move of the navigation graph costs.

The navigation graph (:mod:`rliac.formats.graph`) carries geometric travel times: the
distance between the two regions' centroids over the robot's speed (the paper, Section
III-E; :mod:`rliac.building.graph`).  In the authors' building (``region_map.dat``, the
paper's Fig. 4) every move of a kind takes the same time.  The simulation's
``travel_times`` key says which a run uses:

``"kinds"`` (the default)
    a time per kind of move, ``move_time_s``, by default the medians of the authors'
    ``region_map.dat``: a move inside a room 8 s, through a door (room to room, room to
    corridor) 16 s, along the corridor 14 s (theirs are 12-16 s), ``stay`` 4 s.  On the
    synthetic building the geometric times are much cheaper (an in-room move takes a
    median of 3.4 s at 0.25 m/s, less than a stay), and the paper explains RL-IAC's
    advantage by the time "wasted in displacement": this is the calibration of the
    building's travel on the paper's own building.
``"distance"``
    the graph's own geometric times.

Kinds (:func:`move_kinds`): ``stay`` for ``stay`` and for every move the graph does not
allow (it is a stay); ``corridor`` between two corridor regions; ``room`` between two
regions of one room (the same learner, not the corridor); ``door`` for every other move.

Then every move's time, ``stay`` included, is multiplied by ``travel_scale`` (1: the
times as they are; the travel-cost sweep scales it).  ``learn`` is not a move: it takes
``learn_time_s`` whatever the travel.  The shortest paths of RND, IAC and RND+learn
follow the times the run uses.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from rliac.errors import ConfigError
from rliac.formats.actions import DIRECTIONS, MOVES, STAY
from rliac.formats.graph import NavigationGraph

TRAVEL_TIMES = ("kinds", "distance")
"""Values of ``simulation.travel_times`` (module docstring)."""

KINDS = ("room", "door", "corridor", "stay")
"""The kinds of move (:func:`move_kinds`)."""

AUTHORS_MOVE_TIME_S = {"room": 8.0, "door": 16.0, "corridor": 14.0, "stay": 4.0}
"""The medians of the authors' ``region_map.dat`` per kind of move, seconds (corridor:
theirs are 12-16 s)."""


def move_kinds(graph: NavigationGraph) -> np.ndarray:
    """``(S, 5)`` array of str: the kind (:data:`KINDS`) of every move of the graph.

    Raises
    ------
    ConfigError
        If a region does not say whether it is corridor (the kinds need it).
    """
    nb = graph.neighbour_array()
    corridor = [r.corridor for r in graph.regions]
    if any(c is None for c in corridor):
        bad = [r.id for r in graph.regions if r.corridor is None][:5]
        raise ConfigError(
            f"simulation.travel_times: 'kinds' needs every region to say whether it is "
            f"corridor; regions {bad} do not (use 'distance')"
        )
    learner = graph.learner_array()
    out = np.full(nb.shape, "stay", dtype=object)
    for i in range(nb.shape[0]):
        for m in range(len(DIRECTIONS)):
            j = int(nb[i, m])
            if j == i:
                continue
            if corridor[i] and corridor[j]:
                out[i, m] = "corridor"
            elif not corridor[i] and not corridor[j] and learner[i] == learner[j]:
                out[i, m] = "room"
            else:
                out[i, m] = "door"
    return out


def check_move_times(value: Any) -> dict[str, float]:
    """``simulation.move_time_s`` checked: a mapping of every kind to a positive number
    of seconds (missing kinds take the authors' value)."""
    if not isinstance(value, Mapping):
        raise ConfigError(f"simulation.move_time_s: expected a mapping of {', '.join(KINDS)}")
    unknown = sorted(str(k) for k in value if k not in KINDS)
    if unknown:
        raise ConfigError(
            f"config: unknown key 'simulation.move_time_s.{unknown[0]}' "
            f"(allowed here: {', '.join(KINDS)})"
        )
    out = dict(AUTHORS_MOVE_TIME_S)
    for k, v in value.items():
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
            raise ConfigError(f"simulation.move_time_s.{k}: must be a number > 0, got {v!r}")
        out[k] = float(v)
    return out


def travel_time_array(
    graph: NavigationGraph,
    travel_times: str = "kinds",
    move_time_s: Mapping[str, float] | None = None,
    travel_scale: float = 1.0,
) -> np.ndarray:
    """``(S, 5)`` float64: the duration (s) of every move that the runs use.

    Parameters
    ----------
    graph : NavigationGraph
    travel_times : {"kinds", "distance"}
        A time per kind of move, or the graph's own (module docstring).
    move_time_s : mapping kind -> seconds, optional
        The times of ``"kinds"`` (default :data:`AUTHORS_MOVE_TIME_S`).
    travel_scale : float
        Every move's time is multiplied by it (> 0).
    """
    if travel_times not in TRAVEL_TIMES:
        raise ConfigError(
            f"simulation.travel_times: expected one of {', '.join(TRAVEL_TIMES)}, "
            f"got {travel_times!r}"
        )
    if travel_times == "distance":
        tt = graph.travel_time_array()
    else:
        times = check_move_times(move_time_s or {})
        kinds = move_kinds(graph)
        tt = np.vectorize(times.__getitem__, otypes=[np.float64])(kinds)
    return np.asarray(tt, dtype=np.float64) * float(travel_scale)


def with_travel_times(graph: NavigationGraph, travel_time_s: np.ndarray) -> NavigationGraph:
    """A copy of ``graph`` whose moves take ``travel_time_s`` ``(S, 5)`` (moves the graph
    does not allow keep None; ``stay`` takes the array's ``stay`` column)."""
    tt = np.asarray(travel_time_s, dtype=np.float64)
    if tt.shape != (graph.n_regions(), len(MOVES)):
        raise ValueError(f"travel_time_s must have shape ({graph.n_regions()}, 5), got {tt.shape}")
    regions = []
    for i, r in enumerate(graph.regions):
        times: dict[str, float | None] = {}
        for m, d in enumerate(DIRECTIONS):
            times[d] = float(tt[i, m]) if r.neighbours.get(d) is not None else None
        times["stay"] = float(tt[i, STAY])
        regions.append(dataclasses.replace(r, travel_time_s=times))
    return dataclasses.replace(graph, regions=regions)


def median_times_by_kind(graph: NavigationGraph, travel_time_s: np.ndarray) -> dict[str, float]:
    """The median time of every kind of move of the graph (each allowed move once per
    direction it is taken; ``stay`` once per region), NaN for a kind without moves."""
    kinds = move_kinds(graph)
    nb = graph.neighbour_array()
    out = {}
    for kind in KINDS:
        if kind == "stay":
            values = travel_time_s[:, STAY]
        else:
            mask = (kinds == kind) & (nb != np.arange(len(nb))[:, None])
            mask[:, STAY] = False
            values = travel_time_s[mask]
        out[kind] = float(np.median(values)) if len(values) else math.nan
    return out


__all__ = [
    "AUTHORS_MOVE_TIME_S",
    "KINDS",
    "TRAVEL_TIMES",
    "check_move_times",
    "median_times_by_kind",
    "move_kinds",
    "travel_time_array",
    "with_travel_times",
]
