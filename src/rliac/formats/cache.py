"""Per-sequence perception cache: RGB-D frames, masks, poses and colour features.

The perception stage stores, for every frame of a sequence, everything the
simulation needs later (RGB, depth, the three-state segmentation mask, the
ground-truth mask, the camera pose and the per-pixel colour features), so that
nothing is recomputed.  Two interchangeable formats hold the same content and are
read back by the same :func:`read_cache`: **MCAP** (``.mcap``, the default; opens
as it is in Foxglove) and **NPZ** (``.npz``).

Conventions shared by both formats
----------------------------------
* Frames are stored in increasing order of their 1-based ``index`` (the frame
  number within the sequence); indices are unique.
* ``rgb`` is (H, W, 3) uint8 in R, G, B order; ``depth_mm`` is (H, W) uint16 in
  millimetres with 0 meaning "no measurement", registered to the RGB image.
* ``segmentation``, ``groundtruth`` and the ``features`` all have the feature
  resolution (h, w).  Masks are uint8 with :data:`SALIENT` = 255,
  :data:`NOT_SALIENT` = 0 and :data:`UNKNOWN` = 128 (for a segmentation: not
  decided; for a ground truth: not evaluated).  A frame without ground truth reads
  back as an all-``UNKNOWN`` mask with ``has_groundtruth`` False.
* ``features`` is (h, w, C) uint8, channel fastest; C comes from the data
  (:data:`DEFAULT_FEATURE_CHANNELS` = 39 colour features in the paper's setup).
* ``pose`` is the (4, 4) float64 camera-to-world transform (``x_world = R x_cam +
  t``, metres) with OpenCV camera axes (x right, y down, z forward); the first
  camera of a sequence is the world frame.
* ``meta`` is a JSON object.  Besides what the writer passed it holds these keys,
  computed by the writer (they override same-named keys passed in): ``cache_format``
  (``"rliac.cache"``), ``cache_version`` (1), ``num_frames``, ``image_size``
  ``[H, W]``, ``feature_size`` ``[h, w]``, ``feature_channels`` (C) and
  ``mask_encoding`` (``{"salient": 255, "not_salient": 0, "unknown": 128}``).  If
  ``feature_names`` is given it must list C names.

MCAP layout
-----------
An MCAP file (header profile ``""``, library ``"rliac/<version>; mcap-python/<v>"``)
with zstd-compressed chunks, a summary section with chunk and message indexes, and
protobuf message encoding.  Schemas are stored in the file as protobuf
``FileDescriptorSet`` s, so any MCAP + protobuf reader decodes every message.
Every message has log time = publish time = the frame timestamp in nanoseconds,
and its MCAP ``sequence`` field holds the frame index (the custom messages also
hold it in ``frame_index``), so frames are reassembled exactly even when
timestamps are equal.  Each frame writes its small messages (``/rliac/frame``,
``/camera/pose``, ``/tf``) in one chunk and each image topic in a chunk of its
own, so a reader asking for some topics decompresses only those.

=========================  ========================  ==========================
topic                      schema                    content
=========================  ========================  ==========================
``/rliac/frame``           ``rliac.FrameInfo``       exact index, time, pose
``/camera/pose``           ``foxglove.PoseInFrame``  pose, ``frame_id="world"``
``/tf``                    ``foxglove.FrameTransform``  ``world`` -> ``camera``
``/camera/rgb``            ``foxglove.RawImage``     ``"rgb8"``, H x W
``/camera/depth``          ``foxglove.RawImage``     ``"16UC1"`` (mm, LE), H x W
``/saliency/segmentation`` ``foxglove.RawImage``     ``"mono8"``, h x w
``/saliency/groundtruth``  ``foxglove.RawImage``     ``"mono8"``, h x w; only
                                                     frames that have one
``/saliency/features``     ``rliac.FeatureMap``      h x w x C uint8
=========================  ========================  ==========================

RawImages have ``frame_id="camera"``, ``step`` = width x bytes per pixel (no row
padding) and row-major ``data``.  PoseInFrame and FrameTransform hold the camera
position and its orientation as a unit quaternion (``w >= 0``) in doubles; the
rotation rebuilt from them matches the stored matrix to about 1e-15, so the
exact matrix is kept in ``rliac.FrameInfo`` and that is what :func:`read_cache`
returns.  The custom schemas (file ``rliac/cache.proto``)::

    syntax = "proto3";
    package rliac;
    import "google/protobuf/timestamp.proto";

    message FrameInfo {                         // topic /rliac/frame, one per frame
      google.protobuf.Timestamp timestamp = 1;  // frame time (= log time)
      uint32 frame_index = 2;                   // frame number in the sequence
      double timestamp_s = 3;                   // frame time in seconds, exact float64
      repeated double pose = 4;                 // 16 values: 4x4 camera-to-world, row-major
      bool has_groundtruth = 5;                 // a /saliency/groundtruth message exists
    }

    message FeatureMap {                        // topic /saliency/features, one per frame
      google.protobuf.Timestamp timestamp = 1;
      uint32 frame_index = 2;
      uint32 width = 3;                         // w
      uint32 height = 4;                        // h
      uint32 channels = 5;                      // C
      string encoding = 6;                      // "uint8"
      repeated string names = 7;                // C channel names (meta feature_names) or empty
      bytes data = 8;                           // h*w*C bytes, row-major, channel fastest
    }

The sequence meta is one MCAP Metadata record named ``"rliac"`` whose map sends
each top-level meta key to its value encoded as a JSON string.

NPZ layout
----------
A ``numpy.savez_compressed`` archive (load with ``allow_pickle=False``) with N
frames and these arrays:

==================  ===================  =========================================
key                 shape, dtype         content
==================  ===================  =========================================
``meta``            (), unicode          the meta object as a JSON string
``index``           (N,) int64           frame indices, increasing
``timestamps_s``    (N,) float64         frame times, seconds
``rgb``             (N, H, W, 3) uint8   RGB images
``depth_mm``        (N, H, W) uint16     depth, millimetres, 0 = none
``segmentation``    (N, h, w) uint8      segmentation masks
``groundtruth``     (N, h, w) uint8      ground-truth masks (UNKNOWN where none)
``has_groundtruth`` (N,) bool            whether the frame has a ground truth
``poses``           (N, 4, 4) float64    camera-to-world transforms
``features``        (N, h, w, C) uint8   colour features
==================  ===================  =========================================
"""

