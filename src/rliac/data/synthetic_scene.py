"""Geometry, materials, camera paths and the RGB-D renderer of the synthetic building.

Scene model
-----------
Every sequence is one static scene made of *parts*: triangle meshes built with Open3D
(``TriangleMesh.create_box / create_cylinder / create_sphere / create_torus``), each
added to an ``open3d.t.geometry.RaycastingScene`` as its own geometry, so the geometry
id of a hit names the part.  A part has a material (a palette of four colours, a
procedural texture, a gloss value, a "no depth return" flag), a shading model (flat face
normals, interpolated vertex normals, or analytic cylinder normals) and an object
instance (0 for everything that is not a ground-truth object).

* A **room** (gravity-aligned frame, z up, floor at z = 0, origin at the room centre) is
  a small meeting room like those of RGB-D Scenes v1: a floor, four walls, a ceiling,
  skirting boards, a table (top + four legs), often a small side table next to it,
  ``OBJECTS_PER_ROOM`` (5-9) everyday objects of their real sizes standing on these
  supports (the dataset's categories ``bowl, cap, cereal_box, coffee_mug, flashlight,
  soda_can``), office chairs pushed in at the table where the camera's arc leaves a gap
  (a five-star base on casters, an upholstered seat, a backrest above a lumbar gap,
  mostly armrests) and sometimes one against a wall, a wall-mounted display whose screen
  returns no depth, and non-salient clutter against the walls: a door in its frame,
  cabinets, radiators, a window, posters.  A per-room ``difficulty`` ``d`` in [0, 1]
  sets how far object colours are from the background colours: at 0 the objects have
  saturated colours on a plain neutral table in a plain room; as ``d`` grows the table
  becomes a cloth of palette cells (busier and more contrasted), the walls, floor and
  clutter are pulled towards the same room palette (of ``PALETTE_HUES``, 4 to 7 hues),
  and the object colours, in ``OBJECT_HUES`` (2 to 8) hues that keep at least
  ``object_hue_margin(d)`` (0.1 cycles at 0, 0.025 at 1) from every palette hue, go
  from vivid to the palette's saturation and brightness.  Every room
  stays learnable from its frames (object and background colours never share a hue);
  harder rooms need more frames.
* A **corridor** (x along the corridor) has a floor of irregular tiles, walls with doors,
  light switches, posters and radiators, ceiling lights, and no object.

Textures are solid (3-D) procedural functions of the hit point in the part's own
texture frame: value-like noise from sums of random sinusoids (``cloud``), wood rings,
checkers, stripes and palette cells (a hash of the integer cell).  Shading is Lambert
from point lights (the key light casts shadows, found with a second ray cast from one
pixel in ``SHADOW_STRIDE`` x ``SHADOW_STRIDE``) plus a
hemispheric ambient term, Blinn-Phong highlights on glossy parts and a fake environment
reflection on the screen; then a smooth per-frame exposure gain, vignetting, a slight
blur and Gaussian pixel noise, quantised to uint8.

Camera
------
A Kinect on a robot: OpenCV axes (x right, y down, z forward), ``CAMERA_ABOVE_TABLE_M``
(0.45-0.7 m) above the table top on average, so about 1.2-1.45 m high, no systematic
roll.  In a room it moves along an arc of 200-300 degrees of an ellipse around the table
(``CAMERA_CLEARANCE_M``, 0.5-0.7 m, from its edge) while looking at the table; radius,
height, look-at point, yaw, pitch and roll carry smooth wobbles that are functions of
the arc angle, so a frame-to-frame step is a few cm and 1-3 degrees.  Short sequences
cover a shorter arc (at most ``MAX_ARC_STEP_DEG`` per frame) rather than taking larger
steps.  In a corridor the camera drives along the corridor at ``CORRIDOR_STEP_M`` per
frame with smooth lateral, yaw and pitch wobble.

Depth noise model (Kinect v1)
-----------------------------
``z`` is the z-depth along the optical axis (not the ray length).  The measured depth
is ``z + N(0, sigma(z))`` with ``sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2`` m (Nguyen et
al., 2012), distorted by a smooth disparity error fixed in the image (``z' = 1 / (1 / z
+ e(u, v))``, ``e`` of standard deviation ``DISTORTION_PER_M``: the sensor's residual
depth distortion, a few mm at 1 m), then quantised in inverse depth with a step of
``DISPARITY_STEP_PER_M`` (2.85e-3 / m), i.e. a depth step of about ``2.85e-3 z^2`` m,
then rounded to mm.  No depth (0) is returned: beyond ``max_depth_m`` or nearer than
``MIN_DEPTH_M``; on the screen; at grazing incidence; on a thin band on the far side of
every depth discontinuity; in the projector shadow to the left of foreground edges
(width ``f b (1/z_near - 1/z_far)`` pixels with a 7.5 cm baseline); at a few random
pixels and small blobs.  The object mask is exact (from the part ids) wherever depth is
missing.

Calibration on real frames
--------------------------
The camera's distance and height, the room sizes, the object sizes and counts, the
depth range (``synthetic.max_depth_m``, 5 m) and the distortion are set so that the
median depth of a frame, the share of pixels with depth, the share the depth
segmentation labels salient, the share of object pixels and the depth noise on the
table are within +-30 % of those of the real frames 1-40 of ``meeting_small_1``
(``benchmarks/bench_realism.py`` prints them side by side).
"""

from __future__ import annotations

import colorsys
import contextlib
import functools
import math
from dataclasses import dataclass, field
from typing import Any

import cv2
import numpy as np

from rliac._open3d import import_open3d

CATEGORIES = ("bowl", "cap", "cereal_box", "coffee_mug", "flashlight", "soda_can")
"""Object categories of UW RGB-D Scenes v1 used for the ground-truth objects."""

MIN_DEPTH_M = 0.5
"""Nearest depth the simulated Kinect measures (m)."""
DISPARITY_STEP_PER_M = 2.85e-3
"""Inverse-depth quantisation step (1/m): the depth step is about this times z^2."""
BASELINE_M = 0.075
"""Projector-camera baseline used for the depth shadows (m)."""
DISTORTION_PER_M = 4e-3
"""Standard deviation of the sensor's fixed disparity distortion (1/m): a smooth depth
error of about this times z^2, fixed in the image."""
DISTORTION_WAVES = 6
"""Plane waves summed into the disparity distortion field."""
GRAZING_COS = 0.06
"""No depth where |cos(angle between ray and surface normal)| is below this."""
MAX_ARC_STEP_DEG = 1.7
"""Largest step of the arc angle between successive room frames (degrees)."""
CORRIDOR_STEP_M = 0.045
"""Distance driven between successive corridor frames (m)."""
SHADOW_STRIDE = 2
"""Shadow rays are cast from one pixel in SHADOW_STRIDE x SHADOW_STRIDE (images >= 320 wide)."""
SHADOW_FACTOR = 0.15
"""Fraction of the key light's direct light that reaches a shadowed point."""
LIGHT_RANGE_M = 8.0
"""Lights farther than this from the camera are not evaluated (corridor ceiling lights)."""

CAMERA_CLEARANCE_M = (0.35, 0.55)
"""Range of the distance of the camera's path from the table's edge (m)."""
CAMERA_ABOVE_TABLE_M = (0.45, 0.7)
"""Range of the camera's mean height above the table top (m)."""
LOOK_AT_ABOVE_TABLE_M = (-0.05, 0.1)
"""Range of the height above the table top of the point the camera looks at, above the
table's centre (m): the camera looks down 20-35 degrees, as in the real frames."""
ROOM_SLACK_M = 0.15
"""Largest free space added to each half size of a room beyond what its table, the camera
path and the clutter along the walls need (m)."""
OBJECTS_PER_ROOM = (5, 9)
"""Fewest and most ground-truth objects of a room (on its table and side table)."""
CHAIR_PATH_CLEARANCE_M = 0.6
"""A chair is placed at the table only this far from the camera's path (m)."""

OBJECT_HUE_MARGIN = (0.025, 0.1)
"""Smallest hue distance (cycles) between an object colour and every colour of its room's
palette, in the hardest and in the easiest room: hard rooms hide objects among
background colours of nearby hues (learnable, from more frames)."""
PALETTE_HUES = (4, 7)
"""Number of hues of a room's background palette, in the easiest and the hardest room."""
OBJECT_HUES = (2, 8)
"""Number of hues the objects of a room are coloured in, in the easiest and the hardest
room: one frame shows all the object colours of an easy room, not of a hard one."""

SHADING_FLAT, SHADING_SMOOTH, SHADING_CYLINDER = 0, 1, 2
TEX_PLAIN, TEX_CLOUD, TEX_WOOD, TEX_CHECKER, TEX_STRIPES, TEX_CELLS = range(6)
_N_WAVES = 5


def depth_sigma_m(z_m: np.ndarray) -> np.ndarray:
    """Standard deviation of the simulated Kinect depth noise.

    Parameters
    ----------
    z_m : ndarray, float
        z-depth (m), any shape.

    Returns
    -------
    ndarray, float, same shape
        ``0.0012 + 0.0019 (z - 0.4)^2`` (m).
    """
    return 0.0012 + 0.0019 * (z_m - 0.4) ** 2


# --------------------------------------------------------------------------- colours


