"""Camera trajectories in the TUM RGB-D text format.

File format
-----------
A UTF-8 text file with one pose per line::

    # timestamp tx ty tz qx qy qz qw
    1.000000000 0.1 0.2 1.5 0.0 0.0 0.0 1.0

* fields are separated by whitespace;
* ``timestamp`` is in seconds;
* ``tx ty tz`` is the position of the camera centre in the world frame, in metres;
* ``qx qy qz qw`` is the unit quaternion (scalar *last*) of the camera's orientation
  in the world frame;
* together they give the camera-to-world transform ``x_world = R @ x_cam + t``;
* lines starting with ``#`` and blank lines are ignored.

Values are written with Python's shortest round-trip representation, so a number
read back is bit-identical to the one written.  Quaternions are written with
``qw >= 0``; quaternions read that are not of unit norm are normalised.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from rliac.atomic import write_text
from rliac.errors import DataError

__all__ = ["poses_to_tum_rows", "read_tum", "tum_rows_to_poses", "write_tum"]

HEADER = "# timestamp tx ty tz qx qy qz qw"

PathLike = str | os.PathLike[str]

_ROTATION_TOL = 1e-6


def poses_to_tum_rows(poses: np.ndarray) -> np.ndarray:
    """Convert rigid transforms to TUM rows.

    Parameters
    ----------
    poses : np.ndarray
        (N, 4, 4) float64 camera-to-world transforms with orthonormal rotations
        (det +1) and last row ``[0, 0, 0, 1]``.

    Returns
    -------
    np.ndarray
        (N, 7) float64 rows ``tx ty tz qx qy qz qw`` with ``qw >= 0``.

    Raises
    ------
    ValueError
        If ``poses`` has the wrong shape, is not finite or is not rigid.
    """
    poses = np.asarray(poses, dtype=np.float64)
    if poses.ndim != 3 or poses.shape[1:] != (4, 4):
        raise ValueError(f"poses must have shape (N, 4, 4), got {poses.shape}")
    if not np.all(np.isfinite(poses)):
        raise ValueError("poses contain non-finite values")
    if len(poses) == 0:
        return np.zeros((0, 7), dtype=np.float64)
    bottom = np.broadcast_to(np.array([0.0, 0.0, 0.0, 1.0]), (len(poses), 4))
    if not np.allclose(poses[:, 3, :], bottom, rtol=0.0, atol=_ROTATION_TOL):
        raise ValueError("poses must have last row [0, 0, 0, 1]")
    rotations = poses[:, :3, :3]
    gram = np.einsum("nji,njk->nik", rotations, rotations)
    bad = np.flatnonzero(
        (np.abs(gram - np.eye(3)).max(axis=(1, 2)) > _ROTATION_TOL)
        | (np.linalg.det(rotations) <= 0)
    )
    if bad.size:
        raise ValueError(f"pose {bad[0]} does not have a proper rotation (R^T R != I or det <= 0)")
    from scipy.spatial.transform import Rotation  # here: the cache's readers need none of it

    quat_xyzw = Rotation.from_matrix(rotations).as_quat(canonical=True)
    return np.concatenate([poses[:, :3, 3], quat_xyzw], axis=1)


def tum_rows_to_poses(rows: np.ndarray) -> np.ndarray:
    """Convert TUM rows to rigid transforms.

    Parameters
    ----------
    rows : np.ndarray
        (N, 7) rows ``tx ty tz qx qy qz qw``; quaternions are normalised.

    Returns
    -------
    np.ndarray
        (N, 4, 4) float64 camera-to-world transforms.

    Raises
    ------
    ValueError
        If ``rows`` has the wrong shape or a quaternion has zero norm.
    """
    rows = np.asarray(rows, dtype=np.float64)
    if rows.ndim != 2 or rows.shape[1] != 7:
        raise ValueError(f"TUM rows must have shape (N, 7), got {rows.shape}")
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    if len(rows) == 0:
        return poses
    norms = np.linalg.norm(rows[:, 3:], axis=1)
    if np.any(~(norms > 1e-12)):
        raise ValueError(f"quaternion {int(np.flatnonzero(~(norms > 1e-12))[0])} has zero norm")
    from scipy.spatial.transform import Rotation

    poses[:, :3, :3] = Rotation.from_quat(rows[:, 3:] / norms[:, None]).as_matrix()
    poses[:, :3, 3] = rows[:, :3]
    return poses


def write_tum(path: PathLike, timestamps_s: np.ndarray, poses: np.ndarray) -> None:
    """Write a trajectory atomically.

    Parameters
    ----------
    path : path
        Destination text file.
    timestamps_s : np.ndarray
        (N,) float64 timestamps in seconds.
    poses : np.ndarray
        (N, 4, 4) float64 camera-to-world transforms (translations in metres).

    Raises
    ------
    ValueError
        If the shapes disagree, values are not finite or a pose is not rigid.
    """
    timestamps_s = np.asarray(timestamps_s, dtype=np.float64)
    if timestamps_s.ndim != 1:
        raise ValueError(f"timestamps_s must have shape (N,), got {timestamps_s.shape}")
    if not np.all(np.isfinite(timestamps_s)):
        raise ValueError("timestamps_s contain non-finite values")
    rows = poses_to_tum_rows(poses)
    if len(rows) != len(timestamps_s):
        raise ValueError(f"{len(timestamps_s)} timestamps but {len(rows)} poses")
    lines = [HEADER]
    for t, row in zip(timestamps_s, rows, strict=True):
        lines.append(" ".join(repr(float(v)) for v in (t, *row)))
    write_text(path, "\n".join(lines) + "\n")


def read_tum(path: PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a trajectory.

    Parameters
    ----------
    path : path
        TUM trajectory file.

    Returns
    -------
    timestamps_s : np.ndarray
        (N,) float64 seconds, in file order.
    poses : np.ndarray
        (N, 4, 4) float64 camera-to-world transforms (translations in metres).

    Raises
    ------
    DataError
        If the file is missing or unreadable, or a line does not hold eight finite
        numbers with a non-zero quaternion (the message gives file and line number).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataError(f"{path}: trajectory file does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read trajectory ({exc})") from None
    timestamps: list[float] = []
    rows: list[list[float]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        fields = stripped.split()
        if len(fields) != 8:
            raise DataError(
                f"{path}:{lineno}: expected 8 fields 'timestamp tx ty tz qx qy qz qw', "
                f"found {len(fields)}"
            )
        try:
            values = [float(f) for f in fields]
        except ValueError:
            raise DataError(f"{path}:{lineno}: not a number in {stripped!r}") from None
        if not all(np.isfinite(values)):
            raise DataError(f"{path}:{lineno}: non-finite value in {stripped!r}")
        if np.linalg.norm(values[4:]) <= 1e-12:
            raise DataError(f"{path}:{lineno}: quaternion has zero norm")
        timestamps.append(values[0])
        rows.append(values[1:])
    timestamps_s = np.array(timestamps, dtype=np.float64)
    poses = tum_rows_to_poses(np.array(rows, dtype=np.float64).reshape(-1, 7))
    return timestamps_s, poses
