"""Navigation graphs: the regions the robot moves between, and what each move costs.

The robot's world (paper, Section III-E) is a graph whose nodes are regions.  From a
region the robot may take one of the displacement actions :data:`MOVES` (``up``,
``down``, ``left``, ``right``, ``stay``); a move the graph does not allow is taken as
``stay``.  Moving costs the time needed to drive between the two regions' centroids;
``stay`` picks a new position inside the current region and costs that region's stay
time.  Every region belongs to one learner (one saliency model per room, one for the
corridor), which all regions of that room share.

JSON format (``navigation_graph.json``)
---------------------------------------
A UTF-8 JSON object::

    {"regions": [
       {"id": 0, "learner": 0, "corridor": false, "centroid": [1.2, 3.4],
        "neighbours": {"up": null, "down": 12, "left": null, "right": 1},
        "travel_time_s": {"up": null, "down": 16.0, "left": null, "right": 8.0,
                          "stay": 4.0},
        "frames": {"sequence": "room1_1", "region": 0}},
       ...],
     "learners": [{"id": 0, "name": "room1_1", "corridor": false}, ...],
     "variant": "short", "speed_m_s": 0.25, "learn_time_s": 1.0,
     "meta": {...}}

``regions``
    One object per region, in id order: ``id`` is the region's position in the list
    (0, 1, ...).  ``learner`` is the index of its learner in ``learners``.
    ``corridor`` is true for corridor regions (nothing salient), false for rooms,
    null if unknown.  ``centroid`` is ``[x, y]`` in metres in the building's frame
    (x to the right, y up, as drawn), or null if unknown.  ``neighbours`` maps each
    of ``up, down, left, right`` to the id of the region that move leads to, or null
    where the move is not allowed (a region never names itself).  ``travel_time_s``
    maps each of the five moves to its duration in seconds; ``stay`` is required,
    a move with a neighbour must have a positive time, and the time of a move that is
    not allowed is ignored (null or any non-negative number).  ``frames`` names the
    region table entry that supplies the region's camera frames: region ``region``
    of sequence ``sequence`` (:mod:`rliac.formats.regions`); several corridor regions
    may share the frames of one corridor-sequence region.  null if unknown.
``learners``
    One object per learner, in id order: ``id`` (its position), ``name`` and
    ``corridor`` (true, false or null).
``variant``
    The building variant (``"short"`` or ``"long"`` corridor), or null.
``speed_m_s``, ``learn_time_s``
    The robot's speed used to turn distances into travel times, and the duration of
    the ``learn`` action, or null if unknown.
``meta``
    Optional free-form JSON object (how the graph was made; the building layout used
    by :func:`rliac.building.plot_graph`).

Unknown keys are refused, so typos do not go unnoticed.  :func:`read_graph` checks the
structure and then :meth:`NavigationGraph.validate`; every error is a
:class:`~rliac.errors.DataError` naming the file and the offending region and key.

Array conventions
-----------------
Moves are indexed in :data:`~rliac.formats.actions.MOVES` order (0 up, 1 down, 2 left,
3 right, 4 stay).
:meth:`NavigationGraph.neighbour_array` gives the region each move leads to (the region
itself for ``stay`` and for moves that are not allowed) and
:meth:`NavigationGraph.travel_time_array` their durations (the stay time for ``stay``
and for moves that are not allowed), exactly the semantics of the paper: a move that is
not allowed is a ``stay``.

The authors' ``region_map.dat``
-------------------------------
The navigation graph of the authors' C++ program: one line per region, in region
order::

    # comment
    k = [up,down,left,right,stay], [t_up,t_down,t_left,t_right,t_stay], [model];

each neighbour is a region index, the region itself when the move is not allowed; each
``t`` is a travel time in seconds (the original program reads integers); ``model`` is
the learner index.  Lines starting with ``#`` are comments, blank lines are ignored.
:func:`import_region_map` requires ``k`` to count 0, 1, ... in file order (the original
program ignores ``k`` and numbers regions by line order, so the two agree on every
file it reads correctly).  Centroids, frames, learner names and corridor flags are not
in that format and come back null (learners are named ``learner<m>``).  The format has
a ``stay`` neighbour, which should be the region itself; when it is not (the authors'
own file has one such line), the import keeps ``stay`` as staying in place and records
the discrepancy in ``meta["import_notes"]``.
"""

