"""Surface appearance: colours, materials and the colour design of a room.

A material is a palette of four colours, a procedural texture (``TEX_*``, evaluated by
:class:`rliac.data.synthetic.render.SceneModel`), a gloss value and a "no depth return"
flag.  Textures are solid (3-D) procedural functions of the hit point in the part's own
texture frame: value-like noise from sums of random sinusoids (``cloud``), wood rings,
checkers, stripes and palette cells (a hash of the integer cell).

A per-room ``difficulty`` ``d`` in [0, 1] sets how far object colours are from the
background colours (:class:`Style`): at 0 the objects have saturated colours on a plain
neutral table in a plain room; as ``d`` grows the table becomes a cloth of palette cells
(busier and more contrasted), the walls, floor and clutter are pulled towards the same
room palette (of ``PALETTE_HUES``, 4 to 7 hues), and the object colours, in
``OBJECT_HUES`` (2 to 8) hues that keep at least ``object_hue_margin(d)`` (0.1 cycles at
0, 0.025 at 1) from every palette hue, go from vivid to the palette's saturation and
brightness.  Every room stays learnable from its frames (object and background colours
never share a hue); harder rooms need more frames.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass, field

import numpy as np

OBJECT_HUE_MARGIN = (0.025, 0.1)
"""Smallest hue distance (cycles) between an object colour and every colour of its room's
palette, in the hardest and in the easiest room: hard rooms hide objects among
background colours of nearby hues (learnable, from more frames)."""
PALETTE_HUES = (4, 7)
"""Number of hues of a room's background palette, in the easiest and the hardest room."""
OBJECT_HUES = (2, 8)
"""Number of hues the objects of a room are coloured in, in the easiest and the hardest
room: one frame shows all the object colours of an easy room, not of a hard one."""

TEX_PLAIN, TEX_CLOUD, TEX_WOOD, TEX_CHECKER, TEX_STRIPES, TEX_CELLS = range(6)


def hsv(h: float, s: float, v: float) -> np.ndarray:
    """RGB colour in [0, 1], shape (3,), float64, from hue (cycles), saturation, value."""
    return np.array(colorsys.hsv_to_rgb(h % 1.0, min(max(s, 0.0), 1.0), min(max(v, 0.0), 1.0)))


def jitter(rng: np.random.Generator, rgb: np.ndarray, dh: float, ds: float, dv: float):
    """A colour near ``rgb`` (3,): its hue, saturation and value moved by up to ``dh``,
    ``ds`` and ``dv``."""
    h, s, v = colorsys.rgb_to_hsv(*np.clip(rgb, 0.0, 1.0))
    return hsv(h + rng.uniform(-dh, dh), s + rng.uniform(-ds, ds), v + rng.uniform(-dv, dv))


def lerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    """``(1 - t) a + t b`` (3,) float64 of two colours."""
    return (1.0 - t) * np.asarray(a, float) + t * np.asarray(b, float)


@dataclass
class Material:
    """Surface appearance of a part.

    Attributes
    ----------
    palette : ndarray, (4, 3) float
        RGB colours in [0, 1]; textures blend or pick among them.
    texture : int
        One of ``TEX_*``.
    scale_m : float
        Spatial period of the texture (m).
    contrast : float
        Blend amount in [0, 1] from ``palette[0]`` towards the texture's other colours.
    gloss : float
        Strength of the specular highlight (0 = matte).
    no_depth : bool
        The surface returns no depth (screen).
    reflective : bool
        Shaded as a dark mirror of a fake environment (screen).
    """

    palette: np.ndarray
    texture: int = TEX_PLAIN
    scale_m: float = 0.1
    contrast: float = 1.0
    gloss: float = 0.0
    no_depth: bool = False
    reflective: bool = False


def material(
    rng: np.random.Generator, colours, texture=TEX_PLAIN, scale_m=0.1, contrast=1.0, gloss=0.0, **kw
) -> Material:
    """Material from 1-4 colours (missing ones are jittered copies of the first)."""
    cols = [np.asarray(c, float) for c in colours]
    while len(cols) < 4:
        cols.append(jitter(rng, cols[0], 0.02, 0.1, 0.15))
    return Material(
        np.stack(cols[:4]), texture, float(scale_m), float(contrast), float(gloss), **kw
    )


@dataclass
class Style:
    """Colour design of one room from its difficulty."""

    difficulty: float
    palette: list[np.ndarray]  # room palette, PALETTE_HUES colours
    hues: np.ndarray = field(default_factory=lambda: np.zeros(0))  # their hues (cycles)
    object_hues: np.ndarray = field(default_factory=lambda: np.zeros(0))  # objects' hues

    def background(self, rng, neutral: np.ndarray, amount: float = 1.0) -> np.ndarray:
        """A background colour: ``neutral`` pulled towards a palette colour by difficulty."""
        p = self.palette[rng.integers(len(self.palette))]
        return lerp(neutral, jitter(rng, p, 0.02, 0.05, 0.06), self.difficulty * amount)

    def object_colour(self, rng) -> np.ndarray:
        """An object colour: one of the room's object hues, each at least
        :func:`object_hue_margin` away from every hue of the room palette (at most 0.45 of
        the palette's widest hue gap), with the saturation and value of vivid colours at
        difficulty 0 and of the palette's colours at 1."""
        d = self.difficulty
        if len(self.object_hues):
            hue = float(self.object_hues[rng.integers(len(self.object_hues))])
        else:
            hue = free_hue(rng, self.hues, object_hue_margin(d))
        sat = lerp(rng.uniform(0.75, 1.0), rng.uniform(0.45, 0.65), d)
        val = lerp(rng.uniform(0.55, 0.95), rng.uniform(0.5, 0.8), d)
        return hsv(hue, float(sat), float(val))