from __future__ import annotations

import json
import math
import os
import struct
import zipfile
import zlib
from collections.abc import Collection, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rliac.atomic import atomic_path
from rliac.errors import DataError
from rliac.formats.npz import savez_compressed
from rliac.formats.trajectory import poses_to_tum_rows

# The MCAP writer and reader (protobuf, mcap, zstandard) are in rliac.formats._cache_mcap,
# imported when a cache is MCAP: importing the mask encoding stays cheap.

__all__ = [
    "CACHE_FIELDS",
    "DEFAULT_FEATURE_CHANNELS",
    "DEFAULT_FORMAT",
    "FORMATS",
    "NOT_SALIENT",
    "SALIENT",
    "TOPICS",
    "UNKNOWN",
    "FrameRecord",
    "SequenceCache",
    "cache_suffix",
    "read_cache",
    "write_cache",
]

PathLike = str | os.PathLike[str]

#: Mask value of a salient pixel (segmentation and ground truth).
SALIENT = 255
#: Mask value of a pixel that is not salient.
NOT_SALIENT = 0
#: Mask value of an undecided pixel (segmentation) or one not evaluated (ground truth).
UNKNOWN = 128
MASK_ENCODING = {"salient": SALIENT, "not_salient": NOT_SALIENT, "unknown": UNKNOWN}

#: Number of colour features per pixel in the paper's setup (the cache takes C from the data).
DEFAULT_FEATURE_CHANNELS = 39

#: Cache formats, by name, with their file suffixes.
FORMATS = {"mcap": ".mcap", "npz": ".npz"}
DEFAULT_FORMAT = "mcap"

#: Per-frame arrays that :func:`read_cache` can load selectively.
CACHE_FIELDS = ("rgb", "depth_mm", "segmentation", "groundtruth", "features")