from __future__ import annotations

import json
import logging
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rliac.atomic import write_text
from rliac.errors import DataError
from rliac.formats.actions import DIRECTIONS, MOVES, OPPOSITE

__all__ = [
    "DIRECTIONS",
    "MOVES",
    "OPPOSITE",
    "Learner",
    "NavigationGraph",
    "Region",
    "check_frames",
    "export_region_map",
    "frame_source_warnings",
    "graph_from_dict",
    "graph_to_dict",
    "import_region_map",
    "read_graph",
    "write_graph",
]

PathLike = str | os.PathLike[str]

log = logging.getLogger(__name__)

_REGION_KEYS = {"id", "learner", "corridor", "centroid", "neighbours", "travel_time_s", "frames"}
_LEARNER_KEYS = {"id", "name", "corridor"}
_GRAPH_KEYS = {"regions", "learners", "variant", "speed_m_s", "learn_time_s", "meta"}


def _no_neighbours() -> dict[str, int | None]:
    return dict.fromkeys(DIRECTIONS)


def _no_times() -> dict[str, float | None]:
    return dict.fromkeys(MOVES)


@dataclass
class Region:
    """One node of the navigation graph.

    Attributes
    ----------
    id : int
        Position of the region in :attr:`NavigationGraph.regions`.
    learner : int
        Index of the region's learner in :attr:`NavigationGraph.learners`.
    corridor : bool or None
        True for a corridor region, False for a room region, None if unknown.
    centroid : (float, float) or None
        Position in the building (m), None if unknown.
    neighbours : dict
        ``{"up", "down", "left", "right"} -> region id or None`` (not allowed).
    travel_time_s : dict
        The five :data:`MOVES` -> duration (s) or None.
    frames : (str, int) or None
        ``(sequence, region)`` of the region table supplying the frames.
    """

    id: int
    learner: int
    corridor: bool | None = None
    centroid: tuple[float, float] | None = None
    neighbours: dict[str, int | None] = field(default_factory=_no_neighbours)
    travel_time_s: dict[str, float | None] = field(default_factory=_no_times)
    frames: tuple[str, int] | None = None


@dataclass
class Learner:
    """One saliency learner, shared by the regions that name it."""

    id: int
    name: str
    corridor: bool | None = None


