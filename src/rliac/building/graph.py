"""Navigation graphs from region tables and a building description (paper, Section IV-A;
:mod:`rliac.building` describes the description).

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
   cones go to the first move in :data:`~rliac.formats.actions.MOVES` order) when both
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

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rliac.building.spec import VARIANTS, normalise, number
from rliac.errors import ConfigError, DataError
from rliac.formats.actions import DIRECTIONS, MOVES, OPPOSITE
from rliac.formats.graph import Learner, NavigationGraph, Region, check_frames
from rliac.formats.regions import RegionTable

_UNIT = {"up": (0.0, 1.0), "down": (0.0, -1.0), "left": (-1.0, 0.0), "right": (1.0, 0.0)}
_MIN_TIME_S = 0.1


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


@dataclass
class _Layout:
    """Where the nodes of a building lie, before any edge."""

    pitch: float  # grid spacing of the columns of rooms
    width: float  # length of the building
    n_cor: int  # corridor nodes
    pos: list[tuple[float, float]] = field(default_factory=list)
    learner: list[int] = field(default_factory=list)
    frames: list[tuple[str, int]] = field(default_factory=list)
    room_meta: list[dict[str, Any]] = field(default_factory=list)
    room_nodes: list[list[int]] = field(default_factory=list)
    cor_nodes: list[int] = field(default_factory=list)


def _layout(b: dict[str, Any], tables: Mapping[str, RegionTable], variant: str) -> _Layout:
    """The grid of the building's ``variant`` and every node on it: each room's
    regions, their centroids shrunk to fit its cell, then the corridor nodes."""
    cor = b["corridor"]
    for s in [r["sequence"] for r in b["rooms"]] + cor["sequences"]:
        if s not in tables:
            raise DataError(f"building: no region table for sequence {s!r}")
    size, rooms = b["room_size_m"], b["rooms"]
    n_cols = max(r["cell"][0] for r in rooms) + 1
    room_regions = [sorted(int(v) for v in tables[r["sequence"]].centroids.region) for r in rooms]
    for r, regs in zip(rooms, room_regions, strict=True):
        if not regs:
            raise DataError(f"building: room {r['sequence']} has no regions")
    n_room_nodes = sum(len(v) for v in room_regions)
    if variant == "short":
        n_cor, pitch = cor["short_nodes"], size
    else:
        f = cor["long_fraction"]
        n_cor = max(cor["short_nodes"], round(n_room_nodes * f / (1 - f)))
        pitch = max(size, (n_cor + 1) * cor["long_spacing_m"] / n_cols)
    pool = [(s, r) for s in cor["sequences"] for r in _train_regions(tables[s])]
    if not pool:
        raise DataError(
            "building: the corridor needs at least one region with training frames "
            f"(corridor.sequences = {cor['sequences']})"
        )
    out = _Layout(pitch=pitch, width=n_cols * pitch, n_cor=n_cor)
    row_y = (cor["width_m"] + size) / 2
    for i, (room, regs) in enumerate(zip(rooms, room_regions, strict=True)):
        _place_room(out, i, room, regs, tables, size, b["fill"], row_y)
    for k in range(n_cor):
        out.cor_nodes.append(len(out.pos))
        out.pos.append((round(out.width * (k + 1) / (n_cor + 1), 4), 0.0))
        out.learner.append(len(rooms))
        out.frames.append(pool[k % len(pool)])
    return out


def _place_room(
    out: _Layout,
    i: int,
    room: dict[str, Any],
    regs: list[int],
    tables: Mapping[str, RegionTable],
    size: float,
    fill: float,
    row_y: float,
) -> None:
    """Add room ``i``'s regions to ``out``: its centroids, centred on their mean and
    shrunk (never enlarged) to a square of side ``fill * size`` in its cell."""
    c = tables[room["sequence"]].centroids.set_index("region")
    xy = np.array([[float(c.at[r, "x_m"]), float(c.at[r, "y_m"])] for r in regs])
    off = xy - xy.mean(axis=0)
    ext = float(np.abs(off).max()) if len(off) else 0.0
    scale = min(1.0, fill * size / 2 / ext) if ext > 0 else 1.0
    col, row = room["cell"]
    centre = np.array([(col + 0.5) * out.pitch, row_y if row == 0 else -row_y])
    ids = []
    for r, o in zip(regs, off, strict=True):
        ids.append(len(out.pos))
        p = centre + scale * o
        out.pos.append((round(float(p[0]), 4), round(float(p[1]), 4)))
        out.learner.append(i)
        out.frames.append((room["sequence"], r))
    out.room_nodes.append(ids)
    out.room_meta.append(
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


def _corridor_doors(E: _Edges, lay: _Layout, rooms: list[dict[str, Any]]) -> list[str]:
    """Step 2: one door per room to the corridor, an optimal assignment of rooms to the
    corridor nodes' free moves; returns the rooms left without one."""
    from scipy.optimize import linear_sum_assignment

    P = E.pos
    slots = [(n, d) for n in lay.cor_nodes for d in DIRECTIONS if E.free(n, d)]
    cost = np.full((len(rooms), len(slots)), np.inf)
    choice = np.full((len(rooms), len(slots)), -1, dtype=np.int64)
    for i, ids in enumerate(lay.room_nodes):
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
    return unlinked


