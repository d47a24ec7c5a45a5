"""The building as a registered Gymnasium environment (rliac.explore.gym_env).

The run tables of the strategies driven through the Gymnasium environment are compared
with those of the workflow's own functions (``simulate_job``, ``simulate``), called
here, so that the comparison follows whatever those functions do.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import gymnasium
import numpy as np
import pandas as pd
import pytest
import yaml
from gymnasium.utils.env_checker import check_env

from rliac.explore.gym_env import (
    ENV_ID,
    ExplorationGymEnv,
    GymStrategy,
    StrategyAgent,
    observation_of,
    rollout,
)
from rliac.explore.jobs import simulate_job
from rliac.explore.simulate import SimulationParams, simulate
from rliac.explore.strategies import STRATEGIES, register_strategy
from rliac.formats.actions import ACTIONS, LEARN
from rliac.formats.runs import write_run_table
from rliac.layout import SEQUENCE_FILES

SIMULATION = {"time_budget_s": 60.0}
LEARNER = {"n_estimators": 8, "max_depth": 6, "trees_per_update": 2}
PLANNER = {"episodes": 50, "horizon_s": 200.0}
BUILT_IN = ["iac", "rliac_backward", "rliac_forward", "rliac_time_aware", "rnd", "rnd_learn"]


def _env(world, **kwargs) -> ExplorationGymEnv:
    kwargs = {"simulation": SIMULATION, "learner": LEARNER, **kwargs}
    return ExplorationGymEnv(world=world, **kwargs)


def test_it_passes_gymnasiums_environment_checker(tiny_world):
    env = _env(tiny_world)
    check_env(env, skip_render_check=True)
    assert env.action_space == gymnasium.spaces.Discrete(6)
    assert set(env.observation_space) == {"region", "motivation", "time_s"}


def test_it_is_registered_and_made_by_name(tiny_world):
    env = gymnasium.make(ENV_ID, world=tiny_world, simulation=SIMULATION, learner=LEARNER)
    assert isinstance(env.unwrapped, ExplorationGymEnv)
    # the module:id form imports the module itself
    env2 = gymnasium.make(
        "rliac.explore.gym_env:rliac/Exploration-v0", world=tiny_world, simulation=SIMULATION
    )
    assert isinstance(env2.unwrapped, ExplorationGymEnv)
    obs, info = env.reset(seed=4)
    assert env.observation_space.contains(obs) and info["seed"] == 4
    assert info["action"] == "start" and info["travel_time_s"] == 0.0


def test_a_plain_loop_rewards_learning_and_ends_at_the_time_budget(tiny_world):
    env = _env(tiny_world)
    obs, info = env.reset(seed=0)
    total_time, steps, rewards = 0.0, 0, []
    terminated = truncated = False
    while not (terminated or truncated):
        action = LEARN if steps % 3 == 2 else env.action_space.sample()
        obs, reward, terminated, truncated, info = env.step(action)
        total_time += info["travel_time_s"]
        steps += 1
        if not info["learnt"]:
            assert reward == 0.0  # a move learns nothing
        else:
            rewards.append(reward)
            assert reward == env.unwrapped.world.tracker.progress(int(obs["region"]))
        assert info["row"]["step"] == steps and info["row"]["action"] == info["action"]
    assert terminated and not truncated
    assert (
        obs["time_s"][0] == pytest.approx(total_time) and total_time >= SIMULATION["time_budget_s"]
    )
    assert rewards and set(info["errors"]) == {"ra", "rb", "corridor"}
    assert 0.0 <= info["error"] <= 1.0


def test_error_decrease_sums_to_the_fall_of_the_error_and_the_action_cap_truncates(tiny_world):
    sim = {"time_budget_s": 1e6, "max_actions": 25}
    env = _env(tiny_world, simulation=sim, reward="error_decrease")
    _, info = env.reset(seed=1)
    start, total = info["error"], 0.0
    for k in range(25):
        _, reward, terminated, truncated, info = env.step(LEARN if k % 2 else 3)
        total += reward
    assert not terminated and truncated
    assert total == pytest.approx(start - info["error"])


def test_bad_arguments_are_named(tiny_world):
    with pytest.raises(ValueError, match="reward"):
        _env(tiny_world, reward="fun")
    with pytest.raises(ValueError, match="results= .* or world="):
        ExplorationGymEnv()
    with pytest.raises(ValueError, match="needs the region errors"):
        _env(tiny_world, reads=())
    env = _env(tiny_world)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not in Discrete"):
        env.step(6)


def _results_folder(inputs: dict, root: Path) -> Path:
    """The files of ``tiny_job_inputs`` where a results folder has them (rliac.layout),
    with the experiment's configuration."""
    for kind, key in (("region_frames", "frames"), ("region_centroids", "centroids")):
        for p in inputs[key]:
            seq = Path(p).name.split("_regions")[0].split("_centroids")[0]
            dest = root / SEQUENCE_FILES[kind].format(sequence=seq)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(p, dest)
    for p in inputs["samples"]:
        dest = root / SEQUENCE_FILES["samples"].format(sequence=Path(p).stem)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(p, dest)
    (root / "graphs").mkdir()
    shutil.copy(inputs["graph"], root / "graphs" / "short.json")
    cfg = {"simulation": SIMULATION, "learner": LEARNER, "planner": PLANNER, "progress": {}}
    (root / "config.yaml").write_text(yaml.safe_dump(cfg))
    return root


