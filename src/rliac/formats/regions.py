"""Region tables: which region each frame belongs to, and whether it is held out.

Two tab-separated files per sequence, written by the ``regions`` rule:

``<sequence>_regions.tsv`` -- one row per frame::

    sequence  frame  region  role
    room1_1   1      0       train
    room1_1   2      0       eval

``frame`` is the 1-based frame number of the RGB-D Scenes layout, ``region`` the
region number within the sequence (0, 1, ...; numbered in the order the trajectory
first enters them), ``role`` is ``train`` (frames the robot may learn from) or
``eval`` (held out: the evaluation set, never used for learning).

``<sequence>_centroids.tsv`` -- one row per region::

    sequence  region  x_m  y_m  theta_rad  frames  train_frames  eval_frames

the region's centroid on the ground plane (mean position, circular mean heading) in the
sequence's ground-plane frame (:mod:`rliac.formats.ground_poses`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import pandas as pd

from rliac.errors import DataError
from rliac.formats.tsv import read_tsv, write_tsv

FRAME_COLUMNS = ["sequence", "frame", "region", "role"]
CENTROID_COLUMNS = [
    "sequence",
    "region",
    "x_m",
    "y_m",
    "theta_rad",
    "frames",
    "train_frames",
    "eval_frames",
]
ROLES = ("train", "eval")

PathLike = str | os.PathLike[str]


@dataclass
class RegionTable:
    """Frames -> regions of one sequence, and the regions' centroids."""

    frames: pd.DataFrame  # FRAME_COLUMNS
    centroids: pd.DataFrame  # CENTROID_COLUMNS

    def train_frames(self, region: int) -> list[int]:
        return self._frames(region, "train")

    def eval_frames(self, region: int) -> list[int]:
        return self._frames(region, "eval")

    def _frames(self, region: int, role: str) -> list[int]:
        """The frames of ``region`` with ``role``, in table order (on the columns' arrays:
        a simulation asks for every region's)."""
        f = self.frames
        keep = (f["region"].to_numpy() == region) & (f["role"].to_numpy() == role)
        return f["frame"].to_numpy()[keep].tolist()


def write_regions(frames_path: PathLike, centroids_path: PathLike, table: RegionTable) -> None:
    """Write both tables atomically."""
    write_tsv(table.frames[FRAME_COLUMNS], frames_path)
    write_tsv(table.centroids[CENTROID_COLUMNS], centroids_path)


def read_regions(frames_path: PathLike, centroids_path: PathLike) -> RegionTable:
    """Read a region table; :class:`DataError` naming the file if it is malformed."""
    frames = read_tsv(frames_path, FRAME_COLUMNS, "region table")[FRAME_COLUMNS]
    bad = ~frames.role.isin(ROLES)
    if bad.any():
        line = int(bad.to_numpy().nonzero()[0][0]) + 2
        raise DataError(f"{frames_path}:{line}: role must be one of {ROLES}")
    centroids = read_tsv(centroids_path, CENTROID_COLUMNS, "region table")[CENTROID_COLUMNS]
    unknown = set(frames.region) - set(centroids.region)
    if unknown:
        raise DataError(
            f"{frames_path}: regions {sorted(unknown)} have no centroid in {centroids_path}"
        )
    return RegionTable(frames=frames.reset_index(drop=True), centroids=centroids)
