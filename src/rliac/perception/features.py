"""Make3D-like colour features: 39 ``uint8`` values per pixel of a downscaled image.

Pipeline (the authors' features, paper section II)
--------------------------------------------------
1. The RGB image ``(H, W, 3) uint8`` is downscaled to the feature resolution
   ``(h, w)`` (:func:`feature_shape`; default ``w = 320``, so 640x480 gives 320x240)
   with OpenCV's area averaging (``INTER_AREA``; an image already at that size is used
   as is, a smaller one is enlarged by the same OpenCV call), then converted to the
   feature colour space (:data:`COLOUR_SPACES`):

   ``"lab"`` (default)
       CIELab by ``cv2.COLOR_RGB2Lab``, 8-bit encoding: ``L * 255 / 100``,
       ``a + 128``, ``b + 128`` (sRGB, D65).
   ``"rgb"``
       the RGB values unchanged.
   ``"ycrcb"``
       ``cv2.COLOR_RGB2YCrCb`` (8-bit, BT.601): ``Y``, ``Cr``, ``Cb``.

2. The converted image is segmented into superpixels (:func:`superpixels`):
   ``method="seeds"`` (default, the authors' choice) runs OpenCV's SEEDS on the
   converted image; SEEDS rounds the requested ``superpixels`` to its block grid
   (350 requested at 320x240 give 300).  ``method="grid"`` is a fast alternative:
   a regular grid of about ``superpixels`` rectangular cells, independent of the
   image content.
3. Every pixel takes the mean colour of its superpixel, rounded half up to an
   integer: ``(2 * sum + n) // (2 * n)`` for the ``n`` pixels of the superpixel, so
   the result is exact and reproducible.
4. The same 3 mean-colour channels are sampled at 4 neighbours (left, right, up,
   down) at each offset of ``offsets_px`` (25, 50 and 100 px at 320 px width).
   Offsets are given at 320 px width and scaled to the feature width, rounded half
   up and at least 1 px: ``max(1, (2 * o * w + 320) // 640)``, so width 160 gives
   13, 25 and 50 (:func:`scaled_offsets`).  A neighbour falling outside the image
   is clamped to the border (the nearest pixel of the same row or column).

Feature layout
--------------
The feature map is ``(h, w, F) uint8`` with ``F = 3 + 12 * len(offsets_px)``
(:data:`FEATURE_COUNT` = 39 for the three default offsets).  Channel ``3 + 12 * s +
3 * d + c`` holds colour channel ``c`` of the pixel at offset ``s`` in direction
``d``::

    0..2        own superpixel mean               L, a, b
    3..5        left  (x - 25, y)                 L_left_25, a_left_25, b_left_25
    6..8        right (x + 25, y)                 L_right_25, ...
    9..11       up    (x, y - 25)                 L_up_25, ...
    12..14      down  (x, y + 25)                 L_down_25, ...
    15..26      same for 50                       L_left_50, ...
    27..38      same for 100                      L_left_100, ..., b_down_100

(:func:`feature_names`; names use the nominal offsets at 320 px, whatever the
feature width, and the channel names of the colour space: ``R G B``, ``Y Cr Cb``.)

Determinism and threads
-----------------------
The output depends only on the input image and the parameters: SEEDS re-initialises
its state at every call, so reusing a SEEDS object (:class:`FeatureExtractor`) gives
byte-identical results whatever the order of the frames.  A SEEDS object is not
thread-safe: use one :class:`FeatureExtractor` per thread (:func:`extract_features`
keeps one per thread).  This module does not change OpenCV's thread count; the
per-pixel kernels are single-threaded (numba, compiled on first use and cached).
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import cv2
import numba
import numpy as np

from rliac.errors import ConfigError, DataError
from rliac.formats.grid import FeatureGrid, nearest_indices

REFERENCE_WIDTH = 320
"""Feature width (px) at which ``offsets_px`` are expressed."""

DIRECTIONS = ("left", "right", "up", "down")
"""Neighbour directions, in channel order."""

COLOUR_SPACES: dict[str, tuple[str, str, str]] = {
    "lab": ("L", "a", "b"),
    "rgb": ("R", "G", "B"),
    "ycrcb": ("Y", "Cr", "Cb"),
}
"""Supported colour spaces and the names of their 3 channels."""

METHODS = ("seeds", "grid")
"""Supported superpixel methods."""

_CONVERSIONS = {"lab": cv2.COLOR_RGB2Lab, "ycrcb": cv2.COLOR_RGB2YCrCb}


class FeatureInputError(DataError, ValueError):
    """An image given to the feature extractor has the wrong type, shape or size."""


# --------------------------------------------------------------------------- parameters


def _check_int(key: str, value, lo: int, hi: int | None = None) -> None:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ConfigError(f"features.{key}: expected an integer, got {value!r}")
    if value < lo or (hi is not None and value > hi):
        bound = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise ConfigError(f"features.{key}: must be {bound}, got {value}")


@dataclass(frozen=True)
class FeatureParams:
    """How the colour features are computed.

    ``seeds_*`` parameters are passed to ``cv2.ximgproc.createSuperpixelSEEDS``
    (``num_levels``, ``prior``, ``histogram_bins``) and to ``iterate``
    (``num_iterations``); they are ignored by ``method="grid"``.  OpenCV raises
    ``superpixels`` below 10 to 10 and ``seeds_levels`` below 2 to 2, and lowers the
    number of levels when the image is too small for them.

    ``seeds_levels = 3`` (finest blocks of 4x4 px at 320x240) rather than the 4 of
    OpenCV's SEEDS sample (2x2 px blocks): on rendered 640x480 room frames it gives the
    same number of superpixels (300) with a colour reconstruction error 1 % higher
    (RMS difference between the image and its superpixel means) and makes SEEDS about
    twice as fast (the finest block level dominates the cost of SEEDS).
    """

    width: int = 320  # feature map width in px; height = round(H * width / W)
    superpixels: int = 350  # requested number of superpixels
    offsets_px: tuple[int, ...] = (25, 50, 100)  # neighbour offsets at 320 px width
    colour_space: str = "lab"  # "lab", "rgb" or "ycrcb"
    method: str = "seeds"  # "seeds" (OpenCV SEEDS) or "grid" (regular cells)
    seeds_iterations: int = 4  # pixel-level iterations
    seeds_levels: int = 3  # block levels (OpenCV's sample uses 4; see below)
    seeds_prior: int = 2  # boundary smoothing prior, 0..5
    seeds_histogram_bins: int = 5  # histogram bins per channel

    def __post_init__(self) -> None:
        _check_int("width", self.width, 8, 8192)
        _check_int("superpixels", self.superpixels, 1, 1_000_000)
        offsets = self.offsets_px
        if isinstance(offsets, list):
            offsets = tuple(offsets)
            object.__setattr__(self, "offsets_px", offsets)
        if not isinstance(offsets, tuple) or not offsets:
            raise ConfigError(
                f"features.offsets_px: expected a non-empty list of integers, got {offsets!r}"
            )
        for o in offsets:
            _check_int("offsets_px", o, 1)
        if len(set(offsets)) != len(offsets):
            raise ConfigError(f"features.offsets_px: offsets must be distinct, got {offsets}")
        object.__setattr__(self, "offsets_px", tuple(int(o) for o in offsets))
        if not isinstance(self.colour_space, str) or self.colour_space not in COLOUR_SPACES:
            raise ConfigError(
                f"features.colour_space: expected one of {', '.join(COLOUR_SPACES)}, "
                f"got {self.colour_space!r}"
            )
        if not isinstance(self.method, str) or self.method not in METHODS:
            raise ConfigError(
                f"features.method: expected one of {', '.join(METHODS)}, got {self.method!r}"
            )
        _check_int("seeds_iterations", self.seeds_iterations, 0, 100)
        _check_int("seeds_levels", self.seeds_levels, 1, 10)
        _check_int("seeds_prior", self.seeds_prior, 0, 5)
        _check_int("seeds_histogram_bins", self.seeds_histogram_bins, 1, 16)

    @classmethod
    def from_config(cls, d: Mapping[str, Any] | None) -> FeatureParams:
        """Parameters from the ``features`` section of the configuration.

        Missing keys take the schema's defaults (:func:`rliac.config.section_values`);
        ``None`` gives all of them.  An unknown key or a bad value raises a
        :class:`~rliac.errors.ConfigError` naming it (``features.<key>``).
        """
        from rliac.config import section_values

        return cls(**section_values("features", d))

    @property
    def grid(self) -> FeatureGrid:
        """The grid of the feature maps (:class:`~rliac.formats.grid.FeatureGrid`), which
        the segmentation and the evaluation masks share."""
        return FeatureGrid(self.width)


FEATURE_COUNT = 3 + 12 * len(FeatureParams().offsets_px)
"""Number of features per pixel with the default offsets (39)."""

_DEFAULT = FeatureParams()


def feature_count(params: FeatureParams = _DEFAULT) -> int:
    """Number of feature channels, ``3 + 12 * len(params.offsets_px)``."""
    return 3 + 12 * len(params.offsets_px)


def feature_names(params: FeatureParams = _DEFAULT) -> list[str]:
    """Names of the feature channels, in channel order (see the module docstring).

    ``["L", "a", "b", "L_left_25", "a_left_25", "b_left_25", "L_right_25", ...,
    "b_down_100"]`` for the default parameters.
    """
    chans = COLOUR_SPACES[params.colour_space]
    names = list(chans)
    for o in params.offsets_px:
        for d in DIRECTIONS:
            names.extend(f"{c}_{d}_{o}" for c in chans)
    return names


def scaled_offsets(params: FeatureParams = _DEFAULT) -> tuple[int, ...]:
    """Offsets in px at the feature width: ``max(1, round_half_up(o * width / 320))``."""
    w = params.width
    return tuple(
        max(1, (2 * o * w + REFERENCE_WIDTH) // (2 * REFERENCE_WIDTH)) for o in params.offsets_px
    )


def feature_shape(height: int, width: int, params: FeatureParams = _DEFAULT) -> tuple[int, int]:
    """``(h, w)`` of the feature map of a ``height x width`` image: the shape of
    ``params.grid`` (:meth:`rliac.formats.grid.FeatureGrid.shape`).

    ``w = params.width`` and ``h = max(1, round_half_up(height * w / width))``
    (480x640 gives 240x320).
    """
    try:
        return params.grid.shape(height, width)
    except ValueError as exc:
        raise FeatureInputError(str(exc)) from None


# --------------------------------------------------------------------------- validation


def _check_image(rgb, what: str = "RGB image") -> np.ndarray:
    if not isinstance(rgb, np.ndarray):
        raise FeatureInputError(f"{what} must be a numpy array, got {type(rgb).__name__}")
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise FeatureInputError(f"{what} must have shape (H, W, 3), got {rgb.shape}")
    if rgb.dtype != np.uint8:
        raise FeatureInputError(f"{what} must be uint8, got {rgb.dtype}")
    if rgb.shape[0] < 1 or rgb.shape[1] < 1:
        raise FeatureInputError(f"{what} is empty: shape {rgb.shape}")
    return rgb


# --------------------------------------------------------------------------- resizing


def resize_nearest(array: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Nearest-neighbour resize of a ``(H, W)`` or ``(H, W, C)`` array to ``(h, w)``.

    Output pixel ``(i, j)`` takes input pixel ``(floor((i + 0.5) * H / h),
    floor((j + 0.5) * W / w))``: the input pixel containing the output pixel's centre
    (exact integer arithmetic, :func:`rliac.formats.grid.nearest_indices`).  Works for
    any dtype (masks, labels, features).

    Parameters
    ----------
    array : np.ndarray
        ``(H, W)`` or ``(H, W, C)``, any dtype.
    shape : tuple of int
        ``(h, w)``, positive.

    Returns
    -------
    np.ndarray
        ``(h, w)`` or ``(h, w, C)``, same dtype, C-contiguous.
    """
    array = np.asarray(array)
    if array.ndim not in (2, 3) or array.shape[0] < 1 or array.shape[1] < 1:
        raise FeatureInputError(
            f"resize_nearest expects a non-empty (H, W) or (H, W, C) array, got {array.shape}"
        )
    try:
        h, w = (int(v) for v in shape)
    except (TypeError, ValueError):
        raise FeatureInputError(f"target shape must be (h, w), got {shape!r}") from None
    if h < 1 or w < 1:
        raise FeatureInputError(f"target shape must be positive, got {shape!r}")
    rows = nearest_indices(array.shape[0], h)
    cols = nearest_indices(array.shape[1], w)
    return np.ascontiguousarray(array[rows][:, cols])


