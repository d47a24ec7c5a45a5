"""Region errors, learning progress and intrinsic motivations: the meta-learners of RL-IAC.

Every region ``R_i`` of the navigation graph has a meta-learner
(:class:`RegionMonitor`) that follows how well the saliency learner shared by the
region's room does there.  :class:`ProgressTracker` holds the meta-learners of all
regions and turns their error histories into the intrinsic motivations that reward
the planner (Section III-D and IV-C of the paper).

Region error (Eq. 1 and 4)
    ``Err = 1 - F1(O, E)`` (:func:`f1_error`), where ``O`` is the three-state depth
    segmentation of the region's frame(s) and ``E`` the learner's saliency on them.
    Only pixels labelled salient (255) or not salient (0) count; a pixel is predicted
    salient when ``E >= 0.5``; ``F1 = 2 tp / (2 tp + fp + fn)``, and an undefined F1
    (no positive in the labels nor in the predictions) counts as 0 (footnote 2).
    Pixels of several frames are pooled.

Learning progress (Eq. 2 and 3)
    ``LP_i = -beta_i``, minus the slope of the least-squares line fitted to the last
    ``tau = 10`` errors of the region (:func:`learning_progress`; x = 0, 1, 2, ...).
    While fewer than ``rmax_samples = 3`` frames have been learnt *in the region* its
    progress is forced to ``rmax_lp`` (very high, R-MAX-like): "less than three samples
    collected in that region" (Section III-D), counted the same way in forward and
    backward mode (a learn is a sample, even of a frame learnt before; in backward mode
    the updates of the region's room by its other regions add errors, not samples).
    The authors' code ends it after 2 (their error history starts with a 1).

Sign of the progress (``sign``)
    ``LP_i`` is signed: it is negative when the region's error grows.  What the
    strategies are rewarded with (:meth:`ProgressTracker.progress`, the ``progress``
    motivation) is ``|LP_i|`` by default (``sign="absolute"``, the authors' code,
    ``RegionsM.cpp``), ``LP_i`` itself with ``"signed"`` (the paper's Eq. 5 read
    literally) or ``max(LP_i, 0)`` with ``"clamped"``.  The paper says nothing of a
    negative progress ("the reward ... would eventually decrease to 0").  Read
    literally, once every region's LP is <= 0 learning is worth less than any move
    (reward 0), the planner never learns again, and since LP changes only when
    something is learnt, it never does for the rest of the run: a behaviour neither
    the paper's text nor its figures show.  The R-MAX value is positive in every form.

Forward evaluation (``mode="forward"``, the standard IAC estimate)
    When a frame is learnt in ``R_i``, its error is measured with the learner *before*
    the update on that frame and appended to ``R_i``'s history only.

Backward evaluation (``mode="backward"``, the paper's contribution, Eq. 4)
    Every region keeps at most ``history_size = 10`` frames (features and labels); when
    it is full, a new frame replaces a uniformly chosen stored one.  *After* each
    update of a learner, the error of every region sharing that learner is measured
    again, with the updated learner, on the region's own stored frames, and appended
    to its history (regions without frames are skipped).

Call order, for every ``learn`` action in region ``i`` whose learner is ``L``::

    tracker.before_update(i, X, y, L)   # counts the frame; forward: measures Err_i
    L.partial_fit(X_labelled, y01)       # the caller trains the learner
    tracker.after_update(i, L)           # backward: re-measures every region of L

The tracker measures only what the run reads (``measures``: the error, the
uncertainty, both or neither, from the run's motivation and strategy); a measurement
left out changes no decision, since nothing reads it.

``X`` holds the frame's feature vectors (n, d) and ``y`` their labels, either in
{0, 1} (what the learner is trained on) or in the mask encoding of
:mod:`rliac.formats.cache` (255 / 0 / 128 = unknown); rows labelled unknown do not
count in the error but do in the uncertainty.  The tracker only calls
``L.predict_proba`` (column 1 = saliency); it never trains a learner.  A learner that
raises :class:`~sklearn.exceptions.NotFittedError` is taken to predict saliency 0
everywhere (as the authors' forest does before its first update).

Intrinsic motivations (Section IV-C)
    A motivation is a class registered by name with :func:`register_motivation`
    (:data:`MOTIVATIONS`, both in :mod:`rliac.explore.motivations`, re-exported here);
    its ``value(tracker, region)`` is the reward of learning in the region (Eq. 5).
    ``progress``: ``LP_i``; ``error``: the latest error ``Err_i`` (1.0 before any);
    ``novelty``: ``1 / t_i`` with ``t_i`` the frames learnt in the region (1.0 when
    ``t_i = 0``); ``uncertainty``: how fuzzy the learner's saliency
    maps of the region are (:func:`frame_uncertainty`), measured with the current
    learner on the stored history in backward mode, on the new frame before the
    update in forward mode.  Its default form is the authors' (each map min-max
    normalised, then ``mean(1 - 2|E - 0.5|)``, in [0, 1]; 1 before any measurement);
    ``uncertainty="paper"`` is the formula printed in Section IV-C, ``mean(-|E -
    0.5|)``, which is never positive: with the reward 0 of every move the planner
    then prefers moving to learning everywhere, and the robot stops learning.

Undefined F1
    When a region's labels hold no salient pixel and the learner predicts none, F1 is
    undefined; by default (``undefined_f1="zero"``) it counts as 0 (error 1, the
    paper's footnote 2); ``"repeat"`` repeats the region's previous error (1 before
    any), as the authors' code does with its NaN.

The authors' code (``variant="authors"``) differs from the paper: errors are smoothed
by a trailing moving average of 30 before the regression, the regression covers the
last 15 smoothed errors, LP is multiplied by 100, LP is 100 while fewer than
``rmax_samples`` frames were learnt in the region, the ``progress`` motivation is the
signed form of ``LP`` (``|LP|`` by default) ``x (1 + t_i)`` and
the ``error`` motivation is the latest smoothed error.  Their initial error of 1 in
every history and their per-frame accuracy metric are not reproduced (F1 is used
in both variants).

========================  ============  ==============
parameter                 ``paper``     ``authors``
========================  ============  ==============
``tau`` (regression)      10            15
smoothing window          1 (none)      30
LP scale                  1             100
``rmax_lp``               1000          100
progress motivation       sign(LP)      sign(LP) x (1 + t_i)
========================  ============  ==============

``tau`` and ``rmax_lp`` given explicitly override the variant's values.
"""

