"""Three-state depth segmentation: salient objects, not-salient structure, unknown.

The learning signal of the saliency learner (paper section II, method of Craye et
al.): objects standing on supporting planes are found geometrically in the depth
image, with high precision and low recall.

Mask encoding
-------------
A mask is (h, w) uint8 at the *output* (feature) resolution with the constants of
:mod:`rliac.formats.cache`:

* :data:`SALIENT` (255): a point of a compact cluster of plausible object size
  standing on a support plane (table top) and not touching the image border;
* :data:`NOT_SALIENT` (0): a point of a support plane (floor, table tops) or of a wall;
* :data:`UNKNOWN` (128): everything else: no depth, nearer than ``min_depth_m`` or
  farther than ``max_depth_m``, clusters touching the image border, too small or too
  large, not standing on a support, standing on the floor, enclosing a large area
  without depth (a screen), and output pixels whose depth disagrees with the coarse
  grid they were decided on.

Method
------
1. **Processing grid.**  The depth image (millimetres, 0 = no measurement) is reduced
   to a grid ``processing_width`` pixels wide (same aspect): processing pixel ``(i, j)``
   covers the input block of rows ``[floor(i H / hp), floor((i + 1) H / hp))`` (columns
   alike) and holds the mean of the block's depths within ``[min_depth_m,
   max_depth_m]`` that are close to their median (a block needs a quarter of its
   pixels valid).  Averaging reduces the Kinect's depth quantisation noise, the median
   keeps depth edges sharp.
2. **Back-projection** at the block centre ``(u, v) = ((j + 0.5) W / wp - 0.5,
   (i + 0.5) H / hp - 0.5)`` with the input intrinsics: ``X = (u - cx) z / fx``,
   ``Y = (v - cy) z / fy``, ``Z = z`` (OpenCV camera axes: x right, y down, z forward;
   metres).
3. **Normals** from the organised point grid: points are smoothed over a
   ``(2 normal_window + 1)^2`` window restricted to neighbours without a depth
   discontinuity, then the normal is the cross product of the vertical and horizontal
   differences of smoothed points ``normal_span`` pixels apart (one-sided at edges),
   oriented towards the camera.
4. **Support planes** by RANSAC, several in turn (at most ``max_planes``).  A point is
   an inlier of a plane when its distance to it is below
   ``plane_distance_m + plane_distance_quadratic * z^2`` (the Kinect noise grows with
   ``z^2``) *and* its normal is within ``normal_angle_deg`` of the plane normal
   (points without a normal must be within half the distance).  The first plane is
   searched with 3-point hypotheses among the points whose normal is within
   ``horizontal_tolerance_deg`` of the camera's up axis (-y), which allows a tilted
   camera; its normal becomes the *up* direction, and the next supports are 1-point
   hypotheses parallel to it (within ``parallel_tolerance_deg`` after refinement).  A
   hypothesis is scored on at most ``ransac_score_points`` random candidates; the best
   one is refined by least squares on all its inliers.  A plane is kept when its
   inliers cover at least ``min_support_area_m2``; a rejected candidate only leaves the
   pool of hypothesis points (an object's flat top is not a support).  A support at
   least ``floor_min_distance_m`` below the camera is the *floor*.
5. **Walls**: up to ``max_walls`` planes orthogonal to the floor (2-point hypotheses
   whose normal is orthogonal to *up*), kept when their largest connected inlier region
   covers at least ``min_wall_area_m2`` and touches the image border.
6. **Clusters**: the remaining valid points are grouped into connected components of
   the 8-connected processing grid, two neighbours ``k`` pixels apart being connected
   when their 3-D distance is below ``cluster_distance_m + cluster_distance_pixels * k
   * z / f`` (``z / f`` is the size of a processing pixel at depth ``z``).
7. **Objects**: a cluster is salient when it has at least ``min_cluster_pixels``
   points, the diagonal of its 3-D bounding box (in the frame of the *up* vector) is
   in ``[min_diagonal_m, max_diagonal_m]``, it keeps ``border_margin`` pixels away from
   the image border, it *stands on* a support plane that is not the floor (unless
   ``floor_supports_objects``) -- it would connect to the plane's inliers by the
   clustering rule within ``support_adjacency`` pixels, its lowest point is at most the
   plane distance plus ``support_gap_m`` above the plane, at most
   ``max_below_fraction`` of its points are below the plane, and its top is between
   ``min_height_m`` and ``max_height_m`` above it -- and it encloses fewer no-depth
   pixels than ``max_hole_fraction`` times its pixel count (a screen surrounded by its
   frame is unsure).  Plane pixels within ``object_margin`` pixels of an object become
   UNKNOWN (an object's base lies within the plane distance).
8. **Output**: labels are transferred to the output grid by nearest neighbour at pixel
   centres, output pixel ``(i, j)`` reading processing pixel ``(floor((i + 0.5) hp /
   h), floor((j + 0.5) wp / w))`` (:func:`rliac.formats.grid.nearest_indices`); each
   output pixel then
   checks its own depth, sampled the same way from the input, ``(floor((i + 0.5) H /
   h), floor((j + 0.5) W / w))``: no valid depth, a depth discontinuity with its
   processing pixel, a plane pixel more than 1.5 plane distances off its plane or a
   salient pixel within the plane distance of its support make it UNKNOWN.

Object size: the authors' rule, a bounding-box diagonal of 0.05-0.85 m and no limit
on the height above the support (``max_height_m`` None), is the default.  On the real
RGB-D Scenes frames 1-40 of ``meeting_small_1`` it labels 6.1 % of the pixels salient,
against 5.7 % with ``max_diagonal_m: 0.6, max_height_m: 0.38``; of what it adds, a
little less than half is objects (a standing cereal box and a torch seen from close by,
a bowl) and the rest a tripod leg behind a side table in frames 22-25.  On a frame of
the real ``desk_1`` the stricter rule misses a monitor, a laptop and a keyboard.
Chairs are not objects: they stand on the floor (``floor_supports_objects``) and a
backrest does not stand on its seat (the synthetic building's office chairs are built
so, as real ones are).

Randomness (RANSAC samples) only comes from ``numpy.random.default_rng(seed)``: the
same depth image, parameters and seed give a byte-identical mask.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numba
import numpy as np
from scipy import ndimage

from rliac.errors import ConfigError
from rliac.formats.cache import NOT_SALIENT, SALIENT, UNKNOWN
from rliac.formats.frames import Intrinsics
from rliac.formats.grid import grid_shape, nearest_indices

__all__ = [
    "KIND_FLOOR",
    "KIND_SUPPORT",
    "KIND_WALL",
    "Plane",
    "SegmentationParams",
    "SegmentationResult",
    "output_shape",
    "segment",
    "segment_with_planes",
]

KIND_SUPPORT = "support"
"""A horizontal plane objects may stand on (table top, seat, shelf)."""
KIND_FLOOR = "floor"
"""A horizontal plane at least ``floor_min_distance_m`` below the camera."""
KIND_WALL = "wall"
"""A large vertical plane touching the image border."""


# --------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class SegmentationParams:
    """Parameters of :func:`segment` (configuration section ``segmentation``).

    Lengths are in metres, angles in degrees, pixel counts on the processing grid
    unless stated otherwise.

    Attributes
    ----------
    max_depth_m : float
        Depths beyond are dropped (UNKNOWN).  Default 3.5.
    min_depth_m : float
        Depths nearer are dropped (UNKNOWN).  Default 0.4.
    processing_width : int
        Width of the grid the geometry is computed on (height keeps the aspect; never
        more than the input width, which is processed as it is).  Default 160.
    output_width : int
        Width of the returned mask, the feature resolution (height keeps the aspect).
        Default 320.
    normal_window : int
        Half size of the point smoothing window used for normals.  Default 1.
    normal_span : int
        Pixel distance of the differences whose cross product is the normal.  Default 2.
    ransac_iterations : int
        Hypotheses per plane search.  Default 150.
    ransac_score_points : int
        Candidate points a hypothesis is scored on (a random subset).  Default 1500.
    plane_distance_m : float
        Constant part of the point-to-plane inlier distance.  Default 0.012.
    plane_distance_quadratic : float
        Depth-dependent part of the inlier distance: ``+ this * z^2`` (1/m), following
        the Kinect depth noise.  Default 0.0025.
    normal_angle_deg : float
        Largest angle between a point normal and the plane normal for an inlier.
        Default 25.
    horizontal_tolerance_deg : float
        Largest angle between the first support plane's normal and the camera's -y axis
        (camera tilt).  Default 45.
    parallel_tolerance_deg : float
        Largest angle between a later support plane's normal and the first's (and
        between a wall's normal and the horizontal).  Default 10.
    max_planes : int
        Most support planes kept.  Default 4.
    max_walls : int
        Most walls kept.  Default 3.
    max_plane_attempts : int
        Most plane searches (kept or rejected) of each kind.  Default 8.
    min_plane_fraction : float
        A plane candidate needs at least this fraction of the processing pixels as
        inliers; searching stops when fewer candidate points are left.  Default 0.005.
    min_support_area_m2 : float
        Smallest inlier area (m^2) of a support plane.  Default 0.12.
    min_wall_area_m2 : float
        Smallest area (m^2) of the largest connected inlier region of a wall.
        Default 0.6.
    floor_min_distance_m : float
        A support plane at least this far below the camera is the floor.  Default 0.8.
    floor_supports_objects : bool
        Whether clusters standing on the floor may be objects.  Default False (chairs,
        table legs and furniture stand on the floor).
    cluster_distance_m : float
        Constant part of the distance connecting two neighbouring points.
        Default 0.02.
    cluster_distance_pixels : float
        Depth-dependent part, in processing pixel sizes ``z / f``.  Default 2.0.
    min_cluster_pixels : int
        Smallest object cluster.  Default 6.
    min_diagonal_m, max_diagonal_m : float
        Range of the 3-D bounding-box diagonal of an object.  Defaults 0.05, 0.85 (the
        authors' range; see the module docstring).
    min_height_m : float
        Smallest height of an object's top above its support.  Default 0.025.
    max_height_m : float or None
        Largest height of an object's top above its support; None (the default, the
        authors' rule) sets no limit.  0.38 keeps only objects up to the size of the
        dataset's tallest category (a standing cereal box, about 0.33 m).
    support_gap_m : float
        Largest gap between an object's lowest point and its support, beyond the plane
        distance.  Default 0.03.
    max_below_fraction : float
        Largest fraction of an object's points below its support.  Default 0.05.
    support_adjacency : int
        An object must connect (by the clustering rule) to one of its support's inliers
        at most this many pixels away.  Default 2.
    border_margin : int
        Clusters with a pixel this close to the image border are UNKNOWN (0: only the
        border pixels themselves).  Default 1.
    max_hole_fraction : float
        Largest area of enclosed no-depth pixels, relative to the cluster's pixel count.
        Default 0.3.
    object_margin : int
        Plane pixels this close to an object are UNKNOWN (the object's base is within
        the plane distance).  Default 1.
    jump_slope : float
        Depth discontinuity between pixels ``k`` apart: ``k * jump_slope * z / f +
        jump_noise * z^2``.  Default 4.0.
    jump_noise : float
        See ``jump_slope`` (1/m).  Default 0.008.
    """

    max_depth_m: float = 3.5
    min_depth_m: float = 0.4
    processing_width: int = 160
    output_width: int = 320
    normal_window: int = 1
    normal_span: int = 2
    ransac_iterations: int = 150
    ransac_score_points: int = 1500
    plane_distance_m: float = 0.012
    plane_distance_quadratic: float = 0.0025
    normal_angle_deg: float = 25.0
    horizontal_tolerance_deg: float = 45.0
    parallel_tolerance_deg: float = 10.0
    max_planes: int = 4
    max_walls: int = 3
    max_plane_attempts: int = 8
    min_plane_fraction: float = 0.005
    min_support_area_m2: float = 0.12
    min_wall_area_m2: float = 0.6
    floor_min_distance_m: float = 0.8
    floor_supports_objects: bool = False
    cluster_distance_m: float = 0.02
    cluster_distance_pixels: float = 2.0
    min_cluster_pixels: int = 6
    min_diagonal_m: float = 0.05
    max_diagonal_m: float = 0.85
    min_height_m: float = 0.025
    max_height_m: float | None = None
    support_gap_m: float = 0.03
    max_below_fraction: float = 0.05
    support_adjacency: int = 2
    border_margin: int = 1
    max_hole_fraction: float = 0.3
    object_margin: int = 1
    jump_slope: float = 4.0
    jump_noise: float = 0.008

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.type.endswith("| None"):
                continue
            if f.type == "bool":
                if not isinstance(value, bool | np.bool_):
                    raise ConfigError(
                        f"segmentation.{f.name}: expected true or false, got {value!r}"
                    )
                continue
            if f.type == "int":
                if isinstance(value, bool) or not isinstance(value, int | np.integer):
                    raise ConfigError(f"segmentation.{f.name}: expected an integer, got {value!r}")
            elif isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise ConfigError(f"segmentation.{f.name}: expected a number, got {value!r}")
            if not math.isfinite(value) or value < 0:
                raise ConfigError(f"segmentation.{f.name}: must be finite and >= 0, got {value!r}")
        positive = (
            "max_depth_m",
            "processing_width",
            "output_width",
            "normal_span",
            "ransac_iterations",
            "ransac_score_points",
            "plane_distance_m",
            "normal_angle_deg",
            "cluster_distance_m",
            "max_diagonal_m",
            "max_height_m",
        )
        for name in positive:
            if getattr(self, name) is not None and getattr(self, name) <= 0:
                raise ConfigError(f"segmentation.{name}: must be > 0, got {getattr(self, name)}")
        if self.min_depth_m >= self.max_depth_m:
            raise ConfigError(
                f"segmentation.min_depth_m: must be < max_depth_m "
                f"({self.max_depth_m}), got {self.min_depth_m}"
            )
        if self.min_diagonal_m >= self.max_diagonal_m:
            raise ConfigError(
                f"segmentation.min_diagonal_m: must be < max_diagonal_m "
                f"({self.max_diagonal_m}), got {self.min_diagonal_m}"
            )
        for name in ("normal_angle_deg", "horizontal_tolerance_deg", "parallel_tolerance_deg"):
            if getattr(self, name) >= 90:
                raise ConfigError(f"segmentation.{name}: must be < 90, got {getattr(self, name)}")
        for name in ("min_plane_fraction", "max_below_fraction"):
            if getattr(self, name) > 1:
                raise ConfigError(f"segmentation.{name}: must be <= 1, got {getattr(self, name)}")

    @classmethod
    def fixed_fields(cls) -> frozenset[str]:
        """The fields that are not keys of the ``segmentation`` configuration section:
        the method's constants, and ``output_width`` (the features' width, which the
        perception jobs set)."""
        from rliac.config import load_schema

        keys = load_schema()["properties"]["segmentation"]["properties"]
        return frozenset(f.name for f in fields(cls) if f.name not in keys)

    @classmethod
    def from_config(cls, d: Mapping[str, Any] | None) -> SegmentationParams:
        """Parameters from the ``segmentation`` configuration section (same key names).

        Missing keys take the schema's defaults (:func:`rliac.config.section_values`);
        ``None`` gives all of them.  The fixed fields (:meth:`fixed_fields`) are set
        aside first and passed on as given, so that ``from_config(p.to_dict()) == p``.

        Raises
        ------
        ConfigError
            If a key is unknown or a value has the wrong type or range; the message
            names ``segmentation.<key>``.
        """
        from rliac.config import section_values

        fixed: dict[str, Any] = {}
        if isinstance(d, Mapping):
            names = cls.fixed_fields()
            fixed = {k: v for k, v in d.items() if k in names}
            d = {k: v for k, v in d.items() if k not in names}
        types = {f.name: f.type for f in fields(cls)}
        for k, v in fixed.items():  # integral floats from YAML/JSON are accepted as integers
            if types[k] == "int" and isinstance(v, float) and v.is_integer():
                fixed[k] = int(v)
        return cls(**section_values("segmentation", d), **fixed)

    def to_dict(self) -> dict[str, Any]:
        """Plain dictionary of every parameter (inverse of :meth:`from_config`)."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class Plane:
    """A plane found in the depth image, in camera coordinates.

    Points ``p`` (metres, OpenCV camera axes) on the plane satisfy
    ``normal . p + offset = 0``; ``normal`` is a unit vector pointing towards the
    camera's side, so ``normal . p + offset`` is the signed height above the plane.

    Attributes
    ----------
    kind : str
        :data:`KIND_SUPPORT`, :data:`KIND_FLOOR` or :data:`KIND_WALL`.
    normal : tuple of 3 float
        Unit normal.
    offset : float
        ``d`` of the plane equation (m); the camera is ``offset`` metres from the plane.
    inliers : int
        Inlier points on the processing grid.
    area_m2 : float
        Area of the inliers (m^2).
    """

    kind: str
    normal: tuple[float, float, float]
    offset: float
    inliers: int
    area_m2: float

    def height(self, points: np.ndarray) -> np.ndarray:
        """Signed distance (m) of ``points`` (..., 3) above the plane, shape (...)."""
        return np.asarray(points, np.float64) @ np.asarray(self.normal) + self.offset


@dataclass
class SegmentationResult:
    """Everything :func:`segment_with_planes` computes.

    Attributes
    ----------
    mask : ndarray, (h, w) uint8
        The three-state mask at the output resolution.
    planes : list of Plane
        Support planes (floor included) in the order found, then walls.
    up : ndarray, (3,) float64 or None
        Unit up direction in camera coordinates (the first support's normal), None if
        no support plane was found.
    processing_labels : ndarray, (hp, wp) uint8
        The mask on the processing grid, before the transfer to the output grid.
    plane_index : ndarray, (hp, wp) int16
        Index into ``planes`` of each processing pixel's plane, -1 for none.
    cluster_index : ndarray, (hp, wp) int32
        Cluster of each processing pixel (1..n), 0 for none.
    salient_clusters : ndarray, (n + 1,) bool
        Which clusters were kept as objects (entry 0 unused).
    """

    mask: np.ndarray
    planes: list[Plane] = field(default_factory=list)
    up: np.ndarray | None = None
    processing_labels: np.ndarray | None = None
    plane_index: np.ndarray | None = None
    cluster_index: np.ndarray | None = None
    salient_clusters: np.ndarray | None = None


# --------------------------------------------------------------------------- sampling


def output_shape(
    height: int, width: int, params: SegmentationParams | None = None
) -> tuple[int, int]:
    """``(h, w)`` of the mask of an ``height`` x ``width`` depth image.

    ``w = params.output_width`` and ``h = round(height * w / width)``
    (:func:`rliac.formats.grid.grid_shape`, the rule of the feature maps' grid, so that
    masks and feature maps of a frame have the same shape when ``output_width`` is the
    features' width).
    """
    params = params or SegmentationParams()
    return grid_shape(height, width, params.output_width)


def _check_inputs(depth_mm: Any, intrinsics: Any, params: Any) -> np.ndarray:
    if not isinstance(depth_mm, np.ndarray):
        raise ValueError(f"depth_mm: expected a numpy array, got {type(depth_mm).__name__}")
    if depth_mm.ndim != 2:
        raise ValueError(f"depth_mm: expected a 2-D (H, W) depth image, got shape {depth_mm.shape}")
    if depth_mm.dtype != np.uint16:
        raise ValueError(
            f"depth_mm: expected uint16 millimetres, got dtype {depth_mm.dtype} "
            "(convert metres with (depth_m * 1000).round().astype(np.uint16))"
        )
    if depth_mm.shape[0] < 2 or depth_mm.shape[1] < 2:
        raise ValueError(f"depth_mm: image too small, shape {depth_mm.shape}")
    if not isinstance(intrinsics, Intrinsics):
        raise ValueError(f"intrinsics: expected an Intrinsics, got {type(intrinsics).__name__}")
    if (intrinsics.height, intrinsics.width) != depth_mm.shape:
        raise ValueError(
            f"intrinsics describe {intrinsics.width}x{intrinsics.height} images "
            f"but depth_mm is {depth_mm.shape[1]}x{depth_mm.shape[0]}; use "
            "Intrinsics.scaled() for resized images"
        )
    if not isinstance(params, SegmentationParams):
        raise ValueError(f"params: expected SegmentationParams, got {type(params).__name__}")
    return np.ascontiguousarray(depth_mm)


def _back_project(
    depth_mm: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    intrinsics: Intrinsics,
    params: SegmentationParams,
) -> tuple[np.ndarray, np.ndarray]:
    """Points (h, w, 3) float64 (m) and validity (h, w) bool of the sampled pixels."""
    z = depth_mm[rows[:, None], cols[None, :]].astype(np.float64) * 1e-3
    valid = (z >= params.min_depth_m) & (z <= params.max_depth_m)
    z = np.where(valid, z, 0.0)
    x = (cols[None, :] - intrinsics.cx) / intrinsics.fx * z
    y = (rows[:, None] - intrinsics.cy) / intrinsics.fy * z
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1), valid


