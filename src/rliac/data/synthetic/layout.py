"""Rooms and corridors: where the table, objects, furniture, clutter and lights go.

* A **room** (gravity-aligned frame, z up, floor at z = 0, origin at the room centre) is
  a small meeting room like those of RGB-D Scenes v1: a floor, four walls, a ceiling,
  skirting boards, a table (top + four legs), often a small side table next to it,
  ``OBJECTS_PER_ROOM`` (5-9) everyday objects of their real sizes standing on these
  supports (:mod:`rliac.data.synthetic.objects`), office chairs pushed in at the table
  where the camera's arc leaves a gap and sometimes one against a wall, a wall-mounted
  display whose screen returns no depth, and non-salient clutter against the walls: a
  door in its frame, cabinets, radiators, a window, posters
  (:mod:`rliac.data.synthetic.furniture`).  Its colours follow its difficulty
  (:mod:`rliac.data.synthetic.materials`).
* A **corridor** (x along the corridor) has a floor of irregular tiles, walls with doors,
  light switches, posters and radiators, ceiling lights, and no object.

The camera's path is drawn with the room (its ellipse around the table, its arc), so
that the display faces the camera and the chairs stay off its path; the poses along it
are made by :mod:`rliac.data.synthetic.camera_path`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rliac.data.synthetic.camera_path import (
    CAMERA_ABOVE_TABLE_M,
    CAMERA_CLEARANCE_M,
    LOOK_AT_ABOVE_TABLE_M,
)
from rliac.data.synthetic.furniture import add_display, add_door, add_office_chair, add_poster
from rliac.data.synthetic.materials import (
    TEX_CELLS,
    TEX_CLOUD,
    TEX_STRIPES,
    TEX_WOOD,
    RoomMaterials,
    Style,
    hsv,
    jitter,
    material,
    room_materials,
    room_style,
)
from rliac.data.synthetic.objects import place_objects
from rliac.data.synthetic.parts import (
    WALL_TEXTURE,
    Part,
    box_part,
    on_wall,
    rot_z,
    to_world,
    wall_frame,
)
from rliac.data.synthetic.render import Light, SceneModel

ROOM_SLACK_M = 0.15
"""Largest free space added to each half size of a room beyond what its table, the camera
path and the clutter along the walls need (m)."""
CHAIR_PATH_CLEARANCE_M = 0.6
"""A chair is placed at the table only this far from the camera's path (m)."""


class WallSlots:
    """Free intervals along the four walls of a room, to place clutter without overlap."""

    def __init__(self, half_w: float, half_d: float) -> None:
        self.half = {0: half_d, 1: half_d, 2: half_w, 3: half_w}  # half length of wall k
        self.used: dict[int, list[tuple[float, float]]] = {k: [] for k in range(4)}

    def take(self, rng, wall: int, width: float, margin: float = 0.15) -> float | None:
        h = self.half[wall] - width / 2 - margin
        if h <= 0:
            return None
        for _ in range(50):
            s = rng.uniform(-h, h)
            if all(s + width / 2 + 0.1 < a or s - width / 2 - 0.1 > b for a, b in self.used[wall]):
                self.used[wall].append((s - width / 2, s + width / 2))
                return s
        return None


@dataclass(frozen=True)
class RoomLayout:
    """Where the table, the side table and the walls of a room are (m, rad).

    Attributes
    ----------
    table_l, table_w, table_h, table_yaw : float
        Length, width, height and yaw of the table, whose centre is ``(tcx, tcy)``.
    side : bool
        Whether there is a side table; it stands ``side_gap`` beyond the end
        ``side_dir`` (-1 or +1, along the table's length) of the table.
    side_l, side_w, side_h, side_gap, side_dir : float
        Its length, width, height, gap and side (drawn even without a side table).
    path_a, path_b : float
        Half axes of the ellipse of the camera's path, in the table's frame.
    shift : float
        Offset of the ellipse's centre along the table's length (towards the side table).
    half_w, half_d, room_h : float
        Half sizes of the room along x and y, and its height.
    tcx, tcy : float
        Centre of the table.
    """

    table_l: float
    table_w: float
    table_h: float
    table_yaw: float
    side: bool
    side_l: float
    side_w: float
    side_h: float
    side_gap: float
    side_dir: float
    path_a: float
    path_b: float
    shift: float
    half_w: float
    half_d: float
    room_h: float
    tcx: float
    tcy: float