#: MCAP topic of each kind of message.
TOPICS = {
    "frame": "/rliac/frame",
    "pose": "/camera/pose",
    "tf": "/tf",
    "rgb": "/camera/rgb",
    "depth_mm": "/camera/depth",
    "segmentation": "/saliency/segmentation",
    "groundtruth": "/saliency/groundtruth",
    "features": "/saliency/features",
}

CACHE_FORMAT = "rliac.cache"
CACHE_VERSION = 1
METADATA_NAME = "rliac"
WORLD_FRAME = "world"
CAMERA_FRAME = "camera"

_MCAP_MAGIC = b"\x89MCAP0\r\n"
_ZIP_MAGIC = b"PK\x03\x04"
_NPZ_KEYS = (
    "meta",
    "index",
    "timestamps_s",
    "rgb",
    "depth_mm",
    "segmentation",
    "groundtruth",
    "has_groundtruth",
    "poses",
    "features",
)
# RawImage topics: field -> (encoding, channels, numpy dtype of the data).
_RAW_IMAGES = {
    "rgb": ("rgb8", 3, np.dtype(np.uint8)),
    "depth_mm": ("16UC1", 1, np.dtype("<u2")),
    "segmentation": ("mono8", 1, np.dtype(np.uint8)),
    "groundtruth": ("mono8", 1, np.dtype(np.uint8)),
}
_MAX_INDEX = 2**32 - 1
_MAX_TIMESTAMP_S = 1.8e10  # log times are uint64 nanoseconds
_NO_CHUNK_LIMIT = 2**62  # chunks are closed explicitly, never by size


@dataclass
class FrameRecord:
    """Everything cached about one frame.

    Attributes
    ----------
    index : int
        1-based frame number in the sequence.
    timestamp_s : float
        Acquisition time, seconds (non-negative).
    rgb : np.ndarray
        (H, W, 3) uint8 colour image, R, G, B.
    depth_mm : np.ndarray
        (H, W) uint16 depth registered to ``rgb``, millimetres; 0 = no measurement.
    segmentation : np.ndarray
        (h, w) uint8 mask at the feature resolution, values in {NOT_SALIENT,
        UNKNOWN, SALIENT} = {0, 128, 255}.
    groundtruth : np.ndarray or None
        (h, w) uint8 ground-truth mask with the same encoding, or None when the
        frame has none.
    pose : np.ndarray
        (4, 4) float64 rigid camera-to-world transform (metres, OpenCV axes).
    features : np.ndarray
        (h, w, C) uint8 per-pixel colour features (C = 39 in the paper's setup).
    """

    index: int
    timestamp_s: float
    rgb: np.ndarray
    depth_mm: np.ndarray
    segmentation: np.ndarray
    groundtruth: np.ndarray | None
    pose: np.ndarray
    features: np.ndarray


@dataclass
class SequenceCache:
    """The cached content of one sequence of N frames.

    Attributes
    ----------
    meta : dict
        JSON object: what the writer passed plus the keys listed in the module
        documentation (``num_frames``, ``image_size``, ``feature_size``, ...).
    index : np.ndarray
        (N,) int64 frame indices, increasing.
    timestamps_s : np.ndarray
        (N,) float64 frame times, seconds.
    rgb : np.ndarray or None
        (N, H, W, 3) uint8, or None when not loaded.
    depth_mm : np.ndarray or None
        (N, H, W) uint16 millimetres, or None when not loaded.
    segmentation : np.ndarray or None
        (N, h, w) uint8 masks, or None when not loaded.
    groundtruth : np.ndarray or None
        (N, h, w) uint8 masks (all UNKNOWN for frames without ground truth), or
        None when not loaded.
    has_groundtruth : np.ndarray
        (N,) bool, whether each frame has a ground-truth mask.
    poses : np.ndarray
        (N, 4, 4) float64 camera-to-world transforms.
    features : np.ndarray or None
        (N, h, w, C) uint8, or None when not loaded.
    """

    meta: dict
    index: np.ndarray
    timestamps_s: np.ndarray
    rgb: np.ndarray | None
    depth_mm: np.ndarray | None
    segmentation: np.ndarray | None
    groundtruth: np.ndarray | None
    has_groundtruth: np.ndarray
    poses: np.ndarray
    features: np.ndarray | None

    def __len__(self) -> int:
        return len(self.index)

    def frames(self) -> Iterator[FrameRecord]:
        """Yield the frames as :class:`FrameRecord` s (views into the arrays).

        Raises
        ------
        ValueError
            If some per-frame field was not loaded.
        """
        missing = [name for name in CACHE_FIELDS if getattr(self, name) is None]
        if missing:
            raise ValueError(f"fields not loaded: {', '.join(missing)}")
        for i in range(len(self.index)):
            yield FrameRecord(
                index=int(self.index[i]),
                timestamp_s=float(self.timestamps_s[i]),
                rgb=self.rgb[i],
                depth_mm=self.depth_mm[i],
                segmentation=self.segmentation[i],
                groundtruth=self.groundtruth[i] if self.has_groundtruth[i] else None,
                pose=self.poses[i],
                features=self.features[i],
            )


