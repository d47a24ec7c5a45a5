"""Camera trajectory of an RGB-D sequence by frame-to-frame odometry; ground-plane poses.

RL-IAC defines the regions of the building from the robot's ground-plane pose
``(x, y, theta)`` at every frame.  The RGB-D Scenes data has no poses, so they are
estimated here from the frames themselves.

Conventions
-----------
* Poses are camera-to-world rigid transforms, (4, 4) float64, ``x_world = R @ x_cam + t``
  in metres, with OpenCV camera axes (x right, y down, z forward), as in
  :mod:`rliac.formats.trajectory`.  The world frame is the first camera: ``poses[0]``
  is the identity.
* Step ``k`` (``k = 1 .. N-1``) registers frame ``k`` (Open3D's *source*) against its
  reference frame ``r`` (the *target*; ``r = k - 1`` unless frames were skipped, see
  below).  Open3D returns ``T_r_k``, which maps points of camera ``k`` into camera
  ``r``, so ``poses[k] = poses[r] @ T_r_k``.
* Log messages number frames from 1 (frame ``k`` of the input is "frame k + 1"), as in
  the dataset's file names.

Algorithm
---------
1. Each frame is reduced by the integer factor ``f = 1 / params.scale`` (default 1:
   640x480 frames are processed at full resolution).  Depth is clipped to
   ``depth_max_m`` and reduced by ``f`` x ``f`` block means; a block with a missing
   pixel, or whose depths span more than ``depth_diff_max_m``, becomes missing.  This
   keeps the sample at the block centre (where the scaled intrinsics put it) and
   averages the Kinect's depth quantisation; sub-sampling or nearest-neighbour
   resizing shifts the depth map by half a pixel.  Grey levels (BT.601 weights, in
   [0, 1]) are block-averaged too.
2. Each frame gets a pyramid of ``len(params.iterations)`` levels, each half the size
   of the next (levels narrower than 40 pixels are left out, with their iterations:
   160x120 frames get three), and one coarser level for the retries of step 4, by the
   same block means, with everything Open3D's one-iteration kernels
   (``open3d.t.pipelines.odometry.compute_odometry_result_*``) need: depth
   (NaN where missing), grey levels, their 3x3 Sobel gradients and the vertex map.  It
   is built once per frame and serves as source and then as target, for every attempt
   (Open3D's ``rgbd_odometry_multi_scale`` rebuilds both pyramids on every call, and
   its grey-image reduction reads memory that depends on where the buffers lie, so its
   coarse levels, and the result, vary from run to run).  ``T_r_k`` is refined with
   ``params.method`` (Hybrid = photometric + geometric terms) one level at a time,
   coarse to fine, with at most ``params.iterations[level]`` Gauss-Newton steps (fewer
   once an update moves less than 1e-5 m and rad), starting from the constant-motion
   prediction (the previous frame-to-frame motion).  At every level but the first used
   the source points are those of the level below (a quarter of the pixels, each the
   mean of a 2x2 block) while the target is taken at the level's full resolution: the
   kernels' cost is proportional to the source points, and the full-resolution target
   keeps the accuracy (at 640x480, one iteration costs a quarter of a dense one).
3. The estimate is checked, independently of Open3D's own numbers: the valid depth
   pixels of frame ``k`` (all of them up to 160x120, a regular subsample beyond) are
   moved by ``T_r_k``, projected into frame ``r`` and compared with its depth there
   (bilinear where the four neighbours agree, else the nearest pixel).  *fitness* is
   the fraction of frame ``k``'s valid pixels whose depth agrees within
   ``depth_diff_max_m``, *inlier RMSE* the RMS depth difference of those pixels (m),
   *intensity residual* the standard deviation of their grey-level differences (the
   mean difference, an exposure change, removed).  (Open3D's own fitness is divided by
   all pixels, and its ``inlier_rmse`` is a mean Huber loss mixing depth and
   intensity, not a distance.)  An estimate is *plausible* if ``fitness >=
   min_fitness``, ``inlier RMSE <= max_inlier_rmse_m``, intensity residual ``<=
   max_intensity_residual`` and the motion per frame is within ``max_translation_m``
   and ``max_rotation_deg``.
4. A first estimate that is plausible, with ``fitness >= retry_fitness`` and an
   intensity residual ``<= retry_intensity_residual``, is kept (``"ok"``).  Otherwise
   the step is estimated again: with ``params.method`` from the identity, from the
   identity with one pyramid level more (coarser, for a larger motion; it is built for
   every frame, and left out where it would be narrower than 40 pixels), then with
   each of ``params.recovery_methods`` from the prediction, each of those refined by
   ``params.method`` from where it ended.  Of the plausible estimates whose fitness
   is within 0.05 of the best, the one whose grey levels agree best is kept
   (``"ok"`` if it is the first, else ``"recovered"``): depth alone (point-to-plane)
   survives an exposure change or a fast motion that sends the hybrid estimate into
   the wrong basin, but slides along planes by several millimetres where the hybrid
   estimate does not, and the grey levels tell the two apart.  If no estimate is
   plausible the step is ``"failed"``: the pose is the constant-motion prediction,
   and the frame is not used as a reference, so the next frame is registered against
   the last accepted frame (at most ``max_skipped_frames`` frames back; after that
   the current frame becomes the reference, unless it has almost no depth).

Determinism
-----------
Open3D's CPU kernels sum their normal equations with TBB parallel reductions whose
order depends on thread scheduling, so with several threads two runs on the same
frames differ in the last bits (and then more, through the chaining).  With
``params.threads = 1`` (the default) :func:`estimate_trajectory` limits Open3D to one
thread (``open3d.utility.set_max_threads``, restored afterwards) and its output is
bit-identical for the same input in the same environment.  On two cores the second
thread brought no measurable speed-up; ``threads = 0`` lifts the limit.

Ground plane
------------
:func:`ground_plane_poses` turns camera poses into the robot's pose on the floor.  The
up direction (in the world frame of the poses) is, in order of preference: the ``up``
argument; the normal of the largest plane found by RANSAC (seeded, so deterministic;
2 cm inlier band, least-squares refit) in the depth of the given ``frames`` whose normal
is within 35 degrees of the cameras' mean up axis (-y: the floor or a table top,
parallel to it), or failing that within 60 degrees (a camera looking down at a table
by more than 35 degrees; beyond 45 degrees a wall may be nearer the axis); the normal
of the plane of the camera centres, when they span two directions (a robot driving on
a floor keeps its camera at a constant height); when they span a line, the cameras'
mean -y axis made orthogonal to it; else the cameras' mean -y axis.  It is always
oriented to agree with the cameras' -y axis.

The ground frame has its z axis up, its origin below the first camera centre and its
x axis along the first camera's heading (optical axis projected on the plane); y is
z cross x (to the left).  ``x_m, y_m`` are the camera centre's coordinates in it and
``theta_rad`` the heading of the camera's optical axis projected on the plane,
counter-clockwise from x when seen from above, wrapped to [-pi, pi).  The first frame
is therefore at ``(0, 0, 0)``.
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from rliac._open3d import import_open3d
from rliac.errors import ConfigError, DataError
from rliac.formats.frames import Intrinsics, index_dataset, read_frame
from rliac.formats.trajectory import write_tum
from rliac.progressbar import Progress

__all__ = [
    "METHODS",
    "STATUSES",
    "OdometryParams",
    "OdometryResult",
    "check_alignment",
    "estimate_trajectory",
    "estimate_up",
    "ground_plane_poses",
    "run_odometry",
]

METHODS = ("hybrid", "point_to_plane", "intensity")
"""Odometry methods of the Open3D tensor pipeline, by their configuration names."""

STATUSES = ("ok", "recovered", "failed")
"""Outcomes of an odometry step."""

_MIN_LEVEL_WIDTH = 40  # pyramid levels narrower than this (pixels) are left out
_MIN_REFERENCE_VALID = 0.05  # a frame with fewer valid depth pixels never becomes a reference
_UP_MAX_ANGLE_DEG = (35.0, 60.0)  # tried in turn
_PLANE_INLIER_M = 0.02
_PLANE_ITERATIONS = 2000
_PLANE_SAMPLE = 4000
_PLANE_MIN_POINTS = 300
_PLANE_MIN_FRACTION = 0.05


# --------------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class OdometryParams:
    """Parameters of :func:`estimate_trajectory` (configuration section ``odometry``).

    Attributes
    ----------
    method : str
        Open3D tensor odometry method: ``"hybrid"`` (photometric and geometric terms,
        the default), ``"point_to_plane"`` (geometry only) or ``"intensity"``.
    iterations : tuple of int
        Gauss-Newton iterations per pyramid level, coarse to fine (one level each, the
        last at the processing size); default ``(10, 10, 10, 4)``: at 640x480 the
        levels are 80x60, 160x120, 320x240 and 640x480.  Iterations at the finest
        levels cost the most (one at 640x480 takes as long as four at 320x240) and
        converge slowly (Open3D's projective association rounds to the pixel), so the
        levels below do most of the work.
    scale : float
        Processing scale of the finest level, ``1 / f`` for an integer ``f`` (1.0, 0.5,
        0.25, ...); default 1.0, full resolution.  On the real RGB-D Scenes sample the
        default's frame-to-frame motions are within about 1 mm and 0.05 degrees (RMS)
        of Open3D's own multi-scale odometry run to convergence at full resolution, at
        about 24 frames/s on one core; ``0.5`` (the default before) is twice as fast
        and twice as far (`benchmarks/bench_odometry.py`).
    depth_max_m : float
        Depth beyond this is ignored (m); default 4.0, the Kinect's useful range.
    depth_diff_max_m : float
        Depth difference above which a correspondence is an outlier (Open3D's
        ``depth_outlier_trunc``), also the inlier threshold of the check and the
        largest depth range within a reduced block (m); default 0.07.
    depth_huber_delta_m : float
        Huber threshold of the depth residuals (m), below ``depth_diff_max_m``;
        default 0.05.
    intensity_huber_delta : float
        Huber threshold of the intensity residuals (intensities in [0, 1]); default 0.1.
    max_translation_m : float
        Largest plausible camera translation per frame (m); default 0.3, twice the
        largest step of the hand-held camera of the real sample (0.14 m).
    max_rotation_deg : float
        Largest plausible camera rotation per frame (degrees); default 15, about three
        times the largest of the real sample (5.4 degrees).
    min_fitness : float
        Smallest fraction of the source frame's valid depth pixels that agree with the
        reference frame after alignment: with less, an estimate has failed; default
        0.5.  Correct steps have 0.83-0.96 on the real sample, 0.9-0.98 on the
        synthetic rooms (less when the camera moves fast: part of the frame leaves the
        other's view).
    max_inlier_rmse_m : float
        Largest RMS depth difference of those pixels (m) of an estimate that has not
        failed; default 0.03.  The Kinect's own noise gives 0.008-0.016 m on correct
        steps of the real sample; residuals of a wrong alignment spread over the whole
        +-``depth_diff_max_m`` band (RMS about 0.04).
    max_intensity_residual : float
        Largest standard deviation of the grey-level differences of those pixels (grey
        levels in [0, 1], exposure change removed) of an estimate that has not failed;
        default 0.12, twice the largest of a correct step on the real sample (0.06,
        across an exposure change).  Estimates in the wrong basin give 0.1-0.2.
    retry_fitness : float
        A first estimate with a lower fitness is estimated again from other starts and
        with the recovery methods, and the best estimate kept; default 0.7.
    retry_intensity_residual : float
        The same for a first estimate whose grey levels disagree more than this
        (standard deviation of the differences, grey levels in [0, 1], exposure change
        removed); default 0.05.  Correct steps give 0.011-0.032 on the real sample and
        at most 0.022 on the synthetic rooms; the hybrid estimates that land in the
        wrong basin on real frames (fast motion, exposure change) give 0.06-0.2.
    recovery_methods : tuple of str
        Methods tried, from the constant-motion prediction, when a step is retried
        (after ``method`` from the identity); each estimate is also refined by
        ``method`` from where it ended; default ``("point_to_plane", "intensity")``.
    max_skipped_frames : int
        At most this many consecutive failed frames are skipped as references;
        default 2.
    threads : int
        Open3D CPU threads during the estimate; 1 (default) gives bit-reproducible
        results, 0 lets Open3D use every core (not reproducible in the last bits, and
        no faster on two cores).
    """

    method: str = "hybrid"
    iterations: tuple[int, ...] = (10, 10, 10, 4)
    scale: float = 1.0
    depth_max_m: float = 4.0
    depth_diff_max_m: float = 0.07
    depth_huber_delta_m: float = 0.05
    intensity_huber_delta: float = 0.1
    max_translation_m: float = 0.3
    max_rotation_deg: float = 15.0
    min_fitness: float = 0.5
    max_inlier_rmse_m: float = 0.03
    max_intensity_residual: float = 0.12
    retry_fitness: float = 0.7
    retry_intensity_residual: float = 0.05
    recovery_methods: tuple[str, ...] = ("point_to_plane", "intensity")
    max_skipped_frames: int = 2
    threads: int = 1

    def __post_init__(self) -> None:
        def fail(key: str, message: str) -> None:
            raise ConfigError(f"odometry.{key}: {message}")

        if self.method not in METHODS:
            fail("method", f"expected one of {', '.join(METHODS)}, got {self.method!r}")
        methods = self.recovery_methods
        if isinstance(methods, str) or not isinstance(methods, tuple | list):
            fail("recovery_methods", f"expected a list of methods, got {methods!r}")
        for m in methods:
            if m not in METHODS:
                fail("recovery_methods", f"expected methods among {', '.join(METHODS)}, got {m!r}")
        object.__setattr__(self, "recovery_methods", tuple(methods))
        its = self.iterations
        if isinstance(its, str) or not isinstance(its, tuple | list) or not its:
            fail("iterations", f"expected a non-empty list of integers, got {its!r}")
        for n in its:
            if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
                fail("iterations", f"expected integers >= 1, got {its!r}")
        object.__setattr__(self, "iterations", tuple(int(n) for n in its))
        positive = (
            "scale",
            "depth_max_m",
            "depth_diff_max_m",
            "depth_huber_delta_m",
            "intensity_huber_delta",
            "max_translation_m",
            "max_rotation_deg",
            "max_inlier_rmse_m",
            "max_intensity_residual",
            "retry_intensity_residual",
        )
        for key in (*positive, "min_fitness", "retry_fitness"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                fail(key, f"expected a number, got {value!r}")
            if not math.isfinite(value):
                fail(key, f"must be finite, got {value!r}")
            object.__setattr__(self, key, float(value))
        for key in positive:
            if getattr(self, key) <= 0:
                fail(key, f"must be > 0, got {getattr(self, key)}")
        for key in ("min_fitness", "retry_fitness"):
            if not 0.0 <= getattr(self, key) <= 1.0:
                fail(key, f"must be in [0, 1], got {getattr(self, key)}")
        if self.scale > 1.0 or abs(1.0 / self.scale - round(1.0 / self.scale)) > 1e-6:
            fail(
                "scale",
                f"must be 1/f for an integer f >= 1 (1.0, 0.5, 0.25, ...), got {self.scale}",
            )
        if self.depth_huber_delta_m > self.depth_diff_max_m:
            fail(
                "depth_huber_delta_m",
                f"must be <= depth_diff_max_m "
                f"({self.depth_diff_max_m}), got "
                f"{self.depth_huber_delta_m}",
            )
        for key, minimum in (("max_skipped_frames", 0), ("threads", 0)):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int | np.integer):
                fail(key, f"expected an integer, got {value!r}")
            if value < minimum:
                fail(key, f"must be >= {minimum}, got {value}")
            object.__setattr__(self, key, int(value))

    @property
    def factor(self) -> int:
        """Integer reduction factor ``f = 1 / scale``."""
        return int(round(1.0 / self.scale))

    @classmethod
    def from_config(cls, d: Mapping[str, Any] | None) -> OdometryParams:
        """Parameters from the ``odometry`` configuration section (same key names).

        Missing keys take the schema's defaults (:func:`rliac.config.section_values`);
        ``None`` gives all of them; lists are accepted for the tuple fields.

        Raises
        ------
        ConfigError
            If a key is unknown or a value has the wrong type or range, naming
            ``odometry.<key>`` (``config: unknown key 'odometry.x' ...``).
        """
        from rliac.config import section_values

        return cls(**section_values("odometry", d))


# --------------------------------------------------------------------------- results


@dataclass(frozen=True, eq=False)
class OdometryResult:
    """Trajectory of a sequence and the outcome of every odometry step.

    Attributes
    ----------
    poses : np.ndarray
        (N, 4, 4) float64 camera-to-world transforms, ``poses[0]`` = identity.
    status : tuple of str
        (N-1,) outcome of step ``k`` (the pose of frame ``k + 1``): ``"ok"``,
        ``"recovered"`` or ``"failed"``.
    fitness : np.ndarray
        (N-1,) float64 fraction of the frame's valid depth pixels that agree with its
        reference after alignment (of the accepted estimate; of the first attempt for
        failed steps; NaN if Open3D raised).
    inlier_rmse_m : np.ndarray
        (N-1,) float64 RMS depth difference of those pixels (m), same rules.
    intensity_residual : np.ndarray
        (N-1,) float64 standard deviation of their grey-level differences (grey levels
        in [0, 1], the mean difference removed), same rules.
    reference : np.ndarray
        (N-1,) int64 index of the frame each step was registered against.
    method : tuple of str
        (N-1,) method of the accepted estimate, ``"constant_velocity"`` for failed steps.
    seconds : float
        Wall-clock time of the estimate, frame preparation included.
    """

    poses: np.ndarray
    status: tuple[str, ...]
    fitness: np.ndarray
    inlier_rmse_m: np.ndarray
    intensity_residual: np.ndarray
    reference: np.ndarray
    method: tuple[str, ...]
    seconds: float

    @property
    def n_frames(self) -> int:
        return len(self.poses)

    @property
    def n_ok(self) -> int:
        return self.status.count("ok")

    @property
    def n_recovered(self) -> int:
        return self.status.count("recovered")

    @property
    def n_failed(self) -> int:
        return self.status.count("failed")

    @property
    def frames_per_s(self) -> float:
        return self.n_frames / self.seconds if self.seconds > 0 else float("inf")

    def counts(self) -> dict[str, int]:
        """``{"ok": .., "recovered": .., "failed": ..}`` over the N-1 steps."""
        return {"ok": self.n_ok, "recovered": self.n_recovered, "failed": self.n_failed}


# --------------------------------------------------------------------------- frames


# RGB -> grey in [0, 1] with the ITU-R BT.601 weights of Open3D's RGBToGray, (1, 3).
_GREY_ROW = np.array([[0.299, 0.587, 0.114]], dtype=np.float32) / np.float32(255.0)


@dataclass
class _Level:
    """One pyramid level of a frame, as Open3D's one-iteration odometry kernels take it.

    Every image is an (h, w, 1) float32 tensor (``vertex``: (h, w, 3)); a missing depth
    is NaN, as in Open3D's own multi-scale odometry.  The tensors share memory with the
    NumPy arrays in ``keep``.
    """

    depth: Any  # metres
    intensity: Any  # grey levels in [0, 1]
    depth_dx: Any  # 3x3 Sobel responses (Open3D's kernels scale them by 1/8)
    depth_dy: Any
    intensity_dx: Any
    intensity_dy: Any
    depth_nan: np.ndarray  # (h, w) float32, NaN = missing
    keep: list[np.ndarray]
    vertex: Any = None  # camera coordinates (m) of every pixel, made when first needed
    normal: Any = None  # (h, w, 3) unit normals, made when point_to_plane needs them


@dataclass
class _Prepared:
    """One frame at the processing resolution and its pyramid."""

    levels: list[_Level]  # coarse to fine
    depth_m: np.ndarray  # (h, w) float32 metres at the processing size, 0 = missing
    grey: np.ndarray  # (h, w) float32 grey levels in [0, 1] at the processing size
    valid_fraction: float


def _reduce_depth(depth_m: np.ndarray, f: int, diff_max_m: float) -> np.ndarray:
    """Block means (h, w) float32 of an (h*f, w*f) float32 depth map (m, 0 = missing).

    A block with a missing pixel, or whose depths span more than ``diff_max_m``, is
    missing.
    """
    if f == 1:
        return depth_m
    views = [depth_m[i::f, j::f] for i in range(f) for j in range(f)]
    lo = views[0].copy()
    hi = views[0].copy()
    total = views[0].copy()
    for view in views[1:]:
        np.minimum(lo, view, out=lo)
        np.maximum(hi, view, out=hi)
        total += view
    total *= np.float32(1.0 / (f * f))
    total[(lo <= 0) | (hi - lo > diff_max_m)] = 0.0
    return total


def _reduce(intr: Intrinsics, f: int) -> Intrinsics:
    """Intrinsics after cropping to a multiple of ``f`` and reducing by ``f``."""
    w, h = intr.width // f, intr.height // f
    # Cropping the last rows/columns keeps cx, cy; then scale by exactly 1/f.
    return Intrinsics(intr.fx, intr.fy, intr.cx, intr.cy, w * f, h * f).scaled(w, h)


def _sobel(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """3x3 Sobel responses along x and y, (h, w) float32 each (NaN spreads to neighbours)."""
    return (
        cv2.Sobel(image, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE),
        cv2.Sobel(image, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE),
    )


class _Preparer:
    """Checks frames and converts them to the pyramids of Open3D's odometry kernels.

    Open3D's ``rgbd_odometry_multi_scale`` rebuilds both pyramids (grey images,
    gradients, vertex maps) on every call; here each frame's pyramid is built once and
    serves as source and then as target, and every attempt at a step reuses it.  The
    pyramid is made with NumPy and OpenCV (2x2 block means, see :func:`_reduce_depth`):
    Open3D's grey-image reduction reads memory that depends on where the buffers lie,
    which makes the coarse levels, and so the result, vary from run to run.
    """

    def __init__(self, intrinsics: Intrinsics, params: OdometryParams, o3d: Any) -> None:
        self.o3d = o3d
        self.params = params
        self.given = intrinsics
        self.size: tuple[int, int] | None = None

    def _setup(self, height: int, width: int) -> None:
        intr = self.given
        if (width, height) != (intr.width, intr.height):
            if abs(width * intr.height - height * intr.width) > 0.01 * width * intr.height:
                raise ValueError(
                    f"frames are {width}x{height} but the intrinsics describe "
                    f"{intr.width}x{intr.height} images (other aspect ratio)"
                )
            intr = intr.scaled(width, height)
        its = self.params.iterations
        wanted = len(its) + 1  # one level more, for the retry with a coarser pyramid
        n_levels = wanted
        f = self.params.factor
        while n_levels > 1 and width // (f << (n_levels - 1)) < _MIN_LEVEL_WIDTH:
            n_levels -= 1  # small frames: the coarsest levels are left out
        # Iterations per level (coarse to fine; None: level not used).
        if n_levels == wanted:
            self.schedule: tuple[int | None, ...] = (None, *its)
            self.coarse_schedule: tuple[int, ...] | None = (its[0], *its)
        else:
            self.schedule = tuple(its[len(its) - n_levels :])
            self.coarse_schedule = None
        if height // (f << (n_levels - 1)) < 4 or width // (f << (n_levels - 1)) < 4:
            raise ValueError(
                f"frames of {width}x{height} are too small for scale "
                f"{self.params.scale} and {n_levels} pyramid levels"
            )
        self.size = (height, width)
        self.proc = _reduce(intr, f)
        fine_to_coarse = [self.proc]
        for _ in range(n_levels - 1):
            fine_to_coarse.append(_reduce(fine_to_coarse[-1], 2))
        self.level_intrinsics = fine_to_coarse[::-1]
        self.level_K = [self.o3d.core.Tensor(k.matrix()) for k in self.level_intrinsics]
        self.K = self.proc.matrix()
        w, h = self.proc.width, self.proc.height
        u = (np.arange(w, dtype=np.float32) - np.float32(self.proc.cx)) / np.float32(self.proc.fx)
        v = (np.arange(h, dtype=np.float32) - np.float32(self.proc.cy)) / np.float32(self.proc.fy)
        self.ray_x = np.broadcast_to(u[None, :], (h, w))
        self.ray_y = np.broadcast_to(v[:, None], (h, w))
        # The check uses every pixel up to 160x120, a regular subsample beyond.
        self.check_step = max(1, round(math.sqrt(w * h / (160 * 120))))

    def _level(self, depth_m: np.ndarray, intensity: np.ndarray) -> _Level:
        tensor = self.o3d.core.Tensor.from_numpy
        depth_nan = np.where(depth_m > 0, depth_m, np.float32(np.nan))
        arrays = [depth_nan, intensity, *_sobel(depth_nan), *_sobel(intensity)]
        arrays = [np.ascontiguousarray(a[..., None]) for a in arrays]
        return _Level(*(tensor(a) for a in arrays), depth_nan, arrays)

    def vertex(self, frame: _Prepared, level: int) -> Any:
        """Vertex map (h, w, 3) of a level (made once; NaN where depth is missing).

        The finest level's is needed only by point-to-plane (as target): a level's
        source points are those of the level below.
        """
        lev = frame.levels[level]
        if lev.vertex is None:
            image = self.o3d.t.geometry.Image(lev.depth)
            lev.vertex = image.create_vertex_map(self.level_K[level], math.nan).as_tensor()
        return lev.vertex

    def __call__(self, rgb: np.ndarray, depth_mm: np.ndarray, k: int) -> _Prepared:
        rgb = np.asarray(rgb)
        depth_mm = np.asarray(depth_mm)
        if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
            raise ValueError(
                f"frame {k + 1}: RGB must be (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}"
            )
        if depth_mm.ndim != 2 or depth_mm.dtype != np.uint16:
            raise ValueError(
                f"frame {k + 1}: depth must be (H, W) uint16 millimetres, got "
                f"{depth_mm.shape} {depth_mm.dtype}"
            )
        if rgb.shape[:2] != depth_mm.shape:
            raise ValueError(f"frame {k + 1}: RGB is {rgb.shape[:2]} but depth is {depth_mm.shape}")
        if self.size is None:
            self._setup(*depth_mm.shape)
        elif depth_mm.shape != self.size:
            raise ValueError(
                f"frame {k + 1}: size {depth_mm.shape} differs from the first frame's {self.size}"
            )
        diff_max = self.params.depth_diff_max_m
        levels: list[_Level] = []
        depth_m = grey = fine = None
        for i, intr in enumerate(reversed(self.level_intrinsics)):  # fine to coarse
            f = self.params.factor if i == 0 else 2
            h, w = intr.height, intr.width
            if i == 0:
                d = depth_mm[: h * f, : w * f].astype(np.float32) * np.float32(0.001)
                d[d > self.params.depth_max_m] = 0.0
                c = cv2.transform(rgb[: h * f, : w * f].astype(np.float32), _GREY_ROW)
            else:
                d, c = depth_m[: h * f, : w * f], grey[: h * f, : w * f]
            depth_m = np.ascontiguousarray(_reduce_depth(d, f, diff_max))
            grey = np.ascontiguousarray(
                c if f == 1 else cv2.resize(c, (w, h), interpolation=cv2.INTER_AREA)
            )
            levels.append(self._level(depth_m, grey))
            if i == 0:
                fine, fine_grey = depth_m, grey
        valid = float(np.count_nonzero(fine)) / fine.size
        return _Prepared(levels[::-1], fine, fine_grey, valid)

    def normals(self, frame: _Prepared, level: int) -> Any:
        """Unit normals of a level (made once), from its depth smoothed as Open3D does.

        Open3D's point-to-plane odometry smooths the target depth (a 5x5 filter whose
        weights are nearly Gaussian with sigma 10 px) before taking normals; here a 5x5
        Gaussian of the same sigma over the valid pixels only (normalised convolution),
        so that a hole does not spread over its neighbours.
        """
        lev = frame.levels[level]
        if lev.normal is None:
            valid = np.isfinite(lev.depth_nan)
            blur = functools.partial(
                cv2.GaussianBlur, ksize=(5, 5), sigmaX=10.0, borderType=cv2.BORDER_REPLICATE
            )
            weight = blur(valid.astype(np.float32))
            total = blur(np.where(valid, lev.depth_nan, np.float32(0.0)))
            smooth = np.full(valid.shape, np.nan, np.float32)
            np.divide(total, weight, out=smooth, where=valid)
            smooth = np.ascontiguousarray(smooth[..., None])
            lev.keep.append(smooth)
            image = self.o3d.t.geometry.Image(self.o3d.core.Tensor.from_numpy(smooth))
            vertex = image.create_vertex_map(self.level_K[level], math.nan)
            lev.normal = vertex.create_normal_map(math.nan).as_tensor()
        return lev.normal

    def check(self, src: _Prepared, tgt: _Prepared, T: np.ndarray) -> tuple[float, float, float]:
        """(fitness, inlier RMSE m, intensity residual) of ``T`` (source-to-target).

        The valid depth pixels of the source (on a regular grid of at most 160x120) are
        moved by ``T`` and projected into the target.  *fitness*: the fraction of them
        whose depth agrees with the target's within ``depth_diff_max_m`` (bilinear
        target depth where its four neighbours agree, else the nearest pixel);
        *inlier RMSE*: the RMS depth difference of those inliers (m); *intensity
        residual*: the standard deviation of their grey-level differences (target
        minus source, in [0, 1]; the mean difference, an exposure change, removed).
        """
        step = self.check_step
        depth = src.depth_m[::step, ::step]
        valid = depth > 0
        n = int(np.count_nonzero(valid))
        if n == 0 or not np.all(np.isfinite(T)):
            return 0.0, math.inf, math.inf
        z = depth[valid]
        pts = np.stack(
            [self.ray_x[::step, ::step][valid] * z, self.ray_y[::step, ::step][valid] * z, z]
        )
        q = T[:3, :3].astype(np.float32) @ pts + T[:3, 3:4].astype(np.float32)
        front = q[2] > 1e-3
        qz = np.where(front, q[2], np.float32(1.0))
        u = np.float32(self.K[0, 0]) * q[0] / qz + np.float32(self.K[0, 2])
        v = np.float32(self.K[1, 1]) * q[1] / qz + np.float32(self.K[1, 2])
        h, w = tgt.depth_m.shape
        inside = front & (u >= 0) & (u <= w - 1) & (v >= 0) & (v <= h - 1)
        u, v, qz = u[inside], v[inside], qz[inside]
        # Bilinear target depth where the four neighbours agree, else the nearest pixel.
        u0 = np.minimum(u.astype(np.intp), w - 2)
        v0 = np.minimum(v.astype(np.intp), h - 2)
        a, b = u - u0, v - v0
        d = tgt.depth_m
        z00, z01, z10, z11 = d[v0, u0], d[v0, u0 + 1], d[v0 + 1, u0], d[v0 + 1, u0 + 1]
        lo = np.minimum(np.minimum(z00, z01), np.minimum(z10, z11))
        hi = np.maximum(np.maximum(z00, z01), np.maximum(z10, z11))
        smooth = (lo > 0) & (hi - lo <= self.params.depth_diff_max_m)
        zt = np.where(
            smooth,
            (1 - b) * ((1 - a) * z00 + a * z01) + b * ((1 - a) * z10 + a * z11),
            d[np.rint(v).astype(np.intp), np.rint(u).astype(np.intp)],
        )
        diff = np.abs(qz - zt)
        inl = (zt > 0) & (diff <= self.params.depth_diff_max_m)
        n_in = int(np.count_nonzero(inl))
        if n_in == 0:
            return 0.0, math.inf, math.inf
        rmse = float(np.sqrt(np.mean(np.square(diff[inl], dtype=np.float64))))
        g = tgt.grey
        a, b = a[inl], b[inl]
        u0, v0 = u0[inl], v0[inl]
        gt = (1 - b) * ((1 - a) * g[v0, u0] + a * g[v0, u0 + 1]) + b * (
            (1 - a) * g[v0 + 1, u0] + a * g[v0 + 1, u0 + 1]
        )
        gs = src.grey[::step, ::step][valid][inside][inl]
        photometric = float(np.std(gt - gs, dtype=np.float64))
        return n_in / n, rmse, photometric


# --------------------------------------------------------------------------- odometry


_CONVERGED = 1e-5  # an update moving less than this (m, rad) ends the iterations of a level
_FITNESS_TIE = 0.05  # estimates this close to the best fitness are compared by intensity


def _rotation_deg(R: np.ndarray) -> float:
    return math.degrees(math.acos(max(-1.0, min(1.0, (float(np.trace(R)) - 1.0) / 2.0))))


def _fraction(T: np.ndarray, a: float) -> np.ndarray:
    """Approximately ``T ** a`` (rotation vector and translation scaled by ``a``)."""
    out = np.eye(4)
    out[:3, :3] = Rotation.from_rotvec(Rotation.from_matrix(T[:3, :3]).as_rotvec() * a).as_matrix()
    out[:3, 3] = T[:3, 3] * a
    return out


@contextlib.contextmanager
def _open3d_threads(o3d: Any, threads: int) -> Iterator[None]:
    previous = o3d.utility.get_max_threads()
    o3d.utility.set_max_threads(int(threads))
    try:
        yield
    finally:
        o3d.utility.set_max_threads(int(previous))


@dataclass(frozen=True)
class _Estimate:
    """One attempt at a step: how it was made, its transform and its check."""

    attempt: int  # 0 = the first
    method: str
    start: str  # "the prediction", "the identity" or "the <method> estimate"
    T: np.ndarray | None
    fitness: float
    rmse: float
    photometric: float
    plausible: bool  # passes the failure thresholds and the motion bounds
    good: bool  # also within the retry thresholds
    reason: str  # what it fell short of


class _Registration:
    """Open3D's one-iteration odometry kernels on prepared frames: the estimate of one
    step from one start (steps 2 and 3 of the module docstring) and its check."""

    def __init__(self, prepare: _Preparer, params: OdometryParams, o3d: Any) -> None:
        self.prepare = prepare
        self.params = params
        self.o3d = o3d
        self.od = o3d.t.pipelines.odometry

    def iterate(
        self, method: str, src: _Prepared, tgt: _Prepared, level: int, first: int, T: Any
    ) -> Any:
        """One Gauss-Newton step of Open3D's kernel at ``level`` (its update)."""
        # The source points of a level are those of the next coarser one: a quarter
        # of the pixels, at the target's full resolution (at the first level used, its
        # own pixels).
        od, prepare, params = self.od, self.prepare, self.params
        trunc = params.depth_diff_max_m
        source_level = level - 1 if level > first else level
        s = src.levels[source_level]
        t = tgt.levels[level]
        K = prepare.level_K[level]
        s_vertex = prepare.vertex(src, source_level)
        if method == "hybrid":
            return od.compute_odometry_result_hybrid(
                s.depth,
                t.depth,
                s.intensity,
                t.intensity,
                t.depth_dx,
                t.depth_dy,
                t.intensity_dx,
                t.intensity_dy,
                s_vertex,
                K,
                T,
                trunc,
                params.depth_huber_delta_m,
                params.intensity_huber_delta,
            )
        if method == "intensity":
            return od.compute_odometry_result_intensity(
                s.depth,
                t.depth,
                s.intensity,
                t.intensity,
                t.intensity_dx,
                t.intensity_dy,
                s_vertex,
                K,
                T,
                trunc,
                params.intensity_huber_delta,
            )
        normal = prepare.normals(tgt, level)
        return od.compute_odometry_result_point_to_plane(
            s_vertex, prepare.vertex(tgt, level), normal, K, T, trunc, params.depth_huber_delta_m
        )

    def register(
        self, src: _Prepared, tgt: _Prepared, method: str, init: np.ndarray, coarse: bool = False
    ) -> np.ndarray | None:
        """``T_r_k`` refined coarse to fine from ``init`` ((4, 4) float64), or None."""
        T = self.o3d.core.Tensor(init)
        finest = len(src.levels) - 1
        schedule = self.prepare.coarse_schedule if coarse else self.prepare.schedule
        first = next(i for i, n in enumerate(schedule) if n is not None)
        for level, n_iter in enumerate(schedule):
            for _ in range(n_iter or 0):
                try:
                    delta = self.iterate(method, src, tgt, level, first, T).transformation
                except RuntimeError:
                    # Open3D raises when no pixel has a correspondence (or the normal
                    # equations are singular): a coarse level is skipped, the finest
                    # is fatal.
                    if level == finest:
                        return None
                    break
                T = delta.matmul(T)
                d = delta.numpy()
                if (
                    np.abs(d[:3, 3]).max() < _CONVERGED
                    and np.abs(d[:3, :3] - np.eye(3)).max() < _CONVERGED
                ):
                    break
        out = T.numpy().astype(np.float64)
        return out if np.all(np.isfinite(out)) else None

    def estimate(
        self,
        src: _Prepared,
        tgt: _Prepared,
        attempt: int,
        method: str,
        init: np.ndarray,
        start: str,
        gap: int,
        coarse: bool = False,
    ) -> _Estimate:
        """One attempt at a step, checked against the failure and retry thresholds."""
        params = self.params
        T = self.register(src, tgt, method, init, coarse)
        if T is None:
            return _Estimate(
                attempt,
                method,
                start,
                None,
                math.nan,
                math.nan,
                math.nan,
                False,
                False,
                "Open3D found no solution",
            )
        fitness, rmse, photometric = self.prepare.check(src, tgt, T)
        trans = float(np.linalg.norm(T[:3, 3])) / gap
        rot = _rotation_deg(T[:3, :3]) / gap
        reasons = []
        if fitness < params.min_fitness:
            reasons.append(f"fitness {fitness:.2f} < {params.min_fitness:g}")
        if rmse > params.max_inlier_rmse_m:
            reasons.append(f"inlier RMSE {rmse:.3f} m > {params.max_inlier_rmse_m:g}")
        if photometric > params.max_intensity_residual:
            reasons.append(
                f"intensity residual {photometric:.3f} > {params.max_intensity_residual:g}"
            )
        if trans > params.max_translation_m:
            reasons.append(f"translation {trans:.3f} m/frame > {params.max_translation_m:g}")
        if rot > params.max_rotation_deg:
            reasons.append(f"rotation {rot:.1f} deg/frame > {params.max_rotation_deg:g}")
        plausible = not reasons
        if plausible:
            if fitness < params.retry_fitness:
                reasons.append(f"fitness {fitness:.2f} < {params.retry_fitness:g}")
            if photometric > params.retry_intensity_residual:
                reasons.append(
                    f"intensity residual {photometric:.3f} > {params.retry_intensity_residual:g}"
                )
        return _Estimate(
            attempt,
            method,
            start,
            T,
            fitness,
            rmse,
            photometric,
            plausible,
            plausible and not reasons,
            "; ".join(reasons),
        )

    def attempts(
        self, cur: _Prepared, ref: _Prepared, predicted: np.ndarray, gap: int
    ) -> list[_Estimate]:
        """Every estimate of a step (step 4 of the module docstring): the first, from
        the prediction, and when it is not good enough the retries, in their order."""
        params = self.params
        first = self.estimate(cur, ref, 0, params.method, predicted, "the prediction", gap)
        estimates = [first]
        if first.good:
            return estimates
        if not np.allclose(predicted, np.eye(4), rtol=0.0, atol=1e-9):
            estimates.append(
                self.estimate(cur, ref, 1, params.method, np.eye(4), "the identity", gap)
            )
        if self.prepare.coarse_schedule is not None:
            estimates.append(
                self.estimate(
                    cur,
                    ref,
                    len(estimates),
                    params.method,
                    np.eye(4),
                    "the identity, with one pyramid level more",
                    gap,
                    coarse=True,
                )
            )
        for m in params.recovery_methods:
            rec = self.estimate(cur, ref, len(estimates), m, predicted, "the prediction", gap)
            estimates.append(rec)
            if rec.T is not None and m != params.method:
                estimates.append(
                    self.estimate(
                        cur, ref, len(estimates), params.method, rec.T, f"the {m} estimate", gap
                    )
                )
        return estimates


