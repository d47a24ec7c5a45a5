"""Odometry steps: the outcome of every step of one sequence's odometry, as JSON.

``results/<experiment>/perception/poses/<sequence>_steps.json``, beside the trajectory
(:mod:`rliac.formats.trajectory`) it describes.

File format
-----------
A UTF-8 JSON object (indent 1, a final newline) with, in this order:

``sequence``
    the sequence name;
``counts``
    ``{"ok": n, "recovered": n, "failed": n}``, the steps of each status;
``status``
    the outcome of step ``k`` (the pose of frame ``k + 1`` from frame ``k``'s side),
    ``"ok"``, ``"recovered"`` or ``"failed"``, N-1 values for N frames;
``fitness``, ``inlier_rmse_m``, ``intensity_residual``
    the step's fitness (fraction of agreeing depth pixels), inlier RMSE (m) and
    intensity residual (:class:`rliac.perception.odometry.OdometryResult`), rounded to
    6 decimals, ``NaN`` where Open3D raised; N-1 values each.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rliac.atomic import write_text
from rliac.errors import DataError

__all__ = ["STATUSES", "OdometrySteps", "read_odometry_steps", "write_odometry_steps"]

PathLike = str | os.PathLike[str]

STATUSES = ("ok", "recovered", "failed")
"""Outcomes of an odometry step, in the order of the ``counts`` object."""

_MEASURES = ("fitness", "inlier_rmse_m", "intensity_residual")


@dataclass(frozen=True)
class OdometrySteps:
    """The steps of one sequence's odometry.

    Attributes
    ----------
    sequence : str
    status : tuple of str
        (N-1,) one of :data:`STATUSES` per step.
    fitness, inlier_rmse_m, intensity_residual : ndarray, (N-1,) float64
        The measures of each step (see the module docstring).
    """

    sequence: str
    status: tuple[str, ...]
    fitness: np.ndarray
    inlier_rmse_m: np.ndarray
    intensity_residual: np.ndarray

    @property
    def counts(self) -> dict[str, int]:
        """Steps of each status, ``{"ok": n, "recovered": n, "failed": n}``."""
        return {s: self.status.count(s) for s in STATUSES}

    @property
    def n_failed(self) -> int:
        return self.status.count("failed")

    @property
    def n_recovered(self) -> int:
        return self.status.count("recovered")


def write_odometry_steps(path: PathLike, steps: OdometrySteps) -> None:
    """Write ``steps`` atomically in the format of the module docstring."""
    record = {
        "sequence": steps.sequence,
        "counts": steps.counts,
        "status": list(steps.status),
        **{k: [round(float(v), 6) for v in getattr(steps, k)] for k in _MEASURES},
    }
    write_text(path, json.dumps(record, indent=1) + "\n")


def read_odometry_steps(path: PathLike) -> OdometrySteps:
    """Read a file written by :func:`write_odometry_steps`.

    Raises
    ------
    DataError
        If the file is missing or not JSON, lacks a key, has an unknown status, lists
        of different lengths, or counts that disagree with the statuses (naming the
        file).
    """
    try:
        record = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataError(f"{path}: odometry steps file does not exist") from None
    except (OSError, ValueError) as exc:
        raise DataError(f"{path}: not a JSON file ({exc})") from None
    if not isinstance(record, dict):
        raise DataError(f"{path}: expected a JSON object of odometry steps")
    missing = [k for k in ("sequence", "counts", "status", *_MEASURES) if k not in record]
    if missing:
        raise DataError(f"{path}: odometry steps lack {', '.join(missing)}")
    status = record["status"]
    if not isinstance(status, list) or any(s not in STATUSES for s in status):
        raise DataError(f"{path}: 'status' must be a list of {', '.join(STATUSES)}")
    measures = {}
    for k in _MEASURES:
        values = record[k]
        if (
            not isinstance(values, list)
            or len(values) != len(status)
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
        ):
            raise DataError(f"{path}: '{k}' must be a list of {len(status)} numbers")
        measures[k] = np.array(values, dtype=np.float64)
    steps = OdometrySteps(str(record["sequence"]), tuple(status), **measures)
    if record["counts"] != steps.counts:
        raise DataError(
            f"{path}: counts {record['counts']} disagree with the statuses ({steps.counts})"
        )
    return steps