# ---------------------------------------------------------------------------
# Formats and meta
# ---------------------------------------------------------------------------


def cache_suffix(format: str | None = None) -> str:
    """File suffix of a cache format.

    Parameters
    ----------
    format : str or None
        ``"mcap"`` or ``"npz"`` (case-insensitive); None means :data:`DEFAULT_FORMAT`.

    Returns
    -------
    str
        ``".mcap"`` or ``".npz"``.

    Raises
    ------
    ValueError
        If the format is unknown.
    """
    return FORMATS[_normalise_format(format or DEFAULT_FORMAT)]


def _normalise_format(format: str) -> str:
    name = str(format).lower().lstrip(".")
    if name not in FORMATS:
        raise ValueError(f"unknown cache format {format!r}; expected one of {sorted(FORMATS)}")
    return name


def _resolve_format(path: Path, format: str | None) -> str:
    by_suffix = {suffix: name for name, suffix in FORMATS.items()}.get(path.suffix.lower())
    if format is None:
        if by_suffix is None:
            raise ValueError(
                f"{path}: cannot tell the cache format from the suffix {path.suffix!r}; "
                f"use one of {sorted(FORMATS.values())} or pass format="
            )
        return by_suffix
    name = _normalise_format(format)
    if by_suffix is not None and by_suffix != name:
        raise ValueError(f"{path}: suffix {path.suffix!r} does not match format {name!r}")
    return name


def _check_meta(meta: dict) -> dict:
    if not isinstance(meta, dict):
        raise ValueError(f"meta must be a dict, got {type(meta).__name__}")
    bad = [k for k in meta if not isinstance(k, str)]
    if bad:
        raise ValueError(f"meta keys must be strings, got {bad[0]!r}")
    try:
        # Normalise through JSON so that what is written is exactly what is read.
        return json.loads(json.dumps(meta, allow_nan=False))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"meta is not JSON-serialisable ({exc})") from None


def _feature_names(meta: dict, channels: int) -> list[str]:
    """The meta's ``feature_names`` (checked against the channel count), or []."""
    names = meta.get("feature_names")
    if names is None:
        return []
    if (
        not isinstance(names, list)
        or len(names) != channels
        or not all(isinstance(n, str) for n in names)
    ):
        raise ValueError(f"meta feature_names must list {channels} names (one per feature channel)")
    return names


def _full_meta(meta: dict, shapes: _Shapes, num_frames: int) -> dict:
    _feature_names(meta, shapes.channels)
    out = dict(meta)
    out.update(
        cache_format=CACHE_FORMAT,
        cache_version=CACHE_VERSION,
        num_frames=num_frames,
        image_size=[shapes.height, shapes.width],
        feature_size=[shapes.feat_height, shapes.feat_width],
        feature_channels=shapes.channels,
        mask_encoding=dict(MASK_ENCODING),
    )
    return out


# ---------------------------------------------------------------------------
# Frame validation
# ---------------------------------------------------------------------------


@dataclass
class _Shapes:
    height: int
    width: int
    feat_height: int
    feat_width: int
    channels: int


@dataclass
class _Frame:
    """A validated frame: contiguous arrays of the expected dtypes and shapes."""

    index: int
    timestamp_s: float
    timestamp_ns: int
    rgb: np.ndarray
    depth_mm: np.ndarray
    segmentation: np.ndarray
    groundtruth: np.ndarray | None
    pose: np.ndarray
    tum_row: np.ndarray  # (7,) tx ty tz qx qy qz qw
    features: np.ndarray


