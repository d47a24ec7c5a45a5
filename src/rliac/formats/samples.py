"""Learning samples of one sequence: features and labels on a small R x R grid.

``results/<experiment>/samples/<sequence>.npz`` (reproducible compressed NPZ), made
from the sequence's cache by nearest-neighbour sampling of the feature maps and the
masks at the centres of an R x R grid (:func:`rliac.formats.grid.nearest_indices`;
the authors' R = 12 on RGB-D Scenes, 20-30 elsewhere)::

    frames        (N,) int64           1-based frame numbers
    features      (N, R*R, C) uint8    the C (39) colour features of each grid cell
    segmentation  (N, R*R) uint8       three-state label of the depth segmentation
                                       (255 salient, 0 not salient, 128 unknown)
    groundtruth   (N, R*R) uint8       evaluation mask (255 salient, 0 not, 128 unknown)
    meta          0-d str              JSON: sequence, role, grid, feature names

Cells are in row-major order.  The learner is trained on the cells labelled salient or
not salient by the segmentation (unknown cells dropped) and evaluated against the
ground truth.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from rliac.formats.frame_arrays import read_frame_arrays, write_frame_arrays
from rliac.formats.grid import nearest_indices

PathLike = str | os.PathLike[str]


@dataclass
class Samples:
    frames: np.ndarray  # (N,) int64
    features: np.ndarray  # (N, R*R, C) uint8
    segmentation: np.ndarray  # (N, R*R) uint8
    groundtruth: np.ndarray  # (N, R*R) uint8
    meta: dict[str, Any]

    def index_of(self, frame: int) -> int:
        """Row of the 1-based frame number ``frame``."""
        k = int(np.searchsorted(self.frames, frame))
        if k >= len(self.frames) or self.frames[k] != frame:
            raise KeyError(frame)
        return k


def to_grid(arrays: np.ndarray, grid: int) -> np.ndarray:
    """Sample ``(N, h, w, ...)`` maps at the centres of a ``grid`` x ``grid`` grid.

    Returns ``(N, grid * grid, ...)``.
    """
    n, h, w = arrays.shape[:3]
    rows, cols = nearest_indices(h, grid), nearest_indices(w, grid)
    out = arrays[:, rows][:, :, cols]
    return out.reshape(n, grid * grid, *arrays.shape[3:])


def write_samples(path: PathLike, s: Samples) -> None:
    write_frame_arrays(
        path,
        s.frames,
        {
            "features": s.features,
            "segmentation": s.segmentation,
            "groundtruth": s.groundtruth,
        },
        s.meta,
    )


def read_samples(path: PathLike) -> Samples:
    fa = read_frame_arrays(path, ["features", "segmentation", "groundtruth"])
    return Samples(
        frames=fa.frames,
        features=fa.arrays["features"],
        segmentation=fa.arrays["segmentation"],
        groundtruth=fa.arrays["groundtruth"],
        meta=fa.meta,
    )
