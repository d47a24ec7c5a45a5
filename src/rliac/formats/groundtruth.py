"""Ground truth written beside a synthetic dataset: object masks, poses, metadata.

The real RGB-D Scenes data has only bounding boxes; synthetic sequences also come
with exact per-pixel object masks and camera poses, kept in a separate tree so the
dataset tree itself keeps the original layout (:mod:`rliac.formats.frames`).

File format
-----------
::

    <gt_root>/<scene>/<sequence>/<sequence>_<i>_mask.png   object instance mask
    <gt_root>/<scene>/<sequence>_poses.txt                 camera poses (TUM)
    <gt_root>/<scene>/<sequence>_info.json                 metadata

* The mask of frame ``i`` (same index as the frame's RGB and depth files) is an
  8-bit single-channel PNG of the frame's size: 0 = not an object, ``k > 0`` =
  object instance ``k``.
* The poses file is a TUM trajectory (:mod:`rliac.formats.trajectory`) with one
  camera-to-world pose per frame.
* The info file is a JSON object (free-form metadata), written with sorted keys
  and an indent of 2.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from rliac.atomic import atomic_path, write_text
from rliac.errors import DataError
from rliac.formats.frames import _open_image

__all__ = [
    "info_path",
    "mask_path",
    "poses_path",
    "read_info",
    "read_mask",
    "write_info",
    "write_mask",
]

PathLike = str | os.PathLike[str]


def mask_path(gt_root: PathLike, scene: str, sequence: str, index: int) -> Path:
    """Path of the object mask of frame ``index`` of ``sequence``."""
    return Path(gt_root) / scene / sequence / f"{sequence}_{int(index)}_mask.png"


def poses_path(gt_root: PathLike, scene: str, sequence: str) -> Path:
    """Path of the TUM camera trajectory of ``sequence``."""
    return Path(gt_root) / scene / f"{sequence}_poses.txt"


def info_path(gt_root: PathLike, scene: str, sequence: str) -> Path:
    """Path of the JSON metadata of ``sequence``."""
    return Path(gt_root) / scene / f"{sequence}_info.json"


def write_mask(path: PathLike, mask: np.ndarray) -> None:
    """Write an object instance mask atomically as an 8-bit grayscale PNG.

    Parameters
    ----------
    path : path
        Destination ``.png``.
    mask : np.ndarray
        (H, W) uint8; 0 = no object, ``k > 0`` = instance ``k``.

    Raises
    ------
    ValueError
        If ``mask`` is not a 2-D uint8 array.
    """
    mask = np.asarray(mask)
    if mask.dtype != np.uint8 or mask.ndim != 2:
        raise ValueError(f"write_mask: expected (H, W) uint8, got {mask.shape} {mask.dtype}")
    image = Image.fromarray(np.ascontiguousarray(mask))
    with atomic_path(path) as tmp:
        image.save(tmp, format="PNG")


def read_mask(path: PathLike) -> np.ndarray:
    """Read an object instance mask.

    Returns
    -------
    np.ndarray
        (H, W) uint8; 0 = no object, ``k > 0`` = instance ``k``.

    Raises
    ------
    DataError
        If the file is missing, corrupt, or not an 8-bit single-channel image.
    """
    pixels, mode, rawmode = _open_image(path, "mask")
    if mode != "L":
        raise DataError(f"{path}: expected an 8-bit single-channel mask, found mode {rawmode}")
    return np.ascontiguousarray(pixels, dtype=np.uint8)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    raise TypeError(f"write_info: {type(value).__name__} is not JSON serialisable: {value!r}")


def write_info(path: PathLike, info: dict[str, Any]) -> None:
    """Write sequence metadata atomically as JSON (sorted keys, indent 2).

    NumPy scalars and arrays are converted to plain numbers and lists, paths to
    strings.

    Raises
    ------
    TypeError
        If ``info`` is not a dict or holds a value JSON cannot represent.
    ValueError
        If ``info`` holds NaN or infinity (not valid JSON).
    """
    if not isinstance(info, dict):
        raise TypeError(f"write_info: expected a dict, got {type(info).__name__}")
    text = json.dumps(info, sort_keys=True, indent=2, allow_nan=False, default=_json_default)
    write_text(path, text + "\n")


def read_info(path: PathLike) -> dict[str, Any]:
    """Read sequence metadata.

    Returns
    -------
    dict
        The JSON object.

    Raises
    ------
    DataError
        If the file is missing, not valid JSON, or does not hold a JSON object.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataError(f"{path}: info file does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read info file ({exc})") from None
    try:
        info = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"{path}: invalid JSON at line {exc.lineno}: {exc.msg}") from None
    if not isinstance(info, dict):
        raise DataError(f"{path}: expected a JSON object, found {type(info).__name__}")
    return info