def _processing_points(
    depth_mm: np.ndarray, hp: int, wp: int, intrinsics: Intrinsics, params: SegmentationParams
) -> tuple[np.ndarray, np.ndarray]:
    """Points (hp, wp, 3) (m) and validity (hp, wp) of the processing grid.

    Each processing pixel holds the robust mean depth of its block of input pixels
    (:func:`_block_depth_kernel`), back-projected at the block centre
    ``((j + 0.5) W / wp - 0.5, (i + 0.5) H / hp - 0.5)``.
    """
    big_h, big_w = depth_mm.shape
    if (hp, wp) == (big_h, big_w):
        return _back_project(depth_mm, np.arange(big_h), np.arange(big_w), intrinsics, params)
    z = _block_depth_kernel(
        depth_mm,
        hp,
        wp,
        params.min_depth_m * 1000.0,
        params.max_depth_m * 1000.0,
        params.jump_noise,
    )
    valid = z > 0
    u = (np.arange(wp) + 0.5) * big_w / wp - 0.5
    v = (np.arange(hp) + 0.5) * big_h / hp - 0.5
    x = (u[None, :] - intrinsics.cx) / intrinsics.fx * z
    y = (v[:, None] - intrinsics.cy) / intrinsics.fy * z
    return np.stack(np.broadcast_arrays(x, y, z), axis=-1), valid