@dataclass
class NavigationGraph:
    """Regions, their moves and learners (see the module docstring for the conventions)."""

    regions: list[Region]
    learners: list[Learner]
    variant: str | None = None
    speed_m_s: float | None = None
    meta: dict[str, Any] = field(default_factory=dict)
    learn_time_s: float | None = None

    # -- arrays ------------------------------------------------------------------
    def n_regions(self) -> int:
        """Number of regions ``S``."""
        return len(self.regions)

    def neighbour_array(self) -> np.ndarray:
        """``(S, 5)`` int: the region each of :data:`MOVES` leads to.

        A move that is not allowed, and ``stay``, lead to the region itself.
        """
        out = np.repeat(np.arange(self.n_regions(), dtype=np.int64)[:, None], 5, axis=1)
        for i, r in enumerate(self.regions):
            for m, d in enumerate(DIRECTIONS):
                n = r.neighbours.get(d)
                if n is not None:
                    out[i, m] = n
        return out

    def travel_time_array(self) -> np.ndarray:
        """``(S, 5)`` float: the duration (s) of each of :data:`MOVES`.

        ``stay`` and moves that are not allowed take the region's stay time (NaN if
        that is unknown).
        """
        out = np.empty((self.n_regions(), 5), dtype=np.float64)
        for i, r in enumerate(self.regions):
            stay = r.travel_time_s.get("stay")
            stay = math.nan if stay is None else float(stay)
            out[i, :] = stay
            for m, d in enumerate(DIRECTIONS):
                t = r.travel_time_s.get(d)
                if r.neighbours.get(d) is not None and t is not None:
                    out[i, m] = float(t)
        return out

    def learner_array(self) -> np.ndarray:
        """``(S,)`` int: the learner of each region."""
        return np.array([r.learner for r in self.regions], dtype=np.int64)

    def corridor_array(self) -> np.ndarray:
        """``(S,)`` bool: True for corridor regions (unknown counts as False)."""
        return np.array([bool(r.corridor) for r in self.regions], dtype=bool)

    # -- shortest paths ----------------------------------------------------------
    def shortest_paths(self) -> tuple[np.ndarray, np.ndarray]:
        """Shortest travel times between all regions, and the first move of each path.

        Returns
        -------
        dist_s : (S, S) float
            ``dist_s[i, j]``: the least total travel time from region ``i`` to region
            ``j`` (0 on the diagonal, ``inf`` if ``j`` cannot be reached).
        next_hop : (S, S) int
            ``next_hop[i, j]``: the region to move to first from ``i`` on a shortest
            path to ``j`` (``i`` itself when ``i == j``, -1 if unreachable).

        Notes
        -----
        Distances come from :func:`scipy.sparse.csgraph.dijkstra` on the directed graph
        of allowed moves weighted by their travel times.  Ties are broken
        deterministically, independently of SciPy: ``next_hop[i, j]`` is the neighbour
        reached by the first move in :data:`MOVES` order (up, down, left, right) that
        starts a shortest path, i.e. with ``t(i, move) + dist_s[n, j] == dist_s[i, j]``
        (to 1e-6 s).  Following ``next_hop`` from ``i`` therefore reaches ``j`` along
        a shortest path (travel times of moves are positive in a valid graph).
        """
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import dijkstra

        s = self.n_regions()
        nb = self.neighbour_array()
        tt = self.travel_time_array()
        weights: dict[tuple[int, int], float] = {}
        for i in range(s):
            for m in range(4):
                j = int(nb[i, m])
                if j != i:
                    w = float(tt[i, m])
                    weights[(i, j)] = min(w, weights.get((i, j), math.inf))
        if weights:
            keys = sorted(weights)
            rows = np.array([k[0] for k in keys])
            cols = np.array([k[1] for k in keys])
            data = np.array([weights[k] for k in keys])
        else:
            rows = cols = np.zeros(0, dtype=np.int64)
            data = np.zeros(0)
        mat = csr_matrix((data, (rows, cols)), shape=(s, s))
        dist = np.asarray(dijkstra(mat, directed=True), dtype=np.float64)
        nxt = np.full((s, s), -1, dtype=np.int64)
        for i in range(s):
            row = nxt[i]
            reach = np.isfinite(dist[i])
            for m in range(4):
                n = int(nb[i, m])
                if n == i:
                    continue
                cand = tt[i, m] + dist[n]
                with np.errstate(invalid="ignore"):
                    ok = (row < 0) & reach & (np.abs(cand - dist[i]) <= 1e-6)
                row[ok] = n
            row[i] = i
        return dist, nxt

    # -- validation --------------------------------------------------------------
    def validate(self, *, require_frames: bool = True, source: str | None = None) -> None:
        """Refuse an unusable graph with a :class:`~rliac.errors.DataError`.

        Checks that ids count 0, 1, ...; learners exist; neighbours are in range and
        not the region itself; every move with a neighbour has a positive travel time,
        ``stay`` a non-negative one, no time is negative; every region has frames
        (unless ``require_frames`` is false); a region's corridor flag agrees with its
        learner's; and the graph is connected: every region can reach every other.

        Parameters
        ----------
        require_frames : bool
            Refuse regions without ``frames`` (graphs imported from ``region_map.dat``
            have none).
        source : str, optional
            Prefix of the error messages (e.g. the file name).
        """
        where = f"{source}: " if source else "navigation graph: "

        def fail(msg: str) -> None:
            raise DataError(where + msg)

        s = self.n_regions()
        if s == 0:
            fail("no regions")
        if not self.learners:
            fail("no learners")
        for k, lr in enumerate(self.learners):
            if lr.id != k:
                fail(f"learner at position {k} has id {lr.id} (ids must count 0, 1, ...)")
        for k, r in enumerate(self.regions):
            if r.id != k:
                fail(f"region at position {k} has id {r.id} (ids must count 0, 1, ...)")
            if not 0 <= r.learner < len(self.learners):
                fail(f"region {k}: learner {r.learner} out of range 0..{len(self.learners) - 1}")
            lc = self.learners[r.learner].corridor
            if r.corridor is not None and lc is not None and r.corridor != lc:
                fail(
                    f"region {k}: corridor={r.corridor} but its learner {r.learner} "
                    f"has corridor={lc}"
                )
            extra = set(r.neighbours) - set(DIRECTIONS)
            if extra:
                fail(f"region {k}: unknown move(s) {sorted(extra)} in neighbours")
            extra = set(r.travel_time_s) - set(MOVES)
            if extra:
                fail(f"region {k}: unknown move(s) {sorted(extra)} in travel_time_s")
            for d, t in r.travel_time_s.items():
                if t is not None and not (math.isfinite(t) and t >= 0):
                    fail(f"region {k}: travel_time_s.{d} = {t} (must be a non-negative number)")
            if r.travel_time_s.get("stay") is None:
                fail(f"region {k}: travel_time_s.stay is missing")
            for d in DIRECTIONS:
                n = r.neighbours.get(d)
                if n is None:
                    continue
                if not 0 <= n < s:
                    fail(f"region {k}: neighbours.{d} = {n} out of range 0..{s - 1}")
                if n == k:
                    fail(
                        f"region {k}: neighbours.{d} is the region itself "
                        "(use null for a move that is not allowed)"
                    )
                t = r.travel_time_s.get(d)
                if t is None:
                    fail(f"region {k}: move {d} leads to region {n} but has no travel time")
                if t <= 0:
                    fail(f"region {k}: move {d} to region {n} takes {t} s (must be positive)")
            if require_frames and r.frames is None:
                fail(f"region {k}: no frames")
        self._check_connected(fail)

    def _check_connected(self, fail) -> None:
        s = self.n_regions()
        nb = self.neighbour_array()
        forward = [[int(j) for j in set(nb[i, :4]) if j != i] for i in range(s)]
        backward: list[list[int]] = [[] for _ in range(s)]
        for i, js in enumerate(forward):
            for j in js:
                backward[j].append(i)

        def reach(adj: list[list[int]]) -> np.ndarray:
            seen = np.zeros(s, dtype=bool)
            seen[0] = True
            stack = [0]
            while stack:
                i = stack.pop()
                for j in adj[i]:
                    if not seen[j]:
                        seen[j] = True
                        stack.append(j)
            return seen

        f = reach(forward)
        if not f.all():
            k = int(np.flatnonzero(~f)[0])
            fail(f"graph is not connected: region {k} cannot be reached from region 0")
        b = reach(backward)
        if not b.all():
            k = int(np.flatnonzero(~b)[0])
            fail(f"graph is not connected: region 0 cannot be reached from region {k}")


