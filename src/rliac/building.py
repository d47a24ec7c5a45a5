"""The artificial building: navigation graphs from region tables (paper, Section IV-A).

Each room holds one video sequence, whose regions (:mod:`rliac.formats.regions`) become
the room's nodes; a corridor with nothing salient joins the rooms.  Two variants, as in
the paper (Section IV-C): ``short``, a corridor of two regions between the two rows of
rooms (Fig. 4), and ``long``, the same building with the corridor stretched along the
rows of rooms so that about half of all regions are corridor.

Building description
--------------------
A JSON-able dict (the ``building`` configuration section); every key but ``rooms`` has
a default (:data:`DEFAULTS`), unknown keys are refused::

    {"rooms": [{"sequence": "room1_1", "cell": [0, 0]},
               {"sequence": "room2_1", "cell": [1, 0]},
               {"sequence": "room3_1", "cell": [0, 1]}],
     "doors": [["room1_1", "room2_1"]],
     "room_size_m": 4.0, "fill": 0.8,
     "corridor": {"sequences": ["background_1"], "width_m": 2.0, "short_nodes": 2,
                  "long_fraction": 0.5, "long_spacing_m": 1.0},
     "speed_m_s": 0.25, "stay_distance_m": 1.0}

``rooms``
    One entry per room, in learner order: ``sequence`` (the room's region table),
    ``cell`` ``[col, row]`` its place on the grid: ``col`` = 0, 1, ... from the left,
    ``row`` 0 above the corridor or 1 below it.  Optional ``name`` (the learner's
    name; default the sequence).  Cells and sequences must be distinct.
``doors``
    ``[[sequence_a, sequence_b], ...]``: doors between rooms (any two distinct rooms;
    normally side by side in a row).  Every room also has a door to the corridor; it
    needs no entry.
``room_size_m``
    Side of a grid cell, i.e. of a room (m).
``fill``
    Fraction of the cell the room's regions may span: a room's centroids, centred on
    their mean, are shrunk (never enlarged) to fit a square of side
    ``fill * room_size_m`` centred in the cell.
``corridor.sequences``
    Sequences (region tables) supplying the corridor's frames.  Their regions with
    training frames, in sequence then region order, are dealt to the corridor nodes
    from left to right, cycling when there are more nodes than regions (so several
    corridor nodes may share one region's frames).
``corridor.width_m``
    Distance between the two rows of rooms; the corridor's centre line is at ``y = 0``.
``corridor.short_nodes``
    Number of corridor nodes of the ``short`` variant (the paper: 2).
``corridor.long_fraction``
    Fraction of corridor nodes in the ``long`` variant: ``C = round(R * f / (1 - f))``
    corridor nodes for ``R`` room nodes (0.5: as many corridor as room nodes).
``corridor.long_spacing_m``
    Minimum spacing of the ``long`` variant's corridor nodes; the columns of rooms are
    moved apart (corridor between them) until the corridor is long enough.
``speed_m_s``
    Robot speed (m/s) turning distances into travel times.
``stay_distance_m``
    Distance driven by ``stay`` (moving to another position inside the region: the
    paper picks a new random position in the region).  The default 1 m at 0.25 m/s
    gives 4 s, the authors' stay time.

Geometry and graph
------------------
Building frame: x to the right, y up (as drawn).  Cell ``[col, row]`` is centred at
``x = (col + 0.5) * pitch``, ``y = +-(width_m + room_size_m) / 2`` (row 0 above); the
``pitch`` is ``room_size_m`` (rooms side by side), and in the ``long`` variant
``max(room_size_m, (C + 1) * long_spacing_m / n_cols)``.  The ``C`` corridor nodes lie
on ``y = 0`` at ``x = W * (k + 1) / (C + 1)`` (``W = n_cols * pitch``), chained by
left/right moves.  Node ids: every room's regions (rooms in ``rooms`` order, regions in
region order), then the corridor nodes from left to right.  Learners: one per room, in
order, then one corridor learner shared by all corridor nodes (paper, Section IV-B).

Edges are made in this order, each move used at most once per node and always in
symmetric pairs (``A.right = B`` <=> ``B.left = A``):

1. the corridor chain;
2. one door per room to the corridor: an optimal assignment
   (:func:`scipy.optimize.linear_sum_assignment`) of rooms to the corridor nodes' free
   moves, costing ``distance * (1 + 2 * (1 - cos angle))`` between a room region and
   the node (the angle between the move's direction and the direction of the region),
   using the room's region with the least cost.  With more rooms than free corridor
   moves (short corridor: 2 nodes x 3 free moves = 6 rooms), the rest reach the
   corridor through other rooms (step 6, listed in ``meta["rooms_without_corridor_door"]``);
3. the doors between rooms: the closest pair of regions of the two rooms with the
   move pointing from one room's cell to the other's free on both sides (else the
   closest pair with any free symmetric pair of moves, the best-aligned first);
4. inside each room, all pairs of regions by increasing distance: ``A`` and ``B``
   are joined by the move whose 90-degree cone contains ``B - A`` (ties between
   cones go to the first move in :data:`~rliac.formats.graph.MOVES` order) when both
   sides are free -- so each region's move in a direction leads to the nearest
   region in that cone still free;
5. a room left in several pieces is joined along its closest pairs, with the
   best-aligned free pair of moves;
6. pieces of the whole building still apart are joined the same way.

Travel time of a move: the distance between the two nodes' positions divided by the
speed, rounded to 0.1 s (at least 0.1 s); ``stay`` takes ``stay_distance_m`` / speed,
rounded likewise.  Positions are rounded to 0.1 mm first.  Everything is deterministic.

The graph's ``meta`` records the layout: ``building`` (the description with defaults
filled in), ``rooms`` (per room: ``learner, name, sequence, cell, centre, rect``
``[x0, y0, x1, y1]`` and the ``scale`` applied to its centroids), ``corridor``
(``learner, nodes, rect``), ``pitch_m``, ``stay_time_s``,
``rooms_without_corridor_door`` and ``building_links_added`` (links made by step 6).
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rliac.errors import ConfigError, DataError
from rliac.formats.graph import (
    DIRECTIONS,
    MOVES,
    OPPOSITE,
    Learner,
    NavigationGraph,
    Region,
    check_frames,
)
from rliac.formats.regions import RegionTable

__all__ = ["DEFAULTS", "VARIANTS", "build_graph", "default_building", "plot_graph"]

VARIANTS = ("short", "long")

DEFAULTS: dict[str, Any] = {
    "doors": [],
    "room_size_m": 4.0,
    "fill": 0.8,
    "corridor": {
        "sequences": [],
        "width_m": 2.0,
        "short_nodes": 2,
        "long_fraction": 0.5,
        "long_spacing_m": 1.0,
    },
    "speed_m_s": 0.25,
    "stay_distance_m": 1.0,
}

_UNIT = {"up": (0.0, 1.0), "down": (0.0, -1.0), "left": (-1.0, 0.0), "right": (1.0, 0.0)}
_MIN_TIME_S = 0.1


# -- the building description ------------------------------------------------------------
def default_building(
    room_sequences: Sequence[str], corridor_sequences: Sequence[str]
) -> dict[str, Any]:
    """A building like the paper's Fig. 4: two rows of rooms, the corridor between.

    The first ``ceil(n / 2)`` rooms fill the row above the corridor from the left, the
    others the row below.  Side-by-side rooms of a row have a door between them; every
    room has a door to the corridor.  Other keys take :data:`DEFAULTS`.

    Parameters
    ----------
    room_sequences : sequence of str
        One sequence per room, in learner order.
    corridor_sequences : sequence of str
        The sequences supplying the corridor's frames.
    """
    rooms = list(room_sequences)
    top = math.ceil(len(rooms) / 2)
    cells = [[i, 0] if i < top else [i - top, 1] for i in range(len(rooms))]
    doors = []
    for a in range(len(rooms)):
        for b in range(a + 1, len(rooms)):
            if cells[a][1] == cells[b][1] and cells[b][0] == cells[a][0] + 1:
                doors.append([rooms[a], rooms[b]])
    building = copy.deepcopy(DEFAULTS)
    building["rooms"] = [{"sequence": s, "cell": c} for s, c in zip(rooms, cells, strict=True)]
    building["doors"] = doors
    building["corridor"]["sequences"] = list(corridor_sequences)
    return {k: building[k] for k in ["rooms", *DEFAULTS]}


def _num(v: Any, key: str, *, positive: bool = True, maximum: float | None = None) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ConfigError(f"building.{key}: must be a number, got {v!r}")
    if positive and v <= 0:
        raise ConfigError(f"building.{key}: must be positive, got {v!r}")
    if maximum is not None and v > maximum:
        raise ConfigError(f"building.{key}: must be at most {maximum}, got {v!r}")
    return float(v)


def _normalise(building: Mapping[str, Any]) -> dict[str, Any]:
    """Defaults filled in and every key checked; :class:`ConfigError` naming the key."""
    if not isinstance(building, Mapping):
        raise ConfigError("building: must be a mapping")
    extra = set(building) - {"rooms", *DEFAULTS}
    if extra:
        raise ConfigError(f"building: unknown key(s) {', '.join(sorted(extra))}")
    b = copy.deepcopy(DEFAULTS)
    for k, v in building.items():
        if k == "corridor":
            if not isinstance(v, Mapping):
                raise ConfigError("building.corridor: must be a mapping")
            extra = set(v) - set(DEFAULTS["corridor"])
            if extra:
                raise ConfigError(f"building.corridor: unknown key(s) {', '.join(sorted(extra))}")
            b["corridor"].update(copy.deepcopy(dict(v)))
        else:
            b[k] = copy.deepcopy(v)
    rooms = b.get("rooms")
    if not isinstance(rooms, list) or not rooms:
        raise ConfigError("building.rooms: must be a non-empty list")
    seen_seq: set[str] = set()
    seen_cell: set[tuple[int, int]] = set()
    for i, r in enumerate(rooms):
        at = f"building.rooms[{i}]"
        if not isinstance(r, Mapping):
            raise ConfigError(f"{at}: must be a mapping")
        extra = set(r) - {"sequence", "cell", "name"}
        if extra:
            raise ConfigError(f"{at}: unknown key(s) {', '.join(sorted(extra))}")
        seq = r.get("sequence")
        if not isinstance(seq, str) or not seq:
            raise ConfigError(f"{at}.sequence: must be a sequence name")
        if seq in seen_seq:
            raise ConfigError(f"{at}.sequence: {seq!r} is already a room")
        seen_seq.add(seq)
        cell = r.get("cell")
        if (
            not isinstance(cell, list | tuple)
            or len(cell) != 2
            or not all(isinstance(c, int) and not isinstance(c, bool) for c in cell)
        ):
            raise ConfigError(f"{at}.cell: must be [col, row] (integers)")
        if cell[0] < 0 or cell[1] not in (0, 1):
            raise ConfigError(
                f"{at}.cell: col must be >= 0 and row 0 (above the corridor) "
                f"or 1 (below it), got {list(cell)}"
            )
        if tuple(cell) in seen_cell:
            raise ConfigError(f"{at}.cell: {list(cell)} already holds a room")
        seen_cell.add(tuple(cell))
        name = r.get("name", seq)
        if not isinstance(name, str) or not name:
            raise ConfigError(f"{at}.name: must be a non-empty string")
        rooms[i] = {"sequence": seq, "cell": [int(cell[0]), int(cell[1])], "name": name}
    doors = b["doors"]
    if not isinstance(doors, list):
        raise ConfigError("building.doors: must be a list of [room, room] pairs")
    pairs: set[frozenset[str]] = set()
    for i, d in enumerate(doors):
        at = f"building.doors[{i}]"
        if not isinstance(d, list | tuple) or len(d) != 2:
            raise ConfigError(f"{at}: must be a pair [room, room]")
        for s in d:
            if s not in seen_seq:
                raise ConfigError(f"{at}: {s!r} is not a room of building.rooms")
        if d[0] == d[1]:
            raise ConfigError(f"{at}: a door joins two different rooms")
        if frozenset(d) in pairs:
            raise ConfigError(f"{at}: duplicate door {list(d)}")
        pairs.add(frozenset(d))
        doors[i] = [d[0], d[1]]
    for key in ("room_size_m", "speed_m_s", "stay_distance_m"):
        b[key] = _num(b[key], key)
    b["fill"] = _num(b["fill"], "fill", maximum=1.0)
    c = b["corridor"]
    seqs = c["sequences"]
    if not isinstance(seqs, list) or not all(isinstance(s, str) for s in seqs):
        raise ConfigError("building.corridor.sequences: must be a list of sequence names")
    clash = sorted(set(seqs) & seen_seq)
    if clash:
        raise ConfigError(f"building.corridor.sequences: {clash} are rooms")
    c["width_m"] = _num(c["width_m"], "corridor.width_m")
    c["long_spacing_m"] = _num(c["long_spacing_m"], "corridor.long_spacing_m")
    f = _num(c["long_fraction"], "corridor.long_fraction")
    if f >= 1:
        raise ConfigError(f"building.corridor.long_fraction: must be below 1, got {f}")
    c["long_fraction"] = f
    n = c["short_nodes"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"building.corridor.short_nodes: must be a positive integer, got {n!r}")
    return {k: b[k] for k in ["rooms", *DEFAULTS]}


# -- edge making -------------------------------------------------------------------------
def _by_alignment(v: np.ndarray) -> list[str]:
    """The four directions, best aligned with ``v`` first (ties in MOVES order)."""
    norm = float(np.hypot(v[0], v[1]))
    if norm == 0:
        return list(DIRECTIONS)
    u = v / norm
    key = {d: -round(float(u[0] * _UNIT[d][0] + u[1] * _UNIT[d][1]), 9) for d in DIRECTIONS}
    return sorted(DIRECTIONS, key=lambda d: (key[d], MOVES.index(d)))


class _Edges:
    """Symmetric move slots of the nodes being built."""

    def __init__(self, pos: np.ndarray):
        self.pos = pos
        self.nb: list[dict[str, int | None]] = [dict.fromkeys(DIRECTIONS) for _ in pos]

    def dist(self, a: int, b: int) -> float:
        return float(np.hypot(*(self.pos[b] - self.pos[a])))

    def free(self, a: int, d: str) -> bool:
        return self.nb[a][d] is None

    def link(self, a: int, b: int, directions: Sequence[str]) -> str | None:
        """Join ``a`` -> ``b`` by the first direction free on both sides (or None)."""
        if a == b or b in self.nb[a].values():
            return None
        for d in directions:
            if self.nb[a][d] is None and self.nb[b][OPPOSITE[d]] is None:
                self.nb[a][d] = b
                self.nb[b][OPPOSITE[d]] = a
                return d
        return None

    def join_components(self, nodes: Sequence[int]) -> int:
        """Join the pieces of ``nodes`` (by their links among themselves) along closest pairs.

        Returns the number of links added, -1 if the pieces cannot be joined.
        """
        nodes = list(nodes)
        members = set(nodes)
        parent = {a: a for a in nodes}

        def find(a: int) -> int:
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = parent[a]
            return a

        def union(a: int, b: int) -> None:
            ra, rb = find(a), find(b)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)

        for a in nodes:
            for b in self.nb[a].values():
                if b is not None and b in members:
                    union(a, b)
        pairs = sorted((self.dist(a, b), a, b) for i, a in enumerate(nodes) for b in nodes[i + 1 :])
        added = 0
        while len({find(a) for a in nodes}) > 1:
            for _, a, b in pairs:
                if find(a) != find(b) and self.link(a, b, _by_alignment(self.pos[b] - self.pos[a])):
                    union(a, b)
                    added += 1
                    break
            else:
                return -1
        return added


# -- build -------------------------------------------------------------------------------
def _train_regions(table: RegionTable) -> list[int]:
    f = table.frames
    return sorted(int(r) for r in f.loc[f.role == "train", "region"].unique())


def build_graph(
    tables: Mapping[str, RegionTable],
    building: Mapping[str, Any],
    variant: str,
    *,
    speed_m_s: float | None = None,
    learn_time_s: float = 1.0,
) -> NavigationGraph:
    """Build the navigation graph of ``building`` (module docstring).

    Parameters
    ----------
    tables : mapping
        ``sequence -> RegionTable`` for every room and corridor sequence.
    building : mapping
        The building description (module docstring), e.g. :func:`default_building`.
    variant : {"short", "long"}
        Corridor of ``corridor.short_nodes`` nodes, or about ``corridor.long_fraction``
        of all nodes.
    speed_m_s : float, optional
        Robot speed; default ``building["speed_m_s"]`` (0.25 m/s).
    learn_time_s : float
        Duration of the ``learn`` action, stored in the graph.

    Returns
    -------
    NavigationGraph
        Validated, every region's frames checked against ``tables``.

    Raises
    ------
    ConfigError
        A malformed building description or variant.
    DataError
        A sequence without a region table, a region without training frames, no
        corridor region with training frames, or a graph that cannot be connected.
    """
    if variant not in VARIANTS:
        raise ConfigError(f"building variant must be one of {VARIANTS}, got {variant!r}")
    b = _normalise(building)
    speed = b["speed_m_s"] if speed_m_s is None else _num(speed_m_s, "speed_m_s")
    if isinstance(learn_time_s, bool) or not isinstance(learn_time_s, int | float):
        raise ConfigError(f"learn_time_s: must be a number, got {learn_time_s!r}")
    if not (math.isfinite(learn_time_s) and learn_time_s > 0):
        raise ConfigError(f"learn_time_s: must be positive, got {learn_time_s!r}")
    learn_time_s = float(learn_time_s)
    cor = b["corridor"]
    for s in [r["sequence"] for r in b["rooms"]] + cor["sequences"]:
        if s not in tables:
            raise DataError(f"building: no region table for sequence {s!r}")

    size, fill = b["room_size_m"], b["fill"]
    rooms = b["rooms"]
    n_cols = max(r["cell"][0] for r in rooms) + 1
    room_regions = [sorted(int(v) for v in tables[r["sequence"]].centroids.region) for r in rooms]
    for r, regs in zip(rooms, room_regions, strict=True):
        if not regs:
            raise DataError(f"building: room {r['sequence']} has no regions")
    n_room_nodes = sum(len(v) for v in room_regions)
    if variant == "short":
        n_cor = cor["short_nodes"]
        pitch = size
    else:
        f = cor["long_fraction"]
        n_cor = max(cor["short_nodes"], round(n_room_nodes * f / (1 - f)))
        pitch = max(size, (n_cor + 1) * cor["long_spacing_m"] / n_cols)
    width = n_cols * pitch
    row_y = (cor["width_m"] + size) / 2

    pool = [(s, r) for s in cor["sequences"] for r in _train_regions(tables[s])]
    if not pool:
        raise DataError(
            "building: the corridor needs at least one region with training frames "
            f"(corridor.sequences = {cor['sequences']})"
        )

    # nodes
    pos: list[tuple[float, float]] = []
    learner: list[int] = []
    frames: list[tuple[str, int]] = []
    room_meta = []
    room_nodes: list[list[int]] = []
    for i, (room, regs) in enumerate(zip(rooms, room_regions, strict=True)):
        c = tables[room["sequence"]].centroids.set_index("region")
        xy = np.array([[float(c.at[r, "x_m"]), float(c.at[r, "y_m"])] for r in regs])
        off = xy - xy.mean(axis=0)
        ext = float(np.abs(off).max()) if len(off) else 0.0
        scale = min(1.0, fill * size / 2 / ext) if ext > 0 else 1.0
        col, row = room["cell"]
        centre = np.array([(col + 0.5) * pitch, row_y if row == 0 else -row_y])
        ids = []
        for r, o in zip(regs, off, strict=True):
            ids.append(len(pos))
            p = centre + scale * o
            pos.append((round(float(p[0]), 4), round(float(p[1]), 4)))
            learner.append(i)
            frames.append((room["sequence"], r))
        room_nodes.append(ids)
        room_meta.append(
            {
                "learner": i,
                "name": room["name"],
                "sequence": room["sequence"],
                "cell": list(room["cell"]),
                "centre": [round(float(centre[0]), 4), round(float(centre[1]), 4)],
                "rect": [
                    round(float(centre[0] - size / 2), 4),
                    round(float(centre[1] - size / 2), 4),
                    round(float(centre[0] + size / 2), 4),
                    round(float(centre[1] + size / 2), 4),
                ],
                "scale": round(scale, 6),
            }
        )
    cor_learner = len(rooms)
    cor_nodes = []
    for k in range(n_cor):
        cor_nodes.append(len(pos))
        pos.append((round(width * (k + 1) / (n_cor + 1), 4), 0.0))
        learner.append(cor_learner)
        frames.append(pool[k % len(pool)])
    P = np.array(pos, dtype=np.float64)
    E = _Edges(P)

    # 1. corridor chain
    for a, b2 in zip(cor_nodes, cor_nodes[1:], strict=False):
        E.link(a, b2, ["right"])

    # 2. one door per room to the corridor (optimal assignment to free corridor moves)
    from scipy.optimize import linear_sum_assignment

    slots = [(n, d) for n in cor_nodes for d in DIRECTIONS if E.free(n, d)]
    cost = np.full((len(rooms), len(slots)), np.inf)
    choice = np.full((len(rooms), len(slots)), -1, dtype=np.int64)
    for i, ids in enumerate(room_nodes):
        for j, (n, d) in enumerate(slots):
            for a in ids:
                if not E.free(a, OPPOSITE[d]):
                    continue
                v = P[a] - P[n]
                dist = float(np.hypot(*v))
                cosang = 1.0 if dist == 0 else float(v @ np.array(_UNIT[d])) / dist
                c = dist * (1 + 2 * (1 - cosang))
                if c < cost[i, j] - 1e-12:
                    cost[i, j], choice[i, j] = c, a
    unlinked: list[str] = []
    if slots:
        finite = np.where(np.isfinite(cost), cost, 1e12)
        rows_, cols_ = linear_sum_assignment(finite)
        assigned = dict(zip(rows_.tolist(), cols_.tolist(), strict=True))
    else:
        assigned = {}
    for i in range(len(rooms)):
        j = assigned.get(i)
        if j is None or not np.isfinite(cost[i, j]):
            unlinked.append(rooms[i]["sequence"])
            continue
        n, d = slots[j]
        E.link(n, int(choice[i, j]), [d])

    # 3. doors between rooms
    index = {r["sequence"]: i for i, r in enumerate(rooms)}
    for a_seq, b_seq in b["doors"]:
        ia, ib = index[a_seq], index[b_seq]
        ca = np.array(room_meta[ia]["centre"])
        cb = np.array(room_meta[ib]["centre"])
        pref = _by_alignment(cb - ca)[0]
        pairs = sorted((E.dist(x, y), x, y) for x in room_nodes[ia] for y in room_nodes[ib])
        if not any(E.link(x, y, [pref]) for _, x, y in pairs) and not any(
            E.link(x, y, _by_alignment(P[y] - P[x])) for _, x, y in pairs
        ):
            raise DataError(f"building: no free move left for the door {a_seq} - {b_seq}")

    # 4-5. inside each room
    for i, ids in enumerate(room_nodes):
        pairs = sorted((E.dist(x, y), x, y) for k, x in enumerate(ids) for y in ids[k + 1 :])
        for _, x, y in pairs:
            E.link(x, y, _by_alignment(P[y] - P[x])[:1])
        if E.join_components(ids) < 0:
            raise DataError(
                f"building: cannot connect the regions of room {rooms[i]['sequence']} "
                "with the four moves"
            )

    # 6. the whole building
    repairs = E.join_components(range(len(P)))
    if repairs < 0:
        raise DataError("building: cannot connect the building with the four moves")

    # regions
    stay = max(_MIN_TIME_S, round(b["stay_distance_m"] / speed, 1))
    regions = []
    for k in range(len(P)):
        nbs = dict(E.nb[k])
        tt: dict[str, float | None] = dict.fromkeys(MOVES)
        for d, n in nbs.items():
            if n is not None:
                tt[d] = max(_MIN_TIME_S, round(E.dist(k, n) / speed, 1))
        tt["stay"] = stay
        is_cor = learner[k] == cor_learner
        regions.append(
            Region(
                id=k,
                learner=learner[k],
                corridor=is_cor,
                centroid=pos[k],
                neighbours=nbs,
                travel_time_s=tt,
                frames=frames[k],
            )
        )
    learners = [Learner(id=i, name=r["name"], corridor=False) for i, r in enumerate(rooms)]
    learners.append(Learner(id=cor_learner, name="corridor", corridor=True))
    meta = {
        "building": b,
        "rooms": room_meta,
        "corridor": {
            "learner": cor_learner,
            "nodes": n_cor,
            "rect": [
                0.0,
                round(-cor["width_m"] / 2, 4),
                round(width, 4),
                round(cor["width_m"] / 2, 4),
            ],
        },
        "pitch_m": round(pitch, 4),
        "stay_time_s": stay,
        "rooms_without_corridor_door": unlinked,
        "building_links_added": repairs,
    }
    graph = NavigationGraph(
        regions=regions,
        learners=learners,
        variant=variant,
        speed_m_s=speed,
        meta=meta,
        learn_time_s=learn_time_s,
    )
    graph.validate()
    check_frames(graph, tables)
    return graph


# -- figure ------------------------------------------------------------------------------
def _rects(graph: NavigationGraph) -> list[tuple[str, list[float], bool]]:
    """(label, [x0, y0, x1, y1], is_corridor) of the rooms (and corridor) to draw."""
    out = []
    rooms = graph.meta.get("rooms") if isinstance(graph.meta, dict) else None
    if rooms:
        for r in rooms:
            out.append((str(r.get("name", r.get("sequence", ""))), list(r["rect"]), False))
        cor = graph.meta.get("corridor") or {}
        if "rect" in cor:
            out.append(("corridor", list(cor["rect"]), True))
        return out
    xy = np.array([r.centroid for r in graph.regions])
    span = float(np.ptp(xy, axis=0).max()) if len(xy) > 1 else 1.0
    margin = 0.05 * span + 0.1
    for lr in graph.learners:
        pts = np.array([r.centroid for r in graph.regions if r.learner == lr.id])
        if len(pts) == 0 or lr.corridor:
            continue
        lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
        out.append((lr.name, [lo[0], lo[1], hi[0], hi[1]], False))
    return out


def plot_graph(
    graph: NavigationGraph,
    path: str | os.PathLike[str],
    title: str,
    thumbnails: Mapping[int, np.ndarray] | None = None,
) -> list[Path]:
    """Draw the navigation graph like the paper's Fig. 4.

    Room regions are coloured dots (or image thumbnails), corridor regions black dots,
    rooms dashed rectangles, moves arrows (double-headed when the move back exists;
    doors between learners thicker and black), region ids next to the nodes.

    Parameters
    ----------
    graph : NavigationGraph
        Every region needs a centroid.
    path : path-like
        Output file; without a ``.png``/``.pdf`` suffix both ``<path>.png`` and
        ``<path>.pdf`` are written.
    title : str
    thumbnails : mapping, optional
        ``region id -> (H, W, 3)`` RGB array (uint8 or float in [0, 1]) drawn at the node.

    Returns
    -------
    list of Path
        The files written (atomically).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    if any(r.centroid is None for r in graph.regions):
        raise DataError("navigation graph: cannot draw regions without centroids")
    path = Path(path)
    if path.suffix.lower() in (".png", ".pdf"):
        outputs = [path]
    else:
        outputs = [path.with_name(path.name + ".png"), path.with_name(path.name + ".pdf")]

    xy = np.array([r.centroid for r in graph.regions], dtype=np.float64)
    rects = _rects(graph)
    allx = [xy[:, 0].min(), xy[:, 0].max()] + [v for _, r, _ in rects for v in (r[0], r[2])]
    ally = [xy[:, 1].min(), xy[:, 1].max()] + [v for _, r, _ in rects for v in (r[1], r[3])]
    x0, x1, y0, y1 = min(allx), max(allx), min(ally), max(ally)
    span = max(x1 - x0, y1 - y0, 1e-6)
    pad = 0.04 * span
    x0, x1, y0, y1 = x0 - pad, x1 + pad, y0 - pad * 2.5, y1 + pad * 3
    width_in = 11.0
    height_in = float(np.clip(width_in * (y1 - y0) / max(x1 - x0, 1e-6) + 0.8, 3.0, 14.0))
    fig = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_axis_off()

    for label, (rx0, ry0, rx1, ry1), is_cor in rects:
        ax.add_patch(
            Rectangle(
                (rx0, ry0),
                rx1 - rx0,
                ry1 - ry0,
                fill=is_cor,
                facecolor="0.95",
                edgecolor="0.55" if is_cor else "0.3",
                linestyle=":" if is_cor else "--",
                linewidth=1.0,
                zorder=0,
            )
        )
        if is_cor:
            ax.text(
                rx0 + 0.01 * span,
                ry1 - 0.01 * span,
                label,
                ha="left",
                va="top",
                fontsize=8,
                color="0.4",
                zorder=1,
            )
        elif (ry0 + ry1) / 2 >= 0:  # above the corridor: name above the room
            ax.text(
                (rx0 + rx1) / 2,
                ry1 + 0.006 * span,
                label,
                ha="center",
                va="bottom",
                fontsize=9,
                color="0.15",
                zorder=1,
            )
        else:
            ax.text(
                (rx0 + rx1) / 2,
                ry0 - 0.006 * span,
                label,
                ha="center",
                va="top",
                fontsize=9,
                color="0.15",
                zorder=1,
            )

    learners = graph.learner_array()
    corridor = graph.corridor_array()
    tw = 0.0  # thumbnail width (m)
    if thumbnails:
        nn = []
        for i in range(len(xy)):
            dd = np.hypot(*(xy - xy[i]).T)
            dd[i] = np.inf
            nn.append(dd.min())
        tw = float(np.median(nn)) * 0.7 if len(xy) > 1 else 0.2 * span
        tw = min(tw, 0.055 * span)

    def box(i: int) -> tuple[float, float]:
        """Half width and height of node ``i``'s thumbnail (0, 0 without one)."""
        img = None if thumbnails is None else thumbnails.get(graph.regions[i].id)
        if img is None:
            return 0.0, 0.0
        h, w = np.asarray(img).shape[:2]
        return tw / 2, tw * h / w / 2

    def clip(i: int, u: np.ndarray) -> np.ndarray:
        """Where the segment leaving node ``i`` along ``u`` leaves its thumbnail."""
        hw, hh = box(i)
        if hw == 0:
            return xy[i]
        t = min(hw / abs(u[0]) if u[0] else np.inf, hh / abs(u[1]) if u[1] else np.inf)
        return xy[i] + t * u

    cmap = [f"C{k}" for k in range(10)]
    seen: set[tuple[int, int]] = set()
    for r in graph.regions:
        for d in DIRECTIONS:
            n = r.neighbours.get(d)
            if n is None:
                continue
            key = (min(r.id, n), max(r.id, n))
            if key in seen:
                continue
            seen.add(key)
            back = graph.regions[n].neighbours.get(OPPOSITE[d]) == r.id
            door = learners[r.id] != learners[n]
            v = xy[n] - xy[r.id]
            u = v / max(float(np.hypot(*v)), 1e-12)
            start, end = clip(r.id, u), clip(n, -u)
            if float((end - start) @ u) <= 0:  # thumbnails overlap: centre to centre
                start, end = xy[r.id], xy[n]
            ax.annotate(
                "",
                xy=end,
                xytext=start,
                arrowprops={
                    "arrowstyle": "<|-|>" if back else "-|>",
                    "color": "k" if door else "0.5",
                    "lw": 1.7 if door else 1.0,
                    "shrinkA": 2 if thumbnails else 5,
                    "shrinkB": 2 if thumbnails else 5,
                    "mutation_scale": 8,
                },
                zorder=2,
            )

    for i, r in enumerate(graph.regions):
        x, y = xy[i]
        img = None if thumbnails is None else thumbnails.get(r.id)
        if img is not None:
            img = np.asarray(img)
            h, w = img.shape[:2]
            th = tw * h / w
            ax.imshow(
                img,
                extent=(x - tw / 2, x + tw / 2, y - th / 2, y + th / 2),
                zorder=3,
                interpolation="bilinear",
            )
            ax.add_patch(
                Rectangle(
                    (x - tw / 2, y - th / 2),
                    tw,
                    th,
                    fill=False,
                    edgecolor="k" if corridor[i] else cmap[learners[i] % 10],
                    linewidth=1.2,
                    zorder=4,
                )
            )
        elif corridor[i]:
            ax.plot([x], [y], "o", color="k", markersize=7, zorder=4)
        else:
            ax.plot(
                [x],
                [y],
                "o",
                color=cmap[learners[i] % 10],
                markersize=8,
                markeredgecolor="k",
                markeredgewidth=0.5,
                zorder=4,
            )
        if img is not None:
            ax.annotate(
                str(r.id),
                (x - tw / 2, y + th / 2),
                xytext=(1, -1),
                textcoords="offset points",
                ha="left",
                va="top",
                fontsize=6,
                color="0.1",
                bbox={"boxstyle": "square,pad=0.1", "fc": "w", "ec": "none", "alpha": 0.8},
                zorder=5,
            )
        else:
            ax.annotate(
                str(r.id),
                (x, y),
                xytext=(4, 4),
                textcoords="offset points",
                fontsize=7,
                color="0.1",
                zorder=5,
            )
    # re-apply limits: imshow resets them
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)

    # scale bar: 1 m
    sx, sy = x0 + pad * 0.5, y0 + pad * 0.5
    ax.plot([sx, sx + 1.0], [sy, sy], color="k", lw=2)
    ax.annotate(
        "1 m",
        (sx + 0.5, sy),
        xytext=(0, 4),
        textcoords="offset points",
        ha="center",
        va="bottom",
        fontsize=8,
    )

    handles = [
        Line2D([], [], marker="o", ls="", color="C0", markeredgecolor="k", label="room region"),
        Line2D([], [], marker="o", ls="", color="k", label="corridor region"),
        Line2D([], [], color="0.5", lw=1.0, label="move"),
        Line2D([], [], color="k", lw=1.7, label="door (between learners)"),
    ]
    ax.legend(handles=handles, loc="upper right", fontsize=8, frameon=True, ncols=4)
    n_cor = int(corridor.sum())
    sub = f"{graph.n_regions()} regions ({n_cor} corridor), {len(graph.learners)} learners"
    if graph.variant:
        sub = f"{graph.variant} corridor: " + sub
    ax.set_title(f"{title}\n{sub}", fontsize=11)
    fig.tight_layout()
    from rliac.plotting import save_figure

    # atomically, without creation dates: the same graph gives the same bytes
    save_figure(fig, outputs, dpi=150)
    return outputs