def _room_layout(rng: np.random.Generator) -> RoomLayout:
    """Draw the sizes and places of a room's table, side table and walls (sizes in m)."""
    table_l, table_w = rng.uniform(1.1, 1.5), rng.uniform(0.7, 0.9)
    table_h = rng.uniform(0.72, 0.77)
    table_yaw = rng.uniform(-0.25, 0.25)
    side = rng.uniform() < 0.6
    side_l, side_w, side_h = rng.uniform(0.4, 0.55), rng.uniform(0.4, 0.55), rng.uniform(0.45, 0.65)
    side_gap = rng.uniform(0.1, 0.2)
    side_dir = rng.choice([-1.0, 1.0])
    ext_l = table_l / 2 + (side_gap + side_l if side else 0.0)
    clearance = rng.uniform(*CAMERA_CLEARANCE_M)
    path_a = (table_l / 2 + ext_l) / 2 + clearance + (0.1 if side else 0.0)
    path_b = table_w / 2 + clearance
    shift = side_dir * (ext_l - table_l / 2) / 2  # path centre shifted towards the side table
    # room: path extent + wobble + robot + clutter zone along the walls + slack
    margin = 0.12 + 0.2 + 0.4 + abs(math.sin(table_yaw)) * path_a
    half_w = path_a + abs(shift) + margin + rng.uniform(0.0, ROOM_SLACK_M)
    half_d = path_b + margin + rng.uniform(0.0, ROOM_SLACK_M)
    room_h = rng.uniform(2.5, 2.8)
    tcx, tcy = rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15)
    return RoomLayout(
        table_l,
        table_w,
        table_h,
        table_yaw,
        side,
        side_l,
        side_w,
        side_h,
        side_gap,
        side_dir,
        path_a,
        path_b,
        shift,
        half_w,
        half_d,
        room_h,
        tcx,
        tcy,
    )


def _add_shell(rng, parts: list[Part], lay: RoomLayout, mats: RoomMaterials) -> None:
    """Floor, ceiling, four walls and their skirting boards."""
    t = 0.1
    parts.append(
        box_part(
            (2 * lay.half_w + 2 * t, 2 * lay.half_d + 2 * t, t),
            (0, 0, -t / 2),
            mats.floor,
            offset=rng.uniform(0, 1, 3),
        )
    )
    parts.append(
        box_part(
            (2 * lay.half_w + 2 * t, 2 * lay.half_d + 2 * t, t),
            (0, 0, lay.room_h + t / 2),
            mats.ceiling,
        )
    )
    for wall in range(4):
        base, along, inward, yaw = wall_frame(wall, lay.half_w, lay.half_d)
        length = 2 * (lay.half_d if wall < 2 else lay.half_w) + 2 * t
        c = base - inward * t / 2 + np.array([0, 0, lay.room_h / 2])
        parts.append(
            box_part((t, length, lay.room_h), c, mats.wall, yaw, offset=rng.uniform(0, 9, 3))
        )
        parts[-1].texture_rotation = rot_z(yaw) @ WALL_TEXTURE
        parts.append(
            box_part(
                (0.015, length - 2 * t, 0.08),
                base + inward * 0.0075 + [0, 0, 0.04],
                mats.skirting,
                yaw,
            )
        )