def _best_of(estimates: list[_Estimate]) -> _Estimate | None:
    """The plausible estimate whose intensities agree best, among those whose fitness
    is within ``_FITNESS_TIE`` of the highest (None if none is plausible)."""
    plausible = [e for e in estimates if e.plausible]
    if not plausible:
        return None
    top = max(e.fitness for e in plausible)
    close = [e for e in plausible if e.fitness >= top - _FITNESS_TIE]
    return min(close, key=lambda e: (e.photometric, e.attempt))


class _Chain:
    """The trajectory as it is chained, step by step: the poses, the record of every
    step, the constant-motion prediction and the reference frame (step 4 of the module
    docstring)."""

    def __init__(self, params: OdometryParams, logger: logging.Logger) -> None:
        self.params = params
        self.logger = logger
        self.poses: list[np.ndarray] = []
        self.status: list[str] = []
        self.fitness: list[float] = []
        self.rmse: list[float] = []
        self.photometric: list[float] = []
        self.refs: list[int] = []
        self.used: list[str] = []
        self.velocity = np.eye(4)  # motion per frame, T_{k-1,k}
        self.ref: _Prepared | None = None
        self.ref_idx = 0

    def add(self, k: int, cur: _Prepared, registration: _Registration) -> None:
        """Frame ``k``: the first is the world; any other is registered against the
        reference, and its pose, status and check are recorded."""
        if self.ref is None:
            self.poses.append(np.eye(4))
            self.ref, self.ref_idx = cur, 0
            return
        poses, ref_idx = self.poses, self.ref_idx
        gap = k - ref_idx
        predicted = np.linalg.inv(poses[ref_idx]) @ poses[k - 1] @ self.velocity
        estimates = registration.attempts(cur, self.ref, predicted, gap)
        first, best = estimates[0], _best_of(estimates)
        self.refs.append(ref_idx)
        if best is not None:
            self._accept(k, cur, first, best, gap)
        else:
            self._fail(k, cur, first, predicted)

    def _accept(self, k: int, cur: _Prepared, first: _Estimate, best: _Estimate, gap: int) -> None:
        ref_idx = self.ref_idx
        self.status.append("ok" if best.attempt == 0 else "recovered")
        if best.attempt:
            self.logger.info(
                "odometry: frame %d against frame %d: %s; recovered with %s from %s "
                "(fitness %.2f, inlier RMSE %.3f m, intensity residual %.3f)",
                k + 1,
                ref_idx + 1,
                first.reason,
                best.method,
                best.start,
                best.fitness,
                best.rmse,
                best.photometric,
            )
        self.poses.append(self.poses[ref_idx] @ best.T)
        self.velocity = best.T if gap == 1 else _fraction(best.T, 1.0 / gap)
        self.ref, self.ref_idx = cur, k
        self._record(best.fitness, best.rmse, best.photometric, best.method)

    def _fail(self, k: int, cur: _Prepared, first: _Estimate, predicted: np.ndarray) -> None:
        ref_idx = self.ref_idx
        self.status.append("failed")
        self.poses.append(self.poses[ref_idx] @ predicted)
        switch = (
            k - ref_idx > self.params.max_skipped_frames
            and cur.valid_fraction >= _MIN_REFERENCE_VALID
        )
        self.logger.warning(
            "odometry: frame %d against frame %d failed (%s); pose "
            "predicted from the previous motion%s",
            k + 1,
            ref_idx + 1,
            first.reason,
            "; it becomes the reference" if switch else "",
        )
        if switch:
            self.ref, self.ref_idx = cur, k
        self._record(first.fitness, first.rmse, first.photometric, "constant_velocity")

    def _record(self, fitness: float, rmse: float, photometric: float, method: str) -> None:
        self.fitness.append(fitness)
        self.rmse.append(rmse)
        self.photometric.append(photometric)
        self.used.append(method)

    def result(self, seconds: float) -> OdometryResult:
        """The chained poses made exact rigid transforms, and the steps' record."""
        pose_arr = np.array(self.poses, dtype=np.float64)
        pose_arr[:, 3] = (0.0, 0.0, 0.0, 1.0)
        u, _, vt = np.linalg.svd(pose_arr[:, :3, :3])  # remove the chain's rounding drift
        pose_arr[:, :3, :3] = u @ vt
        pose_arr[0] = np.eye(4)
        return OdometryResult(
            poses=pose_arr,
            status=tuple(self.status),
            fitness=np.array(self.fitness, dtype=np.float64),
            inlier_rmse_m=np.array(self.rmse, dtype=np.float64),
            intensity_residual=np.array(self.photometric, dtype=np.float64),
            reference=np.array(self.refs, dtype=np.int64),
            method=tuple(self.used),
            seconds=seconds,
        )