def _learner_sequences(graph: NavigationGraph) -> dict[int, str]:
    """learner id -> the sequence whose frames its regions should use, where known:
    from the building layout in ``meta["rooms"]``, else a room learner named after a
    sequence that some region's frames come from."""
    out: dict[int, str] = {}
    rooms = graph.meta.get("rooms") if isinstance(graph.meta, dict) else None
    if isinstance(rooms, list):
        for room in rooms:
            if isinstance(room, dict) and _is_int(room.get("learner")):
                if isinstance(room.get("sequence"), str):
                    out[room["learner"]] = room["sequence"]
    used = {r.frames[0] for r in graph.regions if r.frames is not None}
    for lr in graph.learners:
        if lr.id not in out and lr.corridor is not True and lr.name in used:
            out[lr.id] = lr.name
    return out


def _corridor_sequences(graph: NavigationGraph, own: Mapping[int, str]) -> set[str]:
    """The sequences that supply corridor frames: those of ``meta["building"]``, else
    those that corridor regions take their frames from (but the rooms' own, ``own``)."""
    meta = graph.meta if isinstance(graph.meta, dict) else {}
    building = meta.get("building")
    corridor = building.get("corridor") if isinstance(building, dict) else None
    if isinstance(corridor, dict) and isinstance(corridor.get("sequences"), list):
        return {s for s in corridor["sequences"] if isinstance(s, str)}
    used = {r.frames[0] for r in graph.regions if r.frames is not None and r.corridor}
    return used - set(own.values())


