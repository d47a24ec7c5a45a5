"""Split a sequence into regions from the robot's ground-plane poses.

The paper divides each sequence into 5-6 regions "based on their (x, y, theta)
positions" and holds 10 frames per region out as the evaluation set.  Here the
regions are a k-means clustering (scikit-learn, fixed ``random_state``) of the
frames' ground-plane poses embedded as ``(x, y, r cos theta, r sin theta)``, where
``r = heading_weight_m`` says how many metres a full turn of heading is worth; so two
frames at the same place looking in opposite directions fall in different regions.
Clusters are renumbered in the order the trajectory first enters them.

In every region, ``eval_frames`` frames spread evenly over the region's frames (in
frame order) form the evaluation set; the rest are the training frames.  A region with
too few frames for both is refused with a clear message.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from sklearn.cluster import KMeans

from rliac.errors import DataError
from rliac.formats.grid import nearest_indices
from rliac.formats.regions import RegionTable


@dataclass(frozen=True)
class RegionParams:
    """How sequences are split into regions."""

    per_room: int = 6  # regions per room sequence (the paper: 5-6)
    per_corridor: int = 4  # regions per corridor sequence
    eval_frames: int = 10  # held-out frames per region (the paper: 10)
    min_train_frames: int = 3  # a region needs at least this many training frames
    heading_weight_m: float = 0.75  # metres a full turn of heading counts for
    seed: int = 0  # k-means initialisation

    @classmethod
    def from_config(cls, d: Mapping[str, Any] | None) -> RegionParams:
        """Parameters from the ``regions`` configuration section (same key names).

        Missing keys take the schema's defaults (:func:`rliac.config.section_values`);
        ``None`` gives all of them.  An unknown key or a bad value raises a
        :class:`~rliac.errors.ConfigError` naming it (``regions.<key>``).
        """
        from rliac.config import section_values

        return cls(**section_values("regions", d))


def _embed(xytheta: np.ndarray, heading_weight_m: float) -> np.ndarray:
    x, y, th = xytheta[:, 0], xytheta[:, 1], xytheta[:, 2]
    return np.column_stack([x, y, heading_weight_m * np.cos(th), heading_weight_m * np.sin(th)])


def cluster_poses(xytheta: np.ndarray, k: int, *, heading_weight_m: float, seed: int) -> np.ndarray:
    """Region label per frame, ``(N,) int64`` in ``0..k-1``, numbered by first visit."""
    n = len(xytheta)
    if k < 1:
        raise ValueError("k must be >= 1")
    if n < k:
        raise DataError(f"cannot split {n} frames into {k} regions")
    if k == 1:
        return np.zeros(n, np.int64)
    km = KMeans(n_clusters=k, n_init=10, random_state=seed)
    raw = km.fit_predict(_embed(np.asarray(xytheta, float), heading_weight_m))
    order: list[int] = []
    for label in raw:
        if label not in order:
            order.append(int(label))
    if len(order) < k:
        raise DataError(f"only {len(order)} distinct regions found among {n} frames (k={k})")
    remap = {old: new for new, old in enumerate(order)}
    return np.array([remap[int(v)] for v in raw], np.int64)


def split_regions(
    sequence: str,
    frames: np.ndarray,
    xytheta: np.ndarray,
    k: int,
    params: RegionParams,
) -> RegionTable:
    """Assign every frame to a region and a role, and compute the region centroids.

    Parameters
    ----------
    sequence : name of the sequence (a column of the tables).
    frames : (N,) int, the 1-based frame numbers.
    xytheta : (N, 3) float64, ground-plane poses (x_m, y_m, theta_rad).
    k : number of regions.
    """
    frames = np.asarray(frames, np.int64)
    xytheta = np.asarray(xytheta, np.float64)
    if xytheta.shape != (len(frames), 3):
        raise ValueError(f"xytheta must be ({len(frames)}, 3), got {xytheta.shape}")
    labels = cluster_poses(xytheta, k, heading_weight_m=params.heading_weight_m, seed=params.seed)
    role = np.full(len(frames), "train", dtype=object)
    rows = []
    for r in range(k):
        idx = np.flatnonzero(labels == r)
        n_eval = params.eval_frames
        if len(idx) < n_eval + params.min_train_frames:
            raise DataError(
                f"{sequence}: region {r} has {len(idx)} frames, fewer than "
                f"regions.eval_frames ({n_eval}) + regions.min_train_frames "
                f"({params.min_train_frames}); use fewer regions or more frames"
            )
        # spread evenly over the region's frames: the one nearest to the centre of each
        # of n_eval equal parts (the sampling of the feature grid)
        role[idx[nearest_indices(len(idx), n_eval)]] = "eval"
        th = xytheta[idx, 2]
        rows.append(
            {
                "sequence": sequence,
                "region": r,
                "x_m": float(xytheta[idx, 0].mean()),
                "y_m": float(xytheta[idx, 1].mean()),
                "theta_rad": float(np.arctan2(np.sin(th).mean(), np.cos(th).mean())),
                "frames": len(idx),
                "train_frames": int((role[idx] == "train").sum()),
                "eval_frames": int((role[idx] == "eval").sum()),
            }
        )
    table = pd.DataFrame(
        {"sequence": sequence, "frame": frames, "region": labels, "role": role.astype(str)}
    )
    return RegionTable(frames=table, centroids=pd.DataFrame(rows))