def free_hue(rng, hues: np.ndarray, margin: float) -> float:
    """A hue (cycles) drawn uniformly among those at least ``min(margin, 0.45 g)`` from
    every one of ``hues``, ``g`` the widest gap between them."""
    if not len(hues):
        return float(rng.uniform())
    h = np.sort(np.asarray(hues, float) % 1.0)
    nxt = np.append(h[1:], h[0] + 1.0)
    margin = min(margin, 0.45 * float((nxt - h).max()))
    lengths = np.maximum(nxt - h - 2 * margin, 0.0)  # free arc k: h[k] + margin onwards
    cum = np.cumsum(lengths)
    u = rng.uniform(0.0, cum[-1])
    k = min(int(np.searchsorted(cum, u, side="right")), len(h) - 1)
    return float((h[k] + margin + u - (cum[k] - lengths[k])) % 1.0)


def object_hue_margin(difficulty: float) -> float:
    """Smallest hue distance (cycles) between an object colour and the room palette."""
    lo, hi = OBJECT_HUE_MARGIN
    return hi + (lo - hi) * float(difficulty)


def hue_distance(h: float, hues: np.ndarray) -> np.ndarray:
    """Circular distances (cycles, in [0, 0.5]) between hue ``h`` and ``hues``."""
    d = np.abs((np.asarray(hues) - h) % 1.0)
    return np.minimum(d, 1.0 - d)


def room_style(rng: np.random.Generator, difficulty: float) -> Style:
    lo, hi = PALETTE_HUES
    n = lo + int(round((hi - lo) * float(difficulty)))
    h0 = rng.uniform()
    hues = h0 + np.sort(rng.uniform(0, 1, n))
    palette = [hsv(h, rng.uniform(0.45, 0.65), rng.uniform(0.5, 0.8)) for h in hues]
    margin = object_hue_margin(difficulty)
    lo, hi = OBJECT_HUES
    n_obj = lo + int(round((hi - lo) * float(difficulty)))
    object_hues = np.array([free_hue(rng, hues % 1.0, margin) for _ in range(n_obj)])
    return Style(float(difficulty), palette, hues % 1.0, object_hues)


@dataclass(frozen=True)
class RoomMaterials:
    """The materials of a room's table, walls, floor, ceiling, skirting and metal parts."""

    table: Material
    wall: Material
    floor: Material
    ceiling: Material
    skirting: Material
    metal: Material


def room_materials(rng: np.random.Generator, style: Style) -> RoomMaterials:
    """Draw the materials of a room in its colour design ``style``."""
    d = style.difficulty
    neutral_table = hsv(rng.uniform(0.05, 0.13), rng.uniform(0.04, 0.14), rng.uniform(0.6, 0.8))
    tcols = [
        lerp(jitter(rng, neutral_table, 0.01, 0.03, 0.08), p, d)
        for p in rng.permutation(style.palette)[:4]
    ]
    if d < 0.15:  # plain light wood or laminate
        table_mat = material(
            rng,
            [neutral_table, lerp(neutral_table, [0.5, 0.4, 0.3], 0.2)],
            TEX_WOOD if rng.uniform() < 0.5 else TEX_CLOUD,
            rng.uniform(0.02, 0.05),
            0.25 + d,
        )
    else:  # table cloth of palette cells, busier and more contrasted with difficulty
        table_mat = material(
            rng, tcols, TEX_CELLS, rng.uniform(0.04, 0.08) * (1.3 - 0.5 * d), min(1.0, 1.1 * d)
        )
    wall_neutral = hsv(rng.uniform(0.05, 0.6), rng.uniform(0.02, 0.1), rng.uniform(0.75, 0.92))
    wall_cols = [style.background(rng, wall_neutral, 0.8) for _ in range(4)]
    wall_mat = material(
        rng,
        wall_cols,
        TEX_STRIPES if d > 0.6 else TEX_CLOUD,
        rng.uniform(0.08, 0.25) if d > 0.6 else 0.6,
        0.1 + 0.6 * d,
    )
    floor_neutral = hsv(rng.uniform(0.0, 0.12), rng.uniform(0.05, 0.3), rng.uniform(0.3, 0.55))
    floor_cols = [style.background(rng, floor_neutral, 0.6) for _ in range(2)]
    floor_mat = material(
        rng,
        floor_cols,
        [TEX_WOOD, TEX_CLOUD, TEX_CHECKER][rng.integers(3)],
        rng.uniform(0.05, 0.4),
        0.3 + 0.4 * d,
    )
    ceiling_mat = material(rng, [hsv(0, 0, 0.92)], TEX_CLOUD, 0.5, 0.05)
    skirting = material(rng, [style.background(rng, hsv(0.1, 0.05, 0.8), 0.6)])
    metal = material(rng, [hsv(0, 0, rng.uniform(0.25, 0.6))], gloss=0.3)
    return RoomMaterials(table_mat, wall_mat, floor_mat, ceiling_mat, skirting, metal)