def _add_tables(
    rng, parts: list[Part], lay: RoomLayout, mats: RoomMaterials, style: Style
) -> list[tuple]:
    """The table and, if the room has one, the side table; returns their supports
    ``(name, (x, y), yaw, length, width, height)`` for the objects."""
    d = style.difficulty
    parts.append(
        box_part(
            (lay.table_l, lay.table_w, 0.03),
            (lay.tcx, lay.tcy, lay.table_h - 0.015),
            mats.table,
            lay.table_yaw,
            offset=rng.uniform(0, 1, 3),
        )
    )
    for sx in (-1, 1):
        for sy in (-1, 1):
            lx, ly = to_world(
                (sx * (lay.table_l / 2 - 0.06), sy * (lay.table_w / 2 - 0.06)),
                (lay.tcx, lay.tcy),
                lay.table_yaw,
            )
            parts.append(
                box_part(
                    (0.05, 0.05, lay.table_h - 0.03),
                    (lx, ly, (lay.table_h - 0.03) / 2),
                    mats.metal,
                    lay.table_yaw,
                )
            )
    supports = [("table", (lay.tcx, lay.tcy), lay.table_yaw, lay.table_l, lay.table_w, lay.table_h)]
    if lay.side:
        scx, scy = to_world(
            (
                lay.side_dir * (lay.table_l / 2 + lay.side_gap + lay.side_l / 2),
                rng.uniform(-0.1, 0.1),
            ),
            (lay.tcx, lay.tcy),
            lay.table_yaw,
        )
        side_yaw = lay.table_yaw + rng.uniform(-0.2, 0.2)
        side_cols = [
            style.background(
                rng,
                hsv(rng.uniform(0.05, 0.1), rng.uniform(0.2, 0.45), rng.uniform(0.35, 0.6)),
                1.0,
            )
            for _ in range(2)
        ]
        side_mat = material(rng, side_cols, TEX_WOOD, rng.uniform(0.02, 0.04), 0.5 + 0.4 * d)
        parts.append(
            box_part(
                (lay.side_l, lay.side_w, 0.025),
                (scx, scy, lay.side_h - 0.0125),
                side_mat,
                side_yaw,
                offset=rng.uniform(0, 1, 3),
            )
        )
        for sx in (-1, 1):
            for sy in (-1, 1):
                lx, ly = to_world(
                    (sx * (lay.side_l / 2 - 0.04), sy * (lay.side_w / 2 - 0.04)),
                    (scx, scy),
                    side_yaw,
                )
                parts.append(
                    box_part(
                        (0.035, 0.035, lay.side_h - 0.025),
                        (lx, ly, (lay.side_h - 0.025) / 2),
                        mats.metal,
                        side_yaw,
                    )
                )
        supports.append(("side_table", (scx, scy), side_yaw, lay.side_l, lay.side_w, lay.side_h))
    return supports


def _add_wall_clutter(
    rng,
    parts: list[Part],
    lay: RoomLayout,
    mats: RoomMaterials,
    style: Style,
    arc_mid: float,
) -> WallSlots:
    """A door, the wall-mounted display (on the wall the camera faces from ``arc_mid``,
    the middle of its arc), cabinets, radiators, a window and posters along the walls;
    returns the slots they took at floor level."""
    d = style.difficulty
    slots = WallSlots(lay.half_w, lay.half_d)
    walls = list(rng.permutation(4))
    door_wall = int(walls[0])
    s = slots.take(rng, door_wall, 1.1)
    if s is not None:
        add_door(rng, parts, wall_frame(door_wall, lay.half_w, lay.half_d), s, style)
    # a wall-mounted display (its screen returns no depth) on the wall the camera faces
    # from the middle of its arc
    view = -np.array([math.cos(lay.table_yaw + arc_mid), math.sin(lay.table_yaw + arc_mid)])
    outward = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]])  # walls 0-3
    display_wall = int(np.argmax(outward @ view))
    dw, dh = rng.uniform(0.8, 1.2), rng.uniform(0.5, 0.7)
    s = slots.take(rng, display_wall, dw + 0.1)
    if s is not None:
        add_display(rng, parts, wall_frame(display_wall, lay.half_w, lay.half_d), s, dw, dh)
    cab_cols = [
        style.background(
            rng, hsv(rng.uniform(0.05, 0.6), rng.uniform(0.05, 0.3), rng.uniform(0.4, 0.85)), 1.0
        )
        for _ in range(2)
    ]
    cab = material(
        rng,
        cab_cols,
        TEX_WOOD if rng.uniform() < 0.5 else TEX_CLOUD,
        rng.uniform(0.03, 0.2),
        0.3 + 0.5 * d,
    )
    for wall in walls[1:3]:
        wg = wall_frame(int(wall), lay.half_w, lay.half_d)
        cw, cd, ch = rng.uniform(0.7, 1.2), rng.uniform(0.3, 0.4), rng.uniform(0.8, 1.9)
        s = slots.take(rng, int(wall), cw)
        if s is not None:
            parts.append(
                box_part(
                    (cd, cw, ch),
                    on_wall(wg, s, cd / 2 + 0.01, ch / 2),
                    cab,
                    wg[3],
                    offset=rng.uniform(0, 1, 3),
                )
            )
    rad = material(
        rng,
        [style.background(rng, hsv(0, 0, 0.88), 0.5), hsv(0, 0, 0.7)],
        TEX_STRIPES,
        0.05,
        0.5,
        0.2,
    )
    for wall in walls[2:4]:
        wg = wall_frame(int(wall), lay.half_w, lay.half_d)
        rw = rng.uniform(0.8, 1.4)
        s = slots.take(rng, int(wall), rw)
        if s is not None:
            parts.append(box_part((0.1, rw, 0.6), on_wall(wg, s, 0.07, 0.45), rad, wg[3]))
            parts[-1].texture_rotation = rot_z(wg[3]) @ WALL_TEXTURE
    # window and posters higher up: their own slots, the door blocks both levels
    upper = WallSlots(lay.half_w, lay.half_d)
    upper.used[door_wall] = list(slots.used[door_wall])
    upper.used[display_wall] = list(slots.used[display_wall])
    win_wall = int(walls[3])
    wg = wall_frame(win_wall, lay.half_w, lay.half_d)
    win = material(rng, [hsv(0.58, 0.15, 0.97), hsv(0.58, 0.2, 0.9)], TEX_CLOUD, 0.8, 0.3)
    ww = rng.uniform(1.0, 1.6)
    s = upper.take(rng, win_wall, ww + 0.1)
    if s is not None:
        parts.append(box_part((0.01, ww, 1.1), on_wall(wg, s, 0.005, 1.55), win, wg[3]))
        parts.append(
            box_part((0.06, ww + 0.1, 0.05), on_wall(wg, s, 0.03, 0.98), mats.skirting, wg[3])
        )
    for wall in walls:
        wg = wall_frame(int(wall), lay.half_w, lay.half_d)
        for _ in range(int(rng.integers(1, 4))):
            pw, ph = rng.uniform(0.4, 0.9), rng.uniform(0.5, 0.9)
            s = upper.take(rng, int(wall), pw)
            if s is not None:
                add_poster(rng, parts, wg, s, rng.uniform(1.3, 1.8), pw, ph, style)
    return slots


