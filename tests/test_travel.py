"""Travel times of the runs (rliac.explore.travel) and the mechanisms that decide
whether a robot keeps learning: the sign of progress, ties, R-MAX and travel cost."""

from __future__ import annotations

import numpy as np
import pytest

from rliac.errors import ConfigError
from rliac.explore.travel import (
    AUTHORS_MOVE_TIME_S,
    median_times_by_kind,
    move_kinds,
    travel_time_array,
    with_travel_times,
)

from .conftest import simulate_world
from .test_simulate import _graph


def test_move_kinds_of_a_hand_made_building():
    # room A (0, 1) - corridor (2) - room B (3, 4), in a row (left/right moves)
    kinds = move_kinds(_graph())
    up, down, left, right, stay = range(5)
    assert kinds[0, right] == "room" and kinds[1, left] == "room"
    assert kinds[1, right] == "door" and kinds[2, left] == "door" and kinds[2, right] == "door"
    assert kinds[0, left] == "stay" and kinds[0, up] == "stay"  # not allowed: a stay
    assert all(kinds[i, stay] == "stay" for i in range(5))


def test_kinds_take_the_authors_times_and_the_scale_multiplies_every_move():
    g = _graph()
    tt = travel_time_array(g)
    assert tt[0, 3] == 8.0 and tt[1, 3] == 16.0 and tt[0, 4] == 4.0 and tt[0, 0] == 4.0
    assert np.array_equal(travel_time_array(g, "distance"), g.travel_time_array())
    np.testing.assert_array_equal(travel_time_array(g, travel_scale=2.5), 2.5 * tt)
    own = travel_time_array(g, "kinds", {"room": 3.0})
    assert own[0, 3] == 3.0 and own[1, 3] == AUTHORS_MOVE_TIME_S["door"]
    with pytest.raises(ConfigError, match="simulation.travel_times"):
        travel_time_array(g, "walking")
    with pytest.raises(ConfigError, match="simulation.move_time_s.lift"):
        travel_time_array(g, "kinds", {"lift": 3.0})
    with pytest.raises(ConfigError, match="simulation.move_time_s.room"):
        travel_time_array(g, "kinds", {"room": -1.0})
    medians = median_times_by_kind(g, tt)
    assert medians == {
        "room": 8.0,
        "door": 16.0,
        "corridor": pytest.approx(np.nan, nan_ok=True),
        "stay": 4.0,
    }


def test_the_world_and_its_shortest_paths_use_the_run_travel_times():
    g = _graph()
    retimed = with_travel_times(g, travel_time_array(g, travel_scale=3.0))
    assert retimed.regions[0].travel_time_s == {
        "up": None,
        "down": None,
        "left": None,
        "right": 24.0,
        "stay": 12.0,
    }
    dist, _ = retimed.shortest_paths()
    assert dist[0, 4] == pytest.approx(3.0 * (8.0 + 16.0 + 16.0 + 8.0))


@pytest.mark.parametrize("scale", [0.5, 4.0])
def test_a_run_spends_the_scaled_times(tiny_world, scale):
    from rliac.config import validate_config

    cfg = validate_config(
        {"experiment": "t", "simulation": {"time_budget_s": 200.0, "travel_scale": scale}}
    )
    table, _ = simulate_world(tiny_world, "rnd", "progress", cfg, seed=1)
    moved = table[table["action"].isin(["up", "down", "left", "right", "stay"])]
    dt = table["time_s"].diff().loc[moved.index]
    allowed = {scale * t for t in AUTHORS_MOVE_TIME_S.values() if t != 14.0}
    assert set(np.round(dt, 6)) <= {round(t, 6) for t in allowed}
    assert len(moved) > 0


def _negative_world_run(tiny_world, strategy, sign, ties="random", seed=0):
    """A world in which every region's learning progress is negative for the whole run
    (its R-MAX value -0.5, never left: rmax_samples 10 000), no random move."""
    from rliac.config import validate_config

    cfg = validate_config(
        {
            "experiment": "t",
            "simulation": {"time_budget_s": 300.0, "epsilon": 0.0},
            "progress": {"sign": sign, "rmax_lp": -0.5, "rmax_samples": 10_000},
            "planner": {"episodes": 50, "horizon_s": 200.0, "ties": ties},
            "learner": {"n_estimators": 4, "max_depth": 4, "trees_per_update": 2},
        }
    )
    table, _ = simulate_world(tiny_world, strategy, "progress", cfg, seed=seed)
    return table


@pytest.mark.parametrize("strategy", ["rliac_backward", "rliac_forward", "rliac_time_aware"])
def test_with_every_progress_negative_the_default_keeps_learning_and_signed_stops(
    tiny_world, strategy
):
    signed = _negative_world_run(tiny_world, strategy, "signed")
    assert signed["frames"].iloc[-1] == 0  # learn is worth less than any move, for ever
    absolute = _negative_world_run(tiny_world, strategy, "absolute")  # the default
    assert absolute["frames"].iloc[-1] > 50
    # clamped: every reward 0, every action tied: the random tie-break learns now and then
    clamped = _negative_world_run(tiny_world, strategy, "clamped")
    assert 0 < clamped["frames"].iloc[-1] < absolute["frames"].iloc[-1]


def test_with_every_progress_negative_the_first_rule_walks_up_for_ever(tiny_world):
    first = _negative_world_run(tiny_world, "rliac_backward", "signed", ties="first")
    moves = first["action"].iloc[1:]
    assert set(moves) == {"up"}  # the first action wins every tie: a 4 s stay, for ever
    spread = _negative_world_run(tiny_world, "rliac_backward", "signed")["action"].iloc[1:]
    assert set(spread) >= {"up", "down", "left", "right", "stay"}
    assert (spread == "up").mean() < 0.35


def test_learning_stops_of_the_negative_world(tiny_world):
    from rliac.analysis.runs import RunKey
    from rliac.analysis.summary import after_last_learn, learning_stops

    runs = {
        RunKey("short", "rliac_backward", "progress", k): _negative_world_run(
            tiny_world, "rliac_backward", sign, seed=k
        )
        for k, sign in enumerate(["signed", "signed", "absolute"])
    }
    shares = [after_last_learn(t, 300.0) for t in runs.values()]
    assert shares[:2] == [1.0, 1.0] and shares[2] < 0.1
    table = learning_stops(runs, 300.0)
    row = table.iloc[0]
    assert (row["seeds"], row["stopped_runs"]) == (3, 2)
    assert row["stopped_share"] == pytest.approx(2 / 3)
    assert row["after_last_learn_median"] == 1.0 and row["after_last_learn_max"] == 1.0
