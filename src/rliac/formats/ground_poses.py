"""The robot's poses on the ground plane, one per frame, as a tab-separated table.

File format
-----------
A UTF-8 text file, a header line and one line per frame, fields separated by one tab::

    frame	timestamp_s	x_m	y_m	theta_rad
    1	0.0	0.0	0.0	0.0
    2	0.2	0.0412	-0.0021	0.0187

``frame``
    the 1-based frame number of the RGB-D Scenes layout (:mod:`rliac.formats.frames`),
    strictly increasing down the file;
``timestamp_s``
    the frame's time (s), as in the sequence's TUM trajectory;
``x_m, y_m``
    the camera centre on the ground plane (m);
``theta_rad``
    the heading of the camera's optical axis on the plane (rad, counter-clockwise
    from x seen from above, in [-pi, pi)).

The ground frame is the sequence's own (z up, origin below the first camera, x along
its heading; :func:`rliac.perception.odometry.ground_plane_poses`).  Floats are written
with Python's shortest round-trip representation, so values read back are
bit-identical.  Blank lines are not allowed; there are no comments.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rliac.atomic import write_text
from rliac.errors import DataError

__all__ = ["COLUMNS", "HEADER", "GroundPoses", "read_ground_poses", "write_ground_poses"]

COLUMNS = ("frame", "timestamp_s", "x_m", "y_m", "theta_rad")
HEADER = "\t".join(COLUMNS)

PathLike = str | os.PathLike[str]


@dataclass(frozen=True, eq=False)
class GroundPoses:
    """The content of a ground-pose table.

    Attributes
    ----------
    frame : np.ndarray
        (N,) int64 1-based frame numbers, strictly increasing.
    timestamp_s : np.ndarray
        (N,) float64 seconds.
    xy_theta : np.ndarray
        (N, 3) float64 ``(x_m, y_m, theta_rad)``.
    """

    frame: np.ndarray
    timestamp_s: np.ndarray
    xy_theta: np.ndarray

    def __len__(self) -> int:
        return len(self.frame)


def write_ground_poses(
    path: PathLike, frame: np.ndarray, timestamp_s: np.ndarray, xy_theta: np.ndarray
) -> None:
    """Write a ground-pose table atomically.

    Parameters
    ----------
    path : path
        Destination ``.tsv``.
    frame : np.ndarray
        (N,) integer 1-based frame numbers, strictly increasing.
    timestamp_s : np.ndarray
        (N,) float seconds.
    xy_theta : np.ndarray
        (N, 3) float ``(x_m, y_m, theta_rad)``.

    Raises
    ------
    ValueError
        If the shapes disagree, values are not finite, or frames are not positive
        integers in strictly increasing order.
    """
    frame_arr = np.asarray(frame)
    ts = np.asarray(timestamp_s, dtype=np.float64)
    xyt = np.asarray(xy_theta, dtype=np.float64)
    if frame_arr.ndim != 1:
        raise ValueError(f"frame must have shape (N,), got {frame_arr.shape}")
    n = len(frame_arr)
    if frame_arr.dtype.kind not in "iu" and not (
        frame_arr.dtype.kind == "f"
        and np.all(np.isfinite(frame_arr))
        and np.all(frame_arr == np.round(frame_arr))
    ):
        raise ValueError(f"frame numbers must be integers, got dtype {frame_arr.dtype}")
    frame_arr = frame_arr.astype(np.int64)
    if ts.shape != (n,):
        raise ValueError(f"timestamp_s must have shape ({n},), got {ts.shape}")
    if xyt.shape != (n, 3):
        raise ValueError(f"xy_theta must have shape ({n}, 3), got {xyt.shape}")
    if not (np.all(np.isfinite(ts)) and np.all(np.isfinite(xyt))):
        raise ValueError("timestamp_s and xy_theta must be finite")
    if n and (frame_arr.min() < 1 or np.any(np.diff(frame_arr) <= 0)):
        raise ValueError("frame numbers must be >= 1 and strictly increasing")
    lines = [HEADER]
    for f, t, (x, y, th) in zip(frame_arr, ts, xyt, strict=True):
        lines.append(f"{int(f)}\t{float(t)!r}\t{float(x)!r}\t{float(y)!r}\t{float(th)!r}")
    write_text(path, "\n".join(lines) + "\n")


def read_ground_poses(path: PathLike) -> GroundPoses:
    """Read a ground-pose table.

    Raises
    ------
    DataError
        If the file is missing or unreadable, the header is not :data:`HEADER`, or a
        line does not hold an integer frame and four finite numbers, or frames are
        not strictly increasing (the message names the file and line number).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataError(f"{path}: ground-pose table does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read ground-pose table ({exc})") from None
    lines = text.splitlines()
    if not lines or lines[0].rstrip("\r") != HEADER:
        found = lines[0][:80] if lines else "an empty file"
        raise DataError(f"{path}:1: expected the header {HEADER!r}, found {found!r}")
    frames: list[int] = []
    values: list[list[float]] = []
    for lineno, line in enumerate(lines[1:], start=2):
        fields = line.rstrip("\r").split("\t")
        if len(fields) != len(COLUMNS):
            raise DataError(
                f"{path}:{lineno}: expected {len(COLUMNS)} tab-separated fields "
                f"({', '.join(COLUMNS)}), found {len(fields)}"
            )
        try:
            f = int(fields[0])
        except ValueError:
            raise DataError(f"{path}:{lineno}: frame {fields[0]!r} is not an integer") from None
        try:
            row = [float(v) for v in fields[1:]]
        except ValueError:
            raise DataError(f"{path}:{lineno}: not a number in {line!r}") from None
        if not all(math.isfinite(v) for v in row):
            raise DataError(f"{path}:{lineno}: non-finite value in {line!r}")
        if f < 1 or (frames and f <= frames[-1]):
            raise DataError(
                f"{path}:{lineno}: frame {f} must be >= 1 and greater than the previous line's"
            )
        frames.append(f)
        values.append(row)
    arr = np.array(values, dtype=np.float64).reshape(-1, 4)
    return GroundPoses(
        frame=np.array(frames, dtype=np.int64),
        timestamp_s=arr[:, 0].copy(),
        xy_theta=arr[:, 1:].copy(),
    )