def to_feature_image(rgb: np.ndarray, params: FeatureParams = _DEFAULT) -> np.ndarray:
    """The image the features describe: downscaled, in the feature colour space.

    Parameters
    ----------
    rgb : np.ndarray
        ``(H, W, 3) uint8`` RGB image.

    Returns
    -------
    np.ndarray
        ``(h, w, 3) uint8`` C-contiguous, ``(h, w) = feature_shape(H, W, params)``.
    """
    rgb = _check_image(rgb)
    h, w = feature_shape(rgb.shape[0], rgb.shape[1], params)
    if rgb.shape[:2] == (h, w):
        small = np.ascontiguousarray(rgb)
    else:
        small = cv2.resize(np.ascontiguousarray(rgb), (w, h), interpolation=cv2.INTER_AREA)
    return _convert(small, params)


def _convert(small: np.ndarray, params: FeatureParams) -> np.ndarray:
    code = _CONVERSIONS.get(params.colour_space)
    if code is None:
        return np.ascontiguousarray(small)
    return cv2.cvtColor(small, code)


# --------------------------------------------------------------------------- superpixels


def seeds_grid(height: int, width: int, params: FeatureParams = _DEFAULT) -> tuple[int, int, int]:
    """SEEDS' block grid for an image of ``height x width``: ``(levels, rows, cols)``.

    Mirrors ``SuperpixelSEEDSImpl::initialize`` of OpenCV: ``rows * cols`` is the
    number of superpixels SEEDS reports (``getNumberOfSuperpixels``; labels lie in
    ``0..rows*cols-1``).  Raises :class:`FeatureInputError` when the image is too
    small for the requested superpixels and at least 2 levels (OpenCV would loop
    forever or crash).
    """
    n = max(params.superpixels, 10)
    levels = max(params.seeds_levels, 2)
    f32 = np.float32
    nsh = int(np.sqrt(f32(n) * f32(height) / f32(width), dtype=f32))
    nsw = nsh * width // height
    too_small = FeatureInputError(
        f"a {height}x{width} feature map is too small for SEEDS with "
        f"superpixels={params.superpixels}, seeds_levels={params.seeds_levels}"
    )
    if nsh < 1 or nsw < 1:
        raise too_small
    nr_levels = levels + 1
    while True:
        nr_levels -= 1
        if nr_levels < 2:  # a single level crashes OpenCV's SEEDS
            raise too_small
        scale = f32(1 << (nr_levels - 1))
        wf = f32(f32(width) / f32(nsw)) / scale
        hf = f32(f32(height) / f32(nsh)) / scale
        if wf >= 1 and hf >= 1:
            break
    seeds_w = int(np.ceil(wf))
    seeds_h = int(np.ceil(hf))
    cols, rows = width // seeds_w, height // seeds_h
    for _ in range(nr_levels - 1):
        cols //= 2
        rows //= 2
    if rows < 1 or cols < 1:
        raise too_small
    return nr_levels, rows, cols