def frame_source_warnings(graph: NavigationGraph, source: str | None = None) -> list[str]:
    """Regions whose frames come from another learner's sequence, logged as warnings.

    A room region whose frames come from a corridor sequence, a region whose frames
    come from a sequence other than its learner's (a region given another room's
    learner), and a corridor region whose frames come from a room's sequence are
    allowed (the graph is still valid) but almost certainly a mistake.  Each is
    logged as a warning; the messages are returned (e.g. to be counted).
    """
    where = f"{source}: " if source else "navigation graph: "
    own = _learner_sequences(graph)
    corridor_seqs = _corridor_sequences(graph, own)
    room_seqs = {seq: lid for lid, seq in own.items()}
    out = []
    for r in graph.regions:
        if r.frames is None or not 0 <= r.learner < len(graph.learners):
            continue
        seq = r.frames[0]
        learner = graph.learners[r.learner]
        is_corridor = bool(r.corridor) or learner.corridor is True
        if not is_corridor and seq in corridor_seqs:
            msg = (
                f"room region {r.id} (learner {learner.name!r}) takes its frames from "
                f"{seq!r}, a corridor sequence"
            )
        elif not is_corridor and r.learner in own and seq != own[r.learner]:
            msg = (
                f"region {r.id} belongs to learner {learner.name!r} (sequence "
                f"{own[r.learner]!r}) but takes its frames from {seq!r}"
                + (
                    f", the sequence of learner {graph.learners[room_seqs[seq]].name!r}"
                    if seq in room_seqs
                    else ""
                )
            )
        elif is_corridor and seq in room_seqs:
            msg = (
                f"corridor region {r.id} takes its frames from {seq!r}, the sequence of "
                f"room learner {graph.learners[room_seqs[seq]].name!r}"
            )
        else:
            continue
        out.append(where + msg)
        log.warning("%s%s", where, msg)
    return out


def check_frames(graph: NavigationGraph, tables: Mapping[str, Any]) -> list[str]:
    """Refuse a region whose frames have no training frames in the region tables.

    Parameters
    ----------
    graph : NavigationGraph
    tables : mapping
        ``sequence -> RegionTable`` (:class:`rliac.formats.regions.RegionTable`).

    Returns
    -------
    list of str
        The warnings of :func:`frame_source_warnings` (also logged).

    Raises
    ------
    DataError
        Naming the first region with no frames, with frames from a sequence that has
        no region table, or whose ``(sequence, region)`` has no ``train`` frame.
    """
    for r in graph.regions:
        if r.frames is None:
            raise DataError(f"navigation graph: region {r.id} has no frames")
        seq, reg = r.frames
        if seq not in tables:
            raise DataError(
                f"navigation graph: region {r.id} takes its frames from sequence {seq!r}, "
                "which has no region table"
            )
        if not tables[seq].train_frames(reg):
            raise DataError(
                f"navigation graph: region {r.id} takes its frames from region {reg} of "
                f"{seq}, which has no training frames"
            )
    return frame_source_warnings(graph)


