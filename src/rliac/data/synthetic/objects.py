"""The ground-truth objects of a room: the dataset's categories at their real sizes.

``OBJECTS_PER_ROOM`` (5-9) everyday objects of the categories of RGB-D Scenes v1
(``bowl, cap, cereal_box, coffee_mug, flashlight, soda_can``), coloured in the room's
object colours (:meth:`rliac.data.synthetic.materials.Style.object_colour`), stand on
the table and the side table, clear of each other.
"""

from __future__ import annotations

import math

import numpy as np

from rliac.data.synthetic.materials import (
    TEX_CELLS,
    TEX_CLOUD,
    TEX_STRIPES,
    Material,
    Style,
    hsv,
    lerp,
    material,
)
from rliac.data.synthetic.parts import (
    Part,
    box_part,
    cylinder_part,
    shell_part,
    sphere_part,
    to_world,
    torus_part,
)

CATEGORIES = ("bowl", "cap", "cereal_box", "coffee_mug", "flashlight", "soda_can")
"""Object categories of UW RGB-D Scenes v1 used for the ground-truth objects."""
OBJECTS_PER_ROOM = (5, 9)
"""Fewest and most ground-truth objects of a room (on its table and side table)."""


def object_material(rng, style: Style, kind: str) -> Material:
    """Material of one object of category ``kind``, in the room's object colours."""
    c0 = style.object_colour(rng)
    c1 = style.object_colour(rng)
    gloss = 0.35 if kind in ("coffee_mug", "soda_can", "flashlight") else 0.08
    if kind == "cereal_box":
        return material(
            rng,
            [c0, c1, style.object_colour(rng), lerp(c0, [1, 1, 1], 0.5)],
            TEX_CELLS,
            rng.uniform(0.04, 0.07),
            1.0,
            gloss,
        )
    if kind == "soda_can":
        return material(
            rng,
            [c0, c1, lerp(c0, [0.9, 0.9, 0.9], 0.6)],
            TEX_STRIPES,
            rng.uniform(0.03, 0.06),
            1.0,
            gloss,
        )
    if rng.uniform() < 0.3:
        return material(rng, [c0, c1], TEX_STRIPES, rng.uniform(0.02, 0.05), 0.8, gloss)
    return material(rng, [c0], TEX_CLOUD, 0.05, 0.15, gloss)


def make_object(
    rng, category: str, instance: int, mat: Material, pos_xy, z0: float, scale: float
) -> tuple[list[Part], float, float]:
    """Parts of one object standing at ``pos_xy`` on a support of height ``z0`` (m).

    Returns the parts, the footprint radius (m) and the object height (m).
    """
    x, y = pos_xy
    yaw = rng.uniform(0, 2 * np.pi)
    grey = material(rng, [hsv(0, 0, 0.7)], gloss=0.4)
    if category == "soda_can":
        r, hgt = 0.033 * scale, 0.122 * scale
        parts = [
            cylinder_part(r, hgt, (x, y, z0 + hgt / 2), (0, 0, 1), mat, instance),
            cylinder_part(r * 0.85, 0.004, (x, y, z0 + hgt + 0.001), (0, 0, 1), grey, instance),
        ]
        return parts, r, hgt
    if category == "coffee_mug":
        r, hgt = rng.uniform(0.04, 0.047) * scale, rng.uniform(0.085, 0.1) * scale
        coffee = material(rng, [hsv(0.07, 0.6, 0.18)], gloss=0.3)
        hx, hy = math.cos(yaw), math.sin(yaw)
        parts = [
            cylinder_part(r, hgt, (x, y, z0 + hgt / 2), (0, 0, 1), mat, instance),
            cylinder_part(r * 0.88, 0.004, (x, y, z0 + hgt + 0.0005), (0, 0, 1), coffee, instance),
            torus_part(
                0.028 * scale,
                0.007 * scale,
                (x + hx * (r + 0.012 * scale), y + hy * (r + 0.012 * scale), z0 + hgt * 0.5),
                (-hy, hx, 0.0),
                mat,
                instance,
            ),
        ]
        return parts, r + 0.045 * scale, hgt
    if category == "bowl":
        r = rng.uniform(0.07, 0.095) * scale
        depth = r * rng.uniform(0.55, 0.7)
        parts = [
            shell_part(
                r, depth / r, (x, y, z0 + depth), mat, upper=False, instance=instance, yaw=yaw
            )
        ]
        return parts, r, depth
    if category == "cap":
        r = rng.uniform(0.085, 0.1) * scale
        crown = r * 0.75
        hx, hy = math.cos(yaw), math.sin(yaw)
        visor_len = 0.08 * scale
        parts = [
            shell_part(r, 0.75, (x, y, z0 + 0.003), mat, upper=True, instance=instance, yaw=yaw),
            box_part(
                (visor_len, 1.6 * r, 0.006),
                (
                    x + hx * (r + visor_len / 2 - 0.01),
                    y + hy * (r + visor_len / 2 - 0.01),
                    z0 + 0.006,
                ),
                mat,
                yaw,
                instance,
            ),
            sphere_part(0.008, (x, y, z0 + crown + 0.006), mat, instance),
        ]
        return parts, r + visor_len, crown
    if category == "cereal_box":
        wdt, dep, hgt = (
            rng.uniform(0.19, 0.26) * scale,
            rng.uniform(0.06, 0.08) * scale,
            rng.uniform(0.27, 0.33) * scale,
        )
        if rng.uniform() < 0.3:  # lying flat
            dep, hgt = hgt, dep
        parts = [
            box_part(
                (wdt, dep, hgt),
                (x, y, z0 + hgt / 2),
                mat,
                yaw,
                instance,
                offset=rng.uniform(0, 1, 3),
            )
        ]
        return parts, 0.5 * math.hypot(wdt, dep), hgt
    if category == "flashlight":
        r, length = rng.uniform(0.014, 0.02) * scale, rng.uniform(0.15, 0.22) * scale
        rh, lh = r * 1.45, 0.045 * scale
        axis = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        c_body = np.array([x, y, z0 + rh]) - axis * lh / 2
        lens = material(rng, [hsv(0.6, 0.05, 0.9)], gloss=0.8)
        parts = [
            cylinder_part(r, length, c_body, axis, mat, instance),
            cylinder_part(rh, lh, c_body + axis * (length + lh) / 2, axis, mat, instance),
            cylinder_part(
                rh * 0.8, 0.003, c_body + axis * ((length / 2) + lh + 0.001), axis, lens, instance
            ),
        ]
        return parts, (length + lh) / 2, 2 * rh
    raise ValueError(f"unknown category {category!r}")