def _grid_labels(h: int, w: int, n: int) -> np.ndarray:
    rows = max(1, min(h, int(np.floor(np.sqrt(n * h / w) + 0.5))))
    cols = max(1, min(w, int(np.floor(n / rows + 0.5))))
    ry = (np.arange(h, dtype=np.int64) * rows) // h
    cx = (np.arange(w, dtype=np.int64) * cols) // w
    return (ry[:, None] * cols + cx[None, :]).astype(np.int32)


class _Segmenter:
    """Superpixel labels of converted images, reusing SEEDS objects per image size."""

    _MAX_CACHED = 4

    def __init__(self, params: FeatureParams) -> None:
        self.params = params
        self._cache: dict[tuple[int, int], object] = {}

    def _engine(self, h: int, w: int):
        key = (h, w)
        obj = self._cache.get(key)
        if obj is None:
            p = self.params
            if p.method == "seeds":
                seeds_grid(h, w, p)  # refuses sizes OpenCV cannot handle
                obj = cv2.ximgproc.createSuperpixelSEEDS(
                    w,
                    h,
                    3,
                    p.superpixels,
                    p.seeds_levels,
                    p.seeds_prior,
                    p.seeds_histogram_bins,
                    False,
                )
            else:
                obj = _grid_labels(h, w, p.superpixels)
                obj.setflags(write=False)
            if len(self._cache) >= self._MAX_CACHED:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = obj
        return obj

    def __call__(self, image: np.ndarray) -> np.ndarray:
        h, w = image.shape[:2]
        engine = self._engine(h, w)
        if isinstance(engine, np.ndarray):
            return engine
        engine.iterate(image, self.params.seeds_iterations)
        return engine.getLabels()