# -- JSON ------------------------------------------------------------------------------
def graph_to_dict(graph: NavigationGraph) -> dict[str, Any]:
    """The JSON object of ``graph`` (module docstring)."""
    regions = []
    for r in graph.regions:
        regions.append(
            {
                "id": r.id,
                "learner": r.learner,
                "corridor": r.corridor,
                "centroid": None if r.centroid is None else [float(v) for v in r.centroid],
                "neighbours": {d: r.neighbours.get(d) for d in DIRECTIONS},
                "travel_time_s": {
                    m: None if r.travel_time_s.get(m) is None else float(r.travel_time_s[m])
                    for m in MOVES
                },
                "frames": None
                if r.frames is None
                else {"sequence": r.frames[0], "region": int(r.frames[1])},
            }
        )
    return {
        "regions": regions,
        "learners": [
            {"id": lr.id, "name": lr.name, "corridor": lr.corridor} for lr in graph.learners
        ],
        "variant": graph.variant,
        "speed_m_s": graph.speed_m_s,
        "learn_time_s": graph.learn_time_s,
        "meta": graph.meta,
    }


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def graph_from_dict(obj: Any, source: str = "navigation graph") -> NavigationGraph:
    """Parse the JSON object of a graph; :class:`DataError` naming the bad key.

    Only the structure is checked here; call :meth:`NavigationGraph.validate` for the
    rest.
    """

    def fail(msg: str) -> None:
        raise DataError(f"{source}: {msg}")

    if not isinstance(obj, dict):
        fail("not a JSON object")
    extra = set(obj) - _GRAPH_KEYS
    if extra:
        fail(f"unknown key(s) {sorted(extra)}")
    for key in ("regions", "learners"):
        if not isinstance(obj.get(key), list):
            fail(f"'{key}' must be a list")
    for key in ("speed_m_s", "learn_time_s"):
        v = obj.get(key)
        if v is not None and not _is_num(v):
            fail(f"'{key}' must be a number or null")
    variant = obj.get("variant")
    if variant is not None and not isinstance(variant, str):
        fail("'variant' must be a string or null")
    meta = obj.get("meta") or {}
    if not isinstance(meta, dict):
        fail("'meta' must be an object")

    learners = []
    for k, lo in enumerate(obj["learners"]):
        at = f"learners[{k}]"
        if not isinstance(lo, dict):
            fail(f"{at} must be an object")
        extra = set(lo) - _LEARNER_KEYS
        if extra:
            fail(f"{at}: unknown key(s) {sorted(extra)}")
        if not _is_int(lo.get("id")):
            fail(f"{at}.id must be an integer")
        if not isinstance(lo.get("name"), str):
            fail(f"{at}.name must be a string")
        c = lo.get("corridor")
        if c is not None and not isinstance(c, bool):
            fail(f"{at}.corridor must be true, false or null")
        learners.append(Learner(id=lo["id"], name=lo["name"], corridor=c))

    regions = []
    for k, ro in enumerate(obj["regions"]):
        at = f"region {k}"
        if not isinstance(ro, dict):
            fail(f"{at}: must be an object")
        extra = set(ro) - _REGION_KEYS
        if extra:
            fail(f"{at}: unknown key(s) {sorted(extra)}")
        for key in ("id", "learner"):
            if not _is_int(ro.get(key)):
                fail(f"{at}: '{key}' must be an integer")
        c = ro.get("corridor")
        if c is not None and not isinstance(c, bool):
            fail(f"{at}: 'corridor' must be true, false or null")
        cen = ro.get("centroid")
        if cen is not None:
            if not (isinstance(cen, list) and len(cen) == 2 and all(_is_num(v) for v in cen)):
                fail(f"{at}: 'centroid' must be [x, y] or null")
            cen = (float(cen[0]), float(cen[1]))
        nbo = ro.get("neighbours")
        if not isinstance(nbo, dict):
            fail(f"{at}: 'neighbours' must be an object")
        extra = set(nbo) - set(DIRECTIONS)
        if extra:
            fail(f"{at}: neighbours: unknown move(s) {sorted(extra)}")
        neighbours: dict[str, int | None] = {}
        for d in DIRECTIONS:
            v = nbo.get(d)
            if v is not None and not _is_int(v):
                fail(f"{at}: neighbours.{d} must be a region id or null")
            neighbours[d] = v
        tto = ro.get("travel_time_s")
        if not isinstance(tto, dict):
            fail(f"{at}: 'travel_time_s' must be an object")
        extra = set(tto) - set(MOVES)
        if extra:
            fail(f"{at}: travel_time_s: unknown move(s) {sorted(extra)}")
        times: dict[str, float | None] = {}
        for m in MOVES:
            v = tto.get(m)
            if v is not None and not _is_num(v):
                fail(f"{at}: travel_time_s.{m} must be a number or null")
            times[m] = None if v is None else float(v)
        fr = ro.get("frames")
        if fr is not None:
            if not (
                isinstance(fr, dict)
                and set(fr) == {"sequence", "region"}
                and isinstance(fr["sequence"], str)
                and _is_int(fr["region"])
            ):
                fail(f'{at}: \'frames\' must be {{"sequence": str, "region": int}} or null')
            fr = (fr["sequence"], fr["region"])
        regions.append(
            Region(
                id=ro["id"],
                learner=ro["learner"],
                corridor=c,
                centroid=cen,
                neighbours=neighbours,
                travel_time_s=times,
                frames=fr,
            )
        )
    return NavigationGraph(
        regions=regions,
        learners=learners,
        variant=variant,
        speed_m_s=None if obj.get("speed_m_s") is None else float(obj["speed_m_s"]),
        meta=meta,
        learn_time_s=None if obj.get("learn_time_s") is None else float(obj["learn_time_s"]),
    )


