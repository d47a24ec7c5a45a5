"""Exploration strategies (paper Section IV-B), one class each, registered by name.

A strategy sees only what a robot could know: the navigation graph, where it is, and
the intrinsic-motivation value of every region (computed by the meta-learners).  When
asked, it returns a *plan*: a list of primitive actions (the moves ``up`` / ``down`` /
``left`` / ``right`` / ``stay`` and ``learn``) that the simulation executes one by one
before asking again.

``rnd``               RND: pick a random region, go there along the shortest path, learn.
``iac``               IAC: the same, but the region with the highest learning progress.
``rnd_learn``         RND+learn: as RND, but learn once in every region passed on the way.
``rliac_forward``     RL-IAC with forward progress: one action at a time, chosen by the
                      Q-learning planner (paper Eq. 5-7) on the regions' motivations.
``rliac_backward``    RL-IAC with backward progress (the paper's proposal).
``rliac_time_aware``  an extension, not the paper's method: RL-IAC backward whose
                      planner discounts per simulated second (gamma^dt), so travel time
                      is a real cost (:mod:`rliac.explore.planner`, mode ``time_aware``).

RND, IAC and RND+learn go to a *position* in the target region, as the paper says:
the last move of the path draws it, and when the target is the region the robot is
in, a ``stay`` does (a new position inside the region), unless the world's learn
grabs a fresh frame anyway (``simulation.learn_grabs``, :mod:`rliac.explore.environment`).

Random choices (``simulation`` section): RL-IAC's epsilon-greedy move takes a fraction
``epsilon`` (0.1) of its decisions; ``epsilon_move`` says what it is: ``"action"`` (the
default) one uniformly random displacement action (up/down/left/right/stay, a
disallowed one being stay), or ``"trip"`` a shortest-path trip to a uniformly random
region, then learn.  IAC picks a random target instead of the one of highest
progress with probability ``iac_epsilon`` (the paper: none, 0).

Adding a strategy: one class with ``@register_strategy("name")`` and a ``plan`` method,
and the name in the configuration's ``simulation.strategies``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from rliac.explore.environment import SimulationParams, View
from rliac.explore.planner import Planner, PlannerParams
from rliac.formats.actions import LEARN, N_MOVES, STAY

STRATEGIES: dict[str, type[Strategy]] = {}


def register_strategy(name: str) -> Callable[[type[Strategy]], type[Strategy]]:
    """Class decorator: make a strategy available under ``name``."""

    def deco(cls: type[Strategy]) -> type[Strategy]:
        if name in STRATEGIES:
            raise ValueError(f"strategy {name!r} is registered twice")
        cls.name = name
        STRATEGIES[name] = cls
        return cls

    return deco


def path_moves(view: View, target: int) -> list[tuple[int, int]]:
    """``[(move, region_after)]`` along the shortest path from the robot to ``target``."""
    out = []
    s = view.region
    guard = 0
    while s != target:
        nxt = int(view.next_hop[s, target])
        moves = np.flatnonzero(view.neighbours[s, :4] == nxt)
        if nxt < 0 or len(moves) == 0:
            raise RuntimeError(f"no move from region {s} towards {target}")
        out.append((int(moves[0]), nxt))
        s = nxt
        guard += 1
        if guard > len(view.neighbours):
            raise RuntimeError("shortest path does not end")
    return out


def random_region(view: View) -> int:
    return int(view.rng.integers(len(view.neighbours)))


def argmax_random_tie(values: np.ndarray, rng: np.random.Generator) -> int:
    best = np.flatnonzero(values == values.max())
    return int(best[rng.integers(len(best))]) if len(best) > 1 else int(best[0])


class Strategy:
    """Base class: ``plan(view) -> list of action indices`` (0-4 moves, 5 learn).

    Parameters
    ----------
    neighbours, travel_time_s : (S, 5) arrays
        The navigation graph (next region and travel time of every move).
    params : SimulationParams or None
        The run's parameters (``epsilon``, ``epsilon_move``, ``iac_epsilon``).
    planner : mapping or None
        The ``planner`` configuration section (RL-IAC).
    seed : int
        Seed of the strategy's own generator, if it needs one besides ``view.rng``.
    """

    name: ClassVar[str] = ""
    progress_mode: ClassVar[str] = "backward"  # how the meta-learners measure progress
    reads: ClassVar[frozenset[str]] = frozenset({"motivation", "progress"})
    """What :meth:`plan` reads of the meta-learners through its view: ``"motivation"``
    (``view.motivation``), ``"progress"`` (``view.progress``, the regions' LP), both
    (the default, always right) or neither.  A run's meta-learners measure what the
    motivation reads (:attr:`rliac.explore.motivations.Motivation.measures`) if the
    strategy reads it, and the errors if it reads the progress; nothing else, since
    no decision depends on it."""

    def __init__(
        self,
        neighbours: np.ndarray,
        travel_time_s: np.ndarray,
        *,
        params: SimulationParams | None = None,
        planner: dict[str, Any] | None = None,
        seed: int = 0,
    ) -> None:
        self.params = SimulationParams() if params is None else params

    def plan(self, view: View) -> list[int]:
        raise NotImplementedError

    def _go_and_learn(self, view: View, target: int, *, learn_on_way: bool) -> list[int]:
        """Moves along the shortest path to a position in ``target``, then learn."""
        plan: list[int] = []
        visited = {view.region}
        for move, region in path_moves(view, target):
            plan.append(move)
            if learn_on_way and region != target and region not in visited:
                plan.append(LEARN)
            visited.add(region)
        if not plan and view.learn_grabs != "fresh":
            plan.append(STAY)  # a new position inside the region the robot is in
        plan.append(LEARN)
        return plan


@register_strategy("rnd")
class Random(Strategy):
    """RND: a random region, reached along the shortest path, then learn."""

    reads = frozenset()

    def plan(self, view: View) -> list[int]:
        return self._go_and_learn(view, random_region(view), learn_on_way=False)


@register_strategy("iac")
class IAC(Strategy):
    """IAC: the region of highest learning progress (random with probability ``iac_epsilon``).

    Its progress is measured forward, as in the classical IAC the paper compares with.
    """

    progress_mode = "forward"
    reads = frozenset({"motivation"})

    def plan(self, view: View) -> list[int]:
        eps = self.params.iac_epsilon
        if eps > 0 and view.rng.random() < eps:
            target = random_region(view)
        else:
            target = argmax_random_tie(view.motivation, view.rng)
        return self._go_and_learn(view, target, learn_on_way=False)


@register_strategy("rnd_learn")
class RandomLearn(Strategy):
    """RND+learn: as RND, learning once in every region passed on the way."""

    reads = frozenset()

    def plan(self, view: View) -> list[int]:
        return self._go_and_learn(view, random_region(view), learn_on_way=True)


@register_strategy("rliac_backward")
class RLIAC(Strategy):
    """RL-IAC: one action at a time, greedy on the Q matrix of the planner (Eq. 5-7),
    re-planned after every action; with probability ``epsilon`` a random move instead
    (``epsilon_move``: one random displacement action, or a trip to a random region)."""

    reads = frozenset({"motivation"})

    planner_mode: ClassVar[str] = "paper"

    def __init__(
        self,
        neighbours: np.ndarray,
        travel_time_s: np.ndarray,
        *,
        params: SimulationParams | None = None,
        planner: dict[str, Any] | None = None,
        seed: int = 0,
    ) -> None:
        super().__init__(neighbours, travel_time_s, params=params)
        # the planner section, with the learn time of the world (simulation.learn_time_s)
        planner_params = PlannerParams.from_config(planner, learn_time_s=self.params.learn_time_s)
        if type(self).planner_mode == "time_aware":  # the strategy's, never the section's
            planner_params = dataclasses.replace(planner_params, mode="time_aware")
        self.planner = Planner(
            neighbours,
            travel_time_s,
            planner_params,
            rng=np.random.default_rng(seed),
        )

    def plan(self, view: View) -> list[int]:
        if view.rng.random() < self.params.epsilon:
            if self.params.epsilon_move == "trip":
                return self._go_and_learn(view, random_region(view), learn_on_way=False)
            return [int(view.rng.integers(N_MOVES))]  # a disallowed move is stay
        return [int(self.planner.act(view.region, view.motivation))]


@register_strategy("rliac_forward")
class RLIACForward(RLIAC):
    """RL-IAC with the forward evaluation of progress."""

    progress_mode = "forward"


@register_strategy("rliac_time_aware")
class RLIACTimeAware(RLIAC):
    """Extension (not the paper's method): RL-IAC backward with a per-second discount."""

    planner_mode = "time_aware"
