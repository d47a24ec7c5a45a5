"""Furniture and fittings that are not ground-truth objects.

Doors in their frames, posters, the wall-mounted display whose screen returns no depth,
and office chairs (a five-star base on casters, an upholstered seat, a backrest above a
lumbar gap, mostly armrests), each added to a list of parts.  Wall-mounted pieces are
placed in a wall frame (:func:`rliac.data.synthetic.parts.wall_frame`) at a distance
``s`` along the wall.
"""

from __future__ import annotations

import math

import numpy as np

from rliac.data.synthetic.materials import (
    TEX_CELLS,
    TEX_CLOUD,
    TEX_STRIPES,
    TEX_WOOD,
    Material,
    Style,
    hsv,
    jitter,
    lerp,
    material,
)
from rliac.data.synthetic.parts import (
    WALL_TEXTURE,
    box_part,
    cylinder_part,
    on_wall,
    rot_y,
    rot_z,
    to_world,
)


def add_door(rng, parts, wall_geom, s, style: Style, height=2.05, width=0.9):
    _, _, _, yaw = wall_geom
    frame_col = style.background(rng, hsv(0.1, 0.05, 0.85), 0.7)
    frame = material(rng, [frame_col], TEX_CLOUD, 0.3, 0.1)
    door_col = style.background(
        rng, hsv(rng.uniform(0.05, 0.1), rng.uniform(0.25, 0.5), rng.uniform(0.45, 0.7)), 0.8
    )
    door = material(rng, [door_col, lerp(door_col, [0, 0, 0], 0.25)], TEX_WOOD, 0.02, 0.6)
    fw = 0.07
    for side in (-1, 1):
        parts.append(
            box_part(
                (0.05, fw, height + fw),
                on_wall(wall_geom, s + side * (width + fw) / 2, 0.025, (height + fw) / 2),
                frame,
                yaw,
            )
        )
    parts.append(
        box_part(
            (0.05, width + 2 * fw, fw), on_wall(wall_geom, s, 0.025, height + fw / 2), frame, yaw
        )
    )
    parts.append(
        box_part(
            (0.02, width, height),
            on_wall(wall_geom, s, 0.01, height / 2),
            door,
            yaw,
            offset=rng.uniform(0, 1, 3),
        )
    )
    metal = material(rng, [hsv(0, 0, 0.75)], gloss=0.6)
    along = wall_geom[1]
    parts.append(
        cylinder_part(0.01, 0.12, on_wall(wall_geom, s + width / 2 - 0.08, 0.06, 1.0), along, metal)
    )


def add_poster(rng, parts, wall_geom, s, z, w, h, style: Style, off: float = 0.004):
    _, _, _, yaw = wall_geom
    d = style.difficulty
    if d > 0.5 and rng.uniform() < 0.7:
        cols = [jitter(rng, p, 0.02, 0.05, 0.06) for p in rng.permutation(style.palette)[:4]]
    else:
        muted = [
            hsv(rng.uniform(), rng.uniform(0.05, 0.3), rng.uniform(0.5, 0.9)) for _ in range(4)
        ]
        cols = [style.background(rng, c, 1.0) for c in muted]
    kind = TEX_CELLS if rng.uniform() < 0.6 else TEX_STRIPES
    mat = material(rng, cols, kind, rng.uniform(0.06, 0.15), 1.0)
    parts.append(
        box_part(
            (0.006, w, h), on_wall(wall_geom, s, off, z), mat, yaw, offset=rng.uniform(0, 1, 3)
        )
    )
    parts[-1].texture_rotation = rot_z(yaw) @ WALL_TEXTURE