from __future__ import annotations

from collections.abc import Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from rliac.errors import ConfigError
from rliac.explore.learner import is_not_fitted_error
from rliac.explore.motivations import (
    MEASURES,
    MOTIVATIONS,
    ErrorMotivation,
    Motivation,
    NoveltyMotivation,
    ProgressMotivation,
    UncertaintyMotivation,
    get_motivation,
    register_motivation,
)
from rliac.formats.cache import NOT_SALIENT, SALIENT, UNKNOWN

MODES = ("forward", "backward")
"""Values of ``ProgressTracker(mode=...)``."""

SIGNS = ("absolute", "signed", "clamped")
"""Values of ``ProgressTracker(sign=...)``: the progress reward of a region is ``|LP|``
(``"absolute"``, the default, the authors' code), ``LP`` (``"signed"``, Eq. 5 read
literally) or ``max(LP, 0)`` (``"clamped"``); see the module documentation."""

UNDEFINED_F1 = ("zero", "repeat")
"""Values of ``ProgressTracker(undefined_f1=...)``: what a region error is when F1 is
undefined (no salient label and no salient prediction).  ``"zero"``: F1 = 0, error 1
(the paper's footnote 2); ``"repeat"``: the region repeats its previous error, 1 before
any (the authors' code, where the F1 is NaN)."""


@dataclass(frozen=True)
class Variant:
    """Constants of a way of computing learning progress (see the module table)."""

    tau: int
    smooth: int
    lp_scale: float
    rmax_lp: float
    weighted_progress: bool


VARIANTS: dict[str, Variant] = {
    "paper": Variant(tau=10, smooth=1, lp_scale=1.0, rmax_lp=1e3, weighted_progress=False),
    "authors": Variant(tau=15, smooth=30, lp_scale=100.0, rmax_lp=100.0, weighted_progress=True),
}
"""The ``variant`` presets."""


# ---------------------------------------------------------------- primitives
def _pool(a: Any) -> np.ndarray:
    if isinstance(a, list | tuple):
        if not a:
            return np.empty(0)
        return np.concatenate([np.ravel(np.asarray(x)) for x in a])
    return np.ravel(np.asarray(a))


def f1_error(saliency: Any, labels: Any, undefined: float = 1.0) -> float:
    """Region error ``1 - F1`` of a saliency estimate against a three-state mask (Eq. 1, 4).

    Parameters
    ----------
    saliency : array of any shape, float, or a list of such arrays (frames)
        Estimated saliency in [0, 1]; a pixel is predicted salient when ``>= 0.5``.
    labels : array of the same shape (or list of arrays), uint8
        :data:`~rliac.formats.cache.SALIENT` (255), :data:`~rliac.formats.cache.NOT_SALIENT`
        (0) or :data:`~rliac.formats.cache.UNKNOWN` (128, ignored).  Lists are pooled.

    Returns
    -------
    float
        ``1 - 2 tp / (2 tp + fp + fn)`` in [0, 1]; 1.0 when F1 is undefined
        (``2 tp + fp + fn = 0``: no positive label and no positive prediction, or no
        labelled pixel at all).

    Raises
    ------
    ValueError
        If the sizes differ or a label is not 0, 128 or 255.

    Examples
    --------
    >>> f1_error(np.array([0.9, 0.2, 0.7]), np.array([255, 0, 128], dtype=np.uint8))
    0.0
    """
    s = _pool(saliency)
    lab = _pool(labels)
    if s.shape != lab.shape:
        raise ValueError(f"saliency has {s.size} values but labels {lab.size}")
    pos = lab == SALIENT
    neg = lab == NOT_SALIENT
    if not np.all(pos | neg | (lab == UNKNOWN)):
        bad = lab[~(pos | neg | (lab == UNKNOWN))][0]
        raise ValueError(
            f"labels must be {SALIENT} (salient), {NOT_SALIENT} (not salient) or "
            f"{UNKNOWN} (unknown), got {bad!r}"
        )
    pred = s >= 0.5
    tp = int(np.count_nonzero(pred & pos))
    fp = int(np.count_nonzero(pred & neg))
    fn = int(np.count_nonzero(~pred & pos))
    denom = 2 * tp + fp + fn
    if denom == 0:
        return float(undefined)
    return 1.0 - 2.0 * tp / denom