def _timestamp_ns(t: float) -> int:
    seconds = math.floor(t)
    nanos = round((t - seconds) * 1e9)
    if nanos >= 10**9:
        seconds, nanos = seconds + 1, nanos - 10**9
    return int(seconds) * 10**9 + int(nanos)


def _array(index: int, name: str, value: Any, dtype: type, ndim: int) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype != dtype:
        raise ValueError(f"frame {index}: {name} has dtype {arr.dtype}, expected {np.dtype(dtype)}")
    if arr.ndim != ndim:
        raise ValueError(f"frame {index}: {name} has shape {arr.shape}, expected {ndim} dimensions")
    return np.ascontiguousarray(arr)


def _expect_shape(index: int, name: str, arr: np.ndarray, shape: tuple, why: str) -> None:
    if arr.shape != shape:
        raise ValueError(f"frame {index}: {name} has shape {arr.shape}, expected {shape} ({why})")


def _check_mask(index: int, name: str, mask: np.ndarray) -> None:
    bad = (mask != NOT_SALIENT) & (mask != UNKNOWN) & (mask != SALIENT)
    if bad.any():
        value = int(mask[bad][0])
        raise ValueError(
            f"frame {index}: {name} has value {value}; masks hold only "
            f"{NOT_SALIENT} (not salient), {UNKNOWN} (unknown), {SALIENT} (salient)"
        )


class _FrameChecker:
    """Validates frames one by one against the first frame's shapes."""

    def __init__(self) -> None:
        self.shapes: _Shapes | None = None
        self.count = 0
        self._last_index: int | None = None
        self._first_index: int | None = None

    def check(self, frame: FrameRecord) -> _Frame:
        try:
            index = int(frame.index)
        except (TypeError, ValueError):
            raise ValueError(
                f"frame #{self.count}: index {frame.index!r} is not an integer"
            ) from None
        if isinstance(frame.index, float) and frame.index != index:
            raise ValueError(f"frame #{self.count}: index {frame.index!r} is not an integer")
        if not 0 <= index <= _MAX_INDEX:
            raise ValueError(f"frame {index}: index must be in [0, {_MAX_INDEX}]")
        if self._last_index is not None and index <= self._last_index:
            raise ValueError(
                f"frame {index}: indices must be strictly increasing "
                f"(previous frame is {self._last_index})"
            )
        try:
            t = float(frame.timestamp_s)
        except (TypeError, ValueError):
            raise ValueError(
                f"frame {index}: timestamp_s {frame.timestamp_s!r} is not a number"
            ) from None
        if not (math.isfinite(t) and 0.0 <= t < _MAX_TIMESTAMP_S):
            raise ValueError(
                f"frame {index}: timestamp_s {t!r} must be finite and in [0, {_MAX_TIMESTAMP_S:g})"
            )

        rgb = _array(index, "rgb", frame.rgb, np.uint8, 3)
        depth = _array(index, "depth_mm", frame.depth_mm, np.uint16, 2)
        seg = _array(index, "segmentation", frame.segmentation, np.uint8, 2)
        feats = _array(index, "features", frame.features, np.uint8, 3)
        gt = None
        if frame.groundtruth is not None:
            gt = _array(index, "groundtruth", frame.groundtruth, np.uint8, 2)

        if self.shapes is None:
            if rgb.shape[2] != 3 or rgb.shape[0] == 0 or rgb.shape[1] == 0:
                raise ValueError(f"frame {index}: rgb has shape {rgb.shape}, expected (H, W, 3)")
            if seg.shape[0] == 0 or seg.shape[1] == 0 or feats.shape[2] == 0:
                raise ValueError(
                    f"frame {index}: empty segmentation {seg.shape} or features {feats.shape}"
                )
            self.shapes = _Shapes(*rgb.shape[:2], *seg.shape, feats.shape[2])
            first = "as in the first frame"
        else:
            first = f"as in the first frame {self._first_index}"
        s = self.shapes
        _expect_shape(index, "rgb", rgb, (s.height, s.width, 3), first)
        _expect_shape(index, "depth_mm", depth, (s.height, s.width), "the size of rgb")
        _expect_shape(index, "segmentation", seg, (s.feat_height, s.feat_width), first)
        _expect_shape(
            index,
            "features",
            feats,
            (s.feat_height, s.feat_width, s.channels),
            "segmentation's size, channels " + first,
        )
        _check_mask(index, "segmentation", seg)
        if gt is not None:
            _expect_shape(index, "groundtruth", gt, seg.shape, "the size of segmentation")
            _check_mask(index, "groundtruth", gt)

        pose = np.asarray(frame.pose)
        if pose.shape != (4, 4) or not (
            np.issubdtype(pose.dtype, np.floating) or np.issubdtype(pose.dtype, np.integer)
        ):
            raise ValueError(
                f"frame {index}: pose must be a (4, 4) float64 array, got {pose.shape} {pose.dtype}"
            )
        pose = np.ascontiguousarray(pose, dtype=np.float64)
        try:
            tum_row = poses_to_tum_rows(pose[None])[0]
        except ValueError as exc:
            raise ValueError(f"frame {index}: pose is not a rigid transform ({exc})") from None

        if self.count == 0:
            self._first_index = index
        self._last_index = index
        self.count += 1
        return _Frame(index, t, _timestamp_ns(t), rgb, depth, seg, gt, pose, tum_row, feats)


