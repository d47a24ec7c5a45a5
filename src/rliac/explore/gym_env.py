"""The building as a registered Gymnasium environment: ``rliac/Exploration-v0``.

:class:`ExplorationGymEnv` is a :class:`gymnasium.Env` around
:class:`rliac.explore.environment.ExplorationEnv`, so that any Gymnasium agent, wrapper
or tool runs on the building RL-IAC explores.  Importing this module registers it::

    import gymnasium
    import rliac.explore.gym_env  # noqa: F401  (registers rliac/Exploration-v0)

    env = gymnasium.make("rliac/Exploration-v0", results="results/ci", graph="short")

or, without the import, ``gymnasium.make("rliac.explore.gym_env:rliac/Exploration-v0", ...)``
(Gymnasium imports the module named before the colon).

The building
    ``results=`` a results folder of the workflow (``results/<experiment>``, once its
    ``samples`` and ``navigation_graph`` rules have run, e.g. after the CI subset):
    the graph ``graphs/<graph>.json``, the region tables and the learning samples of
    the graph's sequences (:func:`world_from_results`), and the folder's
    ``config.yaml`` for the ``simulation``, ``learner``, ``progress`` and ``planner``
    sections not given as arguments.  Or ``world=`` a prepared ``(graph, regions,
    evaluation)`` (:func:`rliac.explore.jobs.load_world`,
    :func:`rliac.explore.environment.prepare`).

Actions: ``Discrete(6)`` in the paper's order (:data:`rliac.formats.actions.ACTIONS`):
``up``, ``down``, ``left``, ``right``, ``stay``, ``learn``.  A move the graph does not
allow is ``stay``; what a learn grabs follows ``simulation.learn_grabs``.

Observation: a ``Dict`` of what a strategy may see (:class:`rliac.explore.environment.View`):

=============  ===================================  ===============================
``region``     ``Discrete(S)``                      where the robot is
``motivation`` ``Box(-inf, inf, (S,), float64)``    the regions' intrinsic motivation
                                                    (``motivation=``, default LP)
``time_s``     ``Box(0, inf, (1,), float64)``       simulated seconds so far
=============  ===================================  ===============================

Reward (``reward=``)
    ``"progress"`` (default, the paper's reward of Eq. 5 with the ``progress``
    motivation): after a step that learnt a frame, the learning progress ``LP_i`` of
    the region learnt in under ``progress.sign`` (``|LP|`` by default;
    :meth:`rliac.explore.progress.ProgressTracker.progress`); 0 for a step that learnt
    nothing (a move).  It needs the region errors measured
    (``"progress"`` in ``reads``, the default).
    ``"error_decrease"``: the decrease of the overall error (``error`` of the run table)
    over the step, ``error_before - error_after``; it sums over an episode to the
    error's fall since the start.

Episode end: ``terminated`` once the simulated time reaches ``simulation.time_budget_s``
(time is in the observation, so this is the task's own end), ``truncated`` when the
action cap ``simulation.max_actions`` is reached first.

``info`` (of ``reset`` and of every ``step``)
    ``seed`` (reset only): the run's seed, as in the workflow's runs;
    ``action``: the action as the run table logs it (``"up"``, ``"learn"``,
    ``"right+learn"``, ...; ``"start"`` at reset); ``travel_time_s``: what the step
    cost in simulated seconds (0 at reset); ``learnt``: whether a frame was learnt;
    ``error``, ``error_all_frames`` and ``errors`` (each learner's error, by name): the
    evaluation on the held-out frames, for the experimenter: a robot could not see it,
    and an agent compared with the paper's strategies must not read it;
    ``progress``: ``(S,)`` the regions' LP (the view's ``progress``);
    ``row``: the run table's row of the state (:meth:`ExplorationEnv.record`,
    :mod:`rliac.formats.runs`), so that the rows of an episode are its run table.

Strategies through the environment
    :class:`StrategyAgent` drives the environment with a registered strategy
    (:data:`rliac.explore.strategies.STRATEGIES`: the built-in ones and plugins) and
    :func:`rollout` runs one episode into a run table: with the environment made by
    :meth:`StrategyAgent.env_kwargs` and the same seed and sections, it is the run
    table of the workflow's job (``rliac.explore.jobs.simulate_job``).

An agent of your own as a strategy
    A subclass of :class:`GymStrategy` with ``act(observation) -> action`` (and
    ``self.rng``, the strategy's random stream) and ``@register_strategy("name")``
    in ``src/rliac/explore/strategy_<name>.py`` (:mod:`rliac.explore.plugins`) drives
    this environment (:class:`StrategyAgent`) and the workflow's runs alike.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import pandas as pd
import yaml
from gymnasium import spaces

from rliac.explore.environment import ExplorationEnv, SimulationParams, View
from rliac.explore.progress import get_motivation
from rliac.explore.simulate import strategy_class, strategy_policy
from rliac.explore.strategies import Strategy
from rliac.formats.actions import LEARN, N_ACTIONS

ENV_ID = "rliac/Exploration-v0"
"""The Gymnasium id of :class:`ExplorationGymEnv`."""

REWARDS = ("progress", "error_decrease")
"""Values of ``reward=`` (module documentation)."""

SECTIONS = ("simulation", "learner", "progress", "planner")
"""The configuration sections a run reads, taken from a results folder's ``config.yaml``."""


