"""Per-sequence stacks of per-frame arrays (masks, features) as compressed NPZ.

The segmentation, feature and ground-truth rules each write one file per sequence::

    frames   (N,) int64      1-based frame numbers, increasing
    <name>   (N, ...) array  one array per frame, stacked (e.g. masks (N, h, w) uint8)
    meta     0-d str         JSON object describing the content (kind, encoding, params)

A file holds exactly the frames of its sequence, in frame order.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rliac.atomic import atomic_path
from rliac.errors import DataError
from rliac.formats.npz import savez_compressed

PathLike = str | os.PathLike[str]


@dataclass
class FrameArrays:
    frames: np.ndarray  # (N,) int64
    arrays: dict[str, np.ndarray]  # name -> (N, ...) array
    meta: dict[str, Any]

    def __len__(self) -> int:
        return len(self.frames)


def write_frame_arrays(
    path: PathLike, frames: np.ndarray, arrays: dict[str, np.ndarray], meta: dict[str, Any]
) -> None:
    """Write ``arrays`` (each ``(N, ...)``) for ``frames`` ``(N,)`` atomically."""
    frames = np.asarray(frames, np.int64)
    if frames.ndim != 1 or (len(frames) > 1 and np.any(np.diff(frames) <= 0)):
        raise ValueError("frames must be a 1-D increasing array")
    for name, arr in arrays.items():
        if name in ("frames", "meta"):
            raise ValueError(f"array name {name!r} is reserved")
        if len(arr) != len(frames):
            raise ValueError(f"{name}: {len(arr)} entries for {len(frames)} frames")
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        savez_compressed(
            fh, frames=frames, meta=np.array(json.dumps(meta, sort_keys=True)), **arrays
        )


def read_frame_arrays(path: PathLike, names: list[str] | None = None) -> FrameArrays:
    """Read a file written by :func:`write_frame_arrays`.

    :class:`DataError` naming the file if it is missing, truncated or lacks an array.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            keys = [k for k in z.files if k not in ("frames", "meta")]
            wanted = keys if names is None else names
            missing = [k for k in ["frames", "meta", *wanted] if k not in z.files]
            if missing:
                raise DataError(f"{path}: missing array(s) {', '.join(missing)}")
            frames = z["frames"]
            meta = json.loads(str(z["meta"]))
            arrays = {k: z[k] for k in wanted}
    except FileNotFoundError:
        raise DataError(f"file not found: {path}") from None
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise DataError(f"{path}: unreadable or truncated array file ({exc})") from None
    for k, a in arrays.items():
        if len(a) != len(frames):
            raise DataError(f"{path}: array {k} has {len(a)} entries for {len(frames)} frames")
    return FrameArrays(frames=frames, arrays=arrays, meta=meta)