def hsv(h: float, s: float, v: float) -> np.ndarray:
    """RGB colour in [0, 1], shape (3,), float64, from hue (cycles), saturation, value."""
    return np.array(colorsys.hsv_to_rgb(h % 1.0, min(max(s, 0.0), 1.0), min(max(v, 0.0), 1.0)))


def _jitter(rng: np.random.Generator, rgb: np.ndarray, dh: float, ds: float, dv: float):
    h, s, v = colorsys.rgb_to_hsv(*np.clip(rgb, 0.0, 1.0))
    return hsv(h + rng.uniform(-dh, dh), s + rng.uniform(-ds, ds), v + rng.uniform(-dv, dv))


def _lerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    return (1.0 - t) * np.asarray(a, float) + t * np.asarray(b, float)


# --------------------------------------------------------------------------- materials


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
        cols.append(_jitter(rng, cols[0], 0.02, 0.1, 0.15))
    return Material(
        np.stack(cols[:4]), texture, float(scale_m), float(contrast), float(gloss), **kw
    )


# --------------------------------------------------------------------------- meshes


def rot_z(yaw: float) -> np.ndarray:
    """Rotation about +z by ``yaw`` (rad), shape (3, 3)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_align_z(axis) -> np.ndarray:
    """A rotation (3, 3) taking +z to the unit vector ``axis``."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    ref = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(ref, a)
    x /= np.linalg.norm(x)
    y = np.cross(a, x)
    return np.stack([x, y, a], axis=1)


def _arrays(mesh) -> tuple[np.ndarray, np.ndarray]:
    return np.asarray(mesh.vertices, float).copy(), np.asarray(mesh.triangles, np.int64).copy()


@dataclass
class Part:
    """One raycast geometry.

    Attributes
    ----------
    vertices : ndarray, (V, 3) float64, world coordinates (m)
    triangles : ndarray, (T, 3) int64
    material : Material
    instance : int
        Ground-truth object instance (1..255), 0 for non-objects.
    shading : int
        ``SHADING_FLAT`` (face normals), ``SHADING_SMOOTH`` (interpolated vertex normals)
        or ``SHADING_CYLINDER`` (radial normals about ``axis`` through ``centre``; caps flat).
    centre, axis : ndarray, (3,) float64
        Cylinder axis (only for ``SHADING_CYLINDER``).
    texture_rotation : ndarray, (3, 3) float64
        World-from-texture rotation; texture coordinates are
        ``texture_rotation.T @ (x - centre) + texture_offset``.
    texture_offset : ndarray, (3,) float64
    vertex_normals : ndarray or None, (V, 3) float64
    """

    vertices: np.ndarray
    triangles: np.ndarray
    material: Material
    instance: int = 0
    shading: int = SHADING_FLAT
    centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    texture_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    texture_offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    vertex_normals: np.ndarray | None = None


def box_part(
    size,
    centre,
    mat: Material,
    yaw: float = 0.0,
    instance: int = 0,
    rotation: np.ndarray | None = None,
    offset=None,
) -> Part:
    """Axis-aligned (then rotated by ``yaw`` about z, or by ``rotation``) box part.

    ``size`` (3,) in m along its local x, y, z; ``centre`` (3,) world (m).
    """
    o3d = import_open3d()
    size = np.asarray(size, float)
    v, t = _arrays(o3d.geometry.TriangleMesh.create_box(*size))
    rot = rot_z(yaw) if rotation is None else np.asarray(rotation, float)
    c = np.asarray(centre, float)
    v = (v - size / 2) @ rot.T + c
    return Part(
        v,
        t,
        mat,
        instance,
        SHADING_FLAT,
        c,
        rot[:, 2],
        rot,
        np.zeros(3) if offset is None else np.asarray(offset, float),
    )


def cylinder_part(
    radius,
    height,
    centre,
    axis,
    mat: Material,
    instance: int = 0,
    resolution: int = 40,
    offset=None,
) -> Part:
    """Closed cylinder of ``radius``/``height`` (m) centred at ``centre`` along ``axis``."""
    o3d = import_open3d()
    v, t = _arrays(o3d.geometry.TriangleMesh.create_cylinder(radius, height, resolution, 1))
    rot = rot_align_z(axis)
    c = np.asarray(centre, float)
    v = v @ rot.T + c
    return Part(
        v,
        t,
        mat,
        instance,
        SHADING_CYLINDER,
        c,
        rot[:, 2],
        rot,
        np.zeros(3) if offset is None else np.asarray(offset, float),
    )


def _smooth_part(mesh, rotation, centre, mat, instance, offset=None) -> Part:
    mesh.compute_vertex_normals()
    v, t = _arrays(mesh)
    n = np.asarray(mesh.vertex_normals, float) @ rotation.T
    c = np.asarray(centre, float)
    return Part(
        v @ rotation.T + c,
        t,
        mat,
        instance,
        SHADING_SMOOTH,
        c,
        rotation[:, 2],
        rotation,
        np.zeros(3) if offset is None else np.asarray(offset, float),
        n,
    )


def shell_part(
    radius,
    scale_z,
    centre,
    mat: Material,
    upper: bool,
    instance: int = 0,
    yaw: float = 0.0,
    resolution: int = 24,
) -> Part:
    """Open half of an ellipsoid (radius ``radius``, half-height ``radius*scale_z``, m).

    ``upper=True`` keeps the dome above the centre (cap crown), ``False`` the cup below it
    (bowl).  The surface is open: a ray sees its inside as well.
    """
    o3d = import_open3d()
    mesh = o3d.geometry.TriangleMesh.create_sphere(radius, resolution)
    v = np.asarray(mesh.vertices, float)
    t = np.asarray(mesh.triangles)
    zt = v[t, 2]
    keep = (zt >= -1e-9).all(axis=1) if upper else (zt <= 1e-9).all(axis=1)
    mesh.triangles = o3d.utility.Vector3iVector(t[keep])
    mesh.remove_unreferenced_vertices()
    mesh.vertices = o3d.utility.Vector3dVector(np.asarray(mesh.vertices) * [1.0, 1.0, scale_z])
    return _smooth_part(mesh, rot_z(yaw), centre, mat, instance)


def sphere_part(radius, centre, mat: Material, instance: int = 0, resolution: int = 16) -> Part:
    """Sphere of ``radius`` (m) at ``centre``."""
    o3d = import_open3d()
    mesh = o3d.geometry.TriangleMesh.create_sphere(radius, resolution)
    return _smooth_part(mesh, np.eye(3), centre, mat, instance)


def torus_part(radius, tube_radius, centre, axis, mat: Material, instance: int = 0) -> Part:
    """Torus of ring ``radius`` and ``tube_radius`` (m) around ``axis`` through ``centre``."""
    o3d = import_open3d()
    mesh = o3d.geometry.TriangleMesh.create_torus(radius, tube_radius, 24, 10)
    return _smooth_part(mesh, rot_align_z(axis), centre, mat, instance)


# --------------------------------------------------------------------------- scene


@dataclass(frozen=True)
class Light:
    """Point light at ``position_m`` (3,) with ``power`` and optional shadows."""

    position_m: tuple[float, float, float]
    power: float
    falloff_m: float = 3.0
    shadows: bool = False


@dataclass(frozen=True)
class RenderedFrame:
    """One rendered RGB-D frame.

    Attributes
    ----------
    rgb : ndarray, (H, W, 3) uint8
    depth_mm : ndarray, (H, W) uint16
        Kinect-like z-depth in mm, 0 = no measurement.
    mask : ndarray, (H, W) uint8
        Exact object instance per pixel, 0 = not an object.
    z_true_m : ndarray, (H, W) float32
        Exact z-depth of the first hit (m), ``inf`` where the ray hits nothing.
    screen : ndarray, (H, W) bool
        Pixels that see a surface without depth return (the wall display's screen).
    """

    rgb: np.ndarray
    depth_mm: np.ndarray
    mask: np.ndarray
    z_true_m: np.ndarray
    screen: np.ndarray


