"""Simulated exploration on a tiny hand-made building: strategies, bookkeeping, runs."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rliac.errors import ConfigError, DataError
from rliac.explore.simulate import SimulationParams, frame_errors, prepare, simulate
from rliac.explore.strategies import STRATEGIES, Strategy, View, path_moves, register_strategy
from rliac.formats.graph import graph_from_dict
from rliac.formats.regions import RegionTable
from rliac.formats.runs import BASE_COLUMNS, read_run_table, write_run_table
from rliac.formats.samples import Samples

GRID = 6
N_FRAMES = 12  # per sequence: regions 0 and 1, 6 frames each, 2 of them held out


def _samples(seq: str, rng: np.random.Generator, salient: bool) -> Samples:
    """Frames whose cells are salient exactly when feature 0 is high: learnable."""
    n, c = GRID * GRID, 39
    feats = rng.integers(0, 256, (N_FRAMES, n, c), dtype=np.uint8)
    truth = (
        np.where(feats[:, :, 0] > 160, 255, 0).astype(np.uint8)
        if salient
        else np.zeros((N_FRAMES, n), np.uint8)
    )
    seg = truth.copy()
    seg[rng.random(seg.shape) < 0.3] = 128  # the segmentation leaves some cells unknown
    return Samples(
        frames=np.arange(1, N_FRAMES + 1),
        features=feats,
        segmentation=seg,
        groundtruth=truth,
        meta={"sequence": seq, "role": "room" if salient else "corridor"},
    )


def _table(seq: str) -> RegionTable:
    frames = np.arange(1, N_FRAMES + 1)
    region = (frames > N_FRAMES // 2).astype(int)
    role = np.where(frames % 3 == 0, "eval", "train")
    f = pd.DataFrame({"sequence": seq, "frame": frames, "region": region, "role": role})
    c = pd.DataFrame(
        {
            "sequence": seq,
            "region": [0, 1],
            "x_m": [0.0, 1.0],
            "y_m": [0.0, 0.0],
            "theta_rad": [0.0, 0.0],
            "frames": [6, 6],
            "train_frames": [4, 4],
            "eval_frames": [2, 2],
        }
    )
    return RegionTable(frames=f, centroids=c)


def _graph():
    """A corridor of 3 regions: room A (2 regions) - corridor - room B (2 regions)."""

    def node(i, learner, corridor, x, left, right, frames):
        nb = {"up": None, "down": None, "left": left, "right": right}
        tt = {k: (4.0 if v is not None else None) for k, v in nb.items()}
        tt["stay"] = 2.0
        return {
            "id": i,
            "learner": learner,
            "corridor": corridor,
            "centroid": [x, 0.0],
            "neighbours": nb,
            "travel_time_s": tt,
            "frames": frames,
        }

    regions = [
        node(0, 0, False, 0.0, None, 1, {"sequence": "ra_1", "region": 0}),
        node(1, 0, False, 1.0, 0, 2, {"sequence": "ra_1", "region": 1}),
        node(2, 2, True, 2.0, 1, 3, {"sequence": "corr_1", "region": 0}),
        node(3, 1, False, 3.0, 2, 4, {"sequence": "rb_1", "region": 0}),
        node(4, 1, False, 4.0, 3, None, {"sequence": "rb_1", "region": 1}),
    ]
    learners = [
        {"id": 0, "name": "ra", "corridor": False},
        {"id": 1, "name": "rb", "corridor": False},
        {"id": 2, "name": "corridor", "corridor": True},
    ]
    g = graph_from_dict(
        {
            "regions": regions,
            "learners": learners,
            "variant": "short",
            "speed_m_s": 0.25,
            "learn_time_s": 1.0,
            "meta": {},
        }
    )
    g.validate()
    return g


@pytest.fixture(scope="module")
def world(tiny_world):
    return tiny_world  # conftest.py: the building above, prepared


PARAMS = SimulationParams(time_budget_s=120.0)
LEARNER = {"n_estimators": 8, "max_depth": 6, "trees_per_update": 2}
PLANNER = {"episodes": 50, "horizon_s": 200.0}


def _run(world, strategy, motivation="progress", seed=0):
    g, regions, evaluation = world
    return simulate(
        g,
        regions,
        evaluation,
        strategy,
        motivation,
        seed,
        PARAMS,
        learner_config=LEARNER,
        planner_config=PLANNER,
    )


def test_prepare_holds_out_the_evaluation_frames(world):
    g, regions, evaluation = world
    assert len(regions) == 5
    # 4 training frames per region; the evaluation set is keyed by (sequence, region)
    assert all(len(r.train) == 4 for r in regions)
    assert set(evaluation) == {("ra_1", 0), ("ra_1", 1), ("corr_1", 0), ("rb_1", 0), ("rb_1", 1)}
    assert all(X.shape[0] == 2 for _, X, _ in evaluation.values())
    # unknown cells are dropped from the training samples
    X, y = regions[0].train[0]
    assert X.shape[0] < GRID * GRID and set(np.unique(y)) <= {0, 1}


def test_frame_errors_edge_cases():
    truth = np.array([[255, 0, 128, 0], [0, 0, 0, 0], [0, 0, 0, 0]], np.uint8)
    sal = np.array([[1.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    e = frame_errors(sal, truth)
    assert e[0] == pytest.approx(0.0)  # perfect (the unknown pixel is ignored)
    assert e[1] == pytest.approx(1.0)  # nothing salient anywhere: F1 undefined -> 0
    assert e[2] == pytest.approx(1.0)  # a false positive only: F1 = 0


@pytest.mark.parametrize("strategy", sorted(STRATEGIES))
def test_every_strategy_runs_and_learns(world, strategy):
    table, records = _run(world, strategy)
    assert list(table.columns[: len(BASE_COLUMNS)]) == BASE_COLUMNS
    assert {"error_ra", "error_rb", "error_corridor", "frames_ra"} <= set(table.columns)
    assert table.time_s.is_monotonic_increasing
    assert table.time_s.iloc[-1] >= PARAMS.time_budget_s
    assert table.error.iloc[0] == 1.0  # nothing learnt yet
    assert table.frames.iloc[-1] == (table.action == "learn").sum() > 0
    assert table.error.iloc[-1] < 1.0
    # moves follow the graph: consecutive regions are neighbours or the same
    reg = table.region.to_numpy()
    assert np.all(np.abs(np.diff(reg)) <= 1)
    # what the strategy saw: a strategy that reads no motivation measures nothing
    n = 5 if STRATEGIES[strategy].reads else 0
    assert records and len(records[0]["lp"]) == len(records[0]["motivation"]) == n


def test_same_seed_same_table_other_seed_other_table(world, tmp_path):
    a, _ = _run(world, "rliac_backward", seed=3)
    b, _ = _run(world, "rliac_backward", seed=3)
    c, _ = _run(world, "rliac_backward", seed=4)
    write_run_table(tmp_path / "a.tsv", a)
    write_run_table(tmp_path / "b.tsv", b)
    assert (tmp_path / "a.tsv").read_bytes() == (tmp_path / "b.tsv").read_bytes()
    assert not a.equals(c)
    back = read_run_table(tmp_path / "a.tsv")
    assert list(back.columns) == list(a.columns)


def test_strategies_share_their_start_with_the_same_seed(world):
    starts = {_run(world, s, seed=5)[0].region.iloc[0] for s in ("rnd", "iac", "rliac_backward")}
    assert len(starts) == 1


def test_rnd_learn_learns_in_every_region_it_passes(world):
    g, _, _ = world
    nb = g.neighbour_array()
    _, next_hop = g.shortest_paths()
    view = View(
        region=0,
        neighbours=nb,
        travel_time_s=g.travel_time_array(),
        next_hop=next_hop,
        motivation=np.zeros(5),
        progress=np.zeros(5),
        rng=np.random.default_rng(0),
    )
    assert [r for _, r in path_moves(view, 4)] == [1, 2, 3, 4]
    rnd_learn = STRATEGIES["rnd_learn"](nb, g.travel_time_array())
    plan = rnd_learn._go_and_learn(view, 4, learn_on_way=True)
    # right, learn (in 1), right, learn (in 2), right, learn (in 3), right, learn (in 4)
    assert plan == [3, 5, 3, 5, 3, 5, 3, 5]
    rnd = STRATEGIES["rnd"](nb, g.travel_time_array())
    assert rnd._go_and_learn(view, 4, learn_on_way=False) == [3, 3, 3, 3, 5]


def test_unknown_names_are_refused(world):
    with pytest.raises(ConfigError, match="unknown strategy"):
        _run(world, "greedy")
    with pytest.raises(ConfigError, match="unknown motivation"):
        _run(world, "rliac_backward", motivation="boredom")


def test_a_new_strategy_is_one_class():
    @register_strategy("always_learn_test")
    class AlwaysLearn(Strategy):
        def plan(self, view):
            return [5]

    try:
        assert STRATEGIES["always_learn_test"] is AlwaysLearn
    finally:
        del STRATEGIES["always_learn_test"]


def test_a_region_without_training_frames_is_refused(world):
    g, _, _ = world
    rng = np.random.default_rng(1)
    samples = {s: _samples(s, rng, s != "corr_1") for s in ("ra_1", "rb_1", "corr_1")}
    tables = {s: _table(s) for s in samples}
    t = tables["rb_1"]
    t.frames.loc[t.frames.region == 1, "role"] = "eval"
    with pytest.raises(DataError, match="no training frames"):
        prepare(g, tables, samples)


def test_a_strategy_in_a_file_of_its_own_is_found(world, tmp_path, monkeypatch):
    (tmp_path / "my_plugin_strategy.py").write_text(
        "from rliac.explore.strategies import Strategy, register_strategy\n"
        "@register_strategy('learn_here_test')\n"
        "class LearnHere(Strategy):\n"
        "    def plan(self, view):\n"
        "        return [5]\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("RLIAC_PLUGINS", "my_plugin_strategy")
    try:
        table, _ = _run(world, "learn_here_test")
        assert set(table.action[1:]) == {"learn"}
        assert table.region.nunique() == 1
    finally:
        STRATEGIES.pop("learn_here_test", None)


def _measure_everything(monkeypatch):
    """Every motivation read as measuring both, every strategy as reading it."""
    from rliac.explore.motivations import MEASURES, MOTIVATIONS

    for cls in MOTIVATIONS.values():
        monkeypatch.setattr(cls, "measures", MEASURES)
    for cls in STRATEGIES.values():
        monkeypatch.setattr(cls, "reads", frozenset({"motivation", "progress"}))


@pytest.mark.parametrize(
    "strategy, motivation",
    [(s, "progress") for s in sorted(STRATEGIES)]
    + [("rliac_backward", m) for m in ("error", "novelty", "uncertainty")]
    + [("iac", m) for m in ("error", "novelty", "uncertainty")],
)
def test_measuring_only_what_is_read_leaves_the_run_as_it_is(
    world, tmp_path, monkeypatch, strategy, motivation
):
    lean, _ = _run(world, strategy, motivation, seed=1)
    with monkeypatch.context() as m:
        _measure_everything(m)
        full, full_records = _run(world, strategy, motivation, seed=1)
    write_run_table(tmp_path / "lean.tsv", lean)
    write_run_table(tmp_path / "full.tsv", full)
    assert (tmp_path / "lean.tsv").read_bytes() == (tmp_path / "full.tsv").read_bytes()
    # a choice decides in the lean run only where it does when all is measured
    assert all(full.attrs["decided"][k] or not v for k, v in lean.attrs["decided"].items())
    assert len(full_records[0]["lp"]) == 5


def test_a_motivation_that_hides_what_it_reads_changes_the_run(world, tmp_path, monkeypatch):
    """The check above can fail: uncertainty said to read nothing sees only its
    unmeasured value, and RL-IAC then explores otherwise."""
    from rliac.explore.motivations import UncertaintyMotivation

    right, _ = _run(world, "rliac_backward", "uncertainty", seed=1)
    monkeypatch.setattr(UncertaintyMotivation, "measures", frozenset())
    wrong, _ = _run(world, "rliac_backward", "uncertainty", seed=1)
    assert not right.equals(wrong)
