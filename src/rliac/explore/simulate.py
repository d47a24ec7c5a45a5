"""One simulated exploration run: a strategy acting in the building until time runs out.

The world is :class:`rliac.explore.environment.ExplorationEnv`: the navigation graph,
the regions' frames, the learners, the meta-learners and the evaluation.  A run is
the loop of a Gymnasium-style agent::

    env.reset(seed)
    while not env.done:
        plan = plan or strategy.plan(env.view(rng))   # what a robot could know
        env.step(plan.pop(0))                          # what the action cost
        record the state                               # one row of the run table

After every action the state is recorded: simulated time, frames learnt, where the
robot is, the overall error (``error``, and ``error_all_frames``) and each learner's
error and frames (:mod:`rliac.formats.runs`).  The strategy draws its random numbers
from the fourth stream of the run's seed (:func:`rliac.explore.environment.seed_streams`).
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import pandas as pd

from rliac.errors import ConfigError
from rliac.explore import progress as progress_mod
from rliac.explore.environment import (
    ExplorationEnv,
    RegionFrames,
    SimulationParams,
    frame_errors,
    prepare,
    seed_streams,
)
from rliac.explore.plugins import load_plugins
from rliac.explore.strategies import STRATEGIES, Strategy
from rliac.formats.graph import NavigationGraph

log = logging.getLogger(__name__)

__all__ = [
    "RegionFrames",
    "SimulationParams",
    "frame_errors",
    "prepare",
    "simulate",
    "strategy_class",
    "strategy_policy",
]


def strategy_class(strategy: str, motivation: str) -> type[Strategy]:
    """The class of the strategy named ``strategy`` (plugins loaded), once ``strategy``
    and ``motivation`` are known names; a :class:`ConfigError` otherwise."""
    load_plugins()
    if strategy not in STRATEGIES:
        raise ConfigError(f"unknown strategy '{strategy}' (known: {', '.join(sorted(STRATEGIES))})")
    if motivation not in progress_mod.MOTIVATIONS:
        raise ConfigError(
            f"unknown motivation '{motivation}' "
            f"(known: {', '.join(sorted(progress_mod.MOTIVATIONS))})"
        )
    return STRATEGIES[strategy]


def strategy_policy(
    cls: type[Strategy],
    env: ExplorationEnv,
    seed: int,
    params: SimulationParams,
    planner_config: dict[str, Any] | None = None,
) -> tuple[Strategy, np.random.Generator]:
    """The strategy of a run of ``seed`` in ``env`` and the random stream it sees in its
    views: both from the fourth stream of the seed (:func:`seed_streams`)."""
    strat_ss = seed_streams(seed)[3]
    policy = cls(
        env.neighbours,
        env.travel_time_s,
        params=params,
        planner=planner_config,
        seed=int(strat_ss.generate_state(1)[0]),
    )
    return policy, np.random.default_rng(strat_ss)


def simulate(
    graph: NavigationGraph,
    regions: list[RegionFrames],
    evaluation: dict,
    strategy: str,
    motivation: str,
    seed: int,
    params: SimulationParams,
    *,
    learner_config: dict[str, Any] | None = None,
    progress_config: dict[str, Any] | None = None,
    planner_config: dict[str, Any] | None = None,
    logger: logging.Logger | None = None,
) -> tuple[pd.DataFrame, list[dict[str, Any]]]:
    """Run one exploration; return the run table and the planning records for the log.

    Each planning record is ``{"time_s", "region", "lp", "motivation"}``: what the
    strategy saw when it made a plan (``lp`` empty when the run measures no error,
    ``motivation`` empty when the strategy reads none: :attr:`ExplorationEnv.measures
    <rliac.explore.environment.ExplorationEnv>`).  The table's ``attrs["decided"]`` says which of
    the choices read only under a condition decided anything in the run
    (:meth:`ExplorationEnv.decided_choices`; written to the run log).
    """
    logger = logger or log
    cls = strategy_class(strategy, motivation)
    env = ExplorationEnv(
        graph,
        regions,
        evaluation,
        params,
        learner_config=learner_config,
        progress_config=progress_config,
        progress_mode=cls.progress_mode,
        motivation=motivation,
        reads=cls.reads,
    )
    env.reset(seed)
    policy, strat_rng = strategy_policy(cls, env, seed, params, planner_config)
    rows = [env.record(0, "start")]
    records: list[dict[str, Any]] = []
    plan: list[int] = []
    while not env.done:
        if not plan:
            view = env.view(strat_rng)
            plan = [int(a) for a in policy.plan(view)]
            if not plan:
                raise RuntimeError(f"strategy {strategy} returned an empty plan")
            records.append(
                {
                    "time_s": env.time_s,
                    "region": env.region,
                    "lp": view.progress.tolist() if "error" in env.measures else [],
                    "motivation": view.motivation.tolist() if "motivation" in env.reads else [],
                }
            )
        step = env.step(plan.pop(0))
        rows.append(env.record(env.steps, step.action))
    logger.info(
        "%s/%s seed %d: %d actions, %d frames learnt, %.0f s, final error %.4f (all frames %.4f)",
        strategy,
        motivation,
        seed,
        env.steps,
        env.frames,
        env.time_s,
        env.evaluator.error,
        env.evaluator.error_all_frames,
    )
    table = pd.DataFrame(rows)
    table.attrs["decided"] = env.decided_choices()
    return table, records
