"""The pixel grid that a frame's feature maps and masks share, and how arrays reach it.

Every per-pixel product of a frame lies on one grid, :class:`FeatureGrid`: the colour
features (:mod:`rliac.perception.features`), the three-state segmentation
(:mod:`rliac.perception.segmentation`) and the evaluation masks
(:mod:`rliac.perception.evaluation_masks`).  The grid is ``width`` pixels wide (the
configuration key ``features.width``) and as high as keeps the image's aspect, rounded
half up and at least one row: a 640x480 frame on the default 320-pixel grid is 320x240.

Arrays are brought onto a grid by nearest-neighbour sampling at pixel centres
(:func:`nearest_indices`): output index ``i`` of ``n_out`` reads input index
``floor((i + 0.5) * n_in / n_out)``, the input pixel that contains the output pixel's
centre, in exact integer arithmetic.  The same rule samples the learning grid of
:mod:`rliac.formats.samples` and the segmentation's coarser processing grid.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["FeatureGrid", "grid_shape", "nearest_indices"]


def nearest_indices(n_in: int, n_out: int) -> np.ndarray:
    """Input index of each of ``n_out`` output pixels: nearest neighbour at pixel centres.

    Output pixel ``i`` has its centre at input coordinate ``(i + 0.5) * n_in / n_out``
    (in pixel-corner units) and reads input pixel ``floor((i + 0.5) * n_in / n_out)``.

    Parameters
    ----------
    n_in : int
        Length of the input axis, >= 1.
    n_out : int
        Length of the output axis, >= 0.

    Returns
    -------
    np.ndarray
        ``(n_out,) int64``, values in ``[0, n_in)``, non-decreasing.

    >>> nearest_indices(640, 4).tolist()
    [80, 240, 400, 560]
    >>> nearest_indices(2, 4).tolist()
    [0, 0, 1, 1]
    """
    n_in, n_out = int(n_in), int(n_out)
    if n_in < 1 or n_out < 0:
        raise ValueError(f"nearest_indices: need n_in >= 1 and n_out >= 0, got {n_in}, {n_out}")
    i = np.arange(n_out, dtype=np.int64)
    return np.minimum(((2 * i + 1) * n_in) // (2 * n_out), n_in - 1)


def grid_shape(height: int, width: int, grid_width: int) -> tuple[int, int]:
    """``(h, w)`` of a ``grid_width``-wide grid over a ``height`` x ``width`` image.

    ``w = grid_width`` and ``h = max(1, round_half_up(height * w / width))``, in integers
    (480x640 at 320 gives 240x320; 3x640 at 320 gives 2x320).
    """
    w = int(grid_width)
    return max(1, (2 * int(height) * w + int(width)) // (2 * int(width))), w


def _positive_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class FeatureGrid:
    """The grid of a frame's feature maps, segmentation and evaluation masks.

    Parameters
    ----------
    width : int
        Width of the grid in pixels (``features.width``); the height follows the
        image's aspect (:meth:`shape`).

    >>> grid = FeatureGrid(320)
    >>> grid.shape(480, 640)
    (240, 320)
    >>> rows, cols = grid.nearest_indices(480, 640)
    >>> rows[:3].tolist(), cols[:3].tolist()
    ([1, 3, 5], [1, 3, 5])
    """

    width: int = 320

    def __post_init__(self) -> None:
        object.__setattr__(self, "width", _positive_int("grid width", self.width))

    @classmethod
    def from_config(cls, features: Mapping[str, Any]) -> FeatureGrid:
        """The grid of the ``features`` section of the configuration (its ``width``)."""
        return cls(int(features["width"]))

    def shape(self, height: int, width: int) -> tuple[int, int]:
        """``(h, w)`` of the grid over a ``height`` x ``width`` image (:func:`grid_shape`).

        Raises
        ------
        ValueError
            If ``height`` or ``width`` is not a positive integer.
        """
        height = _positive_int("image height", height)
        width = _positive_int("image width", width)
        return grid_shape(height, width, self.width)

    def nearest_indices(self, height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``(h,)`` and columns ``(w,)`` (int64) of a ``height`` x ``width`` image
        that the grid's pixels sample: ``image[rows[:, None], cols[None, :]]`` is the
        image on the grid, ``(h, w) = shape(height, width)``."""
        h, w = self.shape(height, width)
        return nearest_indices(height, h), nearest_indices(width, w)
