"""Ground-truth masks for evaluating saliency, and precision / recall of masks.

Masks use the encoding of :mod:`rliac.formats.cache`: :data:`SALIENT` = 255,
:data:`NOT_SALIENT` = 0 and :data:`UNKNOWN` = 128.  In a *ground truth*, UNKNOWN
means "not evaluated": such pixels are ignored by :func:`precision_recall`.

Two sources of ground truth:

* **Synthetic data** has exact instance masks (:mod:`rliac.formats.groundtruth`);
  :func:`groundtruth_from_instance_mask` turns them into a two-state mask where every
  pixel is evaluated.
* **Real data** (UW RGB-D Scenes v1) has only bounding boxes.  The paper's authors
  cropped object masks by hand on 10 frames per region; these hand-made masks are not
  available, so :func:`groundtruth_from_boxes` makes an *automatic approximation*:
  inside each box, the pixels standing above the fitted support plane.

All resizing is nearest neighbour sampled at pixel centres
(:func:`rliac.formats.grid.nearest_indices`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from rliac.atomic import write_text
from rliac.formats.cache import NOT_SALIENT, SALIENT, UNKNOWN
from rliac.formats.frames import Box, Intrinsics
from rliac.formats.grid import nearest_indices
from rliac.perception.segmentation import (
    KIND_WALL,
    SegmentationParams,
    _back_project,
    _check_inputs,
    _cluster_kernel,
    segment_with_planes,
)

__all__ = [
    "QC_COLUMNS",
    "accumulate",
    "groundtruth_from_boxes",
    "groundtruth_from_instance_mask",
    "precision_recall",
    "write_qc_table",
]

QC_COLUMNS = (
    "sequence",
    "frames",
    "salient_precision",
    "salient_recall",
    "not_salient_precision",
    "not_salient_recall",
    "salient_fraction",
    "not_salient_fraction",
    "unknown_fraction",
)
"""Leading columns of the QC table, in order (further keys of the rows follow, sorted)."""


def _check_shape(out_shape: Any) -> tuple[int, int]:
    try:
        h, w = (int(v) for v in out_shape)
    except (TypeError, ValueError):
        raise ValueError(f"out_shape: expected (h, w), got {out_shape!r}") from None
    if h <= 0 or w <= 0:
        raise ValueError(f"out_shape: expected positive (h, w), got {out_shape!r}")
    return h, w


def groundtruth_from_instance_mask(
    instance_mask: np.ndarray, out_shape: tuple[int, int]
) -> np.ndarray:
    """Exact two-state ground truth from an object instance mask.

    Parameters
    ----------
    instance_mask : ndarray, (H, W) uint8
        0 = no object, ``k > 0`` = object instance ``k``.
    out_shape : (h, w)
        Output resolution; output pixel ``(i, j)`` reads input pixel
        ``(floor((i + 0.5) H / h), floor((j + 0.5) W / w))``.

    Returns
    -------
    ndarray, (h, w) uint8
        :data:`SALIENT` (255) on objects, :data:`NOT_SALIENT` (0) elsewhere: every pixel
        is evaluated.

    Raises
    ------
    ValueError
        If ``instance_mask`` is not a 2-D uint8 array or ``out_shape`` is not positive.
    """
    if not isinstance(instance_mask, np.ndarray) or instance_mask.ndim != 2:
        raise ValueError(
            "instance_mask: expected a 2-D (H, W) array, got "
            f"{getattr(instance_mask, 'shape', type(instance_mask).__name__)}"
        )
    if instance_mask.dtype != np.uint8:
        raise ValueError(f"instance_mask: expected uint8, got dtype {instance_mask.dtype}")
    h, w = _check_shape(out_shape)
    big_h, big_w = instance_mask.shape
    sampled = instance_mask[nearest_indices(big_h, h)[:, None], nearest_indices(big_w, w)[None, :]]
    return np.where(sampled > 0, SALIENT, NOT_SALIENT).astype(np.uint8)


def groundtruth_from_boxes(
    depth_mm: np.ndarray,
    boxes: Sequence[Box],
    intrinsics: Intrinsics,
    params: SegmentationParams | None,
    out_shape: tuple[int, int],
    *,
    seed: int = 0,
    min_height_m: float = 0.015,
) -> np.ndarray:
    """Approximate per-pixel ground truth from object bounding boxes and depth.

    This is an **automatic approximation** of the hand-made object masks of the paper
    (which cropped objects by hand on 10 frames per region); the boxes come from the
    dataset's ``.mat`` labels.  Support planes are fitted exactly as by
    :func:`rliac.perception.segmentation.segment_with_planes` (same parameters and
    seed).  Then, at the output resolution:

    * outside every box: :data:`NOT_SALIENT`;
    * inside a box: the box's support is the support plane (floor included) with the
      most box pixels within its inlier distance; the pixels more than ``min_height_m``
      above it form 3-D connected components (the segmentation's clustering rule), and
      the components that come down to the plane (lowest point within the plane
      distance plus ``params.support_gap_m``) are :data:`SALIENT` -- the object, not the
      wall seen behind it;
    * every other pixel inside a box (on the plane, below it, without depth, farther
      than ``params.max_depth_m``, or not touching the plane) is :data:`UNKNOWN` (not
      evaluated).  Boxes without any support plane are all UNKNOWN.

    Parameters
    ----------
    depth_mm : ndarray, (H, W) uint16
        Depth in millimetres, 0 = no measurement.
    boxes : sequence of Box
        1-indexed inclusive boxes in the ``H`` x ``W`` image.
    intrinsics : Intrinsics
        Camera of ``depth_mm`` (size W x H).
    params : SegmentationParams or None
        Plane fitting and clustering parameters (defaults if None).
    out_shape : (h, w)
        Output resolution (pixel centres sampled by nearest neighbour).
    seed : int
        RANSAC seed.
    min_height_m : float
        Height above the support plane from which a pixel may be salient (m).

    Returns
    -------
    ndarray, (h, w) uint8
        In {0, 128, 255}.
    """
    params = SegmentationParams() if params is None else params
    depth_mm = _check_inputs(depth_mm, intrinsics, params)
    h, w = _check_shape(out_shape)
    big_h, big_w = depth_mm.shape
    rows, cols = nearest_indices(big_h, h), nearest_indices(big_w, w)
    out = np.full((h, w), NOT_SALIENT, np.uint8)
    if not boxes:
        return out
    in_box = np.zeros((h, w), bool)
    box_masks = []
    for box in boxes:
        if not isinstance(box, Box):
            raise ValueError(f"boxes: expected Box items, got {type(box).__name__}")
        r = (rows >= box.top - 1) & (rows <= box.bottom - 1)
        c = (cols >= box.left - 1) & (cols <= box.right - 1)
        m = r[:, None] & c[None, :]
        box_masks.append(m)
        in_box |= m
    out[in_box] = UNKNOWN
    result = segment_with_planes(depth_mm, intrinsics, params, seed=seed)
    supports = [p for p in result.planes if p.kind != KIND_WALL]
    if not supports:
        return out
    pts, valid = _back_project(depth_mm, rows, cols, intrinsics, params)
    z = pts[..., 2]
    dist = params.plane_distance_m + params.plane_distance_quadratic * z * z
    heights = np.stack([p.height(pts) for p in supports])  # (P, h, w)
    pix = float(big_w / w / intrinsics.fx)
    salient = np.zeros((h, w), bool)
    for m in box_masks:
        sel = m & valid
        if not sel.any():
            continue
        on = [int((np.abs(hk[sel]) <= dist[sel]).sum()) for hk in heights]
        k = int(np.argmax(on))
        if on[k] == 0:
            continue
        hk = heights[k]
        above = sel & (hk > max(min_height_m, 0.0))
        if not above.any():
            continue
        lab, count = _cluster_kernel(
            pts, above, params.cluster_distance_m, params.cluster_distance_pixels, pix
        )
        low = np.full(count + 1, np.inf)
        np.minimum.at(low, lab[above], hk[above] - dist[above])
        keep = low <= params.support_gap_m
        keep[0] = False
        salient |= keep[lab] & above
    out[salient] = SALIENT
    return out


def _ratio(num: int, den: int) -> float:
    return float(num) / float(den) if den else math.nan


def precision_recall(pred: np.ndarray, truth: np.ndarray) -> dict[str, float | int]:
    """Precision and recall of the salient and the not-salient labels of a mask.

    Parameters
    ----------
    pred : ndarray, (h, w) uint8
        Predicted three-state mask in {0, 128, 255}.
    truth : ndarray, (h, w) uint8
        Ground truth in {0, 255}; 128 (not evaluated) pixels are ignored altogether.

    Returns
    -------
    dict
        ``salient_precision`` = TP / (pixels predicted salient), ``salient_recall`` = TP
        / (truly salient pixels), where an UNKNOWN prediction counts as missed (it is
        excluded from precision); the same for ``not_salient_*``.  NaN where the
        denominator is 0.  Also the counts ``salient_tp``, ``salient_pred``,
        ``salient_true``, ``not_salient_tp``, ``not_salient_pred``, ``not_salient_true``
        and ``evaluated``, ``unknown_pred`` (pixel counts over evaluated pixels) and the
        fractions ``salient_fraction``, ``not_salient_fraction``, ``unknown_fraction`` of
        the evaluated pixels predicted with each label.

    Raises
    ------
    ValueError
        If the shapes differ or a mask holds other values.
    """
    pred = np.asarray(pred)
    truth = np.asarray(truth)
    if pred.shape != truth.shape or pred.ndim != 2:
        raise ValueError(
            f"precision_recall: pred {pred.shape} and truth {truth.shape} must be "
            "2-D arrays of the same shape"
        )
    for name, arr, allowed in (
        ("pred", pred, (NOT_SALIENT, UNKNOWN, SALIENT)),
        ("truth", truth, (NOT_SALIENT, UNKNOWN, SALIENT)),
    ):
        bad = ~np.isin(arr, allowed)
        if bad.any():
            raise ValueError(
                f"precision_recall: {name} holds values other than 0, 128, 255 "
                f"(e.g. {arr[bad][0]!r})"
            )
    ev = truth != UNKNOWN
    t_sal = ev & (truth == SALIENT)
    t_not = ev & (truth == NOT_SALIENT)
    p_sal = ev & (pred == SALIENT)
    p_not = ev & (pred == NOT_SALIENT)
    n_ev = int(ev.sum())
    out: dict[str, float | int] = {
        "salient_tp": int((p_sal & t_sal).sum()),
        "salient_pred": int(p_sal.sum()),
        "salient_true": int(t_sal.sum()),
        "not_salient_tp": int((p_not & t_not).sum()),
        "not_salient_pred": int(p_not.sum()),
        "not_salient_true": int(t_not.sum()),
        "evaluated": n_ev,
        "unknown_pred": int((ev & (pred == UNKNOWN)).sum()),
    }
    out["salient_precision"] = _ratio(out["salient_tp"], out["salient_pred"])
    out["salient_recall"] = _ratio(out["salient_tp"], out["salient_true"])
    out["not_salient_precision"] = _ratio(out["not_salient_tp"], out["not_salient_pred"])
    out["not_salient_recall"] = _ratio(out["not_salient_tp"], out["not_salient_true"])
    out["salient_fraction"] = _ratio(out["salient_pred"], n_ev)
    out["not_salient_fraction"] = _ratio(out["not_salient_pred"], n_ev)
    out["unknown_fraction"] = _ratio(out["unknown_pred"], n_ev)
    return out


def accumulate(stats: Iterable[Mapping[str, Any]]) -> dict[str, float | int]:
    """Pool the pixel counts of several :func:`precision_recall` results (micro average).

    Returns
    -------
    dict
        The same keys as :func:`precision_recall`, computed from the summed counts.
    """
    keys = (
        "salient_tp",
        "salient_pred",
        "salient_true",
        "not_salient_tp",
        "not_salient_pred",
        "not_salient_true",
        "evaluated",
        "unknown_pred",
    )
    tot = dict.fromkeys(keys, 0)
    for s in stats:
        for k in keys:
            tot[k] += int(s[k])
    out: dict[str, float | int] = dict(tot)
    out["salient_precision"] = _ratio(tot["salient_tp"], tot["salient_pred"])
    out["salient_recall"] = _ratio(tot["salient_tp"], tot["salient_true"])
    out["not_salient_precision"] = _ratio(tot["not_salient_tp"], tot["not_salient_pred"])
    out["not_salient_recall"] = _ratio(tot["not_salient_tp"], tot["not_salient_true"])
    out["salient_fraction"] = _ratio(tot["salient_pred"], tot["evaluated"])
    out["not_salient_fraction"] = _ratio(tot["not_salient_pred"], tot["evaluated"])
    out["unknown_fraction"] = _ratio(tot["unknown_pred"], tot["evaluated"])
    return out


def _cell(value: Any) -> str:
    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        v = float(value)
        return "nan" if math.isnan(v) else f"{v:.4f}"
    text = str(value)
    if any(ch in text for ch in "\t\n\r"):
        raise ValueError(f"write_qc_table: value {text!r} holds a tab or a newline")
    return text


def write_qc_table(rows: Sequence[Mapping[str, Any]], path: str | os.PathLike[str]) -> None:
    """Write the segmentation QC table atomically as TSV, one row per sequence.

    Columns: :data:`QC_COLUMNS` that occur in the rows, in that order, then every other
    key of the rows (sorted).  A header line, then one line per row; floats with 4
    decimals (``nan`` for undefined), missing values empty.

    Parameters
    ----------
    rows : sequence of mapping
        E.g. ``{"sequence": name, "frames": n, **accumulate(stats)}``.
    path : path
        Destination ``.tsv``.
    """
    keys: set[str] = set()
    for row in rows:
        if not isinstance(row, Mapping):
            raise ValueError(f"write_qc_table: rows must be mappings, got {type(row).__name__}")
        keys.update(str(k) for k in row)
    columns = [c for c in QC_COLUMNS if c in keys] + sorted(keys - set(QC_COLUMNS))
    if not columns:
        columns = list(QC_COLUMNS)
    lines = ["\t".join(columns)]
    for row in rows:
        lines.append("\t".join(_cell(row[c]) if c in row else "" for c in columns))
    write_text(path, "\n".join(lines) + "\n")