def place_disc(
    rng, rect, radius: float, placed: list[tuple[float, float, float]], tries: int = 300
) -> tuple[float, float] | None:
    """A point of the rectangle (xmin, xmax, ymin, ymax) whose disc of ``radius`` is inside it
    and clear of the discs ``placed`` (x, y, r)."""
    xmin, xmax, ymin, ymax = rect
    for _ in range(tries):
        if xmax - xmin < 2 * radius or ymax - ymin < 2 * radius:
            return None
        px = rng.uniform(xmin + radius, xmax - radius)
        py = rng.uniform(ymin + radius, ymax - radius)
        if all(math.hypot(px - qx, py - qy) > radius + qr + 0.03 for qx, qy, qr in placed):
            return px, py
    return None


def place_objects(rng, parts: list[Part], supports: list[tuple], style: Style) -> list[dict]:
    """Draw, colour and place the ground-truth objects of a room on its ``supports``
    (``(name, (x, y), yaw, length, width, height)``, the table first); their parts are
    added to ``parts``.  Returns the objects' descriptions, in instance order."""
    side = len(supports) > 1
    n_obj = int(rng.integers(OBJECTS_PER_ROOM[0], OBJECTS_PER_ROOM[1] + 1))
    n_side = int(rng.integers(1, 3)) if side else 0
    cats = list(rng.permutation(CATEGORIES))
    objects: list[dict] = []
    placed: dict[str, list] = {s[0]: [] for s in supports}
    while len(cats) < n_obj + 6:  # spare candidates for objects that find no room
        cats += list(rng.permutation(CATEGORIES))
    for k in range(n_obj + 6):
        if len(objects) == n_obj:
            break
        cat = str(cats[k])
        mat = object_material(rng, style, cat)
        instance = len(objects) + 1
        probe, radius, _ = make_object(
            rng, cat, instance, mat, (0.0, 0.0), 0.0, rng.uniform(0.9, 1.1)
        )
        # the side table first for the last n_side objects, the table otherwise or if full
        order = supports[::-1] if k >= n_obj - n_side else supports[:1]
        for sup in order:
            name, (scx, scy), syaw, sl, sw, sh = sup
            spot = place_disc(
                rng,
                (-sl / 2 + 0.04, sl / 2 - 0.04, -sw / 2 + 0.04, sw / 2 - 0.04),
                radius,
                placed[name],
            )
            if spot is not None:
                break
        if spot is None:
            continue
        placed[name].append((spot[0], spot[1], radius))
        wx, wy = to_world(spot, (scx, scy), syaw)
        obj_parts = []
        for p in probe:  # move the probe object to its place
            shift_v = np.array([wx, wy, sh])
            p.vertices = p.vertices + shift_v
            p.centre = p.centre + shift_v
            obj_parts.append(p)
        parts.extend(obj_parts)
        colour = np.clip(mat.palette[0] * 255, 0, 255).round().astype(int).tolist()
        size = (np.ptp(np.concatenate([p.vertices for p in obj_parts]), axis=0)).round(4)
        objects.append(
            {
                "instance": instance,
                "category": cat,
                "colour_rgb": colour,
                "size_m": size.tolist(),
                "position_m": [round(wx, 4), round(wy, 4), round(sh, 4)],
                "support": name,
            }
        )
    return objects