# ---------------------------------------------------------------------------
# Writing
# ---------------------------------------------------------------------------


def write_cache(
    path: PathLike,
    meta: dict,
    frames: Iterable[FrameRecord],
    *,
    format: str | None = None,
) -> None:
    """Write the cache of one sequence atomically.

    The file is written under a temporary name and renamed to ``path`` only once
    complete; on any error no file is left and an existing ``path`` is untouched.
    The MCAP writer streams: it holds one frame at a time.  The NPZ writer stacks
    all frames in memory.

    Parameters
    ----------
    path : path
        Destination, normally ending in ``.mcap`` or ``.npz``.
    meta : dict
        JSON-serialisable sequence metadata (scene, sequence, role, intrinsics,
        ``feature_names``, ...); the writer adds the keys listed in the module
        documentation.
    frames : iterable of FrameRecord
        At least one frame, in strictly increasing ``index`` order, all with the
        same shapes (see :class:`FrameRecord`).
    format : {"mcap", "npz"} or None
        None picks the format from the suffix of ``path``.

    Raises
    ------
    ValueError
        If the format is unknown or disagrees with the suffix, ``meta`` is not
        JSON-serialisable, there are no frames, or a frame is invalid (wrong dtype
        or shape, shapes differing from the first frame's, mask values outside {0,
        128, 255}, non-rigid pose, decreasing index, negative or non-finite
        timestamp); the message names the frame index and the field.
    """
    path = Path(path)
    fmt = _resolve_format(path, format)
    meta = _check_meta(meta)
    with atomic_path(path) as tmp:
        if fmt == "mcap":
            from rliac.formats._cache_mcap import write_mcap

            write_mcap(tmp, meta, frames)
        else:
            _write_npz(tmp, meta, frames)


def _write_npz(path: Path, meta: dict, frames: Iterable[FrameRecord]) -> None:
    checker = _FrameChecker()
    stacks: dict[str, list] = {k: [] for k in _NPZ_KEYS if k != "meta"}
    for record in frames:
        f = checker.check(record)
        if checker.count == 1:
            _feature_names(meta, f.features.shape[2])
        stacks["index"].append(f.index)
        stacks["timestamps_s"].append(f.timestamp_s)
        stacks["rgb"].append(f.rgb)
        stacks["depth_mm"].append(f.depth_mm)
        stacks["segmentation"].append(f.segmentation)
        stacks["has_groundtruth"].append(f.groundtruth is not None)
        stacks["groundtruth"].append(
            f.groundtruth if f.groundtruth is not None else np.full_like(f.segmentation, UNKNOWN)
        )
        stacks["poses"].append(f.pose)
        stacks["features"].append(f.features)
    if checker.shapes is None:
        raise ValueError("no frames to write")
    full_meta = _full_meta(meta, checker.shapes, checker.count)
    dtypes = {"index": np.int64, "timestamps_s": np.float64, "has_groundtruth": np.bool_}
    arrays = {
        name: np.asarray(values, dtype=dtypes[name]) if name in dtypes else np.stack(values)
        for name, values in stacks.items()
    }
    stacks.clear()
    with open(path, "wb") as fh:
        savez_compressed(fh, meta=np.array(json.dumps(full_meta)), **arrays)


