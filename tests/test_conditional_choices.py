"""Conditional choices (rliac.scenarios.CONDITIONAL): configuration keys that a run reads
only under a condition it records in its log. Each condition is checked on constructed
learners and trackers (met, not met, the same whatever the value), runs whose log says a
key decided nothing are rerun with its other value and compared byte for byte, and the
workflow copies such a base run into a scenario instead of simulating it again."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

import rliac.config as rc
from rliac import scenarios as sc
from rliac.errors import DataError
from rliac.explore.learner import OnlineRandomForest
from rliac.explore.progress import ProgressTracker
from rliac.formats.runlog import DECIDED_METADATA, read_run_decided, read_run_log, write_run_log

from .conftest import REPO, copy_run, run_snakemake, simulate_world

ONE_CLASS_VALUES = ("wait", "train")
UNDEFINED_F1_VALUES = ("zero", "repeat")


# --- the learner: learner.one_class_start ------------------------------------------------


def _batches(labels: list[list[int]], seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    for ys in labels:
        y = np.repeat(np.asarray(ys, np.int8), 20)
        X = rng.integers(0, 256, size=(len(y), 5), dtype=np.uint8)
        X[:, 0] = np.where(y == 1, 200, 40) + rng.integers(0, 20, len(y))  # learnable
        out.append((X, y))
    return out


def _forests(batches, probe):
    """For each value of one_class_start: the saliency of ``probe`` after every update and
    the decided flag after every update."""
    out = {}
    for value in ONE_CLASS_VALUES:
        forest = OnlineRandomForest(
            n_estimators=6, trees_per_update=2, max_depth=4, one_class_start=value, random_state=3
        )
        saliency, flags = [], []
        for X, y in batches:
            forest.partial_fit(X, y)
            saliency.append(forest.predict_proba(probe)[:, 1])
            flags.append(forest.one_class_start_decided_)
        out[value] = (np.array(saliency), flags)
    return out


PROBE = _batches([[0, 1] * 20], seed=9)[0][0]


@pytest.mark.parametrize(
    ("labels", "decided"),
    [
        ([[0, 1, 0, 1], [0, 0, 1], [1, 0]], [False, False, False]),  # both classes at once
        ([[0, 0, 0], [0, 0], [0, 0, 0, 0]], [False, False, False]),  # never a salient sample
        ([[0, 0, 0], [0, 0], [1, 0, 1], [0, 1]], [False, False, True, True]),  # salient late
        ([[1, 1, 1], [0, 1], [0, 0]], [True, True, True]),  # a first update of class 1 only
    ],
    ids=["both-first", "never-salient", "salient-after-the-first", "salient-only-first"],
)
def test_one_class_start_decides_only_where_the_two_values_part(labels, decided):
    """The flag is the same under both values, and while it is False the two forests
    predict exactly the same after every update."""
    runs = _forests(_batches(labels), PROBE)
    (s_wait, f_wait), (s_train, f_train) = runs["wait"], runs["train"]
    assert f_wait == f_train == decided
    n_same = decided.index(True) if True in decided else len(decided)
    np.testing.assert_array_equal(s_wait[:n_same], s_train[:n_same])
    if True in decided:
        assert not np.array_equal(s_wait, s_train)  # the flag is not raised for nothing


def test_one_class_start_decided_is_reset_by_fit():
    forest = OnlineRandomForest(n_estimators=4, trees_per_update=2, random_state=0)
    X, y = _batches([[1, 1, 1]])[0]
    forest.partial_fit(X, y)
    assert forest.one_class_start_decided_
    X, y = _batches([[0, 1, 0, 1]])[0]
    assert not forest.fit(X, y).one_class_start_decided_


# --- the tracker: progress.undefined_f1 --------------------------------------------------


class _Fixed:
    """A learner predicting the saliency ``p`` everywhere."""

    classes_ = np.array([0, 1])

    def __init__(self, p: float) -> None:
        self.p = p

    def predict_proba(self, X):
        return np.column_stack([np.full(len(X), 1 - self.p), np.full(len(X), self.p)])


def _forward_errors(frames, value):
    """Forward errors of region 0 and the decided flag after each frame; ``frames`` is a
    list of (predicted saliency, labels)."""
    tracker = ProgressTracker([0], mode="forward", undefined_f1=value)
    errors, flags = [], []
    for p, y in frames:
        learner = _Fixed(p)
        X = np.zeros((len(y), 3), np.uint8)
        errors.append(tracker.before_update(0, X, np.asarray(y), learner))
        tracker.after_update(0, learner)
        flags.append(tracker.undefined_f1_decided)
    return errors, flags


NO_SALIENT = [0, 0, 0, 0]
HALF = [1, 1, 0, 0]


@pytest.mark.parametrize(
    ("frames", "decided"),
    [
        ([(0.0, NO_SALIENT), (0.0, NO_SALIENT)], [False, False]),  # undefined, nothing before
        ([(0.0, HALF), (0.0, NO_SALIENT)], [False, False]),  # undefined after an error of 1
        ([(0.9, HALF), (0.0, NO_SALIENT), (0.0, HALF)], [False, True, True]),  # after 0
        ([(0.9, [1, 0, 0, 0]), (0.9, HALF)], [False, False]),  # never undefined
    ],
    ids=["first", "after-1", "after-0", "never"],
)
def test_undefined_f1_decides_only_after_an_error_other_than_1(frames, decided):
    errs = {v: _forward_errors(frames, v) for v in UNDEFINED_F1_VALUES}
    (e_zero, f_zero), (e_rep, f_rep) = errs["zero"], errs["repeat"]
    assert f_zero == f_rep == decided
    n_same = decided.index(True) if True in decided else len(decided)
    assert e_zero[:n_same] == e_rep[:n_same]
    if True in decided:
        assert e_zero != e_rep


# --- whole runs: a key that decided nothing changes nothing -------------------------------


def _run(world, strategy, motivation, cfg):
    table, records = simulate_world(world, strategy, motivation, cfg, 5)
    data = table.to_csv(float_format="%.17g") + json.dumps(records, sort_keys=True)
    return data, table.attrs["decided"]


OTHER = {"learner.one_class_start": "train", "progress.undefined_f1": "repeat"}


def test_a_run_is_the_same_with_any_value_of_a_key_that_decided_nothing(tiny_world):
    """Every built-in strategy with two motivations: the run records both conditional
    keys; each that decided nothing is switched to its other value and the run is the
    same, byte for byte (and the record says the same)."""
    from rliac.explore.strategies import STRATEGIES

    assert set(OTHER) == set(sc.CONDITIONAL)
    base = rc.validate_config(
        {
            "experiment": "t",
            "simulation": {"time_budget_s": 150.0},
            "learner": {"n_estimators": 8, "max_depth": 6, "trees_per_update": 2},
            "planner": {"episodes": 50, "horizon_s": 200.0},
        }
    )
    checked = 0
    builtin = [s for s, cls in STRATEGIES.items() if cls.__module__ == "rliac.explore.strategies"]
    for strategy in sorted(builtin):
        for motivation in ("progress", "uncertainty"):
            data, decided = _run(tiny_world, strategy, motivation, base)
            assert set(decided) == set(sc.CONDITIONAL)
            for key, value in OTHER.items():
                if decided[key]:
                    continue
                section, name = key.split(".")
                other = sc.merge(base, {section: {name: value}})
                assert _run(tiny_world, strategy, motivation, other) == (data, decided), (
                    strategy,
                    motivation,
                    key,
                )
                checked += 1
    assert checked >= len(builtin)  # not vacuous


# --- the run log's record -----------------------------------------------------------------


def _table():
    import pandas as pd

    return pd.DataFrame(
        {
            "step": [0],
            "time_s": [0.0],
            "frames": [0],
            "distinct_frames": [0],
            "action": ["start"],
            "region": [0],
            "learner": [0],
            "corridor": [0],
            "error": [1.0],
        }
    )


def test_the_run_log_records_which_choices_decided_something(tmp_path):
    path = tmp_path / "run.mcap"
    decided = {"progress.undefined_f1": True, "learner.one_class_start": False}
    write_run_log(path, _table(), [], [(1.0, 2.0)], decided=decided)
    assert read_run_decided(path) == decided
    assert read_run_log(path).decided == decided
    write_run_log(path, _table(), [], [(1.0, 2.0)])
    assert read_run_decided(path) == {}  # a log that records nothing


def test_a_bad_record_is_refused_naming_the_file(tmp_path):
    from mcap.writer import Writer

    path = tmp_path / "bad.mcap"
    with open(path, "wb") as fh:
        w = Writer(fh)
        w.start()
        w.add_metadata(DECIDED_METADATA, {"progress.undefined_f1": "maybe"})
        w.finish()
    with pytest.raises(DataError, match="bad.mcap.*maybe"):
        read_run_decided(path)
    with pytest.raises(DataError, match="missing.mcap"):
        read_run_decided(tmp_path / "missing.mcap")


# --- which scenario runs may be copies, and the copy ----------------------------------------


def _scenario(**spec):
    cfg = rc.validate_config(
        {"experiment": "t", "scenarios": {"define": {"s": spec}, "run": "all"}}
    )
    return sc.load_scenarios(cfg)["s"]


def test_only_runs_whose_keys_are_all_conditional_may_be_copies():
    one = _scenario(learner={"one_class_start": "train"})
    assert one.conditional_keys("rnd", "progress") == ["learner.one_class_start"]
    assert one.conditional_keys("rliac_backward", "novelty") == ["learner.one_class_start"]
    both = _scenario(learner={"one_class_start": "train"}, progress={"undefined_f1": "repeat"})
    assert both.conditional_keys("iac", "progress") == sorted(OTHER)
    # gamma reaches RL-IAC's runs only: there the run must be simulated
    mixed = _scenario(learner={"one_class_start": "train"}, planner={"gamma": 0.3})
    assert mixed.conditional_keys("rnd", "progress") == ["learner.one_class_start"]
    assert mixed.conditional_keys("rliac_backward", "progress") == []
    assert _scenario(planner={"gamma": 0.3}).conditional_keys("rliac_backward", "progress") == []
    forced = _scenario(learner={"one_class_start": "train"}, reruns="all")
    assert forced.conditional_keys("rnd", "progress") == []


def test_a_plugin_run_is_never_a_copy(monkeypatch):
    from rliac.explore import strategies

    class Plugin(strategies.Strategy):
        def plan(self, view):
            return [strategies.LEARN]

    Plugin.__module__ = "someone.elses.plugin"
    monkeypatch.setitem(strategies.STRATEGIES, "plugin_y", Plugin)
    one = _scenario(learner={"one_class_start": "train"})
    assert one.conditional_keys("plugin_y", "progress") == []


def test_reuse_copies_the_base_run_only_when_the_keys_decided_nothing(tmp_path):
    base_table, base_log = tmp_path / "b.tsv", tmp_path / "b.mcap"
    base_table.write_text("step\ttime_s\n0\t0\n")
    out_table, out_log = tmp_path / "o/x.tsv", tmp_path / "o/x.mcap"
    out_table.parent.mkdir()
    keys = ["learner.one_class_start"]
    write_run_log(base_log, _table(), [], [None], decided={keys[0]: True})
    copied, reason = sc.reuse_base_run(keys, base_table, base_log, out_table, out_log)
    assert not copied and "decided something" in reason and not out_table.exists()
    write_run_log(base_log, _table(), [], [None])
    copied, reason = sc.reuse_base_run(keys, base_table, base_log, out_table, out_log)
    assert not copied and "does not record" in reason and not out_log.exists()
    write_run_log(base_log, _table(), [], [None], decided={keys[0]: False})
    copied, reason = sc.reuse_base_run(keys, base_table, base_log, out_table, out_log)
    assert copied and "decided nothing" in reason
    assert out_table.read_bytes() == base_table.read_bytes()
    assert out_log.read_bytes() == base_log.read_bytes()
    assert sorted(p.name for p in out_table.parent.iterdir()) == ["x.mcap", "x.tsv"]


def test_a_scenario_of_conditional_keys_copies_the_base_runs_on_the_ci_subset(ci_data, tmp_path):
    """A scenario switching both conditional keys, beside the finished CI experiment:
    every run whose base log says they decided nothing is a copy of it (its job log
    says so), any other is simulated; the same scenario with ``reruns: all`` simulates
    its run again, to the same bytes as the copy."""
    work = copy_run(ci_data, tmp_path / "w")
    cfg = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    spec = {"learner": {"one_class_start": "train"}, "progress": {"undefined_f1": "repeat"}}
    cfg["scenarios"] = {"define": {"cond": spec, "cond_all": {**spec, "reruns": "all"}}}
    cfg["scenarios"]["run"] = ["cond"]
    path = tmp_path / "cond.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    res = work / "results/ci"
    proc = run_snakemake(
        work, "results/ci/scenarios/cond/tables/claims.tsv", "--cores", "2", "--configfile", path
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    copies = simulated = 0
    for table in sorted((res / "scenarios/cond/runs").rglob("*.tsv")):
        rel = table.relative_to(res / "scenarios/cond/runs")
        base = res / "runs" / rel
        decided = read_run_decided(base.with_suffix(".mcap"))
        log = (res / "logs/scenarios/cond/simulate" / rel).with_suffix(".log").read_text()
        if not any(decided.values()):
            assert "copied it" in log, rel
            assert table.read_bytes() == base.read_bytes()
            assert table.with_suffix(".mcap").read_bytes() == base.with_suffix(".mcap").read_bytes()
            copies += 1
        else:
            assert "copied it" not in log and "decided something" in log, rel
            simulated += 1
    assert copies > 0, "no run of the CI subset was a copy"
    # every base run the claims read (all but the time-aware planner's)
    read = [p for p in (res / "runs").rglob("*.tsv") if "rliac_time_aware" not in p.parts]
    assert copies + simulated == len(read) < len(list((res / "runs").rglob("*.tsv")))

    # reruns: all simulates the run, to the bytes of the copy
    copied = next(
        p
        for p in sorted((res / "scenarios/cond/runs").rglob("*.tsv"))
        if not any(read_run_decided(p.with_suffix(".mcap")).values())
    )
    rel = copied.relative_to(res / "scenarios/cond/runs")
    target = Path("results/ci/scenarios/cond_all/runs") / rel
    proc = run_snakemake(work, str(target), "--cores", "1", "--configfile", path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    log = (res / "logs/scenarios/cond_all/simulate" / rel).with_suffix(".log").read_text()
    assert "copied it" not in log
    assert (work / target).read_bytes() == copied.read_bytes()