def _room_doors(E: _Edges, lay: _Layout, b: dict[str, Any]) -> None:
    """Step 3: the doors between rooms, along the move from one cell to the other if
    free on both sides, else the closest pair with any free symmetric pair of moves."""
    P = E.pos
    index = {r["sequence"]: i for i, r in enumerate(b["rooms"])}
    for a_seq, b_seq in b["doors"]:
        ia, ib = index[a_seq], index[b_seq]
        ca = np.array(lay.room_meta[ia]["centre"])
        cb = np.array(lay.room_meta[ib]["centre"])
        pref = _by_alignment(cb - ca)[0]
        nodes_a, nodes_b = lay.room_nodes[ia], lay.room_nodes[ib]
        pairs = sorted((E.dist(x, y), x, y) for x in nodes_a for y in nodes_b)
        if not any(E.link(x, y, [pref]) for _, x, y in pairs) and not any(
            E.link(x, y, _by_alignment(P[y] - P[x])) for _, x, y in pairs
        ):
            raise DataError(f"building: no free move left for the door {a_seq} - {b_seq}")


def _inside_rooms(E: _Edges, lay: _Layout, rooms: list[dict[str, Any]]) -> None:
    """Steps 4-5: inside each room, pairs of regions by increasing distance, then the
    room's pieces joined."""
    P = E.pos
    for i, ids in enumerate(lay.room_nodes):
        pairs = sorted((E.dist(x, y), x, y) for k, x in enumerate(ids) for y in ids[k + 1 :])
        for _, x, y in pairs:
            E.link(x, y, _by_alignment(P[y] - P[x])[:1])
        if E.join_components(ids) < 0:
            raise DataError(
                f"building: cannot connect the regions of room {rooms[i]['sequence']} "
                "with the four moves"
            )


def _regions(E: _Edges, lay: _Layout, speed: float, stay: float, cor_learner: int):
    """The graph's regions: every node with its moves and their travel times."""
    regions = []
    for k in range(len(E.pos)):
        nbs = dict(E.nb[k])
        tt: dict[str, float | None] = dict.fromkeys(MOVES)
        for d, n in nbs.items():
            if n is not None:
                tt[d] = max(_MIN_TIME_S, round(E.dist(k, n) / speed, 1))
        tt["stay"] = stay
        regions.append(
            Region(
                id=k,
                learner=lay.learner[k],
                corridor=lay.learner[k] == cor_learner,
                centroid=lay.pos[k],
                neighbours=nbs,
                travel_time_s=tt,
                frames=lay.frames[k],
            )
        )
    return regions


def _learn_time(learn_time_s: Any) -> float:
    if isinstance(learn_time_s, bool) or not isinstance(learn_time_s, int | float):
        raise ConfigError(f"learn_time_s: must be a number, got {learn_time_s!r}")
    if not (math.isfinite(learn_time_s) and learn_time_s > 0):
        raise ConfigError(f"learn_time_s: must be positive, got {learn_time_s!r}")
    return float(learn_time_s)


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
        The building description (:mod:`rliac.building`), e.g. :func:`default_building`.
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
    b = normalise(building)
    speed = b["speed_m_s"] if speed_m_s is None else number(speed_m_s, "speed_m_s")
    learn_time_s = _learn_time(learn_time_s)
    lay = _layout(b, tables, variant)
    E = _Edges(np.array(lay.pos, dtype=np.float64))
    for a, b2 in zip(lay.cor_nodes, lay.cor_nodes[1:], strict=False):
        E.link(a, b2, ["right"])  # 1. the corridor chain
    unlinked = _corridor_doors(E, lay, b["rooms"])  # 2.
    _room_doors(E, lay, b)  # 3.
    _inside_rooms(E, lay, b["rooms"])  # 4-5.
    repairs = E.join_components(range(len(E.pos)))  # 6. the whole building
    if repairs < 0:
        raise DataError("building: cannot connect the building with the four moves")
    cor_learner = len(b["rooms"])
    stay = max(_MIN_TIME_S, round(b["stay_distance_m"] / speed, 1))
    learners = [Learner(id=i, name=r["name"], corridor=False) for i, r in enumerate(b["rooms"])]
    learners.append(Learner(id=cor_learner, name="corridor", corridor=True))
    half = b["corridor"]["width_m"] / 2
    meta = {
        "building": b,
        "rooms": lay.room_meta,
        "corridor": {
            "learner": cor_learner,
            "nodes": lay.n_cor,
            "rect": [0.0, round(-half, 4), round(lay.width, 4), round(half, 4)],
        },
        "pitch_m": round(lay.pitch, 4),
        "stay_time_s": stay,
        "rooms_without_corridor_door": unlinked,
        "building_links_added": repairs,
    }
    graph = NavigationGraph(
        regions=_regions(E, lay, speed, stay, cor_learner),
        learners=learners,
        variant=variant,
        speed_m_s=speed,
        meta=meta,
        learn_time_s=learn_time_s,
    )
    graph.validate()
    check_frames(graph, tables)
    return graph