# ---------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------


def read_cache(path: PathLike, *, fields: Collection[str] | None = None) -> SequenceCache:
    """Read the cache of one sequence (either format, recognised from its content).

    Parameters
    ----------
    path : path
        A file written by :func:`write_cache`.
    fields : collection of str or None
        Per-frame arrays to load, a subset of :data:`CACHE_FIELDS` (``"rgb"``,
        ``"depth_mm"``, ``"segmentation"``, ``"groundtruth"``, ``"features"``); the
        others are None in the result.  ``meta``, ``index``, ``timestamps_s``,
        ``poses`` and ``has_groundtruth`` are always loaded.  None loads all.  From
        MCAP only the topics needed are decompressed.

    Returns
    -------
    SequenceCache
        Arrays bit-identical to those written.

    Raises
    ------
    ValueError
        If ``fields`` names an unknown field.
    DataError
        If the file is missing, unreadable, truncated or corrupt, or is not a
        cache (missing records or arrays, inconsistent shapes or values); the
        message names the file and the problem.
    """
    path = Path(path)
    wanted = _check_fields(fields)
    try:
        with open(path, "rb") as fh:
            magic = fh.read(8)
            if magic == _MCAP_MAGIC:
                from rliac.formats._cache_mcap import read_mcap

                cache = read_mcap(path, fh, wanted)
            elif magic[:4] == _ZIP_MAGIC:
                cache = _read_npz(path, fh, wanted)
            elif not magic:
                raise DataError(f"{path}: cache file is empty")
            else:
                raise DataError(f"{path}: not a cache file (neither MCAP nor NPZ)")
    except FileNotFoundError:
        raise DataError(f"{path}: cache file does not exist") from None
    except DataError:
        raise
    except OSError as exc:
        raise DataError(f"{path}: cannot read cache file ({exc})") from None
    except _corrupt_file_errors() as exc:
        raise DataError(
            f"{path}: cache file is truncated or corrupt ({type(exc).__name__}: {exc})"
        ) from None
    _validate(path, cache)
    return cache


def _corrupt_file_errors() -> tuple[type[Exception], ...]:
    """What reading a truncated or corrupt cache raises (evaluated on an error only)."""
    from rliac.formats._cache_mcap import DECODE_ERRORS

    errors = (zipfile.BadZipFile, zlib.error, struct.error, EOFError, KeyError, IndexError)
    return (*DECODE_ERRORS, *errors, ValueError)


def _check_fields(fields: Collection[str] | None) -> set[str]:
    if fields is None:
        return set(CACHE_FIELDS)
    if isinstance(fields, str):
        fields = [fields]
    wanted = set(fields)
    unknown = wanted - set(CACHE_FIELDS)
    if unknown:
        raise ValueError(
            f"unknown cache fields {sorted(unknown)}; expected a subset of {list(CACHE_FIELDS)}"
        )
    return wanted


def _meta_shapes(path: Path, meta: Any) -> tuple[int, _Shapes]:
    """Check the writer-computed meta keys; return (num_frames, shapes)."""
    if not isinstance(meta, dict):
        raise DataError(f"{path}: meta is not a JSON object")
    if meta.get("cache_format") != CACHE_FORMAT:
        raise DataError(f"{path}: not an rliac cache (meta cache_format is not {CACHE_FORMAT!r})")
    if meta.get("cache_version") != CACHE_VERSION:
        raise DataError(
            f"{path}: unsupported cache version {meta.get('cache_version')!r} "
            f"(this reader handles version {CACHE_VERSION})"
        )

    def positive_ints(key: str, count: int) -> list[int]:
        value = meta.get(key)
        value = [value] if count == 1 and not isinstance(value, list) else value
        if (
            not isinstance(value, list)
            or len(value) != count
            or not all(isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in value)
        ):
            raise DataError(f"{path}: meta {key} is missing or invalid ({meta.get(key)!r})")
        return value

    num_frames = positive_ints("num_frames", 1)[0]
    shapes = _Shapes(
        *positive_ints("image_size", 2),
        *positive_ints("feature_size", 2),
        positive_ints("feature_channels", 1)[0],
    )
    if meta.get("mask_encoding") != MASK_ENCODING:
        raise DataError(f"{path}: unexpected mask_encoding {meta.get('mask_encoding')!r}")
    return num_frames, shapes