def superpixels(rgb_small: np.ndarray, params: FeatureParams = _DEFAULT) -> np.ndarray:
    """Superpixel labels of an RGB image at the feature resolution.

    The image is converted to ``params.colour_space`` and segmented at its own size
    (no resizing) by ``params.method``.  A new SEEDS object is made at every call;
    :meth:`FeatureExtractor.segment` reuses one across frames.

    Parameters
    ----------
    rgb_small : np.ndarray
        ``(h, w, 3) uint8`` RGB image.

    Returns
    -------
    np.ndarray
        ``(h, w) int32`` labels in ``0..n-1``.
    """
    rgb_small = _check_image(rgb_small)
    return _Segmenter(params)(_convert(np.ascontiguousarray(rgb_small), params)).copy()


# --------------------------------------------------------------------------- kernels


@numba.njit(cache=True, nogil=True)
def _mean_lut(image, labels, n):  # pragma: no cover - compiled
    h, w = labels.shape
    sums = np.zeros((n, 3), np.int64)
    counts = np.zeros(n, np.int64)
    for y in range(h):
        for x in range(w):
            lab = labels[y, x]
            counts[lab] += 1
            sums[lab, 0] += image[y, x, 0]
            sums[lab, 1] += image[y, x, 1]
            sums[lab, 2] += image[y, x, 2]
    lut = np.zeros((n, 3), np.uint8)
    for lab in range(n):
        c = counts[lab]
        if c > 0:
            for k in range(3):
                lut[lab, k] = (2 * sums[lab, k] + c) // (2 * c)
    return lut