def estimate_trajectory(
    frames: Iterable[tuple[np.ndarray, np.ndarray]],
    intrinsics: Intrinsics,
    params: OdometryParams | None = None,
    *,
    logger: logging.Logger | None = None,
) -> OdometryResult:
    """Chain frame-to-frame RGB-D odometry over a sequence (see the module docstring).

    Parameters
    ----------
    frames : iterable of (rgb, depth_mm)
        The sequence in order: ``rgb`` (H, W, 3) uint8, ``depth_mm`` (H, W) uint16
        millimetres (0 = no measurement).  Consumed once, one frame at a time.
    intrinsics : Intrinsics
        Camera intrinsics; if they describe another image size with the same aspect
        ratio they are scaled to the frames' size.
    params : OdometryParams, optional
        Defaults to ``OdometryParams()``.
    logger : logging.Logger, optional
        Receives one line per recovered or failed step and a summary.

    Returns
    -------
    OdometryResult
        ``poses`` (N, 4, 4) camera-to-world with ``poses[0]`` = identity, and per-step
        status, fitness and inlier RMSE.

    Raises
    ------
    ValueError
        If ``frames`` is empty or a frame has the wrong shape or dtype.
    """
    params = params or OdometryParams()
    logger = logger or logging.getLogger("rliac.odometry")
    o3d = import_open3d()
    prepare = _Preparer(intrinsics, params, o3d)
    registration = _Registration(prepare, params, o3d)
    chain = _Chain(params, logger)
    t0 = time.perf_counter()
    with _open3d_threads(o3d, params.threads) if params.threads else contextlib.nullcontext():
        for k, (rgb, depth_mm) in enumerate(frames):
            chain.add(k, prepare(rgb, depth_mm, k), registration)
    if not chain.poses:
        raise ValueError("estimate_trajectory: no frame")
    result = chain.result(time.perf_counter() - t0)
    logger.info(
        "odometry: %d frames in %.1f s (%.1f frames/s): %d ok, %d recovered, %d failed",
        result.n_frames,
        result.seconds,
        result.frames_per_s,
        result.n_ok,
        result.n_recovered,
        result.n_failed,
    )
    return result