def _add_chairs(
    rng,
    parts: list[Part],
    lay: RoomLayout,
    mats: RoomMaterials,
    style: Style,
    arc_start: float,
    arc_sweep: float,
    slots: WallSlots,
) -> None:
    """Office chairs pushed in at the table where the camera's arc leaves a gap, and
    sometimes one against a wall."""
    seat_col = style.background(
        rng, hsv(rng.uniform(), rng.uniform(0.1, 0.3), rng.uniform(0.2, 0.5)), 1.0
    )
    seat = material(rng, [seat_col, jitter(rng, seat_col, 0.01, 0.05, 0.1)], TEX_CLOUD, 0.05, 0.3)
    arc = arc_start + arc_sweep * np.linspace(0.0, 1.0, 60)
    arc_xy = np.column_stack([lay.path_a * np.cos(arc) + lay.shift, lay.path_b * np.sin(arc)])
    gap = 2 * np.pi - arc_sweep
    n_chairs = int(np.clip(round(math.degrees(gap) / 45.0), 1, 3))
    chairs: list[tuple[float, float]] = []
    for phi in arc_start + arc_sweep + gap * (np.arange(n_chairs) + 0.5) / n_chairs:
        ux, uy = math.cos(phi), math.sin(phi)
        push = rng.uniform(0.2, 0.3)  # seat centre from the table edge
        if abs(uy) * lay.table_l >= abs(ux) * lay.table_w:  # a long side of the table
            local = (
                float(np.clip(ux * lay.table_l / 2, -lay.table_l / 2 + 0.3, lay.table_l / 2 - 0.3)),
                math.copysign(lay.table_w / 2 + push, uy),
            )
            facing = math.atan2(-math.copysign(1.0, uy), 0.0)
        elif lay.side and ux * lay.side_dir > 0:
            continue  # the side table stands at that end
        else:
            local = (math.copysign(lay.table_l / 2 + push, ux), 0.0)
            facing = math.atan2(0.0, -math.copysign(1.0, ux))
        near_path = np.hypot(*(arc_xy - local).T).min() < CHAIR_PATH_CLEARANCE_M
        if near_path or any(math.hypot(local[0] - a, local[1] - b) < 0.65 for a, b in chairs):
            continue
        chairs.append(local)
        cxw, cyw = to_world(local, (lay.tcx, lay.tcy), lay.table_yaw)
        yaw = lay.table_yaw + facing + rng.uniform(-0.25, 0.25)
        add_office_chair(rng, parts, (cxw, cyw), yaw, seat, mats.metal)
    if rng.uniform() < 0.5:
        wall = int(rng.integers(4))
        wg = wall_frame(wall, lay.half_w, lay.half_d)
        s = slots.take(rng, wall, 0.65)
        if s is not None:
            c = on_wall(wg, s, 0.4, 0.0)
            add_office_chair(
                rng, parts, (c[0], c[1]), wg[3] + rng.uniform(-0.3, 0.3), seat, mats.metal
            )


