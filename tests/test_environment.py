"""The robot's world (rliac.explore.environment) and the paper's mechanisms, on hand-made cases."""

from __future__ import annotations

import numpy as np
import pytest

from rliac.errors import ConfigError
from rliac.explore.environment import Evaluator, ExplorationEnv, SimulationParams
from rliac.explore.planner import LEARN, STAY, Planner, PlannerParams
from rliac.explore.progress import ProgressTracker
from rliac.explore.strategies import STRATEGIES
from tests.test_simulate import LEARNER, world  # noqa: F401  (the fixture)

RIGHT = 3


def _env(world, **params):  # noqa: F811
    g, regions, evaluation = world
    p = SimulationParams(time_budget_s=500.0, **params)
    env = ExplorationEnv(g, regions, evaluation, p, learner_config=LEARNER)
    return env


# ------------------------------------------------------------- what a learn grabs
def test_two_learns_in_place_grab_the_same_frame(world):  # noqa: F811
    env = _env(world)
    env.reset(3)
    start, pos = env.region, env.position
    X, y = env.regions[start].train[pos]
    s1 = env.step(LEARN)
    s2 = env.step(LEARN)
    assert (s1.cost_s, s2.cost_s) == (1.0, 1.0) and env.time_s == 2.0
    assert env.region == start and env.position == pos  # learning does not move the robot
    L = env.regions[start].learner
    forest = env.learners[L]
    assert forest.n_buffer_ == 2 * len(y)  # the same cells, twice
    assert np.array_equal(forest.buffer_X_[: len(y)], forest.buffer_X_[len(y) :])
    assert np.array_equal(forest.buffer_X_[: len(y)], X)
    mon = env.tracker.monitors[start]
    assert mon.n_frames == 2 and mon.frame_ids == [pos]  # stored once
    assert env.frames == 2 and env.frames_by[L] == 2


def test_a_stay_draws_a_new_position_and_costs_its_travel_time(world):  # noqa: F811
    env = _env(world)
    env.reset(0)
    region = env.region
    positions = set()
    for _ in range(30):
        before = env.time_s
        s = env.step(STAY)
        assert s.cost_s == env.travel_time_s[region, STAY] == env.time_s - before
        assert env.region == region and not s.learnt
        positions.add(env.position)
    assert positions == set(range(len(env.regions[region].frames)))  # every frame drawn


def test_fresh_frame_per_learn(world):  # noqa: F811
    env = _env(world, learn_grabs="fresh")
    env.reset(0)
    seen = set()
    for _ in range(30):
        env.step(LEARN)
        seen.add(env.position)
    assert len(seen) == len(env.regions[env.region].frames) and env.time_s == 30.0


def test_authors_rule_every_displacement_learns(world):  # noqa: F811
    env = _env(world, learn_grabs="authors")
    env.reset(0)
    region = env.region
    s = env.step(LEARN)  # not an action of its own: a stay, then a learn
    assert s.action == "stay+learn" and s.learnt
    assert s.cost_s == env.travel_time_s[region, STAY] + 1.0 and env.frames == 1
    move = int(np.flatnonzero(env.neighbours[env.region, :4] != env.region)[0])
    s = env.step(move)
    assert s.learnt and s.cost_s == env.travel_time_s[region, move] + 1.0 and env.frames == 2


def test_step_before_reset_and_bad_actions_fail(world):  # noqa: F811
    env = _env(world)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(LEARN)
    env.reset(0)
    with pytest.raises(ValueError, match="action 6"):
        env.step(6)


@pytest.mark.parametrize(
    "key, value",
    [
        ("learn_grabs", "sometimes"),
        ("epsilon_move", "jump"),
        ("iac_epsilon", 1.5),
        ("epsilon", float("nan")),
        ("time_budget_s", float("inf")),
    ],
)
def test_bad_simulation_options_are_refused_by_name(key, value):
    with pytest.raises(ConfigError, match=rf"simulation\.{key}"):
        SimulationParams.from_config({key: value})


# ---------------------------------------------------------------------- epsilon
def test_rliac_epsilon_step_is_one_random_move(world):  # noqa: F811
    g, _, _ = world
    env = _env(world, epsilon=1.0)
    env.reset(0)
    policy = STRATEGIES["rliac_backward"](
        env.neighbours, env.travel_time_s, params=env.params, planner={"episodes": 10}
    )
    rng = np.random.default_rng(1)
    moves = set()
    for _ in range(60):
        plan = policy.plan(env.view(rng))
        assert len(plan) == 1 and 0 <= plan[0] <= STAY  # one displacement, no learn
        region, before = env.region, env.time_s
        env.step(plan[0])
        assert env.time_s - before == env.travel_time_s[region, plan[0]]  # costs one move
        moves.add(plan[0])
    assert moves == {0, 1, 2, 3, 4}


def test_rliac_epsilon_trip_goes_to_a_random_region_and_learns(world):  # noqa: F811
    env = _env(world, epsilon=1.0, epsilon_move="trip")
    env.reset(0)
    policy = STRATEGIES["rliac_backward"](env.neighbours, env.travel_time_s, params=env.params)
    plan = policy.plan(env.view(np.random.default_rng(4)))
    assert plan[-1] == LEARN and all(a < LEARN for a in plan[:-1])