def check_alignment(
    source: tuple[np.ndarray, np.ndarray],
    target: tuple[np.ndarray, np.ndarray],
    T: np.ndarray,
    intrinsics: Intrinsics,
    params: OdometryParams | None = None,
) -> tuple[float, float, float]:
    """The check of step 3 (module docstring) of one source-to-target motion.

    Parameters
    ----------
    source, target : (rgb, depth_mm)
        Two frames: ``rgb`` (H, W, 3) uint8, ``depth_mm`` (H, W) uint16 millimetres.
    T : np.ndarray
        (4, 4) float64 transform mapping points of the source camera into the target's.
    intrinsics : Intrinsics
        Scaled to the frames' size if it describes another size.
    params : OdometryParams, optional
        ``scale``, ``depth_max_m`` and ``depth_diff_max_m`` are used.

    Returns
    -------
    (fitness, inlier_rmse_m, intensity_residual) : tuple of float
    """
    params = params or OdometryParams()
    prepare = _Preparer(intrinsics, params, import_open3d())
    src = prepare(source[0], source[1], 0)
    tgt = prepare(target[0], target[1], 1)
    return prepare.check(src, tgt, np.asarray(T, dtype=np.float64))


def run_odometry(
    dataset_root: str | Path,
    sequence: str,
    out_tum: str | Path,
    intrinsics: Intrinsics,
    params: OdometryParams | None = None,
    *,
    fps: float | None = None,
    logger: logging.Logger | None = None,
) -> OdometryResult:
    """Estimate the trajectory of one dataset sequence and write it as a TUM file.

    Frame ``i`` (the 1-based index of its file name) gets the timestamp
    ``(i - 1) / fps`` seconds, or ``i - 1`` seconds without ``fps`` (as the synthetic
    ground truth does for its own frame rate).

    Parameters
    ----------
    dataset_root : path
        Root of an RGB-D Scenes v1 tree (:func:`rliac.formats.frames.index_dataset`).
    sequence : str
        Sequence name, e.g. ``"kitchen_small_1"``.
    out_tum : path
        Trajectory written atomically (:func:`rliac.formats.trajectory.write_tum`).
    intrinsics : Intrinsics
    params : OdometryParams, optional
    fps : float, optional
        Frame rate of the timestamps (frames/s).
    logger : logging.Logger, optional
        Receives progress lines and the outcome of the steps.

    Raises
    ------
    DataError
        If the sequence does not exist or a frame cannot be read.
    """
    logger = logger or logging.getLogger("rliac.odometry")
    if fps is not None and not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    sequences = index_dataset(dataset_root)
    if sequence not in sequences:
        raise DataError(f"{dataset_root}: no sequence {sequence!r} (found: {', '.join(sequences)})")
    seq = sequences[sequence]
    logger.info("odometry of %s: %d frames", sequence, len(seq))
    with Progress(len(seq), f"odometry {sequence}", logger) as progress:

        def frames() -> Iterator[tuple[np.ndarray, np.ndarray]]:
            for ref in seq.frames:
                yield read_frame(ref)
                progress.update()

        try:
            result = estimate_trajectory(frames(), intrinsics, params, logger=logger)
        except ValueError as exc:
            raise DataError(f"{seq.directory}: {exc}") from None
    index = np.array([f.index for f in seq.frames], dtype=np.float64)
    timestamps_s = (index - 1.0) / (fps if fps is not None else 1.0)
    write_tum(out_tum, timestamps_s, result.poses)
    return result


