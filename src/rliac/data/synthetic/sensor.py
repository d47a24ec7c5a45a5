"""The simulated Kinect v1 depth sensor of the synthetic building.

Depth noise model
-----------------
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

The colour camera's pixel noise and the depth noise of a frame are cropped from a
stationary noise field drawn once per scene (:func:`noise_field`).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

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


def disparity_distortion(seed: int, h: int, w: int) -> np.ndarray:
    """The sensor's disparity distortion e(u, v) (h, w) float32 (1/m) of one scene.

    A smooth field, the sum of ``DISTORTION_WAVES`` plane waves in the image of
    wavelengths a fifth to a half of the image width with random directions and
    phases, scaled to a standard deviation of ``DISTORTION_PER_M``: a depth error of
    about ``DISTORTION_PER_M * z^2`` that stays where it is in the image (the Kinect's
    residual depth distortion) while the camera moves.  ``seed`` is the scene's.
    """
    g = np.random.default_rng(np.random.SeedSequence([seed, h, w, 1]))
    v, u = np.mgrid[0:h, 0:w].astype(np.float64) / w
    e = np.zeros((h, w))
    for _ in range(DISTORTION_WAVES):
        a = g.uniform(0, 2 * np.pi)
        k = 2 * np.pi / g.uniform(0.2, 0.5)
        e += np.cos(k * (u * math.cos(a) + v * math.sin(a)) + g.uniform(0, 2 * np.pi))
    e *= DISTORTION_PER_M / e.std()
    return e.astype(np.float32)


def noise_field(seed: int, h: int, w: int) -> np.ndarray:
    """Stationary sensor noise (2h, 2w, 5) float32 of one scene, from which the frames
    of size (h, w) crop theirs: 3 RGB and 1 depth standard normals, 1 uniform in [0, 1).
    ``seed`` is the scene's."""
    g = np.random.default_rng(np.random.SeedSequence([seed, h, w]))
    field_ = g.standard_normal((2 * h, 2 * w, 5), dtype=np.float32)
    field_[..., 4] = g.random((2 * h, 2 * w), dtype=np.float32)
    return field_


def kinect_depth(
    z_m: np.ndarray,
    cos_v: np.ndarray,
    screen: np.ndarray,
    fx_px: float,
    distortion: np.ndarray,
    rng: np.random.Generator,
    max_depth_m: float,
    normal01: np.ndarray,
    uniform01: np.ndarray,
) -> np.ndarray:
    """Kinect-like depth (H, W) uint16 mm from exact z-depth (H, W) float32 (m).

    ``cos_v`` (H, W) is |cos| of the incidence angle, ``screen`` (H, W) bool the pixels
    without return, ``fx_px`` the focal length (pixels), ``distortion`` (H, W) float32
    the scene's :func:`disparity_distortion`, ``normal01`` and ``uniform01`` (H, W)
    float32 the frame's standard normal and uniform noise; ``rng`` draws the dropout
    blobs.
    """
    h, w = z_m.shape
    finite = np.isfinite(z_m)
    z = np.where(finite, z_m, 1e3).astype(np.float32)
    noisy = z + depth_sigma_m(z) * normal01
    # the sensor's fixed low-frequency disparity error: z' = 1 / (1 / z + e(u, v))
    noisy = noisy / (1.0 + noisy * distortion)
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
    fb = fx_px * BASELINE_M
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
