"""Intrinsic motivations: the reward of learning in a region (Section IV-C), the
extension point of the exploration.

A motivation is a class registered by name with :func:`register_motivation`
(:data:`MOTIVATIONS`); its ``value(tracker, region)`` is the reward of learning in the
region (Eq. 5), read from the region's meta-learner in the
:class:`rliac.explore.progress.ProgressTracker`:

``progress``
    the learning progress ``LP_i`` under the ``progress.sign`` rule (``|LP_i|`` by
    default; times ``1 + t_i`` in the authors' variant);
``error``
    the latest error ``Err_i`` (1.0 before any);
``novelty``
    ``1 / t_i`` with ``t_i`` the frames learnt in the region (1.0 when ``t_i = 0``);
``uncertainty``
    how fuzzy the learner's saliency maps of the region are
    (:func:`rliac.explore.progress.frame_uncertainty`; the top of the form's range
    before any measurement).

A motivation also says which of the meta-learners' measurements it reads
(:attr:`Motivation.measures`: ``"error"``, ``"uncertainty"``, both or none): a run
measures only those, which leaves every decision, and so the run, as it is (novelty
reads neither and its runs measure nothing).  A new motivation that does not say reads
both.

A new motivation is one class in a file of its own, ``motivation_<name>.py`` beside
this module (:mod:`rliac.explore.plugins`), and its name in ``simulation.motivations``::

    from rliac.explore.motivations import Motivation, register_motivation

    @register_motivation("frames")
    class Frames(Motivation):
        def value(self, tracker, region):
            return float(tracker.n_frames(region))
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import TYPE_CHECKING, ClassVar

from rliac.errors import ConfigError

if TYPE_CHECKING:
    from rliac.explore.progress import ProgressTracker

MEASURES = frozenset({"error", "uncertainty"})
"""What a meta-learner can measure on a region's frames: its error (``Err_i``, whose
history gives ``LP_i``) and the uncertainty of the learner's saliency maps."""

__all__ = [
    "MEASURES",
    "MOTIVATIONS",
    "ErrorMotivation",
    "Motivation",
    "NoveltyMotivation",
    "ProgressMotivation",
    "UncertaintyMotivation",
    "get_motivation",
    "register_motivation",
]


class Motivation:
    """An intrinsic motivation: the reward of learning in a region (Eq. 5).

    Subclasses implement :meth:`value` and are registered with
    :func:`register_motivation`, which sets :attr:`name`.
    """

    name: ClassVar[str] = ""
    measures: ClassVar[frozenset[str]] = MEASURES
    """The tracker's measurements :meth:`value` reads (a subset of :data:`MEASURES`):
    a run measures only these, so a measurement no value reads costs nothing.  The
    default is both, which is always right; a smaller set must hold every measurement
    :meth:`value` depends on, or the motivation would read unmeasured (initial)
    values."""

    def value(self, tracker: ProgressTracker, region: Hashable) -> float:
        """The motivation of ``region`` given the tracker's current state."""
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


MOTIVATIONS: dict[str, type[Motivation]] = {}
"""Registered motivation classes by name."""


def register_motivation(name: str) -> Callable[[type[Motivation]], type[Motivation]]:
    """Class decorator registering a :class:`Motivation` subclass under ``name``.

    Raises
    ------
    ValueError
        If another class is already registered under ``name``.

    Examples
    --------
    >>> @register_motivation("doc-example-constant")
    ... class Constant(Motivation):
    ...     def value(self, tracker, region):
    ...         return 1.0
    >>> "doc-example-constant" in MOTIVATIONS
    True
    >>> del MOTIVATIONS["doc-example-constant"]
    """

    def decorate(cls: type[Motivation]) -> type[Motivation]:
        other = MOTIVATIONS.get(name)
        if other is not None and other is not cls:
            raise ValueError(f"motivation {name!r} is already registered ({other.__name__})")
        cls.name = name
        MOTIVATIONS[name] = cls
        return cls

    return decorate


def get_motivation(name: str) -> Motivation:
    """A new instance of the motivation registered under ``name``.

    Raises
    ------
    ConfigError
        If no motivation has that name.
    """
    try:
        return MOTIVATIONS[name]()
    except KeyError:
        raise ConfigError(
            f"unknown intrinsic motivation {name!r} (known: {', '.join(sorted(MOTIVATIONS))})"
        ) from None


@register_motivation("progress")
class ProgressMotivation(Motivation):
    """``LP_i`` (Eq. 3, R-MAX start included) under the ``progress.sign`` rule
    (:meth:`ProgressTracker.progress`: ``|LP_i|`` by default); times ``1 + t_i`` in the
    authors' variant."""

    measures = frozenset({"error"})

    def value(self, tracker: ProgressTracker, region: Hashable) -> float:
        value = tracker.progress(region)
        if tracker.weighted_progress:
            return value * (1 + tracker.n_frames(region))
        return value


@register_motivation("error")
class ErrorMotivation(Motivation):
    """``Err_i``: the region's latest error (backward error in backward mode); 1.0 before any."""

    measures = frozenset({"error"})

    def value(self, tracker: ProgressTracker, region: Hashable) -> float:
        err = tracker.latest_error(region)
        return 1.0 if err is None else err


@register_motivation("novelty")
class NoveltyMotivation(Motivation):
    """``Nov_i = 1 / t_i``, ``t_i`` the frames learnt in the region; 1.0 when ``t_i = 0``."""

    measures = frozenset()

    def value(self, tracker: ProgressTracker, region: Hashable) -> float:
        return 1.0 / max(tracker.n_frames(region), 1)


@register_motivation("uncertainty")
class UncertaintyMotivation(Motivation):
    """``Unc_i``: the uncertainty of the region's saliency maps (:func:`frame_uncertainty`).

    Higher means fuzzier maps.  Measured whenever the region's errors are (see the
    module documentation), so in backward mode it is the current learner's value on
    the stored history.  Before any measurement a region gets the top of the form's
    range (:data:`UNCERTAINTY_UNMEASURED`: 1 for ``"authors"``, as the authors' code
    starts every region at 1; 0 for ``"paper"``), as error and novelty start at
    theirs, so that every region is tried.
    """

    measures = frozenset({"uncertainty"})

    def value(self, tracker: ProgressTracker, region: Hashable) -> float:
        unc = tracker.uncertainty(region)
        if unc is not None:
            return unc
        # imported here: rliac.explore.progress imports this module
        from rliac.explore.progress import UNCERTAINTY_UNMEASURED

        return UNCERTAINTY_UNMEASURED[tracker.uncertainty_form]