# --------------------------------------------------------------------------- ground plane


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    if not n > 1e-12:
        raise ValueError("cannot normalise a zero vector")
    return v / n


def _check_poses(poses: np.ndarray) -> np.ndarray:
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4) or len(poses) == 0:
        raise ValueError(f"poses must have shape (N, 4, 4) with N >= 1, got {poses.shape}")
    if not np.all(np.isfinite(poses)):
        raise ValueError("poses contain non-finite values")
    return poses


def _plane_up(points: np.ndarray, up_guess: np.ndarray, max_angle_deg: float) -> np.ndarray | None:
    """Normal (3,) of the largest plane within ``max_angle_deg`` of ``up_guess``, or None.

    RANSAC with a fixed seed: plane hypotheses from random point triples, scored on a
    subsample of at most ``_PLANE_SAMPLE`` points, the best refitted by least squares
    on all its inliers.
    """
    n = len(points)
    if n < _PLANE_MIN_POINTS:
        return None
    rng = np.random.default_rng(0)
    sample = points[rng.choice(n, size=min(n, _PLANE_SAMPLE), replace=False)]
    idx = rng.integers(0, len(sample), size=(_PLANE_ITERATIONS, 3))
    a, b, c = sample[idx[:, 0]], sample[idx[:, 1]], sample[idx[:, 2]]
    normals = np.cross(b - a, c - a)
    norms = np.linalg.norm(normals, axis=1)
    good = norms > 1e-9
    normals = normals[good] / norms[good, None]
    a = a[good]
    normals *= np.where(normals @ up_guess >= 0, 1.0, -1.0)[:, None]
    cos_max = math.cos(math.radians(max_angle_deg))
    keep = normals @ up_guess >= cos_max
    if not np.any(keep):
        return None
    normals, a = normals[keep], a[keep]
    offsets = -np.einsum("ij,ij->i", normals, a)
    counts = (np.abs(sample @ normals.T + offsets) <= _PLANE_INLIER_M).sum(axis=0)
    best = int(np.argmax(counts))
    normal, offset = normals[best], float(offsets[best])
    for _ in range(3):  # least-squares refit on the inliers among all points
        inliers = points[np.abs(points @ normal + offset) <= _PLANE_INLIER_M]
        if len(inliers) < max(_PLANE_MIN_POINTS, _PLANE_MIN_FRACTION * n):
            return None
        centre = inliers.mean(axis=0)
        normal = np.linalg.svd(inliers - centre, full_matrices=False)[2][2]
        normal = normal * (1.0 if normal @ up_guess >= 0 else -1.0)
        offset = -float(normal @ centre)
    if normal @ up_guess < cos_max:
        return None
    return normal