def learning_progress(errors: Sequence[float] | np.ndarray, tau: int = 10) -> float:
    """Minus the least-squares slope of the last ``tau`` errors (Eq. 2 and 3).

    Parameters
    ----------
    errors : sequence of float
        The error history, oldest first; x = 0, 1, 2, ... for the errors used.
    tau : int, default 10
        Number of most recent errors in the regression.

    Returns
    -------
    float
        ``-beta``; positive when the error decreases.  0.0 with fewer than two errors
        (no slope).  The R-MAX rule is applied by :meth:`ProgressTracker.lp`, not here.

    Examples
    --------
    >>> learning_progress([5.0, 4.0, 3.0])
    1.0
    """
    if tau < 1:
        raise ValueError(f"tau must be >= 1, got {tau}")
    e = np.asarray(errors, dtype=np.float64)[-tau:]
    m = e.size
    if m < 2:
        return 0.0
    x = np.arange(m, dtype=np.float64)
    xc = x - x.mean()
    return float(-np.dot(xc, e - e.mean()) / np.dot(xc, xc))


def smooth_errors(errors: Sequence[float] | np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average: value ``k`` is the mean of errors ``max(0, k-window+1)..k``.

    Parameters
    ----------
    errors : sequence of float, oldest first
    window : int >= 1

    Returns
    -------
    ndarray of shape (len(errors),), float64
    """
    e = np.asarray(errors, dtype=np.float64)
    if window <= 1 or e.size == 0:
        return e.copy()
    c = np.concatenate([[0.0], np.cumsum(e)])
    k = np.arange(1, e.size + 1)
    lo = np.maximum(0, k - window)
    return (c[k] - c[lo]) / (k - lo)


def as_mask_labels(y: Any) -> np.ndarray:
    """Labels in the mask encoding (255 / 0 / 128) from {0, 1}, booleans or mask values.

    Parameters
    ----------
    y : array of shape (n,)
        Either only 0 and 1 (or booleans; 1 = salient) or only 0, 128 and 255.

    Returns
    -------
    ndarray of shape (n,), uint8

    Raises
    ------
    ValueError
        For any other values.
    """
    y = np.asarray(y)
    if y.dtype == bool:
        return np.where(y, SALIENT, NOT_SALIENT).astype(np.uint8)
    zero = y == 0
    if np.all(zero | (y == 1)):
        return np.where(zero, NOT_SALIENT, SALIENT).astype(np.uint8)
    if np.all(zero | (y == SALIENT) | (y == UNKNOWN)):
        return y.astype(np.uint8)
    raise ValueError(
        f"labels must be 0/1 or {SALIENT}/{NOT_SALIENT}/{UNKNOWN}, got values "
        f"{np.unique(y)[:8].tolist()}"
    )


def learner_saliency(learner: Any, X: np.ndarray) -> np.ndarray:
    """Saliency of ``X`` by any classifier with ``predict_proba``.

    Parameters
    ----------
    learner : object with ``predict_proba(X)``
        Column 1 (or the only column of a 1-D result) is the saliency.  A learner
        raising :class:`~sklearn.exceptions.NotFittedError` predicts 0 everywhere; a
        one-column result follows ``learner.classes_[0]`` (all 1 if it is 1, else 0).
    X : array of shape (n, d)

    Returns
    -------
    ndarray of shape (n,), float64
    """
    n = len(X)
    if n == 0:
        return np.zeros(0)
    try:
        proba = np.asarray(learner.predict_proba(X), dtype=np.float64)
    except Exception as exc:
        if not is_not_fitted_error(exc):
            raise
        return np.zeros(n)
    if proba.ndim == 1:
        return proba
    if proba.ndim == 2 and proba.shape[1] == 2:
        return proba[:, 1]
    if proba.ndim == 2 and proba.shape[1] == 1:
        classes = getattr(learner, "classes_", None)
        one = classes is not None and len(classes) == 1 and classes[0] == 1
        return np.full(n, 1.0 if one else 0.0)
    raise ValueError(f"predict_proba returned shape {proba.shape}; expected (n,) or (n, 2)")


UNCERTAINTY_FORMS = ("authors", "paper")
"""Values of ``ProgressTracker(uncertainty=...)``, see :func:`frame_uncertainty`."""

UNCERTAINTY_UNMEASURED = {"authors": 1.0, "paper": 0.0}
"""Uncertainty of a region before any measurement: the top of each form's range."""


def frame_uncertainty(saliency: np.ndarray, bounds: np.ndarray, form: str = "authors") -> float:
    """Uncertainty of a set of saliency maps: the mean over the maps of a per-map value.

    ``form="authors"`` (the default, the authors' ``getUncertainty``): each map ``E`` is
    min-max normalised over all its pixels, ``E' = (E - min E) / (max E - min E)``, and
    its uncertainty is ``mean(1 - 2 |E' - 0.5|)`` in [0, 1] (1: every pixel halfway
    between the map's extremes; a constant map gives 0: nothing is uncertain in it).

    ``form="paper"`` (the formula printed in Section IV-C): ``mean(-|E - 0.5|)`` in
    [-0.5, 0].  It is never positive, so with the reward 0 of every move (Eq. 5) the
    planner prefers moving to learning everywhere; kept for comparison.

    Parameters
    ----------
    saliency : ndarray of shape (N,), float
        Saliency of the pooled pixels of the maps.
    bounds : ndarray of shape (k + 1,), int
        Map ``j`` is ``saliency[bounds[j]:bounds[j + 1]]``; empty maps are skipped.
    form : {"authors", "paper"}

    Returns
    -------
    float
        In [0, 1] (authors) or [-0.5, 0] (paper); the form's unmeasured value
        (:data:`UNCERTAINTY_UNMEASURED`) if there is no pixel.
    """
    if form not in UNCERTAINTY_FORMS:
        raise ValueError(f"form must be one of {', '.join(UNCERTAINTY_FORMS)}, got {form!r}")
    e = np.asarray(saliency, dtype=np.float64)
    bounds = np.asarray(bounds, dtype=np.int64)
    sizes = np.diff(bounds)
    keep = sizes > 0
    if not keep.any():
        return UNCERTAINTY_UNMEASURED[form]
    starts = bounds[:-1][keep]
    sizes = sizes[keep]
    if form == "paper":
        sums = np.add.reduceat(-np.abs(e - 0.5), starts)
        return float(np.mean(sums / sizes))
    # The non-empty maps cover e contiguously, so reduceat over their starts works.
    e = e[starts[0] : bounds[-1]]
    local = starts - starts[0]
    lo = np.minimum.reduceat(e, local)
    span = np.maximum.reduceat(e, local) - lo
    safe = np.where(span > 0, span, 1.0)
    normalised = (e - np.repeat(lo, sizes)) / np.repeat(safe, sizes)
    values = np.add.reduceat(1.0 - 2.0 * np.abs(normalised - 0.5), local) / sizes
    return float(np.mean(np.where(span > 0, values, 0.0)))  # a constant map: 0


# ------------------------------------------------------------ meta-learners
class RegionMonitor:
    """Meta-learner of one region: its error history, frame count and frame history.

    Parameters
    ----------
    region : hashable
        The region's identifier.
    learner : hashable
        Identifier of the learner the region shares with the other regions of its
        room.
    history_size : int, default 10
        Maximum number of stored frames (backward evaluation).

    Attributes
    ----------
    errors : list of float
        Error history, oldest first.
    n_frames : int
        ``t_i``: frames learnt in the region.
    uncertainty : float or None
        Latest measured uncertainty (:func:`frame_uncertainty`), None before any.
    frames : list of (ndarray (n, d), ndarray (n,) uint8)
        Stored frames: features and mask-encoded labels.
    frame_ids : list of hashable or None
        The identifier given with each stored frame (None when not given); a frame
        whose identifier is already stored is not stored again.
    """

    def __init__(self, region: Hashable, learner: Hashable, history_size: int = 10) -> None:
        if not isinstance(history_size, int | np.integer) or history_size < 1:
            raise ValueError(f"history_size must be an integer >= 1, got {history_size!r}")
        self.region = region
        self.learner = learner
        self.history_size = int(history_size)
        self.errors: list[float] = []
        self.n_frames = 0
        self.uncertainty: float | None = None
        self.frames: list[tuple[np.ndarray, np.ndarray]] = []
        self.frame_ids: list[Hashable | None] = []
        self._lp_cache: tuple[int, float] | None = None  # (errors counted, LP)
        self._pooled: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def __repr__(self) -> str:
        return (
            f"RegionMonitor(region={self.region!r}, learner={self.learner!r}, "
            f"n_frames={self.n_frames}, errors={len(self.errors)}, stored={len(self.frames)})"
        )

    def add_frame(
        self,
        X: np.ndarray,
        labels: np.ndarray,
        rng: np.random.Generator,
        frame_id: Hashable | None = None,
    ) -> int | None:
        """Store a frame; when full, it replaces a uniformly chosen stored frame.

        A frame whose ``frame_id`` (not None) is already stored is not stored again
        (the same RGB-D input grabbed twice adds nothing to the history).

        Parameters
        ----------
        X : ndarray of shape (n, d)
            Feature vectors (copied).
        labels : ndarray of shape (n,), uint8
            Mask-encoded labels (copied).
        rng : numpy.random.Generator
            Source of the replaced slot.
        frame_id : hashable or None
            Identifier of the frame (e.g. its index in the sequence).

        Returns
        -------
        int or None
            Index in :attr:`frames` where the frame was stored; None if it was
            already stored.
        """
        if frame_id is not None and frame_id in self.frame_ids:
            return None
        frame = (np.array(X, copy=True), np.array(labels, dtype=np.uint8, copy=True))
        if len(self.frames) < self.history_size:
            self.frames.append(frame)
            self.frame_ids.append(frame_id)
            slot = len(self.frames) - 1
        else:
            slot = int(rng.integers(self.history_size))
            self.frames[slot] = frame
            self.frame_ids[slot] = frame_id
        self._pooled = None
        return slot

    def history(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The stored frames pooled: ``X`` (N, d), ``labels`` (N,) uint8, ``bounds`` (k + 1,).

        Frame ``j`` is rows ``bounds[j]:bounds[j + 1]``.  Cached until the next
        :meth:`add_frame`.
        """
        if self._pooled is None:
            if not self.frames:
                raise ValueError(f"region {self.region!r} has no stored frame")
            sizes = [len(f[0]) for f in self.frames]
            bounds = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
            X = np.concatenate([f[0] for f in self.frames])
            labels = np.concatenate([f[1] for f in self.frames])
            self._pooled = (X, labels, bounds)
        return self._pooled

    @property
    def latest_error(self) -> float | None:
        """The latest raw error, or None."""
        return self.errors[-1] if self.errors else None


def _check_tracker_param(name: str, value: Any) -> None:
    """Raise ValueError (message without the key) if ``value`` is invalid for ``name``."""
    lows = {"tau": 2, "history_size": 1, "rmax_samples": 0}
    if name in lows:
        if name == "tau" and value is None:
            return
        ok = isinstance(value, int | np.integer) and not isinstance(value, bool)
        if not ok or value < lows[name]:
            extra = " or null" if name == "tau" else ""
            raise ValueError(f"expected an integer >= {lows[name]}{extra}, got {value!r}")
    elif name == "rmax_lp":
        if value is None:
            return
        ok = isinstance(value, int | float | np.number) and not isinstance(value, bool)
        if not ok or not np.isfinite(value):
            raise ValueError(f"expected a finite number or null, got {value!r}")
    elif name == "variant":
        if value not in VARIANTS:
            raise ValueError(f"expected one of {', '.join(VARIANTS)}, got {value!r}")
    elif name == "mode":
        if value not in MODES:
            raise ValueError(f"expected one of {', '.join(MODES)}, got {value!r}")
    elif name == "uncertainty":
        if value not in UNCERTAINTY_FORMS:
            raise ValueError(f"expected one of {', '.join(UNCERTAINTY_FORMS)}, got {value!r}")
    elif name == "sign":
        if value not in SIGNS:
            raise ValueError(f"expected one of {', '.join(SIGNS)}, got {value!r}")
    elif name == "undefined_f1":
        if value not in UNDEFINED_F1:
            raise ValueError(f"expected one of {', '.join(UNDEFINED_F1)}, got {value!r}")


class ProgressTracker:
    """The meta-learners of all regions, in forward or backward mode.

    Parameters
    ----------
    region_learners : mapping region -> learner id, or sequence of learner ids
        Which learner each region uses (a sequence gives regions 0, 1, ...).  Regions
        with the same learner id share a learner.
    mode : {"backward", "forward"}, default "backward"
        How errors are measured, see the module documentation.
    tau : int or None
        Errors in the regression (None: the variant's, 10 for the paper).
    history_size : int, default 10
        Frames stored per region (backward mode).
    rmax_samples : int, default 3
        Fewer frames learnt in a region than this give it ``rmax_lp`` (R-MAX-like
        start, "less than three samples collected in that region").
    sign : {"absolute", "signed", "clamped"}, default "absolute"
        What the progress reward makes of a negative LP (:data:`SIGNS`).
    rmax_lp : float or None
        Progress of a region with too few errors (None: the variant's, 1000 for the
        paper).
    variant : {"paper", "authors"}, default "paper"
        See the module table.
    uncertainty : {"authors", "paper"}, default "authors"
        Form of the uncertainty motivation (:func:`frame_uncertainty`).
    undefined_f1 : {"zero", "repeat"}, default "zero"
        The error recorded when F1 is undefined (:data:`UNDEFINED_F1`).
    random_state : int, numpy Generator or None
        Seed of the generator choosing which stored frame a new one replaces.
    measures : collection of str, default both of :data:`MEASURES`
        What the meta-learners measure: ``"error"`` (the error histories, so ``LP``),
        ``"uncertainty"``, both or neither.  Not a configuration key: the run's
        (``ExplorationEnv.measures``, from the
        :attr:`Motivation.measures <rliac.explore.motivations.Motivation.measures>`
        of its motivation and what its strategy reads); a
        measurement left out is never made, so its queries keep their initial values
        (no error, ``rmax_lp``, no uncertainty).  Frames are counted and stored the
        same way whatever it is, and nothing else depends on it.

    Attributes
    ----------
    regions : tuple
        Region ids in order.
    monitors : dict region -> RegionMonitor
    undefined_f1_decided : bool
        Whether ``undefined_f1`` has decided anything: an F1 was undefined where the
        region's previous error was not 1, the one case in which ``"zero"`` and
        ``"repeat"`` record different errors (set whatever the value; while False, a
        tracker with the other value would have recorded exactly the same errors).
    """

    def __init__(
        self,
        region_learners: Mapping[Hashable, Hashable] | Sequence[Hashable],
        mode: str = "backward",
        tau: int | None = None,
        history_size: int = 10,
        rmax_samples: int = 3,
        rmax_lp: float | None = None,
        sign: str = "absolute",
        variant: str = "paper",
        uncertainty: str = "authors",
        undefined_f1: str = "zero",
        random_state: Any = None,
        measures: Any = MEASURES,
    ) -> None:
        given = {
            "tau": tau,
            "history_size": history_size,
            "rmax_samples": rmax_samples,
            "sign": sign,
            "rmax_lp": rmax_lp,
            "variant": variant,
            "mode": mode,
            "uncertainty": uncertainty,
            "undefined_f1": undefined_f1,
        }
        for name, value in given.items():
            try:
                _check_tracker_param(name, value)
            except ValueError as exc:
                raise ValueError(f"{name}: {exc}") from None
        if isinstance(measures, str) or not set(measures) <= MEASURES:
            raise ValueError(f"measures: expected a subset of {sorted(MEASURES)}, got {measures!r}")
        self.measures = frozenset(measures)
        self._measures_error = "error" in self.measures
        self._measures_uncertainty = "uncertainty" in self.measures
        preset = VARIANTS[variant]
        self.variant = variant
        self.mode = mode
        self.uncertainty_form = uncertainty
        self.undefined_f1 = undefined_f1
        self.tau = preset.tau if tau is None else int(tau)
        self.history_size = int(history_size)
        self.rmax_samples = int(rmax_samples)
        self.sign = sign
        self.rmax_lp = preset.rmax_lp if rmax_lp is None else float(rmax_lp)
        self._smooth = preset.smooth
        self._lp_scale = preset.lp_scale
        self.weighted_progress = preset.weighted_progress
        if isinstance(region_learners, Mapping):
            pairs = list(region_learners.items())
        elif isinstance(region_learners, str | bytes):
            raise ValueError("region_learners: expected a mapping or a sequence of learner ids")
        else:
            pairs = list(enumerate(region_learners))
        if not pairs:
            raise ValueError("region_learners: no region")
        self.monitors: dict[Hashable, RegionMonitor] = {
            r: RegionMonitor(r, key, self.history_size) for r, key in pairs
        }
        self.regions = tuple(self.monitors)
        self._rng = np.random.default_rng(random_state)
        self._pending: Hashable | None = None
        self._has_pending = False
        self.undefined_f1_decided = False

    # ------------------------------------------------------------------ config
    CONFIG_KEYS: ClassVar[tuple[str, ...]] = (
        "tau",
        "history_size",
        "rmax_samples",
        "sign",
        "rmax_lp",
        "variant",
        "mode",
        "uncertainty",
        "undefined_f1",
    )

    @classmethod
    def from_config(
        cls,
        d: Mapping[str, Any] | None,
        region_learners: Mapping[Hashable, Hashable] | Sequence[Hashable],
        *,
        mode: str | None = None,
        random_state: Any = None,
        measures: Any = MEASURES,
    ) -> ProgressTracker:
        """Build a tracker from the ``progress`` section of a configuration.

        Parameters
        ----------
        d : mapping or None
            Keys among ``tau``, ``history_size``, ``rmax_samples``, ``sign``, ``rmax_lp``,
            ``variant``, ``mode``, ``uncertainty`` and ``undefined_f1``; missing
            keys take the defaults (``null`` for ``tau`` / ``rmax_lp`` means the
            variant's value).
        region_learners : see :class:`ProgressTracker`
        mode : str or None
            Overrides ``d["mode"]`` (default "backward") when given.
        random_state : int, Generator or None
        measures : collection of str
            What the meta-learners measure (see :class:`ProgressTracker`).

        Raises
        ------
        ConfigError
            On an unknown key or an invalid value, naming ``progress.<key>``.
        """
        from rliac.config import section_values

        given = None if not isinstance(d, Mapping) else {k: v for k, v in d.items() if k != "mode"}
        params = section_values("progress", d if given is None else given)  # schema defaults
        if isinstance(d, Mapping) and "mode" in d:
            params["mode"] = d["mode"]  # the strategy's, not a configuration key
        if mode is not None:
            params["mode"] = mode
        for key, value in params.items():
            try:
                _check_tracker_param(key, value)
            except ValueError as exc:
                raise ConfigError(f"config: invalid value for 'progress.{key}': {exc}") from None
        return cls(region_learners, random_state=random_state, measures=measures, **params)

    # ------------------------------------------------------------ bookkeeping
    def _monitor(self, region: Hashable) -> RegionMonitor:
        try:
            return self.monitors[region]
        except KeyError:
            raise KeyError(f"unknown region {region!r}") from None

    def learner_of(self, region: Hashable) -> Hashable:
        """Id of the learner used by ``region``."""
        return self._monitor(region).learner

    def regions_of(self, learner: Hashable) -> list[Hashable]:
        """Regions sharing the learner id ``learner``, in order."""
        return [r for r, m in self.monitors.items() if m.learner == learner]

    def _measure(
        self,
        mon: RegionMonitor,
        learner: Any,
        X: np.ndarray,
        labels: np.ndarray,
        bounds: np.ndarray,
    ) -> tuple[float | None, float | None]:
        """Error (with the ``undefined_f1`` rule) and uncertainty of frames of ``mon``,
        each None when :attr:`measures` leaves it out."""
        if not (self._measures_error or self._measures_uncertainty):
            return None, None
        s = learner_saliency(learner, X)
        err = None
        if self._measures_error:
            err = f1_error(s, labels, undefined=np.nan)
            if np.isnan(err):
                previous = mon.errors[-1] if mon.errors else 1.0
                if previous != 1.0:
                    self.undefined_f1_decided = True  # "zero" and "repeat" differ here only
                err = previous if self.undefined_f1 == "repeat" else 1.0
        unc = None
        if self._measures_uncertainty:
            unc = frame_uncertainty(s, bounds, self.uncertainty_form)
        return err, unc

    def before_update(
        self,
        region: Hashable,
        X: Any,
        y: Any,
        learner: Any,
        frame_id: Hashable | None = None,
    ) -> float | None:
        """Record that a frame of ``region`` is about to be learnt (call before training).

        Counts the frame (``t_i += 1``).  Forward mode: measures the frame's error and
        uncertainty with ``learner`` as it is *before* the update and appends the
        error to the region's history (a frame without labelled pixel has error 1).
        Backward mode: stores the frame in the region's history (random replacement
        when full; frames without rows, and a frame whose ``frame_id`` is already
        stored, are not stored).  Must be followed by
        :meth:`after_update` for the same region.

        Parameters
        ----------
        region : hashable
        X : array of shape (n, d)
            The frame's feature vectors.
        y : array of shape (n,)
            Their labels, {0, 1} or 255 / 0 / 128 (see :func:`as_mask_labels`).
        learner : object with ``predict_proba``
            The region's learner.
        frame_id : hashable or None
            Identifier of the frame in its region (backward mode: a frame grabbed
            again is not stored twice).

        Returns
        -------
        float or None
            The forward error, or None in backward mode or when errors are not
            measured (:attr:`measures`).

        Raises
        ------
        RuntimeError
            If the previous :meth:`before_update` was not followed by
            :meth:`after_update`.
        ValueError
            On inconsistent shapes or labels.
        """
        if self._has_pending:
            raise RuntimeError(
                f"before_update({region!r}) called while the update of region "
                f"{self._pending!r} was not closed by after_update()"
            )
        mon = self._monitor(region)
        X_arr = np.asarray(X)
        if X_arr.ndim != 2:
            raise ValueError(f"X must be 2-D of shape (n, d), got shape {X_arr.shape}")
        labels = as_mask_labels(y)
        if labels.ndim != 1 or labels.shape[0] != X_arr.shape[0]:
            raise ValueError(f"y must have shape ({X_arr.shape[0]},), got {labels.shape}")
        result = None
        if self.mode == "forward":
            bounds = np.array([0, X_arr.shape[0]])
            err, unc = self._measure(mon, learner, X_arr, labels, bounds)
            if err is not None:
                mon.errors.append(err)
            if X_arr.shape[0] and unc is not None:
                mon.uncertainty = unc
            result = err
        elif X_arr.shape[0]:
            mon.add_frame(X_arr, labels, self._rng, frame_id)
        mon.n_frames += 1
        self._pending = region
        self._has_pending = True
        return result

    def after_update(self, region: Hashable, learner: Any) -> dict[Hashable, float]:
        """Close the update of ``region`` (call after training its learner).

        Backward mode: measures again, with the updated ``learner``, the error and the
        uncertainty (those of :attr:`measures`) of every region sharing ``region``'s
        learner on its stored frames (regions without frames are skipped) and appends
        the errors to their histories.  Forward mode: nothing to measure.

        Parameters
        ----------
        region : hashable
            The region passed to the matching :meth:`before_update`.
        learner : object with ``predict_proba``
            The updated learner of that region.

        Returns
        -------
        dict region -> float
            The errors appended (empty in forward mode).

        Raises
        ------
        RuntimeError
            If there is no matching :meth:`before_update`.
        """
        if not self._has_pending or self._pending != region:
            pending = repr(self._pending) if self._has_pending else "none"
            raise RuntimeError(
                f"after_update({region!r}) without a matching before_update (pending: {pending})"
            )
        self._has_pending = False
        self._pending = None
        if self.mode == "forward" or not self.measures:
            return {}
        key = self._monitor(region).learner
        measured: dict[Hashable, float] = {}
        for r, mon in self.monitors.items():
            if mon.learner != key or not mon.frames:
                continue
            X, labels, bounds = mon.history()
            err, unc = self._measure(mon, learner, X, labels, bounds)
            if err is not None:
                mon.errors.append(err)
                measured[r] = err
            if unc is not None:
                mon.uncertainty = unc
        return measured

    # --------------------------------------------------------------- queries
    def errors(self, region: Hashable) -> list[float]:
        """The region's raw error history, oldest first (the live list: do not modify)."""
        return self._monitor(region).errors

    def error_curve(self, region: Hashable) -> np.ndarray:
        """The errors the progress is computed on: raw (paper) or smoothed (authors).

        Returns
        -------
        ndarray of shape (n_errors,), float64
        """
        return smooth_errors(self._monitor(region).errors, self._smooth)

    def n_frames(self, region: Hashable) -> int:
        """``t_i``: frames learnt in the region."""
        return self._monitor(region).n_frames

    def latest_error(self, region: Hashable) -> float | None:
        """Latest error (smoothed in the authors' variant), None before any."""
        errs = self._monitor(region).errors
        if not errs:
            return None
        if self._smooth <= 1:
            return errs[-1]
        return float(np.mean(errs[-self._smooth :]))

    def uncertainty(self, region: Hashable) -> float | None:
        """Latest measured uncertainty of the region, None before any."""
        return self._monitor(region).uncertainty

    def in_rmax(self, region: Hashable) -> bool:
        """Whether the region is still in its R-MAX start: fewer than ``rmax_samples``
        frames learnt in it."""
        return self._monitor(region).n_frames < self.rmax_samples

    def lp(self, region: Hashable) -> float:
        """Learning progress ``LP_i`` (Eq. 3), signed; ``rmax_lp`` in the R-MAX start.

        Returns
        -------
        float
            ``rmax_lp`` while fewer than ``rmax_samples`` frames were learnt in the
            region (:meth:`in_rmax`), else ``lp_scale x learning_progress(curve, tau)``
            where ``curve`` is the error history, smoothed in the authors' variant.
        """
        mon = self._monitor(region)
        if mon.n_frames < self.rmax_samples or not self._measures_error:
            return self.rmax_lp  # (errors not measured: nothing reads it, the initial value)
        errs = mon.errors
        if mon._lp_cache is not None and mon._lp_cache[0] == len(errs):
            return mon._lp_cache[1]  # errors are only ever appended
        tail = errs[-(self.tau + self._smooth - 1) :]
        curve = smooth_errors(tail, self._smooth)
        value = self._lp_scale * learning_progress(curve, self.tau)
        mon._lp_cache = (len(errs), value)
        return value

    def progress(self, region: Hashable) -> float:
        """The progress reward of the region: :meth:`lp` under the ``sign`` rule
        (``|LP|``, ``LP`` or ``max(LP, 0)``); ``rmax_lp`` in the R-MAX start."""
        value = self.lp(region)
        if self.sign == "absolute":
            return abs(value)
        if self.sign == "clamped":
            return max(value, 0.0)
        return value

    def motivation(self, motivation: str | Motivation, region: Hashable) -> float:
        """Value of an intrinsic motivation (a name of :data:`MOTIVATIONS` or an instance)."""
        m = get_motivation(motivation) if isinstance(motivation, str) else motivation
        return float(m.value(self, region))

    def motivation_values(self, motivation: str | Motivation) -> np.ndarray:
        """Values of a motivation for all regions, in the order of :attr:`regions`.

        Returns
        -------
        ndarray of shape (n_regions,), float64
        """
        m = get_motivation(motivation) if isinstance(motivation, str) else motivation
        return np.array([m.value(self, r) for r in self.regions], dtype=np.float64)


__all__ = [
    "MEASURES",
    "MODES",
    "MOTIVATIONS",
    "VARIANTS",
    "ErrorMotivation",
    "Motivation",
    "NoveltyMotivation",
    "ProgressMotivation",
    "ProgressTracker",
    "RegionMonitor",
    "SIGNS",
    "UNCERTAINTY_FORMS",
    "UNCERTAINTY_UNMEASURED",
    "UNDEFINED_F1",
    "UncertaintyMotivation",
    "Variant",
    "as_mask_labels",
    "f1_error",
    "frame_uncertainty",
    "get_motivation",
    "learner_saliency",
    "learning_progress",
    "register_motivation",
    "smooth_errors",
]