@numba.njit(cache=True, nogil=True)
def _paint(labels, lut):  # pragma: no cover - compiled
    h, w = labels.shape
    own = np.empty((h, w, 3), np.uint8)
    for y in range(h):
        for x in range(w):
            lab = labels[y, x]
            own[y, x, 0] = lut[lab, 0]
            own[y, x, 1] = lut[lab, 1]
            own[y, x, 2] = lut[lab, 2]
    return own


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _assemble(own, offsets, out):  # pragma: no cover - compiled
    h, w, _ = own.shape
    rows = out.reshape(h * w, out.shape[2])
    for y in range(h):
        base = y * w
        for x in range(w):
            r = base + x
            rows[r, 0] = own[y, x, 0]
            rows[r, 1] = own[y, x, 1]
            rows[r, 2] = own[y, x, 2]
        for s in range(offsets.shape[0]):
            d = offsets[s]
            k = 3 + 12 * s
            yu = max(y - d, 0)
            yd = min(y + d, h - 1)
            for x in range(w):
                r = base + x
                xl = x - d if x >= d else 0
                xr = x + d if x + d < w else w - 1
                for c in range(3):
                    rows[r, k + c] = own[y, xl, c]
                    rows[r, k + 3 + c] = own[y, xr, c]
                    rows[r, k + 6 + c] = own[yu, x, c]
                    rows[r, k + 9 + c] = own[yd, x, c]
    return out


def features_from_labels(
    image: np.ndarray, labels: np.ndarray, params: FeatureParams = _DEFAULT
) -> np.ndarray:
    """Feature map of a converted image and its superpixel labels.

    Parameters
    ----------
    image : np.ndarray
        ``(h, w, 3) uint8``, in the feature colour space (:func:`to_feature_image`).
    labels : np.ndarray
        ``(h, w)`` non-negative integer labels (:func:`superpixels`).

    Returns
    -------
    np.ndarray
        ``(h, w, F) uint8``.
    """
    image = _check_image(image, "feature image")
    labels = np.asarray(labels)
    if labels.shape != image.shape[:2] or labels.dtype.kind not in "iu":
        raise FeatureInputError(
            f"labels must be an integer array of shape {image.shape[:2]}, "
            f"got {labels.dtype} {labels.shape}"
        )
    if labels.min() < 0:
        raise FeatureInputError("labels must be non-negative")
    image = np.ascontiguousarray(image)
    labels = np.ascontiguousarray(labels, dtype=np.int32)
    n = int(labels.max()) + 1
    lut = _mean_lut(image, labels, n)
    own = _paint(labels, lut)
    offsets = np.asarray(scaled_offsets(params), np.int64)
    out = np.empty(image.shape[:2] + (feature_count(params),), np.uint8)
    return _assemble(own, offsets, out)


# --------------------------------------------------------------------------- public API