def add_office_chair(rng, parts, centre_xy, yaw, upholstery: Material, metal: Material):
    """An office chair facing ``yaw`` (its local +x): a five-star base on casters, a gas
    column, an upholstered seat cushion, a backrest above a lumbar gap on a spine behind
    the seat and, mostly, armrests on posts from the seat's sides to the backrest.

    It stands on the floor; its backrest does not stand on the seat (the lumbar gap)
    and the armrests join it to the posts that come down beside the cushion, as on the
    chairs of the real RGB-D Scenes rooms.
    """
    cx, cy = centre_xy
    seat_h = rng.uniform(0.46, 0.5)  # top of the cushion
    sw, sd, th = rng.uniform(0.46, 0.52), rng.uniform(0.44, 0.5), rng.uniform(0.07, 0.1)
    rot = rot_z(yaw)

    def at(lx, ly, z):
        wx, wy = to_world((lx, ly), (cx, cy), yaw)
        return (wx, wy, z)

    # five-star base with casters, gas column, mechanism
    for k in range(5):
        a = yaw + k * 2 * np.pi / 5 + 0.3
        ex, ey = cx + 0.15 * math.cos(a), cy + 0.15 * math.sin(a)
        parts.append(box_part((0.3, 0.045, 0.035), (ex, ey, 0.075), metal, a))
        tx, ty = cx + 0.29 * math.cos(a), cy + 0.29 * math.sin(a)
        parts.append(
            cylinder_part(0.025, 0.03, (tx, ty, 0.04), (math.cos(a), math.sin(a), 0), metal)
        )
    column_top = seat_h - th - 0.04
    parts.append(
        cylinder_part(0.028, column_top - 0.09, (cx, cy, (column_top + 0.09) / 2), (0, 0, 1), metal)
    )
    parts.append(box_part((0.22, 0.2, 0.04), (cx, cy, column_top + 0.02), metal, yaw))
    # seat cushion, tilted back a little
    tilt = math.radians(rng.uniform(2.0, 5.0))
    parts.append(
        box_part(
            (sd, sw, th), at(0.0, 0.0, seat_h - th / 2), upholstery, rotation=rot @ rot_y(-tilt)
        )
    )
    # backrest above the lumbar gap, reclined, on a spine behind the seat
    bw, bh, bt = rng.uniform(0.42, 0.5), rng.uniform(0.45, 0.6), rng.uniform(0.06, 0.08)
    gap = rng.uniform(0.1, 0.16)
    recline = math.radians(rng.uniform(6.0, 12.0))
    bx = -sd / 2 - 0.01
    back_c = np.array(at(bx - math.sin(recline) * bh / 2, 0.0, seat_h + gap + bh / 2))
    parts.append(box_part((bt, bw, bh), back_c, upholstery, rotation=rot @ rot_y(-recline)))
    spine_z0, spine_z1 = seat_h - th - 0.03, seat_h + gap + 0.1
    parts.append(
        box_part(
            (0.03, 0.07, spine_z1 - spine_z0),
            at(bx - 0.03, 0.0, (spine_z0 + spine_z1) / 2),
            metal,
            yaw,
        )
    )
    if rng.uniform() < 0.75:  # armrests
        arm_z = seat_h + rng.uniform(0.19, 0.24)
        arm_len = sd - 0.08
        for side in (-1, 1):
            ay = side * (sw / 2 + 0.035)
            parts.append(
                box_part((arm_len, 0.06, 0.03), at(bx + arm_len / 2, ay, arm_z), upholstery, yaw)
            )
            post_z0 = seat_h - th
            parts.append(
                box_part(
                    (0.05, 0.03, arm_z - post_z0), at(0.0, ay, (arm_z + post_z0) / 2), metal, yaw
                )
            )


def add_display(rng, parts, wall_geom, s, width, height):
    """A wall-mounted display: a dark housing whose screen returns no depth."""
    _, _, _, yaw = wall_geom
    housing = material(rng, [hsv(0, 0, rng.uniform(0.08, 0.2))], gloss=0.2)
    glass = material(rng, [hsv(0.6, 0.2, 0.08)], no_depth=True, reflective=True)
    z = rng.uniform(1.05, 1.25)
    parts.append(box_part((0.05, width, height), on_wall(wall_geom, s, 0.03, z), housing, yaw))
    parts.append(
        box_part((0.004, width - 0.04, height - 0.04), on_wall(wall_geom, s, 0.057, z), glass, yaw)
    )