def _field_shapes(n: int, s: _Shapes) -> dict[str, tuple[tuple[int, ...], np.dtype]]:
    return {
        "index": ((n,), np.dtype(np.int64)),
        "timestamps_s": ((n,), np.dtype(np.float64)),
        "has_groundtruth": ((n,), np.dtype(np.bool_)),
        "poses": ((n, 4, 4), np.dtype(np.float64)),
        "rgb": ((n, s.height, s.width, 3), np.dtype(np.uint8)),
        "depth_mm": ((n, s.height, s.width), np.dtype(np.uint16)),
        "segmentation": ((n, s.feat_height, s.feat_width), np.dtype(np.uint8)),
        "groundtruth": ((n, s.feat_height, s.feat_width), np.dtype(np.uint8)),
        "features": ((n, s.feat_height, s.feat_width, s.channels), np.dtype(np.uint8)),
    }


def _validate(path: Path, cache: SequenceCache) -> None:
    """Check a loaded cache against its meta: shapes, dtypes, order and mask values."""
    n, shapes = _meta_shapes(path, cache.meta)
    for name, (shape, dtype) in _field_shapes(n, shapes).items():
        arr = getattr(cache, name)
        if arr is None:
            continue
        if arr.shape != shape or arr.dtype != dtype:
            raise DataError(
                f"{path}: {name} is {arr.shape} {arr.dtype}, expected {shape} {dtype} from the meta"
            )
    if np.any(np.diff(cache.index) <= 0) or np.any(cache.index < 0):
        raise DataError(f"{path}: frame indices are not non-negative and strictly increasing")
    if not np.all(np.isfinite(cache.timestamps_s)) or not np.all(np.isfinite(cache.poses)):
        raise DataError(f"{path}: non-finite timestamps or poses")
    for name in ("segmentation", "groundtruth"):
        mask = getattr(cache, name)
        if mask is not None and np.any((mask != 0) & (mask != UNKNOWN) & (mask != SALIENT)):
            raise DataError(f"{path}: {name} holds values other than 0, 128 and 255")
    gt = cache.groundtruth
    if gt is not None and np.any(gt[~cache.has_groundtruth] != UNKNOWN):
        raise DataError(f"{path}: frames without ground truth have a non-UNKNOWN groundtruth mask")


def _read_npz(path: Path, fh: Any, wanted: set[str]) -> SequenceCache:
    fh.seek(0)
    with np.load(fh, allow_pickle=False) as npz:
        missing = [k for k in _NPZ_KEYS if k not in npz.files]
        if missing:
            raise DataError(f"{path}: NPZ cache lacks the arrays {', '.join(missing)}")
        meta_arr = npz["meta"]
        if meta_arr.dtype.kind != "U" or meta_arr.size != 1:
            raise DataError(f"{path}: NPZ 'meta' is not a JSON string")
        try:
            meta = json.loads(str(meta_arr.reshape(-1)[0]))
        except json.JSONDecodeError as exc:
            raise DataError(f"{path}: NPZ 'meta' is not valid JSON ({exc})") from None
        _meta_shapes(path, meta)  # reject non-cache archives before loading big arrays
        arrays = {k: npz[k] for k in ("index", "timestamps_s", "has_groundtruth", "poses")}
        for name in CACHE_FIELDS:
            arrays[name] = npz[name] if name in wanted else None
    return SequenceCache(meta=meta, **arrays)


def __getattr__(name: str) -> Any:
    """The protobuf message classes of the custom schemas, ``FrameInfo`` and
    ``FeatureMap``, built on first use (:mod:`rliac.formats._cache_mcap`)."""
    if name in ("FrameInfo", "FeatureMap"):
        from rliac.formats import _cache_mcap

        return getattr(_cache_mcap, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