@pytest.mark.parametrize("strategy", BUILT_IN)
def test_strategies_through_gymnasium_write_the_workflows_run_tables(
    tmp_path, tiny_job_inputs, strategy
):
    """A results folder in, the same run table file, byte for byte, as the job's."""
    assert set(BUILT_IN) <= set(STRATEGIES)
    results = _results_folder(tiny_job_inputs, tmp_path / "results" / "tiny")
    job = tmp_path / "job.tsv"
    simulate_job(
        tiny_job_inputs["graph"],
        tiny_job_inputs["frames"],
        tiny_job_inputs["centroids"],
        tiny_job_inputs["samples"],
        strategy,
        "progress",
        7,
        SIMULATION,
        job,
        tmp_path / "job.mcap",
        learner=LEARNER,
        progress={},
        planner=PLANNER,
    )
    env = gymnasium.make(ENV_ID, results=results, **StrategyAgent.env_kwargs(strategy))
    table = rollout(env, StrategyAgent(env, strategy), seed=7)
    write_run_table(tmp_path / "gym.tsv", table)
    assert (tmp_path / "gym.tsv").read_bytes() == job.read_bytes()


@pytest.mark.parametrize("strategy", BUILT_IN)
def test_strategies_through_gymnasium_give_simulates_tables_exactly(tiny_world, strategy):
    g, regions, evaluation = tiny_world
    params = SimulationParams(time_budget_s=80.0)
    expected, _ = simulate(
        g, regions, evaluation, strategy, "progress", 3, params,
        learner_config=LEARNER, planner_config=PLANNER,
    )  # fmt: skip
    env = _env(tiny_world, simulation=params, **StrategyAgent.env_kwargs(strategy))
    table = rollout(env, StrategyAgent(env, strategy, planner=PLANNER), seed=3)
    pd.testing.assert_frame_equal(table, expected, check_exact=True)


class _Greedy(GymStrategy):
    """A test agent: learn where the motivation is highest, else move right."""

    def act(self, observation):
        here = int(observation["region"])
        best = int(np.argmax(observation["motivation"]))
        return LEARN if best == here else ACTIONS.index("right") + int(self.rng.integers(2)) - 1


@pytest.fixture
def greedy_strategy():
    register_strategy("test_gym_greedy")(_Greedy)
    yield "test_gym_greedy"
    del STRATEGIES["test_gym_greedy"]


def test_an_agent_of_ones_own_runs_in_the_workflow_and_through_gymnasium(
    tiny_world, greedy_strategy
):
    g, regions, evaluation = tiny_world
    params = SimulationParams(time_budget_s=60.0)
    expected, _ = simulate(
        g, regions, evaluation, greedy_strategy, "progress", 5, params, learner_config=LEARNER
    )
    assert (expected.action == "learn").any()
    env = _env(tiny_world, simulation=params, **StrategyAgent.env_kwargs(greedy_strategy))
    table = rollout(env, StrategyAgent(env, greedy_strategy), seed=5)
    pd.testing.assert_frame_equal(table, expected, check_exact=True)


def test_the_observation_of_a_view_is_the_environments(tiny_world):
    env = _env(tiny_world)
    obs, _ = env.reset(seed=2)
    env.step(LEARN)
    obs, *_ = env.step(LEARN)
    view_obs = observation_of(env.world.view(np.random.default_rng(0)))
    assert all(np.array_equal(obs[k], view_obs[k]) for k in obs)
    assert env.observation_space.contains(view_obs)


def test_the_docs_example_runs_on_a_results_folder(tmp_path, tiny_job_inputs, repo):
    import runpy

    results = _results_folder(tiny_job_inputs, tmp_path / "results" / "tiny")
    example = runpy.run_path(str(repo / "docs" / "gym_loop.py"))
    out = example["main"](str(results), "short", 0)
    assert out["time_s"] >= SIMULATION["time_budget_s"] and out["actions"]["learn"] > 0
    with pytest.raises(FileNotFoundError, match="no navigation graph 'long'.*found: short"):
        ExplorationGymEnv(results=results, graph="long")