class FeatureExtractor:
    """Computes feature maps frame after frame, reusing the segmentation engine.

    Creating an OpenCV SEEDS object costs several milliseconds; the extractor keeps
    one per input size (the last few sizes).  Not thread-safe: use one per thread.

    Parameters
    ----------
    params : FeatureParams
        How the features are computed.
    """

    def __init__(self, params: FeatureParams = _DEFAULT) -> None:
        if not isinstance(params, FeatureParams):
            raise TypeError(f"params must be FeatureParams, got {type(params).__name__}")
        self.params = params
        self._segment = _Segmenter(params)

    def __call__(self, rgb: np.ndarray) -> np.ndarray:
        """Feature map of one image.

        Parameters
        ----------
        rgb : np.ndarray
            ``(H, W, 3) uint8`` RGB image.

        Returns
        -------
        np.ndarray
            ``(h, w, F) uint8``, ``(h, w) = feature_shape(H, W, params)``,
            ``F = feature_count(params)`` (39 by default).
        """
        image = to_feature_image(rgb, self.params)
        labels = self._segment(image)
        return features_from_labels(image, labels, self.params)

    def labels(self, rgb: np.ndarray) -> np.ndarray:
        """Superpixel labels ``(h, w) int32`` of an RGB image, at the feature resolution."""
        return self.segment(to_feature_image(rgb, self.params))

    def segment(self, image: np.ndarray) -> np.ndarray:
        """Superpixel labels of an image already converted by :func:`to_feature_image`.

        Parameters
        ----------
        image : np.ndarray
            ``(h, w, 3) uint8``, at the feature resolution, in the feature colour space.

        Returns
        -------
        np.ndarray
            ``(h, w) int32`` labels in ``0..n-1`` (a new array).
        """
        image = np.ascontiguousarray(_check_image(image, "feature image"))
        return self._segment(image).copy()


_local = threading.local()


def _thread_extractor(params: FeatureParams) -> FeatureExtractor:
    cache = getattr(_local, "extractors", None)
    if cache is None:
        cache = _local.extractors = {}
    ext = cache.get(params)
    if ext is None:
        if len(cache) >= 4:
            cache.pop(next(iter(cache)))
        ext = cache[params] = FeatureExtractor(params)
    return ext


def extract_features(rgb: np.ndarray, params: FeatureParams = _DEFAULT) -> np.ndarray:
    """Feature map of an RGB image (see the module docstring for the layout).

    Parameters
    ----------
    rgb : np.ndarray
        ``(H, W, 3) uint8`` RGB image.
    params : FeatureParams

    Returns
    -------
    np.ndarray
        ``(h, w, F) uint8``, ``(h, w) = feature_shape(H, W, params)``,
        ``F = feature_count(params)`` (39 by default).

    Raises
    ------
    FeatureInputError
        (a :class:`~rliac.errors.DataError` and a ``ValueError``) if ``rgb`` is not a
        non-empty ``(H, W, 3) uint8`` array, or is too small for the segmentation.
    """
    if not isinstance(params, FeatureParams):
        raise TypeError(f"params must be FeatureParams, got {type(params).__name__}")
    return _thread_extractor(params)(rgb)


def reference_features(rgb: np.ndarray, params: FeatureParams = _DEFAULT) -> np.ndarray:
    """Slow, direct computation of :func:`extract_features`, for tests and benchmarks.

    Same downscaling, colour conversion and segmentation (a fresh SEEDS object), then
    superpixel means by a Python loop over the labels and neighbours by explicit
    clamped index arrays.  Returns the same ``(h, w, F) uint8`` array.
    """
    image = to_feature_image(rgb, params)
    labels = _Segmenter(params)(image)
    h, w = labels.shape
    own = np.zeros((h, w, 3), np.uint8)
    for lab in np.unique(labels):
        mask = labels == lab
        pix = image[mask].astype(np.int64)
        n = len(pix)
        own[mask] = (2 * pix.sum(axis=0) + n) // (2 * n)
    rows = np.arange(h)
    cols = np.arange(w)
    channels = [own]
    for d in scaled_offsets(params):
        channels.append(own[:, np.clip(cols - d, 0, w - 1)])
        channels.append(own[:, np.clip(cols + d, 0, w - 1)])
        channels.append(own[np.clip(rows - d, 0, h - 1)])
        channels.append(own[np.clip(rows + d, 0, h - 1)])
    return np.concatenate(channels, axis=2)