def _room_lights(rng, lay: RoomLayout) -> list[Light]:
    """The key light above the table (it casts shadows) and a fill light."""
    lights = [
        Light(
            (lay.tcx + rng.uniform(-0.5, 0.5), lay.tcy + rng.uniform(-0.5, 0.5), lay.room_h - 0.15),
            rng.uniform(0.55, 0.7),
            2.5,
            shadows=True,
        ),
        Light(
            (
                rng.uniform(-lay.half_w, lay.half_w) * 0.6,
                rng.uniform(-lay.half_d, lay.half_d) * 0.6,
                lay.room_h - 0.15,
            ),
            0.2,
            3.0,
        ),
    ]
    return lights


def _room_meta(
    rng, lay: RoomLayout, d: float, supports: list[tuple], arc_start: float, arc_sweep: float
) -> dict:
    """The facts of a room kept with its scene: sizes, supports and the camera's path
    (read by :func:`rliac.data.synthetic.camera_path.room_trajectory`)."""
    pcx, pcy = to_world((lay.shift, 0.0), (lay.tcx, lay.tcy), lay.table_yaw)
    cam_h = lay.table_h + rng.uniform(*CAMERA_ABOVE_TABLE_M)
    meta = {
        "kind": "room",
        "difficulty": d,
        "room_size_m": [round(2 * lay.half_w, 4), round(2 * lay.half_d, 4), round(lay.room_h, 4)],
        "table": {
            "centre_m": [round(lay.tcx, 4), round(lay.tcy, 4), round(lay.table_h, 4)],
            "size_m": [round(lay.table_l, 4), round(lay.table_w, 4)],
            "yaw_rad": round(lay.table_yaw, 5),
        },
        "supports": [
            {
                "name": s_[0],
                "centre_m": [round(s_[1][0], 4), round(s_[1][1], 4)],
                "height_m": round(s_[5], 4),
                "size_m": [round(s_[3], 4), round(s_[4], 4)],
            }
            for s_ in supports
        ],
        "path_centre": (pcx, pcy),
        "path_axes": (lay.path_a, lay.path_b),
        "path_yaw": lay.table_yaw,
        "arc_start": arc_start,
        "arc_sweep": arc_sweep,
        "look_at": (lay.tcx, lay.tcy, lay.table_h + rng.uniform(*LOOK_AT_ABOVE_TABLE_M)),
        "camera_height_m": cam_h,
    }
    return meta


def build_room(rng: np.random.Generator, difficulty: float) -> SceneModel:
    """Build one room (see the module docstring); ``difficulty`` in [0, 1]."""
    d = float(difficulty)
    style = room_style(rng, d)
    parts: list[Part] = []
    lay = _room_layout(rng)
    mats = room_materials(rng, style)
    _add_shell(rng, parts, lay, mats)
    supports = _add_tables(rng, parts, lay, mats, style)
    objects = place_objects(rng, parts, supports, style)
    # the camera's arc around the table (table frame), drawn here: the display and
    # the chairs are placed from it
    arc_sweep = math.radians(rng.uniform(200, 300))
    arc_start = rng.uniform(0, 2 * np.pi)
    slots = _add_wall_clutter(rng, parts, lay, mats, style, arc_start + arc_sweep / 2)
    _add_chairs(rng, parts, lay, mats, style, arc_start, arc_sweep, slots)
    lights = _room_lights(rng, lay)
    meta = _room_meta(rng, lay, d, supports, arc_start, arc_sweep)
    return SceneModel(parts, lights, objects, meta, seed=int(rng.integers(2**32)))