def estimate_up(
    poses: np.ndarray,
    *,
    frames: Iterable[Any] | None = None,
    intrinsics: Intrinsics | None = None,
    depth_max_m: float = 4.0,
) -> tuple[np.ndarray, str]:
    """Up direction in the world frame of ``poses`` (see the module docstring).

    Parameters
    ----------
    poses : np.ndarray
        (N, 4, 4) float64 camera-to-world transforms.
    frames : iterable, optional
        Frames taken at ``poses[0], poses[1], ...`` (usually the first few): items are
        ``(rgb, depth_mm)`` pairs or bare ``depth_mm`` (H, W) uint16 arrays.
    intrinsics : Intrinsics, optional
        Needed with ``frames``; scaled to the frames' size if it differs.
    depth_max_m : float
        Depth beyond this is ignored (m).

    Returns
    -------
    up : np.ndarray
        (3,) float64 unit vector.
    source : str
        ``"plane"``, ``"trajectory_plane"``, ``"trajectory_line"`` or ``"camera_axes"``.
    """
    poses = _check_poses(poses)
    axes_up = -poses[:, :3, 1]
    mean_up = _unit(axes_up.mean(axis=0))
    if frames is not None:
        if intrinsics is None:
            raise ValueError("estimate_up: frames need intrinsics")
        clouds = []
        guesses = []
        for i, item in enumerate(frames):
            if i >= len(poses):
                break
            depth = item[1] if isinstance(item, tuple | list) else item
            depth = np.asarray(depth)
            h, w = depth.shape
            intr = (
                intrinsics
                if (w, h) == (intrinsics.width, intrinsics.height)
                else intrinsics.scaled(w, h)
            )
            step = max(1, round(w / 160))
            vv, uu = np.mgrid[0:h:step, 0:w:step]
            z = depth[vv, uu].astype(np.float64) * 0.001
            ok = (z > 0) & (z <= depth_max_m)
            z, uu, vv = z[ok], uu[ok], vv[ok]
            cam = np.stack([(uu - intr.cx) / intr.fx * z, (vv - intr.cy) / intr.fy * z, z], 1)
            clouds.append(cam @ poses[i, :3, :3].T + poses[i, :3, 3])
            guesses.append(axes_up[i])
        if clouds:
            cloud, guess = np.concatenate(clouds), _unit(np.mean(guesses, axis=0))
            for max_angle_deg in _UP_MAX_ANGLE_DEG:
                normal = _plane_up(cloud, guess, max_angle_deg)
                if normal is not None:
                    return normal, "plane"
    centres = poses[:, :3, 3]
    if len(centres) >= 3:
        centred = centres - centres.mean(axis=0)
        _, s, vt = np.linalg.svd(centred, full_matrices=False)
        s = s / math.sqrt(len(centres))  # standard deviations (m)
        if s[1] >= 0.05 and s[2] <= 0.3 * s[1]:
            normal = vt[2]
            return normal * (1.0 if normal @ mean_up >= 0 else -1.0), "trajectory_plane"
        if s[0] >= 0.05:
            line = vt[0]
            up = mean_up - (mean_up @ line) * line
            if np.linalg.norm(up) > 0.5:
                return _unit(up), "trajectory_line"
    return mean_up, "camera_axes"


