"""The building description: its defaults (the schema's ``building`` section), the
default layout of the paper's Fig. 4, and the check of a description
(:mod:`rliac.building` describes every key)."""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping, Sequence
from typing import Any

from rliac.errors import ConfigError

VARIANTS = ("short", "long")
"""The corridor variants: ``short`` (the paper's Fig. 4) and ``long``."""

_ORDER = ("doors", "room_size_m", "fill", "corridor", "speed_m_s", "stay_distance_m")
_CORRIDOR_ORDER = ("sequences", "width_m", "short_nodes", "long_fraction", "long_spacing_m")


def _schema_defaults() -> dict[str, Any]:
    """The defaults of the schema's ``building`` section, in the description's key order
    (the order of the graphs' ``meta.building``), with the two keys the configuration
    does not set: ``doors`` (``[]``; null in the configuration: the default layout's)
    and ``corridor.sequences`` (the experiment's corridor sequences)."""
    from rliac.config import load_schema

    props = load_schema()["properties"]["building"]["properties"]
    values = {k: copy.deepcopy(sub["default"]) for k, sub in props.items() if "default" in sub}
    values["doors"] = []
    corridor = {k: sub["default"] for k, sub in props["corridor"]["properties"].items()}
    corridor["sequences"] = []
    values["corridor"] = {k: corridor[k] for k in _CORRIDOR_ORDER}
    return {k: values[k] for k in _ORDER}


DEFAULTS: dict[str, Any] = _schema_defaults()
"""Every key of a building description but ``rooms``, at its default (the schema's)."""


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


def number(v: Any, key: str, *, positive: bool = True, maximum: float | None = None) -> float:
    """``v`` as a float, refused naming ``building.<key>`` unless a finite number (> 0
    with ``positive``, <= ``maximum`` if given)."""
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ConfigError(f"building.{key}: must be a number, got {v!r}")
    if positive and v <= 0:
        raise ConfigError(f"building.{key}: must be positive, got {v!r}")
    if maximum is not None and v > maximum:
        raise ConfigError(f"building.{key}: must be at most {maximum}, got {v!r}")
    return float(v)


def _refuse_unknown(at: str, values: Mapping[str, Any], allowed: set[str]) -> None:
    """The configuration's one error format for an unknown key (:mod:`rliac.config`)."""
    extra = sorted(str(k) for k in values if k not in allowed)
    if extra:
        raise ConfigError(
            f"config: unknown key '{at}.{extra[0]}' (allowed here: {', '.join(sorted(allowed))})"
        )


def _merged(building: Mapping[str, Any]) -> dict[str, Any]:
    """:data:`DEFAULTS` with ``building``'s keys over them; unknown keys refused."""
    if not isinstance(building, Mapping):
        raise ConfigError("config: invalid value for 'building': expected a mapping")
    _refuse_unknown("building", building, {"rooms", *DEFAULTS})
    b = copy.deepcopy(DEFAULTS)
    for k, v in building.items():
        if k == "corridor":
            if not isinstance(v, Mapping):
                raise ConfigError(
                    "config: invalid value for 'building.corridor': expected a mapping"
                )
            _refuse_unknown("building.corridor", v, set(DEFAULTS["corridor"]))
            b["corridor"].update(copy.deepcopy(dict(v)))
        else:
            b[k] = copy.deepcopy(v)
    return b


def _room(i: int, r: Any, seen_seq: set[str], seen_cell: set[tuple[int, int]]) -> dict:
    """Room ``i`` of ``building.rooms`` checked and completed (its ``name``)."""
    at = f"building.rooms[{i}]"
    if not isinstance(r, Mapping):
        raise ConfigError(f"config: invalid value for '{at}': expected a mapping")
    _refuse_unknown(at, r, {"sequence", "cell", "name"})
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
    return {"sequence": seq, "cell": [int(cell[0]), int(cell[1])], "name": name}


def _doors(doors: Any, rooms: set[str]) -> list[list[str]]:
    """``building.doors`` checked: pairs of distinct rooms, each pair once."""
    if not isinstance(doors, list):
        raise ConfigError("building.doors: must be a list of [room, room] pairs")
    pairs: set[frozenset[str]] = set()
    out = []
    for i, d in enumerate(doors):
        at = f"building.doors[{i}]"
        if not isinstance(d, list | tuple) or len(d) != 2:
            raise ConfigError(f"{at}: must be a pair [room, room]")
        for s in d:
            if s not in rooms:
                raise ConfigError(f"{at}: {s!r} is not a room of building.rooms")
        if d[0] == d[1]:
            raise ConfigError(f"{at}: a door joins two different rooms")
        if frozenset(d) in pairs:
            raise ConfigError(f"{at}: duplicate door {list(d)}")
        pairs.add(frozenset(d))
        out.append([d[0], d[1]])
    return out


def _corridor(c: dict[str, Any], rooms: set[str]) -> dict[str, Any]:
    """``building.corridor`` checked, its numbers as floats."""
    seqs = c["sequences"]
    if not isinstance(seqs, list) or not all(isinstance(s, str) for s in seqs):
        raise ConfigError("building.corridor.sequences: must be a list of sequence names")
    clash = sorted(set(seqs) & rooms)
    if clash:
        raise ConfigError(f"building.corridor.sequences: {clash} are rooms")
    c["width_m"] = number(c["width_m"], "corridor.width_m")
    c["long_spacing_m"] = number(c["long_spacing_m"], "corridor.long_spacing_m")
    f = number(c["long_fraction"], "corridor.long_fraction")
    if f >= 1:
        raise ConfigError(f"building.corridor.long_fraction: must be below 1, got {f}")
    c["long_fraction"] = f
    n = c["short_nodes"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"building.corridor.short_nodes: must be a positive integer, got {n!r}")
    return c


def normalise(building: Mapping[str, Any]) -> dict[str, Any]:
    """The description with defaults filled in and every key checked, keys in order;
    :class:`ConfigError` naming the key."""
    b = _merged(building)
    rooms = b.get("rooms")
    if not isinstance(rooms, list) or not rooms:
        raise ConfigError("building.rooms: must be a non-empty list")
    seen_seq: set[str] = set()
    seen_cell: set[tuple[int, int]] = set()
    b["rooms"] = [_room(i, r, seen_seq, seen_cell) for i, r in enumerate(rooms)]
    b["doors"] = _doors(b["doors"], seen_seq)
    for key in ("room_size_m", "speed_m_s", "stay_distance_m"):
        b[key] = number(b[key], key)
    b["fill"] = number(b["fill"], "fill", maximum=1.0)
    b["corridor"] = _corridor(b["corridor"], seen_seq)
    return {k: b[k] for k in ["rooms", *DEFAULTS]}