def test_iac_has_no_epsilon_by_default(world):  # noqa: F811
    env = _env(world)
    env.reset(0)
    iac = STRATEGIES["iac"](env.neighbours, env.travel_time_s, params=env.params)
    view = env.view(np.random.default_rng(0))
    view.motivation = np.array([0.0, 0.0, 0.0, 0.0, 1.0])  # region 4 is the most promising
    view.region = 4
    for _ in range(20):  # already there: a new position (stay), then learn; never elsewhere
        assert iac.plan(view) == [STAY, LEARN]
    iac_eps = STRATEGIES["iac"](
        env.neighbours, env.travel_time_s, params=SimulationParams(iac_epsilon=1.0)
    )
    assert any(iac_eps.plan(view) != [STAY, LEARN] for _ in range(20))


# ------------------------------------------------------------------ uncertainty
class _Fuzzy:
    """Saliency between 0.3 and 0.7, following feature 0: a fuzzy map."""

    def predict_proba(self, X):
        s = 0.3 + 0.4 * np.asarray(X, float)[:, 0] / 255.0
        return np.column_stack([1 - s, s])


class _Zero:
    """Saliency 0 everywhere: a constant map."""

    def predict_proba(self, X):
        return np.column_stack([np.ones(len(X)), np.zeros(len(X))])


@pytest.mark.parametrize("mode", ["paper", "exact"])
def test_default_uncertainty_learns_where_fuzzy_the_paper_form_parks(mode):
    """Two regions side by side: 0 (fuzzy maps) and 1 (constant maps), 4 s apart."""
    nb = np.array([[0, 0, 0, 1, 0], [1, 1, 0, 1, 1]])
    tt = np.array([[0.0, 0.0, 0.0, 4.0, 4.0], [0.0, 0.0, 4.0, 0.0, 4.0]])
    planner = Planner(nb, tt, PlannerParams(mode=mode, episodes=300, horizon_s=200.0), seed=0)
    X = np.arange(0, 256, 8, dtype=np.uint8)[:, None]
    labels = np.zeros(len(X), np.uint8)
    chosen = {}
    for form in ("authors", "paper"):
        t = ProgressTracker([0, 1], mode="backward", uncertainty=form)
        for region, learner in ((0, _Fuzzy()), (1, _Zero())):
            t.before_update(region, X, labels, learner)
            t.after_update(region, learner)
        values = t.motivation_values("uncertainty")
        chosen[form] = [planner.act(s, values) for s in (0, 1)]
        if form == "authors":
            # normalised map uniform on [0, 1]: mean(1 - 2|e - 0.5|) = 1/2; constant: 0
            assert values[0] == pytest.approx(0.5, abs=0.02) and values[1] == 0.0
        else:
            assert values[0] == pytest.approx(-0.1, abs=0.01) and values[1] == -0.5
    assert chosen["authors"] == [LEARN, 2]  # learns in the fuzzy region, leaves the constant one
    # the printed formula: learning always costs reward, moving is free; the robot leaves
    # the fuzzy region and never learns anywhere
    assert chosen["paper"][0] != LEARN and chosen["paper"][1] != LEARN


# ------------------------------------------------------------------ overall error
def test_overall_error_pools_pixels_per_region_and_drops_regions_without_salient():
    # learner 0: region A (2 frames), region B (1 frame); learner 1: a corridor region C
    # with no salient pixel.  Feature 0 of a cell is its id (A: 0-7, B: 8-11, C: 12-19).
    truth_a = np.array([[255, 0, 0, 0], [255, 255, 0, 128]], np.uint8)
    truth_b = np.array([[0, 0, 255, 255]], np.uint8)
    truth_c = np.zeros((2, 4), np.uint8)
    ids = np.arange(20, dtype=np.uint8)
    evaluation = {
        ("ra", 0): (0, ids[0:8].reshape(2, 4, 1), truth_a),
        ("ra", 1): (0, ids[8:12].reshape(1, 4, 1), truth_b),
        ("corr", 0): (1, ids[12:20].reshape(2, 4, 1), truth_c),
    }
    ev = Evaluator(evaluation, 2)
    assert ev.error == 1.0 and ev.error_all_frames == 1.0  # before learning

    class Pred:  # salient exactly on the listed cells
        def __init__(self, cells):
            self.cells = list(cells)

        def predict_proba(self, X):
            s = np.isin(np.asarray(X)[:, 0], self.cells).astype(float)
            return np.column_stack([1 - s, s])

    ev.update(0, Pred([0, 2, 4, 7, 8, 10]))
    # A frame 0: tp 1 (cell 0), fp 1 (cell 2); frame 1: tp 1 (4), fn 1 (5), cell 7 unknown.
    # A pooled: tp 2, fp 1, fn 1 -> F1 4/6.  B: tp 1 (10), fp 1 (8), fn 1 (11) -> F1 2/4.
    assert ev.region_f1[:2] == pytest.approx([4 / 6, 2 / 4])
    assert list(ev.evaluable) == [True, True, False]
    assert ev.error == pytest.approx(1 - (4 / 6 + 2 / 4) / 2)
    assert ev.learner_error(0) == pytest.approx(ev.error)
    assert ev.learner_error(1) == 1.0  # the corridor has no evaluable region
    # per frame: A0 F1 2/3, A1 2/3, B 1/2, the two corridor frames 0 (undefined)
    assert ev.error_all_frames == pytest.approx(1 - np.mean([2 / 3, 2 / 3, 1 / 2, 0, 0]))


def test_run_table_has_both_error_columns(world):  # noqa: F811
    from tests.test_simulate import _run

    table, _ = _run(world, "rnd_learn")
    assert {"error", "error_all_frames"} <= set(table.columns)
    # the corridor's frames (F1 0) weigh on the all-frames error, not on the regions' one
    assert (table.error_all_frames >= table.error - 1e-12).all()
    assert table.error.iloc[-1] < table.error.iloc[0] == 1.0