def world_from_results(results: str | Path, graph: str = "short") -> tuple[Any, list, dict]:
    """``(graph, regions, evaluation)`` of the navigation graph ``graph`` of a results
    folder (``results/<experiment>``): the files the workflow's ``simulate`` rule reads
    (:mod:`rliac.layout`), read by :func:`rliac.explore.jobs.load_world`."""
    from rliac.explore.jobs import load_world
    from rliac.formats.graph import read_graph
    from rliac.layout import SEQUENCE_FILES

    root = Path(results)
    graph_path = root / "graphs" / f"{graph}.json"
    if not graph_path.is_file():
        found = sorted(p.stem for p in (root / "graphs").glob("*.json"))
        raise FileNotFoundError(
            f"{graph_path}: no navigation graph '{graph}' in {root} (found: "
            f"{', '.join(found) or 'none; run the workflow up to its navigation_graph rule'})"
        )
    sequences = list(dict.fromkeys(r.frames[0] for r in read_graph(graph_path).regions))

    def paths(kind: str) -> list[Path]:
        return [root / SEQUENCE_FILES[kind].format(sequence=s) for s in sequences]

    return load_world(
        graph_path, paths("region_frames"), paths("region_centroids"), paths("samples")
    )


def results_config(results: str | Path) -> dict[str, Any]:
    """The sections :data:`SECTIONS` of a results folder's ``config.yaml`` (the
    experiment's configuration, every default filled in); empty without the file."""
    path = Path(results) / "config.yaml"
    if not path.is_file():
        return {}
    cfg = yaml.safe_load(path.read_text()) or {}
    return {k: cfg[k] for k in SECTIONS if isinstance(cfg.get(k), dict)}