def build_corridor(rng: np.random.Generator) -> SceneModel:
    """Build one corridor along +x (see the module docstring); it has no objects."""
    length, width, height = rng.uniform(12.0, 20.0), rng.uniform(2.0, 2.5), rng.uniform(2.5, 2.8)
    style = Style(0.0, [hsv(0, 0, 0.5)] * 5)
    parts: list[Part] = []
    t = 0.1
    tile_a = hsv(rng.uniform(0.05, 0.15), rng.uniform(0.03, 0.15), rng.uniform(0.55, 0.75))
    # irregular tiles (not a periodic checker, which would alias frame-to-frame tracking)
    tiles = [tile_a] + [jitter(rng, tile_a, 0.02, 0.05, 0.15) for _ in range(3)]
    floor = material(rng, tiles, TEX_CELLS, rng.uniform(0.3, 0.45), 1.0)
    wall_col = hsv(rng.uniform(0.0, 0.6), rng.uniform(0.03, 0.15), rng.uniform(0.72, 0.9))
    wall = material(rng, [wall_col, jitter(rng, wall_col, 0.01, 0.03, 0.12)], TEX_CLOUD, 0.4, 0.7)
    ceiling = material(rng, [hsv(0, 0, 0.93)], TEX_CLOUD, 0.5, 0.05)
    skirting = material(rng, [hsv(0.08, 0.1, 0.35)])
    parts.append(box_part((length + 2 * t, width + 2 * t, t), (length / 2, 0, -t / 2), floor))
    parts.append(
        box_part((length + 2 * t, width + 2 * t, t), (length / 2, 0, height + t / 2), ceiling)
    )
    half_w = width / 2
    # The corridor reuses the room wall frames with x shifted by length / 2.
    centre = np.array([length / 2, 0.0, 0.0])
    for wl in range(4):
        base, along, inward, yaw = wall_frame(wl, length / 2, half_w)
        wlen = 2 * (half_w if wl < 2 else length / 2) + 2 * t
        c = centre + base - inward * t / 2 + np.array([0, 0, height / 2])
        parts.append(box_part((t, wlen, height), c, wall, yaw, offset=rng.uniform(0, 9, 3)))
        parts[-1].texture_rotation = rot_z(yaw) @ WALL_TEXTURE
        parts.append(
            box_part(
                (0.015, wlen - 2 * t, 0.1),
                centre + base + inward * 0.0075 + [0, 0, 0.05],
                skirting,
                yaw,
            )
        )
    for wl in (2, 3):  # long walls at y = -half_w, +half_w
        wg_local = wall_frame(wl, length / 2, half_w)
        wg = (centre + wg_local[0], wg_local[1], wg_local[2], wg_local[3])
        s = -length / 2 + rng.uniform(1.0, 2.5)
        switch = material(rng, [hsv(0, 0, 0.95)], gloss=0.1)
        while s < length / 2 - 1.0:
            door_w = rng.uniform(0.85, 1.0)
            add_door(rng, parts, wg, s, style, width=door_w)
            parts.append(
                box_part(
                    (0.015, 0.08, 0.08),
                    on_wall(wg, s + door_w / 2 + 0.2, 0.0075, 1.05),
                    switch,
                    wg[3],
                )
            )
            gap = rng.uniform(2.5, 4.0)
            mid = s + gap / 2
            if mid < length / 2 - 1.0:
                if rng.uniform() < 0.75:  # poster or notice board
                    add_poster(
                        rng,
                        parts,
                        wg,
                        mid + rng.uniform(-0.3, 0.3),
                        rng.uniform(1.3, 1.7),
                        rng.uniform(0.5, 1.1),
                        rng.uniform(0.5, 0.9),
                        style,
                    )
                if rng.uniform() < 0.5:
                    rad = material(
                        rng, [hsv(0, 0, 0.9), hsv(0, 0, 0.72)], TEX_STRIPES, 0.05, 0.5, 0.2
                    )
                    rw = rng.uniform(0.8, 1.2)
                    parts.append(box_part((0.1, rw, 0.6), on_wall(wg, mid, 0.07, 0.45), rad, wg[3]))
                    parts[-1].texture_rotation = rot_z(wg[3]) @ WALL_TEXTURE
            s += gap
    lights = [
        Light((x, 0.0, height - 0.1), 0.3, 2.5)
        for x in np.arange(1.5, length, rng.uniform(2.5, 3.5))
    ]
    for lt in lights:
        parts.append(
            box_part(
                (0.6, 0.3, 0.02),
                (lt.position_m[0], 0, height - 0.01),
                material(rng, [hsv(0, 0, 1.0)]),
            )
        )
    meta = {
        "kind": "corridor",
        "difficulty": None,
        "length_m": length,
        "width_m": width,
        "room_size_m": [round(length, 4), round(width, 4), round(height, 4)],
        # the camera heights of the rooms: a table's height plus the height above it
        "camera_height_m": rng.uniform(0.72, 0.77) + rng.uniform(*CAMERA_ABOVE_TABLE_M),
        "camera_pitch_deg": rng.uniform(12.0, 20.0),
    }
    return SceneModel(parts, lights, [], meta, ambient=0.45, seed=int(rng.integers(2**32)))