# --------------------------------------------------------------------------- numba kernels


@numba.njit(cache=True)
def _block_depth_kernel(depth_mm, hp, wp, min_mm, max_mm, noise):
    """Robust mean depth (m) of each block of the processing grid, 0 where undecided.

    Block ``(i, j)`` covers input rows ``[floor(i H / hp), floor((i + 1) H / hp))`` and the
    columns alike.  Its valid depths (within ``[min_mm, max_mm]``) are averaged over
    those within ``noise * z^2`` (+ 1 mm) of their median; a block needs at least a
    quarter of its pixels valid.
    """
    big_h, big_w = depth_mm.shape
    out = np.zeros((hp, wp))
    buf = np.empty((big_h // hp + 2) * (big_w // wp + 2))
    for i in range(hp):
        r0 = (i * big_h) // hp
        r1 = max(r0 + 1, ((i + 1) * big_h) // hp)
        for j in range(wp):
            c0 = (j * big_w) // wp
            c1 = max(c0 + 1, ((j + 1) * big_w) // wp)
            n = 0
            for r in range(r0, r1):
                for c in range(c0, c1):
                    v = depth_mm[r, c]
                    if v >= min_mm and v <= max_mm:
                        buf[n] = v
                        n += 1
            if n == 0 or 4 * n < (r1 - r0) * (c1 - c0):
                continue
            for a in range(1, n):  # insertion sort: blocks are small
                v = buf[a]
                b = a - 1
                while b >= 0 and buf[b] > v:
                    buf[b + 1] = buf[b]
                    b -= 1
                buf[b + 1] = v
            med = buf[n // 2] * 1e-3
            lim = noise * med * med + 1e-3
            acc = 0.0
            m = 0
            for k in range(n):
                z = buf[k] * 1e-3
                if abs(z - med) <= lim:
                    acc += z
                    m += 1
            out[i, j] = acc / m
    return out


@numba.njit(cache=True)
def _jump(z, k, slope, noise, pix):
    """Depth discontinuity threshold (m) between pixels ``k`` apart at depth ``z``."""
    return k * slope * z * pix + noise * z * z


@numba.njit(cache=True)
def _normals_kernel(pts, valid, win, span, slope, noise, pix):
    h, w = valid.shape
    sm = np.zeros((h, w, 3))
    for i in range(h):
        for j in range(w):
            if not valid[i, j]:
                continue
            zc = pts[i, j, 2]
            sx = 0.0
            sy = 0.0
            sz = 0.0
            n = 0
            for di in range(-win, win + 1):
                ii = i + di
                if ii < 0 or ii >= h:
                    continue
                for dj in range(-win, win + 1):
                    jj = j + dj
                    if jj < 0 or jj >= w or not valid[ii, jj]:
                        continue
                    k = max(abs(di), abs(dj))
                    if abs(pts[ii, jj, 2] - zc) > _jump(zc, k, slope, noise, pix):
                        continue
                    sx += pts[ii, jj, 0]
                    sy += pts[ii, jj, 1]
                    sz += pts[ii, jj, 2]
                    n += 1
            sm[i, j, 0] = sx / n
            sm[i, j, 1] = sy / n
            sm[i, j, 2] = sz / n
    out = np.full((h, w, 3), np.nan)
    for i in range(h):
        for j in range(w):
            if not valid[i, j]:
                continue
            zc = pts[i, j, 2]
            lim = _jump(zc, span, slope, noise, pix)
            # horizontal difference: right - left, falling back to the centre
            a = j
            b = j
            jl = j - span
            jr = j + span
            if jl >= 0 and valid[i, jl] and abs(pts[i, jl, 2] - zc) <= lim:
                a = jl
            if jr < w and valid[i, jr] and abs(pts[i, jr, 2] - zc) <= lim:
                b = jr
            c = i
            d = i
            iu = i - span
            idn = i + span
            if iu >= 0 and valid[iu, j] and abs(pts[iu, j, 2] - zc) <= lim:
                c = iu
            if idn < h and valid[idn, j] and abs(pts[idn, j, 2] - zc) <= lim:
                d = idn
            if a == b or c == d:
                continue
            ux = sm[i, b, 0] - sm[i, a, 0]
            uy = sm[i, b, 1] - sm[i, a, 1]
            uz = sm[i, b, 2] - sm[i, a, 2]
            vx = sm[d, j, 0] - sm[c, j, 0]
            vy = sm[d, j, 1] - sm[c, j, 1]
            vz = sm[d, j, 2] - sm[c, j, 2]
            # v x u points towards the camera for a fronto-parallel surface
            nx = vy * uz - vz * uy
            ny = vz * ux - vx * uz
            nz = vx * uy - vy * ux
            norm = math.sqrt(nx * nx + ny * ny + nz * nz)
            if norm <= 1e-12:
                continue
            if nx * pts[i, j, 0] + ny * pts[i, j, 1] + nz * pts[i, j, 2] > 0:
                norm = -norm
            out[i, j, 0] = nx / norm
            out[i, j, 1] = ny / norm
            out[i, j, 2] = nz / norm
    return out


@numba.njit(cache=True)
def _score_kernel(p, nrm, has_normal, dist, normals, offsets, cos_normal):
    """Inlier count of each plane hypothesis (k,) over the points ``p`` (m, 3)."""
    k = normals.shape[0]
    m = p.shape[0]
    out = np.zeros(k, np.int64)
    for a in range(k):
        nx = normals[a, 0]
        ny = normals[a, 1]
        nz = normals[a, 2]
        d = offsets[a]
        c = 0
        for b in range(m):
            r = abs(p[b, 0] * nx + p[b, 1] * ny + p[b, 2] * nz + d)
            if has_normal[b]:
                if r <= dist[b] and nrm[b, 0] * nx + nrm[b, 1] * ny + nrm[b, 2] * nz >= cos_normal:
                    c += 1
            elif r <= 0.5 * dist[b]:
                c += 1
        out[a] = c
    return out


@numba.njit(cache=True)
def _find(parent, x):
    root = x
    while parent[root] != root:
        root = parent[root]
    while parent[x] != root:
        nxt = parent[x]
        parent[x] = root
        x = nxt
    return root


@numba.njit(cache=True)
def _cluster_kernel(pts, mask, dist_m, dist_pixels, pix):
    """Connected components (8-neighbours, 3-D distance test); labels 1..n in raster order."""
    h, w = mask.shape
    n = h * w
    parent = np.arange(n)
    for i in range(h):
        for j in range(w):
            if not mask[i, j]:
                continue
            p = i * w + j
            z = pts[i, j, 2]
            for di, dj in ((0, 1), (1, -1), (1, 0), (1, 1)):
                ii = i + di
                jj = j + dj
                if ii >= h or jj < 0 or jj >= w or not mask[ii, jj]:
                    continue
                k = 1.4142135623730951 if di != 0 and dj != 0 else 1.0
                lim = dist_m + dist_pixels * k * max(z, pts[ii, jj, 2]) * pix
                dx = pts[ii, jj, 0] - pts[i, j, 0]
                dy = pts[ii, jj, 1] - pts[i, j, 1]
                dz = pts[ii, jj, 2] - z
                if dx * dx + dy * dy + dz * dz <= lim * lim:
                    ra = _find(parent, p)
                    rb = _find(parent, ii * w + jj)
                    if ra != rb:
                        if ra < rb:
                            parent[rb] = ra
                        else:
                            parent[ra] = rb
    labels = np.zeros((h, w), np.int32)
    ids = np.zeros(n, np.int32)
    count = 0
    for i in range(h):
        for j in range(w):
            if not mask[i, j]:
                continue
            r = _find(parent, i * w + j)
            if ids[r] == 0:
                count += 1
                ids[r] = count
            labels[i, j] = ids[r]
    return labels, count


@numba.njit(cache=True)
def _cluster_stats(labels, count, q, margin):
    """Per cluster: pixel count, min/max of ``q`` (h, w, 3), touches the border."""
    h, w = labels.shape
    n = np.zeros(count + 1, np.int64)
    lo = np.full((count + 1, 3), np.inf)
    hi = np.full((count + 1, 3), -np.inf)
    border = np.zeros(count + 1, np.bool_)
    for i in range(h):
        for j in range(w):
            c = labels[i, j]
            if c == 0:
                continue
            n[c] += 1
            for k in range(3):
                v = q[i, j, k]
                if v < lo[c, k]:
                    lo[c, k] = v
                if v > hi[c, k]:
                    hi[c, k] = v
            if i <= margin or j <= margin or i >= h - 1 - margin or j >= w - 1 - margin:
                border[c] = True
    return n, lo, hi, border


@numba.njit(cache=True)
def _contact_kernel(labels, cand, plane_mask, pts, radius, dist_m, dist_pixels, pix):
    """Per cluster: whether one of its pixels would connect to a ``plane_mask`` pixel.

    Two pixels ``k`` apart (Chebyshev distance <= ``radius``) connect when their 3-D
    distance is at most ``dist_m + dist_pixels * k * z * pix`` (the clustering rule).
    """
    h, w = labels.shape
    out = np.zeros(cand.shape[0], np.bool_)
    for i in range(h):
        for j in range(w):
            c = labels[i, j]
            if c == 0 or not cand[c] or out[c]:
                continue
            z = pts[i, j, 2]
            for ii in range(max(0, i - radius), min(h, i + radius + 1)):
                for jj in range(max(0, j - radius), min(w, j + radius + 1)):
                    if not plane_mask[ii, jj]:
                        continue
                    k = max(abs(ii - i), abs(jj - j))
                    lim = dist_m + dist_pixels * k * max(z, pts[ii, jj, 2]) * pix
                    dx = pts[ii, jj, 0] - pts[i, j, 0]
                    dy = pts[ii, jj, 1] - pts[i, j, 1]
                    dz = pts[ii, jj, 2] - z
                    if dx * dx + dy * dy + dz * dz <= lim * lim:
                        out[c] = True
                        break
                if out[c]:
                    break
    return out


# --------------------------------------------------------------------------- planes


class _Geometry:
    """Processing-grid points, normals and per-pixel thresholds of one image."""

    def __init__(
        self,
        pts: np.ndarray,
        valid: np.ndarray,
        normals: np.ndarray,
        pix: float,
        params: SegmentationParams,
    ) -> None:
        self.shape = valid.shape
        self.flat = np.flatnonzero(valid)
        self.p = pts.reshape(-1, 3)[self.flat]
        self.nrm = normals.reshape(-1, 3)[self.flat]
        self.has_normal = np.isfinite(self.nrm[:, 0])
        self.nrm = np.where(self.has_normal[:, None], self.nrm, 0.0)
        z = self.p[:, 2]
        self.dist = params.plane_distance_m + params.plane_distance_quadratic * z * z
        # area (m^2) of a processing pixel seen square-on
        self.pixel_area = (z * pix) ** 2
        self.ray = self.p / np.linalg.norm(self.p, axis=1)[:, None]
        self.cos_normal = math.cos(math.radians(params.normal_angle_deg))

    def inliers(self, n: np.ndarray, d: float, idx: np.ndarray | None = None) -> np.ndarray:
        """Inlier flags of the points ``idx`` (all by default) for the plane (n, d)."""
        sl = slice(None) if idx is None else idx
        r = np.abs(self.p[sl] @ n + d)
        agree = self.nrm[sl] @ n >= self.cos_normal
        return np.where(self.has_normal[sl], agree & (r <= self.dist[sl]), r <= 0.5 * self.dist[sl])

    def image(self, flags: np.ndarray) -> np.ndarray:
        out = np.zeros(self.shape[0] * self.shape[1], bool)
        out[self.flat] = flags
        return out.reshape(self.shape)

    def area(self, flags: np.ndarray, n: np.ndarray) -> float:
        """Area (m^2) of the points ``flags`` on a plane of normal ``n``."""
        cos_view = np.maximum(np.abs(self.ray[flags] @ n), 0.2)
        return float((self.pixel_area[flags] / cos_view).sum())

    def largest_region(self, flags: np.ndarray, n: np.ndarray) -> tuple[float, np.ndarray]:
        """Area (m^2) and pixel image of the largest 8-connected region of ``flags``."""
        img = self.image(flags)
        lab, count = ndimage.label(img, structure=np.ones((3, 3), bool))
        if count == 0:
            return 0.0, img
        cos_view = np.maximum(np.abs(self.ray @ n), 0.2)
        area_pt = self.pixel_area / cos_view
        lab_pts = lab.reshape(-1)[self.flat]
        areas = np.bincount(
            lab_pts, weights=np.where(lab_pts > 0, area_pt, 0.0), minlength=count + 1
        )
        best = int(np.argmax(areas[1:])) + 1
        return float(areas[best]), lab == best


def _refine(
    g: _Geometry,
    n: np.ndarray,
    d: float,
    up: np.ndarray | None,
    mode: str,
    avail: np.ndarray,
    cos_parallel: float,
) -> tuple[np.ndarray, float, np.ndarray]:
    """Least-squares refinement of (n, d) on its inliers among ``avail`` points."""
    for _ in range(2):
        inl = avail & g.inliers(n, d)
        if inl.sum() < 3:
            break
        q = g.p[inl]
        c = q.mean(axis=0)
        if mode == "free":
            _, _, vt = np.linalg.svd(q - c, full_matrices=False)
            m = vt[2]
        elif mode == "parallel":
            _, _, vt = np.linalg.svd(q - c, full_matrices=False)
            m = vt[2]
            if m @ up < 0:
                m = -m
            if m @ up < cos_parallel:
                m = up
        else:  # vertical: a line fitted to the points projected on the horizontal plane
            basis = _gravity_basis(up)[:2]  # (2, 3) horizontal unit vectors
            _, _, vt = np.linalg.svd((q - c) @ basis.T, full_matrices=False)
            m = vt[1] @ basis
        if m @ c > 0:
            m = -m
        n, d = m, float(-(m @ c))
    return n, d, avail & g.inliers(n, d)


def _hypotheses(
    g: _Geometry,
    cand: np.ndarray,
    rng: np.random.Generator,
    k: int,
    mode: str,
    up: np.ndarray | None,
    params: SegmentationParams,
) -> tuple[np.ndarray, np.ndarray]:
    """``k`` plane hypotheses (normals (m, 3), offsets (m,)) from the candidate points."""
    p = g.p[cand]
    if mode == "parallel":
        sel = rng.integers(0, len(cand), size=k)
        normals = np.broadcast_to(up, (k, 3)).copy()
        return normals, -(p[sel] @ up)
    if mode == "free":
        sel = rng.integers(0, len(cand), size=(k, 3))
        a, b, c = p[sel[:, 0]], p[sel[:, 1]], p[sel[:, 2]]
        normals = np.cross(b - a, c - a)
        ref = np.array([0.0, -1.0, 0.0])
        tol = math.cos(math.radians(params.horizontal_tolerance_deg))
    else:  # vertical
        sel = rng.integers(0, len(cand), size=(k, 2))
        a, b = p[sel[:, 0]], p[sel[:, 1]]
        normals = np.cross(b - a, up)
        ref = None
        tol = 0.0
    norm = np.linalg.norm(normals, axis=1)
    ok = norm > 1e-9
    normals = normals[ok] / norm[ok][:, None]
    a = a[ok]
    flip = np.einsum("ij,ij->i", normals, a) > 0
    normals[flip] *= -1
    if ref is not None:
        keep = normals @ ref >= tol
        normals, a = normals[keep], a[keep]
    return normals, -np.einsum("ij,ij->i", normals, a)


def _search_plane(
    g: _Geometry,
    cand: np.ndarray,
    avail: np.ndarray,
    rng: np.random.Generator,
    mode: str,
    up: np.ndarray | None,
    params: SegmentationParams,
) -> tuple[np.ndarray, float, np.ndarray] | None:
    """Best plane of ``mode`` among candidate points ``cand`` (indices); None if none."""
    normals, offsets = _hypotheses(g, cand, rng, params.ransac_iterations, mode, up, params)
    if len(normals) == 0:
        return None
    m = min(len(cand), params.ransac_score_points)
    score_idx = cand if m == len(cand) else cand[rng.choice(len(cand), m, replace=False)]
    score = _score_kernel(
        g.p[score_idx],
        g.nrm[score_idx],
        g.has_normal[score_idx],
        g.dist[score_idx],
        np.ascontiguousarray(normals),
        offsets,
        g.cos_normal,
    )
    best = int(np.argmax(score))
    return _refine(
        g,
        normals[best],
        float(offsets[best]),
        up,
        mode,
        avail,
        math.cos(math.radians(params.parallel_tolerance_deg)),
    )


def _find_planes(
    g: _Geometry, rng: np.random.Generator, params: SegmentationParams
) -> tuple[list[Plane], list[np.ndarray], np.ndarray | None]:
    """Support planes then walls; returns planes, their inlier flags and the up vector."""
    npts = len(g.p)
    total = g.shape[0] * g.shape[1]
    min_inliers = max(10, int(math.ceil(params.min_plane_fraction * total)))
    planes: list[Plane] = []
    flags: list[np.ndarray] = []
    up: np.ndarray | None = None
    avail = np.ones(npts, bool)  # not yet assigned to a kept plane
    pool = np.ones(npts, bool)  # may still seed a hypothesis
    cos_h = math.cos(math.radians(params.horizontal_tolerance_deg))
    cos_p = math.cos(math.radians(params.parallel_tolerance_deg))
    sin_p = math.sin(math.radians(params.parallel_tolerance_deg))
    # --- support planes
    attempts = 0
    while len(planes) < params.max_planes and attempts < params.max_plane_attempts:
        attempts += 1
        if up is None:
            ok = g.nrm @ np.array([0.0, -1.0, 0.0]) >= cos_h
            mode = "free"
        else:
            ok = g.nrm @ up >= cos_p
            mode = "parallel"
        cand = np.flatnonzero(pool & avail & ok & g.has_normal)
        if len(cand) < min_inliers:
            break
        found = _search_plane(g, cand, avail, rng, mode, up, params)
        if found is None:
            break
        n, d, inl = found
        if not inl.any():
            break
        if inl.sum() < min_inliers or (mode == "free" and n @ np.array([0, -1.0, 0]) < cos_h):
            pool &= ~inl
            continue
        area = g.area(inl, n)
        if area < params.min_support_area_m2:
            pool &= ~inl
            continue
        if up is None:
            up = n.copy()
        kind = KIND_FLOOR if d >= params.floor_min_distance_m else KIND_SUPPORT
        planes.append(
            Plane(kind, (float(n[0]), float(n[1]), float(n[2])), float(d), int(inl.sum()), area)
        )
        flags.append(inl)
        avail &= ~inl
    # --- walls
    up_w = up if up is not None else np.array([0.0, -1.0, 0.0])
    sin_w = sin_p if up is not None else math.sin(math.radians(params.horizontal_tolerance_deg))
    pool = np.ones(npts, bool)
    attempts = 0
    walls = 0
    hp, wp = g.shape
    m = params.border_margin
    while walls < params.max_walls and attempts < params.max_plane_attempts:
        attempts += 1
        ok = np.abs(g.nrm @ up_w) <= sin_w
        cand = np.flatnonzero(pool & avail & ok & g.has_normal)
        if len(cand) < min_inliers:
            break
        found = _search_plane(g, cand, avail, rng, "vertical", up_w, params)
        if found is None:
            break
        n, d, inl = found
        if not inl.any():
            break
        if inl.sum() < min_inliers:
            pool &= ~inl
            continue
        area, region = g.largest_region(inl, n)
        touches = (
            region[: m + 1].any()
            or region[hp - 1 - m :].any()
            or region[:, : m + 1].any()
            or region[:, wp - 1 - m :].any()
        )
        if area < params.min_wall_area_m2 or not touches:
            pool &= ~inl
            continue
        planes.append(
            Plane(
                KIND_WALL,
                (float(n[0]), float(n[1]), float(n[2])),
                float(d),
                int(inl.sum()),
                g.area(inl, n),
            )
        )
        flags.append(inl)
        avail &= ~inl
        walls += 1
    return planes, flags, up


# --------------------------------------------------------------------------- segmentation


def _gravity_basis(up: np.ndarray | None) -> np.ndarray:
    """Rows: two horizontal unit vectors and ``up`` (3, 3)."""
    if up is None:
        return np.eye(3)
    e1 = np.array([1.0, 0.0, 0.0]) - up[0] * up
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(up, e1)
    return np.stack([e1, e2, up])


def segment_with_planes(
    depth_mm: np.ndarray,
    intrinsics: Intrinsics,
    params: SegmentationParams | None = None,
    *,
    seed: int = 0,
) -> SegmentationResult:
    """Segment a depth image and return the mask with the planes found.

    Parameters
    ----------
    depth_mm : ndarray, (H, W) uint16
        Depth in millimetres, 0 = no measurement.
    intrinsics : Intrinsics
        Camera of ``depth_mm`` (its size must be W x H).
    params : SegmentationParams, optional
        Defaults to ``SegmentationParams()``.
    seed : int
        Seed of the RANSAC sampling (``numpy.random.default_rng(seed)``).

    Returns
    -------
    SegmentationResult
        ``mask`` is (h, w) uint8 in {0, 128, 255} with ``(h, w) = output_shape(H, W)``.

    Raises
    ------
    ValueError
        If ``depth_mm`` is not a 2-D uint16 array, or ``intrinsics`` do not describe an
        image of its size.
    """
    params = SegmentationParams() if params is None else params
    depth_mm = _check_inputs(depth_mm, intrinsics, params)
    rng = np.random.default_rng(seed)
    big_h, big_w = depth_mm.shape
    hp, wp = grid_shape(big_h, big_w, min(params.processing_width, big_w))
    pts, valid = _processing_points(depth_mm, hp, wp, intrinsics, params)
    pix = float(big_w / wp / intrinsics.fx)  # processing pixel size at 1 m (m)
    normals = _normals_kernel(
        pts,
        valid,
        params.normal_window,
        params.normal_span,
        params.jump_slope,
        params.jump_noise,
        pix,
    )
    g = _Geometry(pts, valid, normals, pix, params)

    labels = np.full((hp, wp), UNKNOWN, np.uint8)
    plane_index = np.full((hp, wp), -1, np.int16)
    if len(g.p) >= 3:
        planes, flags, up = _find_planes(g, rng, params)
    else:
        planes, flags, up = [], [], None
    assigned = np.zeros(len(g.p), bool)
    for k, inl in enumerate(flags):
        plane_index.reshape(-1)[g.flat[inl]] = k
        assigned |= inl
    labels[plane_index >= 0] = NOT_SALIENT

    # --- clusters of the remaining points
    rest = g.image(~assigned)
    cluster, count = _cluster_kernel(
        pts, rest, params.cluster_distance_m, params.cluster_distance_pixels, pix
    )
    salient = np.zeros(count + 1, bool)
    support_of = np.full(count + 1, -1, np.int64)
    if count:
        basis = _gravity_basis(up)
        q = pts @ basis.T
        npix, lo, hi, border = _cluster_stats(cluster, count, q, params.border_margin)
        diag = np.sqrt(((hi - lo) ** 2).sum(axis=1))
        cand = (
            (npix >= params.min_cluster_pixels)
            & ~border
            & (diag >= params.min_diagonal_m)
            & (diag <= params.max_diagonal_m)
        )
        cand[0] = False
        if cand.any():
            salient, support_of = _objects(
                pts, cluster, count, cand, planes, plane_index, valid, params, pix
            )
    objects = salient[cluster] & (cluster > 0)
    labels[objects] = SALIENT
    if params.object_margin > 0 and objects.any():
        ring = ndimage.binary_dilation(
            objects, iterations=int(params.object_margin), structure=np.ones((3, 3), bool)
        )
        labels[ring & (labels == NOT_SALIENT)] = UNKNOWN

    mask = _to_output(
        depth_mm,
        intrinsics,
        params,
        pts,
        valid,
        labels,
        plane_index,
        planes,
        cluster,
        support_of,
        pix,
    )
    return SegmentationResult(
        mask=mask,
        planes=planes,
        up=up,
        processing_labels=labels,
        plane_index=plane_index,
        cluster_index=cluster,
        salient_clusters=salient,
    )


def _objects(
    pts: np.ndarray,
    cluster: np.ndarray,
    count: int,
    cand: np.ndarray,
    planes: list[Plane],
    plane_index: np.ndarray,
    valid: np.ndarray,
    params: SegmentationParams,
    pix: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Which candidate clusters stand on a support; (salient (n+1,), support (n+1,))."""
    salient = np.zeros(count + 1, bool)
    support_of = np.full(count + 1, -1, np.int64)
    lab = cluster.reshape(-1)
    in_cand = cand[lab] & (lab > 0)
    idx = np.flatnonzero(in_cand)
    if len(idx) == 0:
        return salient, support_of
    cl = lab[idx]
    p = pts.reshape(-1, 3)[idx]
    z = p[:, 2]
    dist = params.plane_distance_m + params.plane_distance_quadratic * z * z
    npix = np.bincount(cl, minlength=count + 1).astype(np.float64)
    best_gap = np.full(count + 1, np.inf)
    for k, plane in enumerate(planes):
        if plane.kind == KIND_WALL or (
            plane.kind == KIND_FLOOR and not params.floor_supports_objects
        ):
            continue
        h = p @ np.asarray(plane.normal) + plane.offset
        low = np.full(count + 1, np.inf)
        np.minimum.at(low, cl, h - dist)
        top = np.full(count + 1, -np.inf)
        np.maximum.at(top, cl, h)
        below = np.bincount(cl, weights=(h < -dist).astype(np.float64), minlength=count + 1)
        touch = _contact_kernel(
            cluster,
            cand,
            plane_index == k,
            pts,
            params.support_adjacency,
            params.cluster_distance_m,
            params.cluster_distance_pixels,
            pix,
        )
        ok = (
            cand
            & touch
            & (low <= params.support_gap_m)
            & (top >= params.min_height_m)
            & (params.max_height_m is None or top <= params.max_height_m)
            & (below <= params.max_below_fraction * npix)
        )
        better = ok & (np.abs(low) < best_gap)
        best_gap[better] = np.abs(low[better])
        support_of[better] = k
    standing = support_of >= 0
    if not standing.any():
        return salient, support_of
    # enclosed no-depth areas: holes of the cluster's pixel set filled with invalid pixels
    holes = _hole_pixels(cluster, standing, valid)
    salient = standing & (holes <= params.max_hole_fraction * npix)
    salient[0] = False
    support_of[~salient] = -1
    return salient, support_of


def _hole_pixels(cluster: np.ndarray, which: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Per cluster (n+1,), the number of no-depth pixels enclosed by it (``which`` only)."""
    out = np.zeros(len(which), np.int64)
    objs = ndimage.find_objects(cluster)
    for c in np.flatnonzero(which):
        sl = objs[c - 1]
        if sl is None:
            continue
        m = cluster[sl] == c
        filled = ndimage.binary_fill_holes(m)
        out[c] = int((filled & ~m & ~valid[sl]).sum())
    return out


def _to_output(
    depth_mm: np.ndarray,
    intrinsics: Intrinsics,
    params: SegmentationParams,
    pts: np.ndarray,
    valid: np.ndarray,
    labels: np.ndarray,
    plane_index: np.ndarray,
    planes: list[Plane],
    cluster: np.ndarray,
    support_of: np.ndarray,
    pix: float,
) -> np.ndarray:
    """Transfer processing-grid labels to the output grid, checking each pixel's depth."""
    big_h, big_w = depth_mm.shape
    hp, wp = labels.shape
    ho, wo = output_shape(big_h, big_w, params)
    normals = np.array([pl.normal for pl in planes] or [(0.0, 0.0, 0.0)], np.float64)
    offsets = np.array([pl.offset for pl in planes] or [0.0], np.float64)
    k = max(1.0, max(hp / ho, wp / wo))
    return _output_kernel(
        depth_mm,
        nearest_indices(big_h, ho),
        nearest_indices(big_w, wo),
        nearest_indices(hp, ho),
        nearest_indices(wp, wo),
        intrinsics.fx,
        intrinsics.fy,
        intrinsics.cx,
        intrinsics.cy,
        params.min_depth_m,
        params.max_depth_m,
        pts,
        valid,
        labels,
        plane_index,
        cluster,
        support_of,
        normals,
        offsets,
        params.plane_distance_m,
        params.plane_distance_quadratic,
        k * params.jump_slope * pix,
        params.jump_noise,
    )


@numba.njit(cache=True)
def _output_kernel(
    depth_mm,
    rows,
    cols,
    prow,
    pcol,
    fx,
    fy,
    cx,
    cy,
    zmin,
    zmax,
    pts,
    valid,
    labels,
    plane_index,
    cluster,
    support_of,
    normals,
    offsets,
    dist_a,
    dist_b,
    jump_a,
    jump_b,
):
    """Output mask: each output pixel's depth sample checked against its processing pixel.

    No depth, a depth discontinuity with the processing pixel, a plane pixel farther
    than 1.5 plane distances from its plane or a salient pixel within the plane distance
    of its support make the pixel UNKNOWN.
    """
    ho = rows.shape[0]
    wo = cols.shape[0]
    out = np.full((ho, wo), UNKNOWN, np.uint8)
    for i in range(ho):
        pi = prow[i]
        for j in range(wo):
            pj = pcol[j]
            z = depth_mm[rows[i], cols[j]] * 1e-3
            if z < zmin or z > zmax or not valid[pi, pj]:
                continue
            if abs(z - pts[pi, pj, 2]) > jump_a * z + jump_b * z * z:
                continue
            lab = labels[pi, pj]
            if lab == UNKNOWN:
                continue
            x = (cols[j] - cx) / fx * z
            y = (rows[i] - cy) / fy * z
            dist = dist_a + dist_b * z * z
            if lab == NOT_SALIENT:
                k = plane_index[pi, pj]
                if k < 0:
                    continue
                r = x * normals[k, 0] + y * normals[k, 1] + z * normals[k, 2] + offsets[k]
                if abs(r) > 1.5 * dist:
                    continue
            else:
                k = support_of[cluster[pi, pj]]
                if k >= 0:
                    r = x * normals[k, 0] + y * normals[k, 1] + z * normals[k, 2] + offsets[k]
                    if r <= dist:
                        continue
            out[i, j] = lab
    return out


def segment(
    depth_mm: np.ndarray,
    intrinsics: Intrinsics,
    params: SegmentationParams | None = None,
    *,
    seed: int = 0,
) -> np.ndarray:
    """Three-state segmentation mask of a depth image (see the module docstring).

    Parameters
    ----------
    depth_mm : ndarray, (H, W) uint16
        Depth in millimetres, 0 = no measurement.
    intrinsics : Intrinsics
        Camera of ``depth_mm``; ``intrinsics.width`` x ``intrinsics.height`` must be
        W x H.
    params : SegmentationParams, optional
        Defaults to ``SegmentationParams()``.
    seed : int
        Seed of the RANSAC sampling; the same input and seed give the same mask.

    Returns
    -------
    ndarray, (h, w) uint8
        :data:`SALIENT` (255), :data:`NOT_SALIENT` (0) or :data:`UNKNOWN` (128) per
        pixel, at ``(h, w) = output_shape(H, W, params)``: output pixel ``(i, j)`` is
        decided at input pixel ``(floor((i + 0.5) H / h), floor((j + 0.5) W / w))``.

    Raises
    ------
    ValueError
        If ``depth_mm`` is not a 2-D uint16 array or ``intrinsics`` does not match its
        size.
    """
    return segment_with_planes(depth_mm, intrinsics, params, seed=seed).mask