class ExplorationGymEnv(gymnasium.Env):
    """The building RL-IAC explores, as a Gymnasium environment (module documentation).

    Parameters
    ----------
    results : path, optional
        A results folder (:func:`world_from_results`); or ``world``.
    graph : str
        The navigation graph of the results folder (``short``, ``long``).
    world : (graph, regions, evaluation), optional
        A prepared building.
    simulation, learner, progress : mapping, optional
        The configuration sections (a results folder's ``config.yaml`` otherwise, then
        the schema's defaults); ``simulation`` may be a :class:`SimulationParams`.
    motivation : str
        The intrinsic motivation observed (:data:`rliac.explore.progress.MOTIVATIONS`).
    progress_mode : {"backward", "forward"}
        How the meta-learners measure progress.
    reads : collection of str
        What the agent reads of the meta-learners (``"motivation"``, ``"progress"``):
        the meta-learners measure only that (:class:`ExplorationEnv`); both by default.
    reward : {"progress", "error_decrease"}
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        results: str | Path | None = None,
        graph: str = "short",
        *,
        world: tuple[Any, list, dict] | None = None,
        simulation: Mapping[str, Any] | SimulationParams | None = None,
        learner: Mapping[str, Any] | None = None,
        progress: Mapping[str, Any] | None = None,
        motivation: str = "progress",
        progress_mode: str = "backward",
        reads: Collection[str] = ("motivation", "progress"),
        reward: str = "progress",
    ) -> None:
        if (results is None) == (world is None):
            raise ValueError("give the building as results= (a results folder) or world=")
        if reward not in REWARDS:
            raise ValueError(f"reward: expected one of {', '.join(REWARDS)}, got {reward!r}")
        sections = results_config(results) if results is not None else {}
        if world is None:
            world = world_from_results(results, graph)
        if simulation is None:
            simulation = sections.get("simulation")
        params = (
            simulation
            if isinstance(simulation, SimulationParams)
            else SimulationParams.from_config(simulation)
        )
        self.planner_config = sections.get("planner")
        """The results folder's ``planner`` section (what :class:`StrategyAgent` uses)."""
        self.reward_kind = reward
        self.motivation = motivation
        g, regions, evaluation = world
        self.world = ExplorationEnv(
            g,
            regions,
            evaluation,
            params,
            learner_config=learner if learner is not None else sections.get("learner"),
            progress_config=progress if progress is not None else sections.get("progress"),
            progress_mode=progress_mode,
            motivation=motivation,
            reads=frozenset(reads),
        )
        if reward == "progress" and "error" not in self.world.measures:
            raise ValueError(
                'reward="progress" needs the region errors measured: "progress" in reads, '
                'or "motivation" in reads with a motivation that reads the errors; '
                'or reward="error_decrease"'
            )
        n = self.world.n_regions
        self.action_space = spaces.Discrete(N_ACTIONS)
        self.observation_space = spaces.Dict(
            {
                "region": spaces.Discrete(n),
                "motivation": spaces.Box(-np.inf, np.inf, (n,), np.float64),
                "time_s": spaces.Box(0.0, np.inf, (1,), np.float64),
            }
        )

    # what every strategy may know of the building (the navigation graph)
    @property
    def params(self) -> SimulationParams:
        return self.world.params

    @property
    def neighbours(self) -> np.ndarray:
        """(S, 5) int: the next region of every move (itself where not allowed)."""
        return self.world.neighbours

    @property
    def travel_time_s(self) -> np.ndarray:
        """(S, 5) float: the travel time of every move."""
        return self.world.travel_time_s

    @property
    def next_hop(self) -> np.ndarray:
        """(S, S) int: the first region on the shortest path from s to t."""
        return self.world.next_hop

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start a run of ``seed`` (the workflow's seed of a run); without a seed, one
        drawn from the environment's generator (:attr:`np_random`)."""
        super().reset(seed=seed)
        run_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31))
        self.world.reset(run_seed)
        obs, info = self._observe("start", 0.0, False)
        info["seed"] = run_seed
        return obs, info

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        before = self.world.evaluator.error
        step = self.world.step(int(action))
        obs, info = self._observe(step.action, step.cost_s, step.learnt)
        if self.reward_kind == "progress":
            reward = float(self.world.tracker.progress(step.region)) if step.learnt else 0.0
        else:
            reward = float(before - info["error"])
        terminated = bool(self.world.time_s >= self.params.time_budget_s)
        truncated = bool(not terminated and self.world.steps >= self.params.max_actions)
        return obs, reward, terminated, truncated, info

    def _observe(self, action: str, cost_s: float, learnt: bool):
        w = self.world
        view = w.view(self.np_random)  # its rng is not used here
        obs = {
            "region": np.int64(w.region),
            "motivation": np.asarray(view.motivation, np.float64),
            "time_s": np.array([w.time_s], np.float64),
        }
        row = w.record(w.steps, action)
        error, error_all_frames, learner_errors = w.evaluator.summary()
        info = {
            "action": action,
            "travel_time_s": float(cost_s),
            "learnt": bool(learnt),
            "error": error,
            "error_all_frames": error_all_frames,
            "errors": dict(zip(w.learner_names, learner_errors, strict=True)),
            "progress": np.asarray(view.progress, np.float64),
            "row": row,
        }
        return obs, info


def observation_of(view: View) -> dict[str, Any]:
    """The observation of :class:`ExplorationGymEnv` in the state a strategy's view shows."""
    return {
        "region": np.int64(view.region),
        "motivation": np.asarray(view.motivation, np.float64),
        "time_s": np.array([view.time_s], np.float64),
    }