class SceneModel:
    """A static raycast scene with materials and ground-truth objects.

    Parameters
    ----------
    parts : list of Part
    lights : list of Light
    objects : list of dict
        Ground-truth object descriptions (instance, category, colour...), in instance order.
    meta : dict
        Extra scene facts (room size, difficulty, ...) for the info file.
    ambient : float
        Ambient light level.
    seed : int
        Seed of the texture patterns and of the stationary noise fields that frames crop
        their sensor noise from.
    """

    def __init__(
        self,
        parts: list[Part],
        lights: list[Light],
        objects: list[dict],
        meta: dict[str, Any],
        ambient: float = 0.38,
        seed: int = 0,
    ) -> None:
        o3d = import_open3d()
        self.parts = parts
        self.lights = lights
        self.objects = objects
        self.meta = meta
        self.ambient = float(ambient)
        self._scene = o3d.t.geometry.RaycastingScene()
        mats: list[Material] = []
        mat_index: dict[int, int] = {}
        n = len(parts)
        self.part_material = np.zeros(n + 1, np.int32)
        self.part_instance = np.zeros(n + 1, np.uint8)
        self.part_shading = np.zeros(n + 1, np.int8)
        self.part_centre = np.zeros((n + 1, 3), np.float32)
        self.part_axis = np.zeros((n + 1, 3), np.float32)
        self.part_texture = np.zeros((n + 1, 3, 4), np.float32)
        self.tri_offset = np.zeros(n + 1, np.int64)
        tri_normals = []
        offset = 0
        for k, p in enumerate(parts):
            gid = self._scene.add_triangles(
                p.vertices.astype(np.float32), p.triangles.astype(np.uint32)
            )
            if gid != k:  # pragma: no cover - Open3D numbers geometries in order
                raise RuntimeError("unexpected geometry id")
            if id(p.material) not in mat_index:
                mat_index[id(p.material)] = len(mats)
                mats.append(p.material)
            self.part_material[k] = mat_index[id(p.material)]
            self.part_instance[k] = p.instance
            self.part_shading[k] = p.shading
            self.part_centre[k] = p.centre
            self.part_axis[k] = p.axis
            r_t = p.texture_rotation.T
            self.part_texture[k, :, :3] = r_t
            self.part_texture[k, :, 3] = -r_t @ p.centre + p.texture_offset
            self.tri_offset[k] = offset
            if p.vertex_normals is not None:
                tri_normals.append(p.vertex_normals[p.triangles])
            else:
                tri_normals.append(np.zeros((len(p.triangles), 3, 3)))
            offset += len(p.triangles)
        self.tri_vertex_normals = np.concatenate(tri_normals).astype(np.float32)
        self.materials = mats
        m = len(mats)
        self.mat_palette = np.stack([mt.palette for mt in mats]).astype(np.float32)
        self.mat_texture = np.array([mt.texture for mt in mats], np.int8)
        self.mat_scale = np.array([mt.scale_m for mt in mats], np.float32)
        self.mat_contrast = np.array([mt.contrast for mt in mats], np.float32)
        self.mat_gloss = np.array([mt.gloss for mt in mats] + [0.0], np.float32)
        self.mat_no_depth = np.array([mt.no_depth for mt in mats] + [True], bool)
        self.mat_reflective = np.array([mt.reflective for mt in mats] + [False], bool)
        # The miss "part" (index n) gets a black dummy material m.
        self.part_material[n] = m
        wave_rng = np.random.default_rng(np.random.SeedSequence([int(seed), 7]))
        dirs = wave_rng.normal(size=(m, _N_WAVES, 3))
        dirs /= np.linalg.norm(dirs, axis=2, keepdims=True)
        freq = wave_rng.uniform(0.6, 1.6, size=(m, _N_WAVES, 1))
        self.mat_waves = (dirs * freq * 2 * np.pi / self.mat_scale[:, None, None]).astype(
            np.float32
        )
        self.mat_phase = wave_rng.uniform(0, 2 * np.pi, size=(m, _N_WAVES)).astype(np.float32)
        self.mat_seed = wave_rng.integers(1, 2**31, size=m).astype(np.uint32)
        self._ray_cache: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self._noise_seed = int(seed)
        self._noise_cache: dict[tuple[int, int], np.ndarray] = {}

    def _distortion(self, h: int, w: int) -> np.ndarray:
        """The sensor's disparity distortion e(u, v) (h, w) float32 (1/m), fixed per model.

        A smooth field, the sum of ``DISTORTION_WAVES`` plane waves in the image of
        wavelengths a fifth to a half of the image width with random directions and
        phases, scaled to a standard deviation of ``DISTORTION_PER_M``: a depth error of
        about ``DISTORTION_PER_M * z^2`` that stays where it is in the image (the Kinect's
        residual depth distortion) while the camera moves.
        """
        key = (-h, -w)
        if key not in self._noise_cache:
            g = np.random.default_rng(np.random.SeedSequence([self._noise_seed, h, w, 1]))
            v, u = np.mgrid[0:h, 0:w].astype(np.float64) / w
            e = np.zeros((h, w))
            for _ in range(DISTORTION_WAVES):
                a = g.uniform(0, 2 * np.pi)
                k = 2 * np.pi / g.uniform(0.2, 0.5)
                e += np.cos(k * (u * math.cos(a) + v * math.sin(a)) + g.uniform(0, 2 * np.pi))
            e *= DISTORTION_PER_M / e.std()
            self._noise_cache[key] = e.astype(np.float32)
        return self._noise_cache[key]

    def _noise(self, rng: np.random.Generator, h: int, w: int) -> np.ndarray:
        """Sensor noise of one frame, (h, w, 5) float32: 3 RGB and 1 depth standard
        normals, 1 uniform in [0, 1).

        Cropped at a random offset (drawn from ``rng``) from a (2h, 2w, 5) field drawn once
        per model: within a frame the values are independent, and a crop costs far less
        than drawing ~5 values per pixel for every frame.
        """
        if (h, w) not in self._noise_cache:
            g = np.random.default_rng(np.random.SeedSequence([self._noise_seed, h, w]))
            field_ = g.standard_normal((2 * h, 2 * w, 5), dtype=np.float32)
            field_[..., 4] = g.random((2 * h, 2 * w), dtype=np.float32)
            self._noise_cache[(h, w)] = field_
        oy, ox = int(rng.integers(0, h)), int(rng.integers(0, w))
        return self._noise_cache[(h, w)][oy : oy + h, ox : ox + w]

    # ----------------------------------------------------------------- rays

    def _camera_rays(self, intrinsics) -> tuple[np.ndarray, np.ndarray]:
        """Camera-frame ray directions (H*W, 3) float32 with z = 1, and vignetting (H*W,)."""
        key = (
            intrinsics.fx,
            intrinsics.fy,
            intrinsics.cx,
            intrinsics.cy,
            intrinsics.width,
            intrinsics.height,
        )
        if key not in self._ray_cache:
            w, h = int(intrinsics.width), int(intrinsics.height)
            u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
            d = np.stack(
                [
                    (u - intrinsics.cx) / intrinsics.fx,
                    (v - intrinsics.cy) / intrinsics.fy,
                    np.ones_like(u),
                ],
                axis=-1,
            ).reshape(-1, 3)
            r2 = ((u - (w - 1) / 2) ** 2 + (v - (h - 1) / 2) ** 2) / (
                ((w - 1) / 2) ** 2 + ((h - 1) / 2) ** 2
            )
            vignette = (1.0 - 0.22 * r2).reshape(-1)
            self._ray_cache[key] = (d.astype(np.float32), vignette.astype(np.float32))
        return self._ray_cache[key]

    def raycast(self, world_from_camera: np.ndarray, intrinsics) -> dict[str, np.ndarray]:
        """Cast one ray per pixel.

        Parameters
        ----------
        world_from_camera : ndarray, (4, 4) float
            Camera pose (OpenCV camera axes) in the scene frame.
        intrinsics : Intrinsics
            Pinhole model (fx, fy, cx, cy, width, height), 0-indexed pixel centres.

        Returns
        -------
        dict
            ``z_m`` (N,) float32 z-depth (inf = miss), ``part`` (N,) int64 part index
            (``len(parts)`` = miss), ``prim`` (N,) int64, ``uv`` (N, 2) float32,
            ``face_normal`` (N, 3) float32, ``dirs`` (N, 3) float32 world ray directions
            (camera z component 1), ``origin`` (3,) float32; N = H*W in row-major order.
        """
        with _one_blas_thread():
            return self._raycast(world_from_camera, intrinsics)

    def _raycast(self, world_from_camera, intrinsics):
        o3d = import_open3d()
        d_cam, _ = self._camera_rays(intrinsics)
        rot = np.asarray(world_from_camera, np.float32)[:3, :3]
        origin = np.asarray(world_from_camera, np.float32)[:3, 3]
        dirs = d_cam @ rot.T
        rays = np.empty((len(dirs), 6), np.float32)
        rays[:, :3] = origin
        rays[:, 3:] = dirs
        res = self._scene.cast_rays(o3d.core.Tensor(rays))
        z = res["t_hit"].numpy()
        gid = res["geometry_ids"].numpy().astype(np.int64)
        miss = ~np.isfinite(z)
        gid[miss] = len(self.parts)
        prim = res["primitive_ids"].numpy().astype(np.int64)
        prim[miss] = 0
        return {
            "z_m": z,
            "part": gid,
            "prim": prim,
            "uv": res["primitive_uvs"].numpy(),
            "face_normal": res["primitive_normals"].numpy(),
            "dirs": dirs,
            "origin": origin,
        }

    # ----------------------------------------------------------------- render

    def render(
        self,
        world_from_camera: np.ndarray,
        intrinsics,
        rng: np.random.Generator,
        exposure: float = 1.0,
        max_depth_m: float = 4.0,
    ) -> RenderedFrame:
        """Render one frame (RGB, Kinect-like depth, exact mask).

        Parameters
        ----------
        world_from_camera : ndarray, (4, 4) float
            Camera pose in the scene frame, OpenCV camera axes.
        intrinsics : Intrinsics
        rng : numpy.random.Generator
            Source of the sensor noise of this frame.
        exposure : float
            Global gain of the colour camera.
        max_depth_m : float
            Farthest depth returned (m).
        """
        with _one_blas_thread():
            return self._render(world_from_camera, intrinsics, rng, exposure, max_depth_m)

    def _render(self, world_from_camera, intrinsics, rng, exposure, max_depth_m):
        h, w = int(intrinsics.height), int(intrinsics.width)
        hits = self._raycast(world_from_camera, intrinsics)
        z = hits["z_m"]
        part = hits["part"]
        hit = np.isfinite(z)
        # Shading works on pixels sorted by part, so that every part is one slice.
        order = np.argsort(part.astype(np.int16), kind="stable")
        counts = np.bincount(part, minlength=len(self.parts) + 1)
        bounds = np.concatenate([[0], np.cumsum(counts)])
        part_s = part[order]
        dirs_s = hits["dirs"][order]
        z_s = np.where(hit, z, 0.0).astype(np.float32)[order]
        x_s = hits["origin"] + dirs_s * z_s[:, None]
        normal_s = hits["face_normal"][order]
        albedo_s = np.empty_like(x_s)
        for k in np.flatnonzero(counts):
            sl = slice(bounds[k], bounds[k + 1])
            if k == len(self.parts):  # misses
                albedo_s[sl] = 0.0
                continue
            if self.part_shading[k] == SHADING_SMOOTH:
                idx = order[sl]
                self._part_normals(k, x_s[sl], normal_s[sl], hits["prim"][idx], hits["uv"][idx])
            else:
                self._part_normals(k, x_s[sl], normal_s[sl], None, None)
            a = self.part_texture[k]
            albedo_s[sl] = self._texture(int(self.part_material[k]), x_s[sl] @ a[:, :3].T + a[:, 3])
        view_s = dirs_s * (1.0 / _row_norm(dirs_s))[:, None]
        cos_s = _rowdot(normal_s, view_s)
        normal_s *= np.where(cos_s > 0, np.float32(-1.0), np.float32(1.0))[:, None]
        mat_s = self.part_material[part_s]
        lit = self._key_light_visibility(hits, h, w)
        rgb_s = self._shade(
            x_s,
            normal_s,
            view_s,
            mat_s,
            albedo_s,
            hits["origin"],
            None if lit is None else lit[order],
        )
        rgb_lin = np.empty_like(rgb_s)
        rgb_lin[order] = rgb_s
        cos_v = np.empty_like(cos_s)
        cos_v[order] = np.abs(cos_s)
        _, vignette = self._camera_rays(intrinsics)
        rgb_lin *= (np.float32(255.0 * exposure) * vignette)[:, None]
        rgb = rgb_lin.reshape(h, w, 3)
        sigma_blur = 0.55 * w / 640.0
        if sigma_blur >= 0.3:
            rgb = cv2.GaussianBlur(rgb, (0, 0), sigma_blur)
        noise = self._noise(rng, h, w)
        rgb += noise[..., :3] * np.float32(2.2)
        rgb8 = np.clip(np.rint(rgb), 0, 255).astype(np.uint8)
        mat = self.part_material[part]
        screen = (self.mat_no_depth[mat] & hit).reshape(h, w)
        depth_mm = self._kinect_depth(
            z.reshape(h, w),
            cos_v.reshape(h, w),
            screen,
            intrinsics,
            rng,
            max_depth_m,
            noise[..., 3],
            noise[..., 4],
        )
        mask = self.part_instance[part].reshape(h, w)
        z_true = np.where(hit, z, np.inf).astype(np.float32).reshape(h, w)
        return RenderedFrame(rgb8, depth_mm, mask, z_true, screen)

    def _part_normals(self, k: int, x, normal, prim, uv) -> None:
        """Overwrite ``normal`` (K, 3) float32 in place with the unit shading normals of the
        hits ``x`` (K, 3) on part ``k`` (triangles ``prim`` (K,), barycentric ``uv`` (K, 2))."""
        shading = self.part_shading[k]
        if shading == SHADING_SMOOTH:
            tri = self.tri_vertex_normals[self.tri_offset[k] + prim]
            u, v = uv[:, :1], uv[:, 1:]
            normal[:] = tri[:, 0] * (1 - u - v) + tri[:, 1] * u + tri[:, 2] * v
        elif shading == SHADING_CYLINDER:
            axis = self.part_axis[k]
            side = np.abs(_matvec(normal, axis)) < 0.5
            rel = x - self.part_centre[k]
            radial = rel - np.outer(_matvec(rel, axis), axis)
            normal[side] = radial[side]
        else:
            return
        normal *= (1.0 / np.maximum(_row_norm(normal), 1e-9))[:, None]

    def _texture(self, m: int, p: np.ndarray) -> np.ndarray:
        """Albedo (K, 3) of material ``m`` at texture-frame points ``p`` (K, 3) (m)."""
        pal = self.mat_palette[m]
        kind = int(self.mat_texture[m])
        scale = float(self.mat_scale[m])
        contrast = float(self.mat_contrast[m])
        if kind == TEX_PLAIN:
            return np.broadcast_to(pal[0], p.shape).astype(np.float32)
        cloud = self._cloud(m, p)
        if kind == TEX_CLOUD:
            t = np.clip(0.5 + 0.45 * cloud, 0.0, 1.0)[:, None] * contrast
            return pal[0] * (1 - t) + pal[1] * t
        if kind == TEX_WOOD:
            r = np.sqrt(p[:, 1] ** 2 + (p[:, 2] * 0.3) ** 2) / scale + 0.8 * cloud
            plank = np.floor(p[:, 1] / (scale * 6.0))
            f = (r + 0.37 * plank) % 1.0
            t = (np.clip(np.abs(f - 0.5) * 2.0, 0, 1) ** 3)[:, None] * contrast
            base = pal[0] * (1 - 0.12 * contrast * (plank % 2))[:, None]
            return base * (1 - t) + pal[1] * t
        cell = np.floor(p / scale).astype(np.int64)
        if kind == TEX_CHECKER:
            odd = (cell.sum(axis=1) & 1).astype(np.float32)[:, None] * contrast
            col = pal[0] * (1 - odd) + pal[1] * odd
            return col * (1.0 + 0.04 * cloud)[:, None]
        if kind == TEX_STRIPES:
            f = (p[:, 2] / scale) % 1.0
            band = (f < 0.35).astype(np.float32) + (f > 0.8).astype(np.float32) * 2
            col = pal[0] + (np.take(pal, band.astype(np.int64), axis=0) - pal[0]) * contrast
            return col * (1.0 + 0.04 * cloud)[:, None]
        # TEX_CELLS: palette colour per hashed cell (half-period offset in odd rows).
        cell[:, 0] = np.floor(p[:, 0] / scale + 0.5 * (cell[:, 2] & 1)).astype(np.int64)
        h = _hash3(cell, int(self.mat_seed[m]))
        idx = (h % np.uint32(4)).astype(np.int64)
        col = pal[0] + (pal[idx] - pal[0]) * contrast
        return col * (1.0 + 0.05 * cloud)[:, None]

    def _cloud(self, m: int, p: np.ndarray) -> np.ndarray:
        """Smooth pseudo-noise (K,) of roughly unit variance, sum of random sinusoids."""
        arg = p @ self.mat_waves[m].T + self.mat_phase[m]
        return _matvec(np.sin(arg), np.full(_N_WAVES, math.sqrt(2.0 / _N_WAVES), np.float32))

    def _key_light_visibility(self, hits: dict[str, np.ndarray], h: int, w: int):
        """Shadow factor (N,) float32 of the first shadow-casting light, image order.

        1 where the light is visible, ``SHADOW_FACTOR`` where it is occluded; the shadow
        rays are cast from every ``SHADOW_STRIDE``-th pixel in each direction and the result
        repeated over the block.  None if no light casts shadows.
        """
        lights = [lt for lt in self.lights if lt.shadows]
        if not lights:
            return None
        o3d = import_open3d()
        stride = SHADOW_STRIDE if w >= 320 else 1
        grid = np.arange(h * w).reshape(h, w)[::stride, ::stride].ravel()
        z = hits["z_m"][grid]
        z = np.where(np.isfinite(z), z, 0.0).astype(np.float32)
        dirs = hits["dirs"][grid]
        x = hits["origin"] + dirs * z[:, None]
        n = hits["face_normal"][grid]
        n *= np.where(_rowdot(n, dirs) > 0, np.float32(-1.0), np.float32(1.0))[:, None]
        pos = np.asarray(lights[0].position_m, np.float32)
        rays = np.empty((len(grid), 6), np.float32)
        np.multiply(n, np.float32(2e-3), out=rays[:, :3])
        rays[:, :3] += x
        np.subtract(pos, x, out=rays[:, 3:])
        occ = self._scene.test_occlusions(o3d.core.Tensor(rays), tnear=0.0, tfar=0.999).numpy()
        lit = np.where(occ, np.float32(SHADOW_FACTOR), np.float32(1.0))
        gh, gw = -(-h // stride), -(-w // stride)
        lit = np.repeat(np.repeat(lit.reshape(gh, gw), stride, 0), stride, 1)[:h, :w]
        return np.ascontiguousarray(lit).ravel()

    def _shade(self, x, normal, view, mat, albedo, camera=None, lit=None) -> np.ndarray:
        """Linear RGB (N, 3) float32 in [0, ~1] from Lambert + ambient + highlights.

        ``x``, ``normal`` (facing the camera), ``view`` (unit ray directions) and
        ``albedo`` are (N, 3) float32, ``mat`` (N,) material indices, ``lit`` (N,) the
        shadow factor of the first shadow-casting light.  Lights farther than
        ``LIGHT_RANGE_M`` from ``camera`` (3,) are skipped.
        """
        light = np.float32(self.ambient) + np.float32(0.12) * normal[:, 2]
        xx = _rowdot(x, x)
        nx = _rowdot(normal, x)
        glossy = np.flatnonzero(self.mat_gloss[mat] > 0)
        spec = np.zeros(len(glossy), np.float32)
        for li, lt in enumerate(self.lights):
            pos = np.asarray(lt.position_m, np.float32)
            if camera is not None and np.linalg.norm(pos - camera) > LIGHT_RANGE_M:
                continue
            # |L - x|^2 and n.(L - x) without (N, 3) temporaries
            dist2 = np.maximum(xx - 2.0 * _matvec(x, pos) + pos @ pos, 1e-12)
            inv_d = 1.0 / np.sqrt(dist2)
            lam = np.maximum((_matvec(normal, pos) - nx) * inv_d, 0.0)
            power = np.float32(lt.power) / (1.0 + dist2 * np.float32(1.0 / lt.falloff_m**2))
            if lt.shadows and lit is not None:
                lam *= lit
                lit = None  # only the first shadow-casting light has shadows
            light += lam * power
            if li == 0 and glossy.size:
                ldir = (pos - x[glossy]) * inv_d[glossy, None]
                half = ldir - view[glossy]
                half *= (1.0 / np.maximum(_row_norm(half), 1e-6))[:, None]
                cos_h = np.maximum(_rowdot(normal[glossy], half), 0.0)
                spec += cos_h**40 * power[glossy] * (lam[glossy] > 0)
        rgb = albedo * light[:, None]
        if glossy.size:
            rgb[glossy] += (spec * self.mat_gloss[mat[glossy]])[:, None]
        refl = np.flatnonzero(self.mat_reflective[mat])
        if refl.size:
            v = view[refl]
            n = normal[refl]
            r = v - 2.0 * _rowdot(v, n)[:, None] * n
            env = 0.06 + 0.22 * np.clip(r[:, 2], 0, 1) ** 2 + 0.08 * (np.abs(r[:, 0]) > 0.55)
            rgb[refl] = albedo[refl] * 0.6 + env[:, None].astype(np.float32) * np.float32(
                [0.85, 0.9, 1.0]
            )
        return rgb

    def _kinect_depth(
        self, z_m, cos_v, screen, intrinsics, rng, max_depth_m, normal01, uniform01
    ) -> np.ndarray:
        """Kinect-like depth (H, W) uint16 mm from exact z-depth (H, W) float32 (m).

        ``cos_v`` (H, W) is |cos| of the incidence angle, ``screen`` (H, W) bool the pixels
        without return, ``normal01`` and ``uniform01`` (H, W) float32 the frame's standard
        normal and uniform noise; ``rng`` draws the dropout blobs.
        """
        h, w = z_m.shape
        finite = np.isfinite(z_m)
        z = np.where(finite, z_m, 1e3).astype(np.float32)
        noisy = z + depth_sigma_m(z) * normal01
        # the sensor's fixed low-frequency disparity error: z' = 1 / (1 / z + e(u, v))
        noisy = noisy / (1.0 + noisy * self._distortion(h, w))
        inv = np.rint(1.0 / (noisy * DISPARITY_STEP_PER_M))
        zq = 1.0 / (np.maximum(inv, 1.0) * DISPARITY_STEP_PER_M)
        valid = finite & ~screen & (z >= MIN_DEPTH_M) & (zq <= max_depth_m)
        valid &= cos_v >= GRAZING_COS
        # Thin band of no depth on the far side of each depth discontinuity.
        band = max(1, round(w / 640))
        edge = np.zeros((h, w), bool)
        for axis in (0, 1):
            a = np.diff(z, axis=axis)
            zmin = np.minimum(z[:-1] if axis == 0 else z[:, :-1], z[1:] if axis == 0 else z[:, 1:])
            jump = np.abs(a) > 0.04 + 0.03 * zmin
            far_first = jump & (a < 0)  # the first pixel is the farther one
            far_second = jump & (a > 0)
            if axis == 0:
                edge[:-1] |= far_first
                edge[1:] |= far_second
            else:
                edge[:, :-1] |= far_first
                edge[:, 1:] |= far_second
        if band > 1:
            edge = cv2.dilate(edge.astype(np.uint8), np.ones((band, band), np.uint8)) > 0
        valid &= ~edge
        # Projector shadow to the left of foreground edges: the background pixel at column u
        # is shadowed by an edge at e > u when e - u < f b (1/z_near - 1/z_far).
        fb = intrinsics.fx * BASELINE_M
        zl, zr = z[:, :-1], z[:, 1:]
        shadow_px = fb * (1.0 / zr - 1.0 / zl)
        is_edge = zl > zr + 0.04 + 0.03 * zr
        cols = np.arange(1, w, dtype=np.float32)[None, :]
        reach = np.where(is_edge, cols - shadow_px, np.inf).astype(np.float32)
        reach_min = np.minimum.accumulate(reach[:, ::-1], axis=1)[:, ::-1]
        shadow = np.zeros((h, w), bool)
        shadow[:, :-1] = reach_min <= np.arange(w - 1, dtype=np.float32)[None, :]
        valid &= ~shadow
        # Random dropouts: isolated pixels and a few small blobs.
        valid &= uniform01 >= 0.002
        n_blobs = rng.poisson(2.0 * w * h / (640 * 480))
        if n_blobs:
            blobs = np.zeros((h, w), np.uint8)
            for cx, cy, r in zip(
                rng.uniform(0, w, n_blobs),
                rng.uniform(0, h, n_blobs),
                rng.uniform(1.0, 4.0, n_blobs) * w / 640,
                strict=True,
            ):
                cv2.circle(blobs, (int(cx), int(cy)), max(1, int(round(r))), 1, -1)
            valid &= blobs == 0
        depth_mm = np.where(valid, np.rint(zq * 1000.0), 0.0)
        return depth_mm.astype(np.uint16)


@functools.cache
def _blas_controller():
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover - installed with scikit-learn
        return None
    return ThreadpoolController()


@contextlib.contextmanager
def _one_blas_thread():
    """Run the block with one BLAS thread: the renderer's matrix products have an inner
    dimension of 3-5, where BLAS threads only add synchronisation (and stall badly when the
    cores are shared with other jobs)."""
    controller = _blas_controller()
    if controller is None:  # pragma: no cover
        yield
        return
    with controller.limit(limits=1, user_api="blas"):
        yield


def _matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``a @ v`` (N,) for ``a`` (N, K) float32, ``v`` (K,), as a sum of scaled columns
    (faster than NumPy's matrix-vector path for small K, and free of BLAS threads)."""
    v = np.asarray(v, np.float32)
    out = a[:, 0] * v[0]
    for k in range(1, a.shape[1]):
        out += a[:, k] * v[k]
    return out


def _rowdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise dot products (N,) of ``a`` and ``b`` (N, 3) float32."""
    out = a[:, 0] * b[:, 0]
    out += a[:, 1] * b[:, 1]
    out += a[:, 2] * b[:, 2]
    return out


def _row_norm(a: np.ndarray) -> np.ndarray:
    """Euclidean norms (N,) of the rows of ``a`` (N, 3)."""
    return np.sqrt(_rowdot(a, a))


def _hash3(cell: np.ndarray, seed: int) -> np.ndarray:
    """Integer hash (K,) uint32 of integer cells (K, 3)."""
    c = cell.astype(np.int64) & 0xFFFFFFFF
    h = (c[:, 0] * 0x8DA6B343) ^ (c[:, 1] * 0xD8163841) ^ (c[:, 2] * 0xCB1AB31F) ^ seed
    h &= 0xFFFFFFFF
    h ^= h >> 13
    h = (h * 0x5BD1E995) & 0xFFFFFFFF
    h ^= h >> 15
    return h.astype(np.uint32)


# --------------------------------------------------------------------------- camera


def look_rotation(forward, roll: float = 0.0) -> np.ndarray:
    """World-from-camera rotation (3, 3), OpenCV axes, camera z along ``forward``, no roll
    about it except ``roll`` (rad); world z is up."""
    f = np.asarray(forward, float)
    f = f / np.linalg.norm(f)
    right = np.cross(f, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(f, right)
    c, s = math.cos(roll), math.sin(roll)
    x = c * right + s * down
    y = -s * right + c * down
    return np.stack([x, y, f], axis=1)


def _wobble(rng: np.random.Generator, amplitude: float, freqs=(0.8, 3.0), n: int = 3):
    """Smooth random function ``g(s)``: a sum of ``n`` sinusoids with frequencies (cycles per
    unit of ``s``) in ``freqs`` and total amplitude about ``amplitude``."""
    f = rng.uniform(*freqs, size=n)
    ph = rng.uniform(0, 2 * np.pi, size=n)
    a = rng.uniform(0.5, 1.0, size=n)
    a *= amplitude / a.sum()

    def g(s: np.ndarray) -> np.ndarray:
        return (a * np.sin(2 * np.pi * f * np.asarray(s, float)[..., None] + ph)).sum(axis=-1)

    return g


def _poses(position, forward, roll) -> np.ndarray:
    n = len(position)
    poses = np.tile(np.eye(4), (n, 1, 1))
    for i in range(n):
        poses[i, :3, :3] = look_rotation(forward[i], roll[i])
        poses[i, :3, 3] = position[i]
    return poses


def room_trajectory(rng: np.random.Generator, meta: dict, n_frames: int) -> np.ndarray:
    """Camera poses (n_frames, 4, 4) world-from-camera along an arc around the table.

    ``meta`` holds the table layout written by :func:`build_room` (``path_centre``,
    ``path_axes``, ``path_yaw``, ``arc_start``, ``arc_sweep``, ``look_at``).
    """
    cx, cy = meta["path_centre"]
    a0, b0 = meta["path_axes"]
    yaw0 = meta["path_yaw"]
    sweep = min(meta["arc_sweep"], math.radians(MAX_ARC_STEP_DEG) * max(n_frames - 1, 0))
    theta = meta["arc_start"] + sweep * np.linspace(0.0, 1.0, n_frames)
    turn = theta / (2 * np.pi)  # wobble frequencies are in cycles per turn around the table
    radius = _wobble(rng, 0.12, (2.0, 6.0))(turn)
    height = meta["camera_height_m"] + _wobble(rng, 0.04, (1.0, 4.0))(turn)
    look_dx = _wobble(rng, 0.15, (1.0, 3.0))(turn)
    look_dy = _wobble(rng, 0.15, (1.0, 3.0))(turn)
    yaw_off = np.radians(_wobble(rng, 4.0, (2.0, 5.0))(turn))
    pitch_off = np.radians(_wobble(rng, 2.0, (2.0, 5.0))(turn))
    roll = np.radians(_wobble(rng, 1.0, (2.0, 5.0))(turn))
    local = np.stack([(a0 + radius) * np.cos(theta), (b0 + radius) * np.sin(theta)], axis=1)
    pos_xy = local @ rot_z(yaw0)[:2, :2].T + [cx, cy]
    position = np.column_stack([pos_xy, height])
    tx, ty, tz = meta["look_at"]
    target = np.column_stack([tx + look_dx, ty + look_dy, np.full(n_frames, tz)])
    forward = target - position
    yaw = np.arctan2(forward[:, 1], forward[:, 0]) + yaw_off
    horiz = np.hypot(forward[:, 0], forward[:, 1])
    pitch = np.arctan2(-forward[:, 2], horiz) + pitch_off  # positive = looking down
    fwd = np.column_stack(
        [np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), -np.sin(pitch)]
    )
    return _poses(position, fwd, roll)


def corridor_trajectory(rng: np.random.Generator, meta: dict, n_frames: int) -> np.ndarray:
    """Camera poses (n_frames, 4, 4) world-from-camera driving along the corridor (+x)."""
    length = meta["length_m"]
    x0 = rng.uniform(0.8, 1.4)
    travel = min(CORRIDOR_STEP_M * max(n_frames - 1, 0), length - x0 - 1.2)
    s = x0 + travel * np.linspace(0.0, 1.0, n_frames)
    half_w = meta["width_m"] / 2
    y = _wobble(rng, min(0.25, half_w - 0.6), (0.08, 0.25))(s)
    height = meta["camera_height_m"] + _wobble(rng, 0.03, (0.1, 0.4))(s)
    yaw = np.radians(_wobble(rng, 16.0, (0.08, 0.3))(s))
    pitch = np.radians(meta["camera_pitch_deg"] + _wobble(rng, 2.0, (0.1, 0.5))(s))
    roll = np.radians(_wobble(rng, 1.0, (0.1, 0.5))(s))
    position = np.column_stack([s, y, height])
    fwd = np.column_stack(
        [np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw), -np.sin(pitch)]
    )
    return _poses(position, fwd, roll)


# --------------------------------------------------------------------------- rooms


@dataclass
class _Style:
    """Colour design of one room from its difficulty."""

    difficulty: float
    palette: list[np.ndarray]  # room palette, PALETTE_HUES colours
    hues: np.ndarray = field(default_factory=lambda: np.zeros(0))  # their hues (cycles)
    object_hues: np.ndarray = field(default_factory=lambda: np.zeros(0))  # objects' hues

    def background(self, rng, neutral: np.ndarray, amount: float = 1.0) -> np.ndarray:
        """A background colour: ``neutral`` pulled towards a palette colour by difficulty."""
        p = self.palette[rng.integers(len(self.palette))]
        return _lerp(neutral, _jitter(rng, p, 0.02, 0.05, 0.06), self.difficulty * amount)

    def object_colour(self, rng) -> np.ndarray:
        """An object colour: one of the room's object hues, each at least
        :func:`object_hue_margin` away from every hue of the room palette (at most 0.45 of
        the palette's widest hue gap), with the saturation and value of vivid colours at
        difficulty 0 and of the palette's colours at 1."""
        d = self.difficulty
        if len(self.object_hues):
            hue = float(self.object_hues[rng.integers(len(self.object_hues))])
        else:
            hue = _free_hue(rng, self.hues, object_hue_margin(d))
        sat = _lerp(rng.uniform(0.75, 1.0), rng.uniform(0.45, 0.65), d)
        val = _lerp(rng.uniform(0.55, 0.95), rng.uniform(0.5, 0.8), d)
        return hsv(hue, float(sat), float(val))


def _free_hue(rng, hues: np.ndarray, margin: float) -> float:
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


def _hue_distance(h: float, hues: np.ndarray) -> np.ndarray:
    """Circular distances (cycles, in [0, 0.5]) between hue ``h`` and ``hues``."""
    d = np.abs((np.asarray(hues) - h) % 1.0)
    return np.minimum(d, 1.0 - d)


def _room_style(rng: np.random.Generator, difficulty: float) -> _Style:
    lo, hi = PALETTE_HUES
    n = lo + int(round((hi - lo) * float(difficulty)))
    h0 = rng.uniform()
    hues = h0 + np.sort(rng.uniform(0, 1, n))
    palette = [hsv(h, rng.uniform(0.45, 0.65), rng.uniform(0.5, 0.8)) for h in hues]
    margin = object_hue_margin(difficulty)
    lo, hi = OBJECT_HUES
    n_obj = lo + int(round((hi - lo) * float(difficulty)))
    object_hues = np.array([_free_hue(rng, hues % 1.0, margin) for _ in range(n_obj)])
    return _Style(float(difficulty), palette, hues % 1.0, object_hues)


def _object_material(rng, style: _Style, kind: str) -> Material:
    """Material of one object of category ``kind``, in the room's object colours."""
    c0 = style.object_colour(rng)
    c1 = style.object_colour(rng)
    gloss = 0.35 if kind in ("coffee_mug", "soda_can", "flashlight") else 0.08
    if kind == "cereal_box":
        return material(
            rng,
            [c0, c1, style.object_colour(rng), _lerp(c0, [1, 1, 1], 0.5)],
            TEX_CELLS,
            rng.uniform(0.04, 0.07),
            1.0,
            gloss,
        )
    if kind == "soda_can":
        return material(
            rng,
            [c0, c1, _lerp(c0, [0.9, 0.9, 0.9], 0.6)],
            TEX_STRIPES,
            rng.uniform(0.03, 0.06),
            1.0,
            gloss,
        )
    if rng.uniform() < 0.3:
        return material(rng, [c0, c1], TEX_STRIPES, rng.uniform(0.02, 0.05), 0.8, gloss)
    return material(rng, [c0], TEX_CLOUD, 0.05, 0.15, gloss)


def _make_object(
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


def _place(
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


def _to_world(local_xy, centre_xy, yaw: float) -> tuple[float, float]:
    c, s = math.cos(yaw), math.sin(yaw)
    lx, ly = local_xy
    return centre_xy[0] + c * lx - s * ly, centre_xy[1] + s * lx + c * ly


class _WallSlots:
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


def _wall_frame(wall: int, half_w: float, half_d: float):
    """(point on wall at floor for s=0, along-wall unit vector, inward normal, yaw) of a wall.

    Walls: 0 at x = -half_w, 1 at x = +half_w, 2 at y = -half_d, 3 at y = +half_d.
    """
    if wall == 0:
        return np.array([-half_w, 0, 0.0]), np.array([0, 1, 0.0]), np.array([1, 0, 0.0]), 0.0
    if wall == 1:
        return np.array([half_w, 0, 0.0]), np.array([0, -1, 0.0]), np.array([-1, 0, 0.0]), np.pi
    if wall == 2:
        return (
            np.array([0, -half_d, 0.0]),
            np.array([-1, 0, 0.0]),
            np.array([0, 1, 0.0]),
            np.pi / 2,
        )
    return np.array([0, half_d, 0.0]), np.array([1, 0, 0.0]), np.array([0, -1, 0.0]), -np.pi / 2


_WALL_TEXTURE = np.array([[0, 0, 1.0], [1, 0, 0], [0, 1, 0]])
"""Box-from-texture axes of wall-mounted boxes (box x = wall normal, y = along, z = up):
texture z runs along the wall, so stripes are vertical."""


def _on_wall(wall_geom, s: float, depth_from_wall: float, z: float) -> np.ndarray:
    base, along, inward, _ = wall_geom
    return base + along * s + inward * depth_from_wall + np.array([0, 0, z])


def _add_door(rng, parts, wall_geom, s, style: _Style, height=2.05, width=0.9):
    _, _, _, yaw = wall_geom
    frame_col = style.background(rng, hsv(0.1, 0.05, 0.85), 0.7)
    frame = material(rng, [frame_col], TEX_CLOUD, 0.3, 0.1)
    door_col = style.background(
        rng, hsv(rng.uniform(0.05, 0.1), rng.uniform(0.25, 0.5), rng.uniform(0.45, 0.7)), 0.8
    )
    door = material(rng, [door_col, _lerp(door_col, [0, 0, 0], 0.25)], TEX_WOOD, 0.02, 0.6)
    fw = 0.07
    for side in (-1, 1):
        parts.append(
            box_part(
                (0.05, fw, height + fw),
                _on_wall(wall_geom, s + side * (width + fw) / 2, 0.025, (height + fw) / 2),
                frame,
                yaw,
            )
        )
    parts.append(
        box_part(
            (0.05, width + 2 * fw, fw), _on_wall(wall_geom, s, 0.025, height + fw / 2), frame, yaw
        )
    )
    parts.append(
        box_part(
            (0.02, width, height),
            _on_wall(wall_geom, s, 0.01, height / 2),
            door,
            yaw,
            offset=rng.uniform(0, 1, 3),
        )
    )
    metal = material(rng, [hsv(0, 0, 0.75)], gloss=0.6)
    along = wall_geom[1]
    parts.append(
        cylinder_part(
            0.01, 0.12, _on_wall(wall_geom, s + width / 2 - 0.08, 0.06, 1.0), along, metal
        )
    )


def _add_poster(rng, parts, wall_geom, s, z, w, h, style: _Style, off: float = 0.004):
    _, _, _, yaw = wall_geom
    d = style.difficulty
    if d > 0.5 and rng.uniform() < 0.7:
        cols = [_jitter(rng, p, 0.02, 0.05, 0.06) for p in rng.permutation(style.palette)[:4]]
    else:
        muted = [
            hsv(rng.uniform(), rng.uniform(0.05, 0.3), rng.uniform(0.5, 0.9)) for _ in range(4)
        ]
        cols = [style.background(rng, c, 1.0) for c in muted]
    kind = TEX_CELLS if rng.uniform() < 0.6 else TEX_STRIPES
    mat = material(rng, cols, kind, rng.uniform(0.06, 0.15), 1.0)
    parts.append(
        box_part(
            (0.006, w, h), _on_wall(wall_geom, s, off, z), mat, yaw, offset=rng.uniform(0, 1, 3)
        )
    )
    parts[-1].texture_rotation = rot_z(yaw) @ _WALL_TEXTURE


def _rot_y(angle: float) -> np.ndarray:
    """Rotation about +y by ``angle`` (rad), shape (3, 3)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _add_office_chair(rng, parts, centre_xy, yaw, upholstery: Material, metal: Material):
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
        wx, wy = _to_world((lx, ly), (cx, cy), yaw)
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
            (sd, sw, th), at(0.0, 0.0, seat_h - th / 2), upholstery, rotation=rot @ _rot_y(-tilt)
        )
    )
    # backrest above the lumbar gap, reclined, on a spine behind the seat
    bw, bh, bt = rng.uniform(0.42, 0.5), rng.uniform(0.45, 0.6), rng.uniform(0.06, 0.08)
    gap = rng.uniform(0.1, 0.16)
    recline = math.radians(rng.uniform(6.0, 12.0))
    bx = -sd / 2 - 0.01
    back_c = np.array(at(bx - math.sin(recline) * bh / 2, 0.0, seat_h + gap + bh / 2))
    parts.append(box_part((bt, bw, bh), back_c, upholstery, rotation=rot @ _rot_y(-recline)))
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


def _add_display(rng, parts, wall_geom, s, width, height):
    """A wall-mounted display: a dark housing whose screen returns no depth."""
    _, _, _, yaw = wall_geom
    housing = material(rng, [hsv(0, 0, rng.uniform(0.08, 0.2))], gloss=0.2)
    glass = material(rng, [hsv(0.6, 0.2, 0.08)], no_depth=True, reflective=True)
    z = rng.uniform(1.05, 1.25)
    parts.append(box_part((0.05, width, height), _on_wall(wall_geom, s, 0.03, z), housing, yaw))
    parts.append(
        box_part((0.004, width - 0.04, height - 0.04), _on_wall(wall_geom, s, 0.057, z), glass, yaw)
    )


def build_room(rng: np.random.Generator, difficulty: float) -> SceneModel:
    """Build one room (see the module docstring); ``difficulty`` in [0, 1]."""
    d = float(difficulty)
    style = _room_style(rng, d)
    parts: list[Part] = []
    # --- table and its surroundings (sizes in m)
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
    # --- materials of the room
    neutral_table = hsv(rng.uniform(0.05, 0.13), rng.uniform(0.04, 0.14), rng.uniform(0.6, 0.8))
    tcols = [
        _lerp(_jitter(rng, neutral_table, 0.01, 0.03, 0.08), p, d)
        for p in rng.permutation(style.palette)[:4]
    ]
    if d < 0.15:  # plain light wood or laminate
        table_mat = material(
            rng,
            [neutral_table, _lerp(neutral_table, [0.5, 0.4, 0.3], 0.2)],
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
    # --- shell
    t = 0.1
    parts.append(
        box_part(
            (2 * half_w + 2 * t, 2 * half_d + 2 * t, t),
            (0, 0, -t / 2),
            floor_mat,
            offset=rng.uniform(0, 1, 3),
        )
    )
    parts.append(
        box_part((2 * half_w + 2 * t, 2 * half_d + 2 * t, t), (0, 0, room_h + t / 2), ceiling_mat)
    )
    for wall in range(4):
        base, along, inward, yaw = _wall_frame(wall, half_w, half_d)
        length = 2 * (half_d if wall < 2 else half_w) + 2 * t
        c = base - inward * t / 2 + np.array([0, 0, room_h / 2])
        parts.append(box_part((t, length, room_h), c, wall_mat, yaw, offset=rng.uniform(0, 9, 3)))
        parts[-1].texture_rotation = rot_z(yaw) @ _WALL_TEXTURE
        parts.append(
            box_part(
                (0.015, length - 2 * t, 0.08), base + inward * 0.0075 + [0, 0, 0.04], skirting, yaw
            )
        )
    # --- table
    parts.append(
        box_part(
            (table_l, table_w, 0.03),
            (tcx, tcy, table_h - 0.015),
            table_mat,
            table_yaw,
            offset=rng.uniform(0, 1, 3),
        )
    )
    for sx in (-1, 1):
        for sy in (-1, 1):
            lx, ly = _to_world(
                (sx * (table_l / 2 - 0.06), sy * (table_w / 2 - 0.06)), (tcx, tcy), table_yaw
            )
            parts.append(
                box_part(
                    (0.05, 0.05, table_h - 0.03), (lx, ly, (table_h - 0.03) / 2), metal, table_yaw
                )
            )
    supports = [("table", (tcx, tcy), table_yaw, table_l, table_w, table_h)]
    if side:
        scx, scy = _to_world(
            (side_dir * (table_l / 2 + side_gap + side_l / 2), rng.uniform(-0.1, 0.1)),
            (tcx, tcy),
            table_yaw,
        )
        side_yaw = table_yaw + rng.uniform(-0.2, 0.2)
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
                (side_l, side_w, 0.025),
                (scx, scy, side_h - 0.0125),
                side_mat,
                side_yaw,
                offset=rng.uniform(0, 1, 3),
            )
        )
        for sx in (-1, 1):
            for sy in (-1, 1):
                lx, ly = _to_world(
                    (sx * (side_l / 2 - 0.04), sy * (side_w / 2 - 0.04)), (scx, scy), side_yaw
                )
                parts.append(
                    box_part(
                        (0.035, 0.035, side_h - 0.025),
                        (lx, ly, (side_h - 0.025) / 2),
                        metal,
                        side_yaw,
                    )
                )
        supports.append(("side_table", (scx, scy), side_yaw, side_l, side_w, side_h))
    # --- ground-truth objects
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
        mat = _object_material(rng, style, cat)
        instance = len(objects) + 1
        probe, radius, _ = _make_object(
            rng, cat, instance, mat, (0.0, 0.0), 0.0, rng.uniform(0.9, 1.1)
        )
        # the side table first for the last n_side objects, the table otherwise or if full
        order = supports[::-1] if k >= n_obj - n_side else supports[:1]
        for sup in order:
            name, (scx, scy), syaw, sl, sw, sh = sup
            spot = _place(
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
        wx, wy = _to_world(spot, (scx, scy), syaw)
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
    # --- the camera's arc around the table (table frame), drawn here: the display and
    # the chairs are placed from it
    arc_sweep = math.radians(rng.uniform(200, 300))
    arc_start = rng.uniform(0, 2 * np.pi)
    # --- clutter against the walls
    slots = _WallSlots(half_w, half_d)
    walls = list(rng.permutation(4))
    door_wall = int(walls[0])
    s = slots.take(rng, door_wall, 1.1)
    if s is not None:
        _add_door(rng, parts, _wall_frame(door_wall, half_w, half_d), s, style)
    # a wall-mounted display (its screen returns no depth) on the wall the camera faces
    # from the middle of its arc
    mid = arc_start + arc_sweep / 2
    view = -np.array([math.cos(table_yaw + mid), math.sin(table_yaw + mid)])
    outward = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, -1.0], [0.0, 1.0]])  # walls 0-3
    display_wall = int(np.argmax(outward @ view))
    dw, dh = rng.uniform(0.8, 1.2), rng.uniform(0.5, 0.7)
    s = slots.take(rng, display_wall, dw + 0.1)
    if s is not None:
        _add_display(rng, parts, _wall_frame(display_wall, half_w, half_d), s, dw, dh)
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
        wg = _wall_frame(int(wall), half_w, half_d)
        cw, cd, ch = rng.uniform(0.7, 1.2), rng.uniform(0.3, 0.4), rng.uniform(0.8, 1.9)
        s = slots.take(rng, int(wall), cw)
        if s is not None:
            parts.append(
                box_part(
                    (cd, cw, ch),
                    _on_wall(wg, s, cd / 2 + 0.01, ch / 2),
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
        wg = _wall_frame(int(wall), half_w, half_d)
        rw = rng.uniform(0.8, 1.4)
        s = slots.take(rng, int(wall), rw)
        if s is not None:
            parts.append(box_part((0.1, rw, 0.6), _on_wall(wg, s, 0.07, 0.45), rad, wg[3]))
            parts[-1].texture_rotation = rot_z(wg[3]) @ _WALL_TEXTURE
    # window and posters higher up: their own slots, the door blocks both levels
    upper = _WallSlots(half_w, half_d)
    upper.used[door_wall] = list(slots.used[door_wall])
    upper.used[display_wall] = list(slots.used[display_wall])
    win_wall = int(walls[3])
    wg = _wall_frame(win_wall, half_w, half_d)
    win = material(rng, [hsv(0.58, 0.15, 0.97), hsv(0.58, 0.2, 0.9)], TEX_CLOUD, 0.8, 0.3)
    ww = rng.uniform(1.0, 1.6)
    s = upper.take(rng, win_wall, ww + 0.1)
    if s is not None:
        parts.append(box_part((0.01, ww, 1.1), _on_wall(wg, s, 0.005, 1.55), win, wg[3]))
        parts.append(box_part((0.06, ww + 0.1, 0.05), _on_wall(wg, s, 0.03, 0.98), skirting, wg[3]))
    for wall in walls:
        wg = _wall_frame(int(wall), half_w, half_d)
        for _ in range(int(rng.integers(1, 4))):
            pw, ph = rng.uniform(0.4, 0.9), rng.uniform(0.5, 0.9)
            s = upper.take(rng, int(wall), pw)
            if s is not None:
                _add_poster(rng, parts, wg, s, rng.uniform(1.3, 1.8), pw, ph, style)
    # office chairs: pushed in at the table where the camera's arc leaves a gap, and
    # sometimes one against a wall
    seat_col = style.background(
        rng, hsv(rng.uniform(), rng.uniform(0.1, 0.3), rng.uniform(0.2, 0.5)), 1.0
    )
    seat = material(rng, [seat_col, _jitter(rng, seat_col, 0.01, 0.05, 0.1)], TEX_CLOUD, 0.05, 0.3)
    arc = arc_start + arc_sweep * np.linspace(0.0, 1.0, 60)
    arc_xy = np.column_stack([path_a * np.cos(arc) + shift, path_b * np.sin(arc)])
    gap = 2 * np.pi - arc_sweep
    n_chairs = int(np.clip(round(math.degrees(gap) / 45.0), 1, 3))
    chairs: list[tuple[float, float]] = []
    for phi in arc_start + arc_sweep + gap * (np.arange(n_chairs) + 0.5) / n_chairs:
        ux, uy = math.cos(phi), math.sin(phi)
        push = rng.uniform(0.2, 0.3)  # seat centre from the table edge
        if abs(uy) * table_l >= abs(ux) * table_w:  # a long side of the table
            local = (
                float(np.clip(ux * table_l / 2, -table_l / 2 + 0.3, table_l / 2 - 0.3)),
                math.copysign(table_w / 2 + push, uy),
            )
            facing = math.atan2(-math.copysign(1.0, uy), 0.0)
        elif side and ux * side_dir > 0:
            continue  # the side table stands at that end
        else:
            local = (math.copysign(table_l / 2 + push, ux), 0.0)
            facing = math.atan2(0.0, -math.copysign(1.0, ux))
        near_path = np.hypot(*(arc_xy - local).T).min() < CHAIR_PATH_CLEARANCE_M
        if near_path or any(math.hypot(local[0] - a, local[1] - b) < 0.65 for a, b in chairs):
            continue
        chairs.append(local)
        cxw, cyw = _to_world(local, (tcx, tcy), table_yaw)
        yaw = table_yaw + facing + rng.uniform(-0.25, 0.25)
        _add_office_chair(rng, parts, (cxw, cyw), yaw, seat, metal)
    if rng.uniform() < 0.5:
        wall = int(rng.integers(4))
        wg = _wall_frame(wall, half_w, half_d)
        s = slots.take(rng, wall, 0.65)
        if s is not None:
            c = _on_wall(wg, s, 0.4, 0.0)
            _add_office_chair(rng, parts, (c[0], c[1]), wg[3] + rng.uniform(-0.3, 0.3), seat, metal)
    # --- lights and camera path
    lights = [
        Light(
            (tcx + rng.uniform(-0.5, 0.5), tcy + rng.uniform(-0.5, 0.5), room_h - 0.15),
            rng.uniform(0.55, 0.7),
            2.5,
            shadows=True,
        ),
        Light(
            (rng.uniform(-half_w, half_w) * 0.6, rng.uniform(-half_d, half_d) * 0.6, room_h - 0.15),
            0.2,
            3.0,
        ),
    ]
    pcx, pcy = _to_world((shift, 0.0), (tcx, tcy), table_yaw)
    cam_h = table_h + rng.uniform(*CAMERA_ABOVE_TABLE_M)
    meta = {
        "kind": "room",
        "difficulty": d,
        "room_size_m": [round(2 * half_w, 4), round(2 * half_d, 4), round(room_h, 4)],
        "table": {
            "centre_m": [round(tcx, 4), round(tcy, 4), round(table_h, 4)],
            "size_m": [round(table_l, 4), round(table_w, 4)],
            "yaw_rad": round(table_yaw, 5),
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
        "path_axes": (path_a, path_b),
        "path_yaw": table_yaw,
        "arc_start": arc_start,
        "arc_sweep": arc_sweep,
        "look_at": (tcx, tcy, table_h + rng.uniform(*LOOK_AT_ABOVE_TABLE_M)),
        "camera_height_m": cam_h,
    }
    return SceneModel(parts, lights, objects, meta, seed=int(rng.integers(2**32)))


def build_corridor(rng: np.random.Generator) -> SceneModel:
    """Build one corridor along +x (see the module docstring); it has no objects."""
    length, width, height = rng.uniform(12.0, 20.0), rng.uniform(2.0, 2.5), rng.uniform(2.5, 2.8)
    style = _Style(0.0, [hsv(0, 0, 0.5)] * 5)
    parts: list[Part] = []
    t = 0.1
    tile_a = hsv(rng.uniform(0.05, 0.15), rng.uniform(0.03, 0.15), rng.uniform(0.55, 0.75))
    # irregular tiles (not a periodic checker, which would alias frame-to-frame tracking)
    tiles = [tile_a] + [_jitter(rng, tile_a, 0.02, 0.05, 0.15) for _ in range(3)]
    floor = material(rng, tiles, TEX_CELLS, rng.uniform(0.3, 0.45), 1.0)
    wall_col = hsv(rng.uniform(0.0, 0.6), rng.uniform(0.03, 0.15), rng.uniform(0.72, 0.9))
    wall = material(rng, [wall_col, _jitter(rng, wall_col, 0.01, 0.03, 0.12)], TEX_CLOUD, 0.4, 0.7)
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
        base, along, inward, yaw = _wall_frame(wl, length / 2, half_w)
        wlen = 2 * (half_w if wl < 2 else length / 2) + 2 * t
        c = centre + base - inward * t / 2 + np.array([0, 0, height / 2])
        parts.append(box_part((t, wlen, height), c, wall, yaw, offset=rng.uniform(0, 9, 3)))
        parts[-1].texture_rotation = rot_z(yaw) @ _WALL_TEXTURE
        parts.append(
            box_part(
                (0.015, wlen - 2 * t, 0.1),
                centre + base + inward * 0.0075 + [0, 0, 0.05],
                skirting,
                yaw,
            )
        )
    for wl in (2, 3):  # long walls at y = -half_w, +half_w
        wg_local = _wall_frame(wl, length / 2, half_w)
        wg = (centre + wg_local[0], wg_local[1], wg_local[2], wg_local[3])
        s = -length / 2 + rng.uniform(1.0, 2.5)
        switch = material(rng, [hsv(0, 0, 0.95)], gloss=0.1)
        while s < length / 2 - 1.0:
            door_w = rng.uniform(0.85, 1.0)
            _add_door(rng, parts, wg, s, style, width=door_w)
            parts.append(
                box_part(
                    (0.015, 0.08, 0.08),
                    _on_wall(wg, s + door_w / 2 + 0.2, 0.0075, 1.05),
                    switch,
                    wg[3],
                )
            )
            gap = rng.uniform(2.5, 4.0)
            mid = s + gap / 2
            if mid < length / 2 - 1.0:
                if rng.uniform() < 0.75:  # poster or notice board
                    _add_poster(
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
                    parts.append(
                        box_part((0.1, rw, 0.6), _on_wall(wg, mid, 0.07, 0.45), rad, wg[3])
                    )
                    parts[-1].texture_rotation = rot_z(wg[3]) @ _WALL_TEXTURE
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