def ground_plane_poses(
    poses: np.ndarray,
    *,
    up: np.ndarray | Sequence[float] | None = None,
    frames: Iterable[Any] | None = None,
    intrinsics: Intrinsics | None = None,
) -> np.ndarray:
    """The robot's poses on the floor (convention in the module docstring).

    Parameters
    ----------
    poses : np.ndarray
        (N, 4, 4) float64 camera-to-world transforms.
    up : array-like, optional
        (3,) up direction in the world frame of ``poses``; estimated by
        :func:`estimate_up` (with ``frames`` and ``intrinsics``) if omitted.
    frames, intrinsics : optional
        See :func:`estimate_up`.

    Returns
    -------
    np.ndarray
        (N, 3) float64 ``(x_m, y_m, theta_rad)``; the first row is ``(0, 0, 0)``.
    """
    poses = _check_poses(poses)
    if up is None:
        up_v, _ = estimate_up(poses, frames=frames, intrinsics=intrinsics)
    else:
        up_v = np.asarray(up, dtype=np.float64)
        if up_v.shape != (3,) or not np.all(np.isfinite(up_v)):
            raise ValueError(f"up must be a finite (3,) vector, got {up!r}")
        up_v = _unit(up_v)

    def flat(v: np.ndarray) -> np.ndarray:
        return v - np.outer(v @ up_v, up_v)

    forward = flat(poses[:, :3, 2])
    # A camera looking straight down or up has no heading: use its -y axis instead.
    weak = np.linalg.norm(forward, axis=1) < 1e-3
    forward[weak] = flat(-poses[weak, :3, 1])
    ex = _unit(forward[0])
    ey = np.cross(up_v, ex)
    rel = poses[:, :3, 3] - poses[0, :3, 3]
    out = np.empty((len(poses), 3), dtype=np.float64)
    out[:, 0] = rel @ ex
    out[:, 1] = rel @ ey
    theta = np.arctan2(forward @ ey, forward @ ex)
    out[:, 2] = (theta + np.pi) % (2 * np.pi) - np.pi
    out[0] = 0.0
    return out