class GymStrategy(Strategy):
    """A strategy written as a Gymnasium agent: ``act(observation) -> action``.

    ``observation`` is :class:`ExplorationGymEnv`'s; ``self.rng`` is the strategy's own
    random stream and ``self.neighbours``, ``self.travel_time_s`` the navigation graph
    (``(S, 5)`` arrays).  Registered with ``@register_strategy("name")``, it runs in
    the workflow as any strategy does (one action per plan) and through the Gymnasium
    environment (:class:`StrategyAgent`).
    """

    reads = frozenset({"motivation"})

    def __init__(self, neighbours, travel_time_s, *, params=None, planner=None, seed=0) -> None:
        super().__init__(neighbours, travel_time_s, params=params, planner=planner, seed=seed)
        self.neighbours = neighbours
        self.travel_time_s = travel_time_s
        self.rng: np.random.Generator | None = None

    def act(self, observation: dict[str, Any]) -> int:
        raise NotImplementedError

    def plan(self, view: View) -> list[int]:
        self.rng = view.rng
        return [int(self.act(observation_of(view)))]


class StrategyAgent:
    """A registered strategy (:data:`~rliac.explore.strategies.STRATEGIES`) acting in an
    :class:`ExplorationGymEnv`: it sees the observation, the regions' LP of ``info`` and
    the navigation graph, which is what the strategy sees in the workflow's runs.

    Parameters
    ----------
    env : ExplorationGymEnv (or a wrapper of one)
    strategy : str
    planner : mapping, optional
        The ``planner`` section (RL-IAC); the results folder's otherwise.
    """

    def __init__(self, env: gymnasium.Env, strategy: str, *, planner: Mapping | None = None):
        self.env = env.unwrapped
        self.cls = strategy_class(strategy, self.env.motivation)
        self.planner = dict(planner) if planner is not None else self.env.planner_config
        self.policy: Strategy | None = None

    @staticmethod
    def env_kwargs(strategy: str, motivation: str = "progress") -> dict[str, Any]:
        """The environment's arguments for ``strategy`` as the workflow runs it:
        ``motivation``, the strategy's ``progress_mode`` and ``reads`` (so that the
        meta-learners measure what they measure in the workflow), and ``reward``:
        ``"progress"`` where the run measures the region errors, ``"error_decrease"``
        otherwise (RND does not read them; a reward enters no built-in strategy's
        decisions)."""
        cls = strategy_class(strategy, motivation)
        measured = get_motivation(motivation).measures if "motivation" in cls.reads else set()
        errors = "error" in measured or "progress" in cls.reads
        return {
            "motivation": motivation,
            "progress_mode": cls.progress_mode,
            "reads": cls.reads,
            "reward": "progress" if errors else "error_decrease",
        }

    def reset(self, seed: int) -> None:
        """A new run of ``seed`` (``info["seed"]`` of the environment's reset)."""
        self.policy, self.rng = strategy_policy(
            self.cls, self.env.world, seed, self.env.params, self.planner
        )
        self.plan: list[int] = []

    def act(self, observation: Mapping[str, Any], info: Mapping[str, Any]) -> int:
        """The next action: the strategy plans when its last plan is done."""
        if self.policy is None:
            raise RuntimeError("call reset(seed) before act()")
        if not self.plan:
            view = View(
                region=int(observation["region"]),
                neighbours=self.env.neighbours,
                travel_time_s=self.env.travel_time_s,
                next_hop=self.env.next_hop,
                motivation=np.asarray(observation["motivation"]),
                progress=np.asarray(info["progress"]),
                rng=self.rng,
                learn_grabs=self.env.params.learn_grabs,
                time_s=float(observation["time_s"][0]),
            )
            self.plan = [int(a) for a in self.policy.plan(view)]
            if not self.plan:
                raise RuntimeError(f"strategy {self.cls.name} returned an empty plan")
        a = self.plan.pop(0)
        if not 0 <= a <= LEARN:
            raise ValueError(f"strategy {self.cls.name} planned action {a}")
        return a


def rollout(env: gymnasium.Env, agent: StrategyAgent, seed: int) -> pd.DataFrame:
    """One episode of ``agent`` from ``seed``: its run table (the ``row`` of every
    ``info``, :mod:`rliac.formats.runs`)."""
    obs, info = env.reset(seed=seed)
    agent.reset(info["seed"])
    rows = [info["row"]]
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        rows.append(info["row"])
        done = terminated or truncated
    return pd.DataFrame(rows)


if ENV_ID not in gymnasium.registry:  # also imported by make("rliac.explore.gym_env:...")
    gymnasium.register(id=ENV_ID, entry_point=f"{__name__}:ExplorationGymEnv")

__all__ = [
    "ENV_ID",
    "REWARDS",
    "ExplorationGymEnv",
    "GymStrategy",
    "StrategyAgent",
    "observation_of",
    "results_config",
    "rollout",
    "world_from_results",
]