def write_graph(path: PathLike, graph: NavigationGraph) -> None:
    """Write ``graph`` as JSON (atomically) after validating it (frames not required)."""
    graph.validate(require_frames=False)
    text = json.dumps(graph_to_dict(graph), indent=1, allow_nan=False)
    write_text(path, text + "\n")


def read_graph(path: PathLike, *, require_frames: bool = True) -> NavigationGraph:
    """Read and validate a JSON navigation graph.

    Parameters
    ----------
    path : path-like
    require_frames : bool
        Refuse regions without frames (default), see :meth:`NavigationGraph.validate`.

    Regions whose frames come from another learner's sequence are logged as warnings
    (:func:`frame_source_warnings`).

    Raises
    ------
    DataError
        Naming the file, and the region and key, for any malformed content.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataError(f"navigation graph not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read navigation graph: {exc}") from None
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"{path}: not JSON: {exc}") from None
    graph = graph_from_dict(obj, source=str(path))
    graph.validate(require_frames=require_frames, source=str(path))
    frame_source_warnings(graph, source=str(path))
    return graph


# -- region_map.dat --------------------------------------------------------------------
_NUM = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_LINE = re.compile(r"^\s*(\d+)\s*=\s*\[([^\]]*)\]\s*,\s*\[([^\]]*)\]\s*,\s*\[([^\]]*)\]\s*;\s*$")


def _numbers(text: str, what: str, n: int, fail, integer: bool) -> list:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != n:
        fail(f"{what} must have {n} value(s), found {len(parts)}")
    out = []
    for p in parts:
        if integer:
            if not re.fullmatch(r"\d+", p):
                fail(f"{what}: {p!r} is not a non-negative integer")
            out.append(int(p))
        else:
            if not re.fullmatch(_NUM, p):
                fail(f"{what}: {p!r} is not a number")
            out.append(float(p))
    return out


def import_region_map(path: PathLike) -> NavigationGraph:
    """Read the authors' ``region_map.dat`` (module docstring).

    A move pointing to the region itself becomes not allowed (null); centroids, frames
    and corridor flags are unknown (null).  The graph is validated without requiring
    frames.

    Raises
    ------
    DataError
        ``<file>:<line>: ...`` for a malformed line; ``<file>: ...`` for a graph that
        is not valid (e.g. disconnected).
    """
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise DataError(f"region map not found: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read region map: {exc}") from None

    rows: list[tuple[int, list[int], list[float], int]] = []
    for lineno, line in enumerate(lines, start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue

        def fail(msg: str, lineno: int = lineno) -> None:
            raise DataError(f"{path}:{lineno}: {msg}")

        m = _LINE.match(line)
        if not m:
            fail(
                "expected 'k = [up,down,left,right,stay], [t_up,t_down,t_left,t_right,"
                f"t_stay], [model];', got {stripped!r}"
            )
        k = int(m.group(1))
        if k != len(rows):
            fail(f"region index {k} out of order (expected {len(rows)})")
        nbs = _numbers(m.group(2), "neighbours", 5, fail, integer=True)
        times = _numbers(m.group(3), "travel times", 5, fail, integer=False)
        (model,) = _numbers(m.group(4), "model", 1, fail, integer=True)
        rows.append((lineno, nbs, times, model))
    if not rows:
        raise DataError(f"{path}: no regions")

    s = len(rows)
    notes: list[str] = []
    regions = []
    for k, (lineno, nbs, times, model) in enumerate(rows):
        for d, n in zip(MOVES, nbs, strict=True):
            if n >= s:
                raise DataError(f"{path}:{lineno}: neighbour {d} = {n} out of range 0..{s - 1}")
        if nbs[4] != k:
            notes.append(
                f"line {lineno}: the stay move of region {k} points to region "
                f"{nbs[4]}; stay is kept as staying in region {k}"
            )
        neighbours = {d: (None if n == k else n) for d, n in zip(DIRECTIONS, nbs, strict=False)}
        tt: dict[str, float | None] = {
            d: (None if neighbours[d] is None else t)
            for d, t in zip(DIRECTIONS, times, strict=False)
        }
        tt["stay"] = times[4]
        regions.append(
            Region(
                id=k,
                learner=model,
                corridor=None,
                centroid=None,
                neighbours=neighbours,
                travel_time_s=tt,
                frames=None,
            )
        )
    n_learners = max(r.learner for r in regions) + 1
    learners = [Learner(id=m, name=f"learner{m}", corridor=None) for m in range(n_learners)]
    meta: dict[str, Any] = {"source": path.name}
    if notes:
        meta["import_notes"] = notes
    graph = NavigationGraph(regions=regions, learners=learners, meta=meta)
    graph.validate(require_frames=False, source=str(path))
    return graph


def _fmt_time(t: float) -> str:
    s = repr(float(t))
    return s[:-2] if s.endswith(".0") else s


def export_region_map(graph: NavigationGraph, path: PathLike) -> None:
    """Write ``graph`` as the authors' ``region_map.dat`` (atomically).

    Not-allowed moves point to the region itself and take the stay time.  Times are
    written exactly (integers without a decimal point; the original program reads
    integers only).  Learner names are written as comments.
    """
    graph.validate(require_frames=False)
    nb = graph.neighbour_array()
    tt = graph.travel_time_array()
    out = [
        "# region = [up, down, left, right, stay], [t_up, t_down, t_left, t_right, t_stay], "
        "[model];"
    ]
    if graph.variant:
        out.append(f"# variant: {graph.variant}")
    for lr in graph.learners:
        kind = {True: "corridor", False: "room", None: "unknown"}[lr.corridor]
        out.append(f"# model {lr.id}: {lr.name} ({kind})")
    for k in range(graph.n_regions()):
        ns = ",".join(str(int(v)) for v in nb[k])
        ts = ",".join(_fmt_time(v) for v in tt[k])
        out.append(f"{k} = [{ns}], [{ts}], [{graph.regions[k].learner}];")
    write_text(path, "\n".join(out) + "\n")
