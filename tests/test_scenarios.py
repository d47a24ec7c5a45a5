"""Scenarios (rliac.scenarios) and the ablation (rliac.analysis.ablation): overrides
merged and refused naming the key, the table of which keys affect which runs checked
against the simulation, the runs a scenario reruns and those it takes from the base
sweep, the ablation table, sentences and figure on fake sweeps, the `rliac results
ablation` command, and the workflow on the CI subset with two scenarios."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import rliac.config as rc
from rliac import scenarios as sc
from rliac.analysis.ablation import (
    ABLATION_COLUMNS,
    VERDICT_COLORS,
    ablation_figure,
    ablation_job,
    ablation_table,
    claim_sentence,
    claim_sentences,
    is_seed_control,
    read_ablation,
    summary_sentences,
)
from rliac.analysis.runs import claim_runs, parse_run_path
from rliac.errors import ConfigError, DataError
from rliac.formats.result_tables import read_claims
from rliac.formats.samples import read_samples

from .conftest import REPO, copy_run, job_counts, run_snakemake, simulate_world, tree_digest
from .fake_runs import write_fake_sweep

FIG7 = ["rnd", "iac", "rnd_learn", "rliac_forward", "rliac_backward"]
MOTIVATIONS = ["progress", "error", "novelty", "uncertainty"]
RLIAC = {"rliac_forward", "rliac_backward", "rliac_time_aware"}


def _config(scenarios: dict, run="all", **sections) -> dict:
    cfg = {"experiment": "t", "scenarios": {"define": scenarios, "run": run}, **sections}
    return rc.validate_config(cfg)


# --- merging and validation -------------------------------------------------------------


def test_merge_is_deep_and_leaves_the_base_alone():
    base = {"planner": {"gamma": 0.1, "mode": "paper"}, "results": {"fig6": {"graph": "short"}}}
    merged = sc.merge(base, {"planner": {"gamma": 0.3}, "results": {"fig6": {"frames": 4}}})
    assert merged == {
        "planner": {"gamma": 0.3, "mode": "paper"},
        "results": {"fig6": {"graph": "short", "frames": 4}},
    }
    assert base["planner"]["gamma"] == 0.1 and "frames" not in base["results"]["fig6"]
    assert sc.leaf_keys({"planner": {"gamma": 0.3}, "results": {"fig6": {"frames": 4}}}) == [
        "planner.gamma",
        "results.fig6.frames",
    ]


def test_a_scenario_runs_with_the_merged_and_validated_configuration():
    cfg = _config(
        {"g": {"description": "authors' gamma", "planner": {"gamma": 0.3}}},
        simulation={"seeds": 4},
    )
    (s,) = sc.scenarios_to_run(cfg)
    assert s.name == "g" and s.description == "authors' gamma" and s.reruns == "auto"
    assert s.config["planner"]["gamma"] == 0.3
    assert s.config["planner"]["mode"] == "paper"  # defaults filled in
    assert s.config["simulation"]["seeds"] == 4  # the experiment's own values kept
    assert cfg["planner"]["gamma"] == 0.1  # the experiment itself unchanged
    assert s.changes() == "planner.gamma=0.3"
    assert sc.selected(_config({"g": {"planner": {"gamma": 0.3}}}, run=[])) == []


@pytest.mark.parametrize(
    ("scenarios", "run", "message"),
    [
        ({"g": {"planner": {"gama": 0.3}}}, "all", "unknown key 'scenarios.define.g.planner.gama'"),
        (
            {"g": {"planner": {"gamma": 3}}},
            "all",
            "invalid value for 'scenarios.define.g.planner.gamma'",
        ),
        (
            {"g": {"learner": {"max_features": 0}}},
            "all",
            "'scenarios.define.g.learner.max_features'",
        ),
        ({"g": {"features": {"width": 80}}}, "all", "unknown key 'scenarios.define.g.features'"),
        (
            {"g": {"simulation": {"graphs": ["short"]}}},
            "all",
            "'scenarios.define.g.simulation.graphs': a scenario keeps the base sweep",
        ),
        (
            {"g": {"simulation": {"grid": 0}}},
            "all",
            "invalid value for 'scenarios.define.g.simulation.grid'",
        ),
        ({"g": {"reruns": "some", "planner": {"gamma": 0.3}}}, "all", "scenarios.define.g.reruns"),
        ({"g": {"description": "nothing"}}, "all", "'scenarios.define.g' overrides nothing"),
        ({"g": {"planner": {}}}, "all", "'scenarios.define.g' overrides nothing"),
        ({"Gamma": {"planner": {"gamma": 0.3}}}, "all", "'scenarios.define'"),
        ({"default": {"planner": {"gamma": 0.3}}}, "all", "it names the base experiment"),
        ({"g": {"planner": {"gamma": 0.3}}}, ["h"], "'scenarios.run[0]': 'h' is not defined"),
        ({"g": {"planner": {"gamma": 0.3}}}, "every", "'scenarios.run'"),
        (
            {"g": {"results": {"fig6": {"strategy": "nope"}}}},
            "all",
            "scenarios.define.g: invalid value for 'results.fig6.strategy'",
        ),
    ],
)
def test_bad_scenarios_are_refused_naming_the_key(scenarios, run, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        _config(scenarios, run=run)


def test_the_shipped_ablation_is_valid_and_switches_one_choice_each():
    cfg = rc.load_config(REPO / "config" / "ablation.yaml")
    chosen = sc.scenarios_to_run(cfg)
    names = [s.name for s in chosen]
    assert names == [
        "other_seeds",  # the seed control: the default on seeds 10-19
        "uncertainty_paper",
        "epsilon_trip",
        "learn_grabs_fresh",
        "learn_grabs_authors",
        "features_4",
        "one_class_train",
        "error_all_frames",
        "undefined_f1_repeat",
        "gamma_03",
        "iac_epsilon_03",
        "time_aware_planner",
        "each_claim_alone",
        "unpaired",
        "percentile_interval",
        "ties_first",
        "progress_signed",
        "progress_clamped",
        "rmax_2",
        "travel_distance",
        "travel_x0_5",  # the travel-cost sweep
        "travel_x2",
        "travel_x4",
    ]
    # defined, run on demand (a check of the planner's approximation, not a choice)
    assert set(cfg["scenarios"]["define"]) - set(names) == {"planner_exact"}
    chosen += [sc.scenarios_to_run({**cfg, "scenarios": {**cfg["scenarios"], "run": "all"}})[-1]]
    assert chosen[-1].name == "planner_exact"
    assert cfg["experiment"] == "default"  # its base runs are the default experiment's
    for s in chosen:
        (key,) = s.keys  # one choice per scenario
        section, *name = key.split(".")
        mine, base = s.config[section], cfg[section]
        for part in name:
            mine, base = mine.get(part), (base or {}).get(part)
        assert mine != base, key  # not the default value
        assert s.description


# --- which keys affect which runs ----------------------------------------------------------


def test_the_affects_table_reads_the_keys_as_documented():
    assert sc.runs_affected_by("planner.gamma") is sc.RLIAC_RUNS
    assert sc.runs_affected_by("results.fig6.frames") is sc.NO_RUN
    assert sc.runs_affected_by("learner.max_features") is sc.EVERY_RUN
    assert sc.runs_affected_by("simulation.learn_grabs") is sc.EVERY_RUN
    assert sc.affects("simulation.epsilon", "rliac_time_aware", "progress")
    assert not sc.affects("simulation.epsilon", "iac", "progress")
    assert sc.affects("simulation.iac_epsilon", "iac", "progress")
    assert not sc.affects("simulation.iac_epsilon", "rnd", "progress")
    assert sc.affects("progress.uncertainty", "rliac_backward", "uncertainty")
    assert not sc.affects("progress.uncertainty", "rliac_backward", "novelty")
    assert not sc.affects("results.overall_error", "rnd", "progress")
    assert not sc.affects("simulation.seeds", "rnd", "progress")
    assert sc.runs_affected_by("simulation.grid") is sc.EVERY_RUN


def test_a_plugin_strategy_is_affected_by_every_run_key(monkeypatch):
    from rliac.explore import strategies

    class Plugin(strategies.Strategy):
        def plan(self, view):
            return [strategies.LEARN]

    Plugin.__module__ = "someone.elses.plugin"
    monkeypatch.setitem(strategies.STRATEGIES, "plugin_x", Plugin)
    assert sc.affects("planner.gamma", "plugin_x", "progress")
    assert sc.affects("simulation.iac_epsilon", "plugin_x", "progress")
    assert not sc.affects("results.alpha", "plugin_x", "progress")


def _run_bytes(world, path: Path, strategy: str, motivation: str, cfg: dict) -> bytes:
    """A run's table and planning records (what its TSV and MCAP hold), as bytes."""
    from rliac.formats.runs import write_run_table

    table, records = simulate_world(world, strategy, motivation, cfg, 3)
    write_run_table(path, table)
    return path.read_bytes() + json.dumps(records, sort_keys=True).encode()


# one override per entry of AFFECTS that reaches a run, and one key that affects every run
OVERRIDES = [
    ("simulation", "epsilon", 0.6),
    ("simulation", "epsilon_move", "trip"),
    ("simulation", "iac_epsilon", 0.6),
    ("progress", "uncertainty", "paper"),
    ("progress", "sign", "signed"),
    ("progress", "rmax_samples", 1),
    ("planner", "gamma", 0.9),
    ("planner", "ties", "first"),
    ("planner", "episodes", 2),
    ("learner", "max_features", 3),
]


@pytest.mark.parametrize(("section", "key", "value"), OVERRIDES, ids=lambda v: str(v))
def test_a_run_the_table_says_a_key_does_not_affect_is_byte_identical(
    tiny_world, tmp_path, section, key, value
):
    """Every run is simulated with and without the override: those that AFFECTS says the
    key cannot change are byte-identical (table and planning records), and some of
    those it says it can change do change (the entry is not vacuous)."""
    from rliac.explore.strategies import STRATEGIES

    base = rc.validate_config(
        {
            "experiment": "t",
            "simulation": {"time_budget_s": 120.0},
            "learner": {"n_estimators": 8, "max_depth": 6, "trees_per_update": 2},
            "planner": {"episodes": 50, "horizon_s": 200.0},
        }
    )
    over = sc.merge(base, {section: {key: value}})
    dotted = f"{section}.{key}"
    changed, affected = [], []
    builtin = [s for s, cls in STRATEGIES.items() if cls.__module__ == "rliac.explore.strategies"]
    for strategy in sorted(builtin):
        for motivation in ("progress", "uncertainty"):
            same = _run_bytes(tiny_world, tmp_path / "a.tsv", strategy, motivation, base) == (
                _run_bytes(tiny_world, tmp_path / "b.tsv", strategy, motivation, over)
            )
            if sc.affects(dotted, strategy, motivation):
                affected.append((strategy, motivation))
                changed += [] if same else [(strategy, motivation)]
            else:
                assert same, f"{dotted} changed {strategy}/{motivation}, which AFFECTS excludes"
    assert affected and changed, f"{dotted}: no affected run changed ({affected})"


# --- which runs a scenario reruns --------------------------------------------------------


def test_a_scenario_reruns_only_the_runs_its_keys_affect():
    cfg = _config(
        {
            "gamma": {"planner": {"gamma": 0.3}},
            "unc": {"progress": {"uncertainty": "paper"}},
            "iac": {"simulation": {"iac_epsilon": 0.3}},
            "alpha": {"results": {"alpha": 0.1}},
            "trees": {"learner": {"max_features": 4}},
            "everything": {"reruns": "all", "results": {"alpha": 0.1}},
            "more": {"simulation": {"seeds": 12}, "planner": {"gamma": 0.3}},
        },
        simulation={"seeds": 10},
    )
    every = sc.load_scenarios(cfg)
    combos = rc.sweep_combos(cfg)
    assert len(combos) == 9
    # no claim reads the time-aware planner's runs (it stands in for no strategy here)
    read = [c for c in combos if c[0] != "rliac_time_aware"]
    assert sc.rerun_combos(every["gamma"]) == [
        c for c in read if c[0] in RLIAC
    ]  # rliac_forward, rliac_backward x 4 motivations
    assert sc.rerun_combos(every["unc"]) == [("rliac_backward", "uncertainty")]
    assert sc.rerun_combos(every["iac"]) == [("iac", "progress")]
    assert sc.rerun_combos(every["alpha"]) == []
    assert sc.rerun_combos(every["trees"]) == read
    assert sc.rerun_combos(every["everything"]) == read

    root = "results/t"
    runs = sc.scenario_runs(every["iac"], root)
    assert len(runs) == 2 * 8 * 10
    own = [p for p, rerun in runs if rerun]
    assert own == [
        f"results/t/scenarios/iac/runs/{g}/iac/progress/seed{k}.tsv"
        for g in ("short", "long")
        for k in range(10)
    ]
    base = sc.base_runs(cfg, root)
    assert [p for p, rerun in runs if not rerun] == [
        p for p in base if "/iac/" not in p and "/rliac_time_aware/" not in p
    ]
    # more seeds: the affected runs under the scenario, every seed; the others from the
    # base sweep, whose seeds 10 and 11 are the same files a larger base sweep would make
    more = sc.scenario_runs(every["more"], root)
    assert len(more) == 2 * 8 * 12
    assert "results/t/runs/short/rnd/progress/seed11.tsv" in [p for p, _ in more]
    assert "results/t/scenarios/more/runs/long/rliac_backward/error/seed11.tsv" in [
        p for p, _ in more
    ]
    assert sc.claims_table(root, "iac") == "results/t/scenarios/iac/tables/claims.tsv"
    assert sc.claims_table(root, sc.BASE) == "results/t/tables/claims.tsv"


# --- the ablation on fake sweeps ------------------------------------------------------------

SPEEDS = dict(zip(FIG7, [0.1, 0.3, 1.0, 3.0, 10.0], strict=True))
FAKE_SIM = {
    "graphs": ["short", "long"],
    "seeds": 5,
    "time_budget_s": 300,
    "strategies": FIG7,
    "motivations": MOTIVATIONS,
}
FAKE_SCENARIOS = {
    # RL-IAC made the slowest learner: its runs are rerun (fake: written slow)
    "slow_rliac": {"description": "a slower planner", "planner": {"gamma": 0.3}},
    # the analysis only: no run is rerun
    "all_frames": {"results": {"overall_error": "error_all_frames"}},
}


def _fake_experiment(root: Path, seeds: int = 5) -> tuple[Path, dict]:
    """A fake sweep of ``seeds`` seeds at ``root/runs``, the runs of scenario slow_rliac
    (RL-IAC 200 times slower; 5 seeds) at ``root/scenarios/slow_rliac/runs``, navigation
    graphs at ``root/graphs`` and the configuration at ``root/config.yaml``."""
    from rliac.formats.graph import write_graph

    from .test_analysis import fake_graph

    def combos(speeds, backward_speed):
        out = {(g, s, "progress"): {"speed": v} for g in FAKE_SIM["graphs"] for s, v in speeds}
        for g in FAKE_SIM["graphs"]:
            for m, share in zip(MOTIVATIONS[1:], (0.1, 0.2, 0.3), strict=True):
                out[(g, "rliac_backward", m)] = {"speed": backward_speed, "corridor_share": share}
        return out

    write_fake_sweep(root, combos(SPEEDS.items(), 2.0), seeds=seeds)
    slow = [(s, 0.05) for s in ("rliac_forward", "rliac_backward")]
    write_fake_sweep(root / "scenarios" / "slow_rliac", combos(slow, 0.05), seeds=5)
    (root / "graphs").mkdir()
    for g in FAKE_SIM["graphs"]:
        write_graph(root / "graphs" / f"{g}.json", fake_graph([False, True, True, False]))
    cfg = {
        "experiment": "t",
        "simulation": FAKE_SIM | {"seeds": seeds},
        # not the default experiment's row on seeds of its own (config/config.yaml)
        "results": {"bootstrap": 300, "claim_seeds": None},
        "scenarios": {"define": FAKE_SCENARIOS, "run": "all"},
    }
    (root / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return root, rc.load_config(root / "config.yaml")


@pytest.fixture(scope="module")
def fake_ablation(tmp_path_factory):
    """The ablation of the fake experiment, made by `rliac results ablation`."""
    from rliac.cli import main

    root, cfg = _fake_experiment(tmp_path_factory.mktemp("fake") / "exp")
    out = root / "ablation"
    args = ["results", "ablation", "--runs", str(root / "runs"), "--config"]
    assert main([*args, str(root / "config.yaml"), "--out", str(out)]) == 0
    return root, cfg, out


def _rows(table: pd.DataFrame, claim: str, graph: str) -> dict[str, pd.Series]:
    sel = table[(table["id"] == claim) & (table["graph"] == graph)]
    return {r.scenario: r for _, r in sel.iterrows()}


def test_the_ablation_table_puts_each_scenarios_claims_beside_the_defaults(fake_ablation):
    root, cfg, out = fake_ablation
    table = read_ablation(out / "ablation.tsv")
    assert list(table.columns) == ABLATION_COLUMNS
    default = read_claims(out / "claims.tsv")
    names = ["default", "slow_rliac", "all_frames"]
    assert len(table) == len(default) * len(names)
    # claim-major, the scenarios in order, default first
    assert list(table["scenario"][: len(names)]) == names
    assert list(dict.fromkeys(zip(table["id"], table["graph"], strict=True))) == list(
        zip(default["id"], default["graph"], strict=True)
    )
    for name in names:
        path = out / "claims.tsv" if name == "default" else out / f"scenarios/{name}/claims.tsv"
        claims = read_claims(path)
        mine = table[table["scenario"] == name].reset_index(drop=True)
        assert list(mine["verdict"]) == list(claims["verdict"])
        np.testing.assert_allclose(mine["effect"], claims["effect"], rtol=1e-5)
        assert list(mine["default_verdict"]) == list(default["verdict"])
    changes = dict(zip(table["scenario"], table["changes"], strict=True))
    assert changes == {
        "default": "",
        "slow_rliac": "planner.gamma=0.3",
        "all_frames": "results.overall_error=error_all_frames",
    }
    # RL-IAC made slow: no longer fastest; the claims without RL-IAC read the base runs
    fastest = _rows(table, "fig7-rliac-fastest", "short")
    assert fastest["default"].verdict == "holds"
    assert fastest["slow_rliac"].verdict == "contradicted"
    assert fastest["slow_rliac"].effect < 0 < fastest["default"].effect
    for claim in ("fig7-iac-beats-rnd", "fig7-rndlearn-beats-iac", "fig6-rooms-differ"):
        rows = _rows(table, claim, "short")
        assert rows["slow_rliac"].effect == rows["default"].effect, claim
        assert rows["slow_rliac"].ci_low == rows["default"].ci_low, claim


def test_fewer_scenario_seeds_are_compared_with_the_default_on_the_same_seeds(tmp_path):
    """scenarios.seeds below the experiment's: every scenario has that many seeds, and
    the ablation's default column is the base sweep graded on its first seeds."""
    from rliac.cli import main

    root, _ = _fake_experiment(tmp_path / "exp")
    cfg = yaml.safe_load((root / "config.yaml").read_text())
    cfg["scenarios"]["seeds"] = 3
    cfg["results"]["min_seeds"] = 2
    (root / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    loaded = rc.load_config(root / "config.yaml")
    chosen = sc.scenarios_to_run(loaded)
    assert sc.scenario_seeds(loaded) == 3 and loaded["simulation"]["seeds"] == 5
    assert {s.config["simulation"]["seeds"] for s in chosen} == {3}
    assert [s.keys for s in chosen] == [["planner.gamma"], ["results.overall_error"]]
    base = sc.base_at_seeds(loaded)
    assert base.name == "default" and base.keys == [] and base.config["simulation"]["seeds"] == 3
    assert sc.ablation_base_table(loaded, "r") == "r/scenarios/default/tables/claims.tsv"
    read = [path for path, rerun in sc.scenario_runs(base, str(root))]
    assert read and all(path.startswith(f"{root}/runs/") for path in read)
    assert {path.rsplit("/", 1)[1] for path in read} == {"seed0.tsv", "seed1.tsv", "seed2.tsv"}
    out = root / "ablation"
    args = ["results", "ablation", "--runs", str(root / "runs"), "--config"]
    assert main([*args, str(root / "config.yaml"), "--out", str(out)]) == 0
    table = read_ablation(out / "ablation.tsv")
    matched = read_claims(out / "scenarios/default/claims.tsv")
    tested = matched.verdict != "not tested"
    assert tested.any() and set(matched.n[tested]) == {3}
    default = table[table.scenario == "default"].reset_index(drop=True)
    assert list(default.verdict) == list(matched.verdict)
    np.testing.assert_array_equal(default.n, matched.n)
    for name in ("slow_rliac", "all_frames"):
        mine = table[table.scenario == name].reset_index(drop=True)
        assert set(mine.n[mine.verdict != "not tested"]) == {3}, name
        assert list(mine.default_verdict) == list(matched.verdict), name
    # as many scenario seeds as the experiment's, or more: the experiment's own table
    for seeds in (5, 9, None):
        cfg["scenarios"]["seeds"] = seeds
        (root / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
        loaded = rc.load_config(root / "config.yaml")
        assert sc.scenario_seeds(loaded) == 5 and sc.base_at_seeds(loaded) is None, seeds
        assert sc.ablation_base_table(loaded, "r") == "r/tables/claims.tsv"


def test_a_seed_control_grades_the_default_on_other_seeds_of_its_sweep(tmp_path):
    """A scenario that sets only simulation.first_seed (config/ablation.yaml's
    other_seeds) reruns nothing and reads the base sweep's next seeds: its claims table is
    that of those runs graded as a sweep of their own, and the ablation's sentences count
    it apart from the scenarios of a choice, as the draw of seeds alone."""
    import shutil

    from rliac.analysis.jobs import claims_job
    from rliac.cli import main

    root, _ = _fake_experiment(tmp_path / "exp", seeds=10)
    cfg = yaml.safe_load((root / "config.yaml").read_text())
    cfg["scenarios"]["seeds"] = 5
    cfg["scenarios"]["define"] = {
        "other_seeds": {"description": "seeds 5-9", "simulation": {"first_seed": 5}},
        **cfg["scenarios"]["define"],
    }
    (root / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    loaded = rc.load_config(root / "config.yaml")
    control = sc.scenarios_to_run(loaded)[0]
    assert control.keys == ["simulation.first_seed"] and sc.rerun_combos(control) == []
    read = sc.scenario_runs(control, str(root))
    assert read and not any(rerun for _, rerun in read)
    seeds = {parse_run_path(path).seed for path, _ in read}
    assert seeds == {5, 6, 7, 8, 9}
    base = sc.scenario_runs(sc.base_at_seeds(loaded), str(root))
    assert {parse_run_path(p).seed for p, _ in base} == {0, 1, 2, 3, 4}
    assert {parse_run_path(p).combo for p, _ in base} == {parse_run_path(p).combo for p, _ in read}

    out = root / "ablation"
    args = ["results", "ablation", "--runs", str(root / "runs"), "--config"]
    assert main([*args, str(root / "config.yaml"), "--out", str(out)]) == 0
    mine = out / "scenarios/other_seeds/claims.tsv"
    # the same runs numbered 0-4 in a sweep of their own give the same table, byte for byte
    alone = tmp_path / "alone/runs"
    for path, _ in read:
        key = parse_run_path(path)
        dst = alone / key.graph / key.strategy / key.motivation / f"seed{key.seed - 5}.tsv"
        dst.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, dst)
    sim = dict(control.config["simulation"], first_seed=0)
    again = tmp_path / "alone/claims.tsv"
    claims_job(
        sorted(str(p) for p in alone.rglob("*.tsv")),
        sim,
        control.config["results"],
        loaded["seed"],
        again,
        again.with_suffix(".html"),
        again.with_name("claims_verdicts.rst"),
        graph_paths=[root / "graphs" / f"{g}.json" for g in sim["graphs"]],
    )
    assert again.read_bytes() == mine.read_bytes()
    default = read_claims(out / "scenarios/default/claims.tsv")
    other = read_claims(mine)
    assert set(other.n[other.verdict != "not tested"]) == {5}
    assert not np.allclose(other.effect, default.effect, equal_nan=True)  # other runs

    table = read_ablation(out / "ablation.tsv")
    assert table[table.scenario == "other_seeds"].changes.iloc[0] == "simulation.first_seed=5"
    summary = summary_sentences(table)
    paper = default[default.scope == "paper"]
    assert summary[0].startswith(f"Of the {len(paper)} claims as the paper states them")
    assert summary[0].endswith("under all 2 scenarios.")  # the control is not counted
    assert summary[-1].startswith("On other seeds alone (other_seeds), ")
    moved = table[
        (table.scenario == "other_seeds")
        & (table.scope == "paper")
        & (table.verdict != table.default_verdict)
    ]
    if len(moved):
        assert f", {len(moved)} of the {len(paper)} paper verdicts change: " in summary[-1]
    else:
        assert summary[-1].endswith(f"none of the {len(paper)} paper verdicts changes.")
    sentences = claim_sentences(table)
    assert len(sentences) == len(default)
    for (key, rows), sentence in zip(_claim_groups(table), sentences, strict=True):
        by = {r["scenario"]: r for r in rows}
        kept = by["other_seeds"]["verdict"] == by["default"]["verdict"]
        assert ("It keeps this verdict on other seeds alone, under other_seeds" in sentence) == (
            kept
        ), key
        assert ("On other seeds alone it " in sentence) == (not kept), key
        assert "under all 3 scenarios" not in sentence and "of the 3" not in sentence, key
    # the figure names the control in italics, parted from the choices by a line
    (ax,) = ablation_figure(table).axes
    styles = {t.label2.get_text(): t.label2.get_fontstyle() for t in ax.xaxis.get_major_ticks()}
    assert styles["other_seeds"] == "italic" and styles["slow_rliac"] == "normal"
    vertical = [x[0] for x in (line.get_xdata() for line in ax.get_lines()) if x[0] == x[1]]
    assert vertical == [2]
    # a verdict that the seeds alone move
    flipped = table.copy()
    at = (flipped.scenario == "other_seeds") & (flipped.id == "fig6-rooms-differ")
    assert at.sum() == 1 and flipped.verdict[at].iloc[0] == "holds"
    flipped.loc[at, "verdict"] = "inconclusive"
    first = claim_sentences(flipped)[0]
    assert "On other seeds alone it is inconclusive under other_seeds (effect " in first
    assert first.endswith(
        "the draw of seeds moves this verdict, so a scenario may change it by chance."
    )
    n_moved = len(moved) + 1
    assert f", {n_moved} of the {len(paper)} paper verdicts " in summary_sentences(flipped)[-1]
    assert "fig6-rooms-differ (short)" in summary_sentences(flipped)[-1]
    # a table of seed controls only (config/stability.yaml) counts them as the scenarios
    only = table[table.scenario.isin(["default", "other_seeds"])]
    assert not any("other seeds alone" in s for s in claim_sentences(only))
    assert summary_sentences(only)[0].endswith("under other_seeds.")


def _claim_groups(table: pd.DataFrame) -> list[tuple[tuple[str, str], list[dict]]]:
    groups: dict[tuple[str, str], list[dict]] = {}
    for rec in table.to_dict("records"):
        groups.setdefault((rec["id"], rec["graph"]), []).append(rec)
    return list(groups.items())


@pytest.mark.parametrize(
    ("changes", "control"),
    [
        ("simulation.first_seed=10", True),
        ("simulation_seed=1", True),
        ("simulation.seeds=20, simulation_seed=1", True),
        ("simulation.seeds=20", False),
        ("planner.gamma=0.3, simulation_seed=1", False),
        ("results.multiple_testing=none", False),
        ("", False),
    ],
)
def test_a_seed_control_is_a_scenario_of_seed_keys_only(changes, control):
    assert is_seed_control(changes) is control


def test_the_sentences_are_generated_from_the_numbers(fake_ablation):
    _, _, out = fake_ablation
    table = read_ablation(out / "ablation.tsv")
    text = (out / "ablation_sentences.rst").read_text()
    rows = _rows(table, "fig7-rliac-fastest", "short")
    expected = claim_sentence(list(rows.values()))
    assert expected.startswith("fig7-rliac-fastest (short) holds by default (effect ")
    slow = rows["slow_rliac"]
    assert (
        f"but it is contradicted under slow_rliac (effect {slow.effect:.2f} "
        f"[{slow.ci_low:.2f}, {slow.ci_high:.2f}])" in expected
    )
    n_claims = len(dict.fromkeys(zip(table["id"], table["graph"], strict=True)))
    bullets = [line for line in text.splitlines() if line.startswith("- ")]
    assert len(bullets) == n_claims
    assert expected.replace("_", "\\_") in text
    page = (out / "ablation.html").read_text()
    assert page.count("<tr>") == n_claims + 1
    assert summary_sentences(table)[0] in page


def _row(scenario, verdict, effect, low, high, default="holds"):
    return {
        "scenario": scenario,
        "id": "fig7-x",
        "graph": "short",
        "scope": "paper",
        "verdict": verdict,
        "default_verdict": default,
        "effect": effect,
        "ci_low": low,
        "ci_high": high,
    }


HEAD = "fig7-x (short) holds by default (effect 0.10 [0.05, 0.15])"


def test_a_claim_sentence_when_no_scenario_changes_the_verdict():
    base = _row("default", "holds", 0.1, 0.05, 0.15)
    same = _row("a", "holds", 0.12, 0.06, 0.2)
    also = _row("e", "holds", 0.3, 0.2, 0.4)
    third = _row("f", "holds", 0.2, 0.1, 0.3)
    assert claim_sentence([base]) == f"{HEAD}."
    assert claim_sentence([base, same]) == f"{HEAD} and under a (effect 0.12 [0.06, 0.20]) too."
    assert claim_sentence([base, same, also]) == (
        f"{HEAD} and under both scenarios (effects from 0.12 to 0.30)."
    )
    assert claim_sentence([base, same, also, third]) == (
        f"{HEAD} and under all 3 scenarios (effects from 0.12 to 0.30)."
    )


def test_a_claim_sentence_when_some_scenarios_change_the_verdict():
    base = _row("default", "holds", 0.1, 0.05, 0.15)
    same = _row("a", "holds", 0.12, 0.06, 0.2)
    reversed_ = _row("b", "contradicted", -0.08, -0.12, -0.03)
    unsure = _row("c", "inconclusive", 0.01, -0.04, 0.05)
    nan = _row("d", "not tested", math.nan, math.nan, math.nan)
    assert claim_sentence([base, same, reversed_]) == (
        f"{HEAD} and under 1 of the 2 scenarios, but it is contradicted under b (effect "
        "-0.08 [-0.12, -0.03])."
    )
    # grouped by verdict, each scenario with its own effect; not tested: no effect
    assert claim_sentence([base, same, reversed_, unsure, nan]) == (
        f"{HEAD} and under 1 of the 4 scenarios, but it is inconclusive under c (effect "
        "0.01 [-0.04, 0.05]), is contradicted under b (effect -0.08 [-0.12, -0.03]), and "
        "is not tested under d."
    )
    worse = _row("g", "contradicted", -0.2, -0.3, -0.1)
    assert claim_sentence([base, same, reversed_, worse]).endswith(
        "but it is contradicted under b (effect -0.08 [-0.12, -0.03]) and g (effect -0.20 "
        "[-0.30, -0.10])."
    )


def test_a_claim_sentence_when_every_scenario_changes_the_verdict():
    base = _row("default", "holds", 0.1, 0.05, 0.15)
    reversed_ = _row("b", "contradicted", -0.08, -0.12, -0.03)
    unsure = _row("c", "inconclusive", 0.01, -0.04, 0.05)
    nan = _row("d", "not tested", math.nan, math.nan, math.nan)
    # one scenario (config/stability.yaml's seeds_1): named, no "under no scenario"
    assert claim_sentence([base, unsure]) == (
        f"{HEAD}, but it is inconclusive under c (effect 0.01 [-0.04, 0.05])."
    )
    assert claim_sentence([base, nan]) == f"{HEAD}, but it is not tested under d."
    assert claim_sentence([base, reversed_, unsure]) == (
        f"{HEAD}, but both scenarios change its verdict: it is inconclusive under c (effect "
        "0.01 [-0.04, 0.05]), and is contradicted under b (effect -0.08 [-0.12, -0.03])."
    )
    assert claim_sentence([base, reversed_, unsure, nan]).startswith(
        f"{HEAD}, but all 3 scenarios change its verdict: it is inconclusive under c"
    )
    for rows in ([base, unsure], [base, reversed_, unsure], [base, reversed_, unsure, nan]):
        assert "under no scenario" not in claim_sentence(rows)


def test_the_summary_counts_the_paper_rows_each_scenario_changes():
    rows = []
    for claim, verdicts in (("c1", ["holds", "holds", "contradicted"]), ("c2", ["holds"] * 3)):
        for scenario, verdict in zip(["default", "a", "b"], verdicts, strict=True):
            rows.append(_row(scenario, verdict, 0.1, 0.0, 0.2) | {"id": claim})
    ext = _row("b", "inconclusive", 0.0, -0.1, 0.1) | {"id": "c3", "scope": "extension"}
    table = pd.DataFrame([*rows, ext])
    assert summary_sentences(table) == [
        "Of the 2 claims as the paper states them (scope paper), 1 keep their default "
        "verdict under all 2 scenarios.",
        "Scenarios that change a paper verdict: b (1 row). No paper verdict changes under a.",
    ]


def test_the_summary_does_not_count_an_untested_row_as_a_changed_verdict():
    rows = []
    for claim, verdicts in (
        ("c1", ["holds", "holds", "not tested"]),
        ("c2", ["holds", "contradicted", "not tested"]),
        ("c3", ["holds", "holds", "holds"]),
    ):
        for scenario, verdict in zip(["default", "a", "b"], verdicts, strict=True):
            rows.append(_row(scenario, verdict, 0.1, 0.0, 0.2) | {"id": claim})
    assert summary_sentences(pd.DataFrame(rows)) == [
        "Of the 3 claims as the paper states them (scope paper), 2 keep their default "
        "verdict under every scenario that tests them (2 scenarios).",
        "Scenarios that change a paper verdict: a (1 row). No paper verdict changes under b.",
        "Paper rows the default tests but a scenario does not (its claims.tsv says why): "
        "b (2 rows).",
    ]
    # one scenario (config/stability.yaml, or the time-aware planner alone): by its name
    alone = pd.DataFrame([r for r in rows if r["scenario"] != "a"])
    assert summary_sentences(alone)[0] == (
        "Of the 3 claims as the paper states them (scope paper), 3 keep their default "
        "verdict under b, where it tests them."
    )
    alone = alone[alone["id"] != "c1"].replace({"not tested": "holds"})
    assert summary_sentences(alone) == [
        "Of the 2 claims as the paper states them (scope paper), 2 keep their default "
        "verdict under b."
    ]


def test_the_time_aware_planner_scenario_reads_its_runs_for_rl_iac_backward(tmp_path):
    """The shipped scenario time_aware_planner on a fake sweep whose time-aware planner
    is slower than RND: it reruns nothing, the claims about RL-IAC backward read the
    time-aware runs (and say so), the Fig. 9 rows are not tested (and say why)."""
    from rliac.cli import main
    from rliac.formats.graph import write_graph

    from .test_analysis import fake_graph

    shipped = yaml.safe_load((REPO / "config" / "ablation.yaml").read_text())
    scenario = shipped["scenarios"]["define"]["time_aware_planner"]
    root = tmp_path / "exp"
    combos = {
        (g, s, "progress"): {"speed": v} for g in ("short", "long") for s, v in SPEEDS.items()
    }
    for g in ("short", "long"):
        combos[(g, "rliac_time_aware", "progress")] = {"speed": 0.05}
        for m, share in zip(MOTIVATIONS[1:], (0.1, 0.2, 0.3), strict=True):
            combos[(g, "rliac_backward", m)] = {"speed": 2.0, "corridor_share": share}
    write_fake_sweep(root, combos, seeds=5)
    (root / "graphs").mkdir()
    for g in ("short", "long"):
        write_graph(root / "graphs" / f"{g}.json", fake_graph([False, True, True, False]))
    sim = FAKE_SIM | {"strategies": [*FIG7, "rliac_time_aware"]}
    cfg = {
        "experiment": "t",
        "simulation": sim,
        "results": {"bootstrap": 300, "claim_seeds": None},  # not the default's 400
        "scenarios": {"define": {"time_aware_planner": scenario}, "run": "all"},
    }
    (root / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    (chosen,) = sc.scenarios_to_run(rc.load_config(root / "config.yaml"))
    assert sc.rerun_combos(chosen) == []  # a results key: no run is rerun
    assert all(not rerun for _, rerun in sc.scenario_runs(chosen, str(root)))
    out = root / "ablation"
    args = ["results", "ablation", "--runs", str(root / "runs"), "--config"]
    assert main([*args, str(root / "config.yaml"), "--out", str(out)]) == 0
    assert not (root / "scenarios").exists()  # no run of its own
    table = read_ablation(out / "ablation.tsv")
    assert set(table.changes) == {"", "results.stand_in.rliac_backward=rliac_time_aware"}
    rows = _rows(table, "fig7-backward-beats-forward", "short")
    assert rows["default"].verdict == "holds"
    assert rows["time_aware_planner"].verdict == "contradicted"
    rows = _rows(table, "fig9-progress-best", "long")
    assert rows["default"].verdict != "not tested"
    assert rows["time_aware_planner"].verdict == "not tested"
    claims = read_claims(out / "scenarios/time_aware_planner/claims.tsv")
    statistic = dict(zip(zip(claims.id, claims.graph, strict=True), claims.statistic, strict=True))
    read = "rliac_backward read from the runs of rliac_time_aware"
    assert read in statistic[("fig7-backward-beats-forward", "short")]
    assert read not in statistic[("fig7-iac-beats-rnd", "short")]
    assert (
        "no runs for long/rliac_time_aware/error (the stand-in for rliac_backward"
        in (statistic[("fig9-progress-best", "long")])
    )
    summary = summary_sentences(table)
    assert summary[0].endswith("under time_aware_planner, where it tests them.")
    assert summary[-1].startswith("Paper rows the default tests but a scenario does not")
    assert summary[-1].endswith("time_aware_planner (6 rows).")  # the paper's Fig. 9 rows


def test_the_figure_colours_each_cell_by_its_verdict(fake_ablation, tmp_path):
    from matplotlib.colors import to_hex
    from matplotlib.patches import Rectangle

    _, _, out = fake_ablation
    table = read_ablation(out / "ablation.tsv")
    fig = ablation_figure(table)
    (ax,) = fig.axes
    cells = [p for p in ax.patches if isinstance(p, Rectangle) and p.get_fill()]
    frames = [p for p in ax.patches if isinstance(p, Rectangle) and not p.get_fill()]
    scenarios = list(dict.fromkeys(table["scenario"]))
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert len(cells) == len(table) and len(labels) == len(table) // len(scenarios)
    by_cell = {}
    for r in table.itertuples():
        label = f"{r.id} ({r.graph})" + ("" if r.scope == "paper" else " [ext.]")
        by_cell[(labels.index(label), scenarios.index(r.scenario))] = r
    for cell in cells:
        r = by_cell[(int(cell.get_y()), int(cell.get_x()))]
        assert to_hex(cell.get_facecolor()) == VERDICT_COLORS[r.verdict]
    # a frame exactly on each cell whose verdict differs from the default's
    framed = {(int(f.get_y()), int(f.get_x())) for f in frames}
    assert len(framed) == len(frames)
    changed = {k for k, r in by_cell.items() if r.verdict != r.default_verdict}
    assert framed == changed and changed
    assert all(to_hex(f.get_edgecolor()) == "#000000" for f in frames)
    texts = {t.get_text() for t in ax.texts}
    assert f"{table.effect.iloc[0]:+.2f}" in texts
    # the paper rows come first
    paper = table[table.scope == "paper"]
    assert labels[0] == f"{paper.id.iloc[0]} ({paper.graph.iloc[0]})"
    # the same table gives the same bytes
    assert (out / "ablation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    from rliac.analysis.ablation import plot_ablation

    plot_ablation(table, [a])
    plot_ablation(table, [b])
    assert a.read_bytes() == b.read_bytes()


def test_the_ablation_job_refuses_a_table_without_the_default(fake_ablation, tmp_path):
    _, _, out = fake_ablation
    with pytest.raises(DataError, match="base experiment"):
        ablation_table({"slow_rliac": read_claims(out / "scenarios/slow_rliac/claims.tsv")})
    with pytest.raises(DataError, match="nope.tsv"):
        ablation_job(
            {"default": tmp_path / "nope.tsv"},
            {},
            tmp_path / "a.tsv",
            tmp_path / "a.html",
            tmp_path / "a.rst",
            [tmp_path / "a.png"],
        )
    assert not (tmp_path / "a.tsv").exists()


def test_rliac_results_ablation_names_a_missing_scenario_run(tmp_path, capsys):
    from rliac.cli import main

    root, _ = _fake_experiment(tmp_path / "exp")
    gone = root / "scenarios/slow_rliac/runs/long/rliac_forward/progress/seed3.tsv"
    gone.unlink()
    args = ["results", "ablation", "--runs", str(root / "runs"), "--config"]
    assert main([*args, str(root / "config.yaml"), "--out", str(tmp_path / "out")]) == 2
    assert "slow_rliac/runs/long/rliac_forward/progress/seed3.tsv" in capsys.readouterr().err
    assert not (tmp_path / "out" / "ablation.tsv").exists()


# --- the workflow on the CI subset ------------------------------------------------------------

CI_SCENARIOS = {
    "iac_random": {"description": "IAC's random choice", "simulation": {"iac_epsilon": 0.5}},
    "unc_paper": {"progress": {"uncertainty": "paper"}},
}


def test_two_scenarios_on_the_ci_subset(ci_data, tmp_path):
    """Two scenarios beside the finished CI experiment: only their runs are planned (the
    base runs are the same files, not recomputed), their outputs are apart, the ablation
    compares them, and one scenario run is remade alone by its path."""
    work = copy_run(ci_data, tmp_path / "w")
    cfg = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    cfg["scenarios"] = {"define": CI_SCENARIOS, "run": "all"}
    path = tmp_path / "ci_scenarios.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    res = work / "results/ci"
    base_before = tree_digest(res / "runs")

    def snake(*args, check=True):
        return run_snakemake(work, *args, "--configfile", str(path), check=check)

    # the whole experiment: the scenarios add only their own jobs to what the same
    # experiment without scenarios would run (nothing, on a finished run)
    ci = ["-n", "--cores", "1", "--configfile", str(REPO / "config" / "ci.yaml")]
    without = job_counts(run_snakemake(work, *ci, check=True).stdout)
    planned = job_counts(snake("-n", "--cores", "1").stdout)
    added = {k: n - without.get(k, 0) for k, n in planned.items() if n != without.get(k, 0)}
    added.pop("all", None)
    added.pop("experiment_config", None)  # its configuration gained the scenarios
    seeds, graphs = cfg["simulation"]["seeds"], 2
    # iac runs for one, rliac_backward/uncertainty runs for the other
    assert added == {"simulate_scenario": 2 * graphs * seeds, "scenario_claims": 2, "ablation": 1}

    targets = ["results/ci/tables/ablation.tsv", "results/ci/figures/ablation.png"]
    snake(*targets, "--cores", "2")
    assert tree_digest(res / "runs") == base_before  # the base runs untouched
    own = {}
    for name in CI_SCENARIOS:
        folder = res / f"scenarios/{name}/runs"
        own[name] = sorted(str(p.relative_to(folder)) for p in folder.rglob("*.tsv"))
    assert own == {
        "iac_random": [f"{g}/iac/progress/seed{k}.tsv" for g in ("long", "short") for k in (0, 1)],
        "unc_paper": [
            f"{g}/rliac_backward/uncertainty/seed{k}.tsv" for g in ("long", "short") for k in (0, 1)
        ],
    }
    # apart: a scenario's run differs from the base run of the same seed
    for name, runs in own.items():
        for run in runs:
            mine = (res / f"scenarios/{name}/runs/{run}").read_bytes()
            assert mine != (res / f"runs/{run}").read_bytes(), (name, run)
            assert (res / f"scenarios/{name}/runs/{run}").with_suffix(".mcap").is_file()
    table = read_ablation(res / "tables/ablation.tsv")
    assert list(dict.fromkeys(table.scenario)) == ["default", "iac_random", "unc_paper"]
    assert (res / "scenarios/iac_random/tables/claims.tsv").is_file()
    base_claims = read_claims(res / "tables/claims.tsv")
    assert list(table[table.scenario == "default"].verdict) == list(base_claims.verdict)
    log = (res / "logs/scenarios/unc_paper/claims.log").read_text()
    assert "read 32 run tables" in log  # every run but the time-aware planner's 4
    assert list((res / "benchmarks/scenarios/iac_random/simulate").rglob("seed*.tsv"))

    # one scenario run remade alone, by its path, to the same bytes
    target = res / "scenarios/iac_random/runs/short/iac/progress/seed1.tsv"
    before = target.read_bytes()
    target.unlink()
    proc = snake(str(target.relative_to(work)), "--cores", "1")
    out = proc.stdout + proc.stderr
    assert "1 of 1 steps (100%) done" in out and "simulate_scenario" in out
    assert target.read_bytes() == before

    # a run the scenario does not change is refused by its path, naming the base run
    proc = snake(
        "results/ci/scenarios/iac_random/runs/short/rnd/progress/seed0.tsv", "-n", check=False
    )
    assert proc.returncode != 0
    assert "results/ci/runs/short/rnd/progress/seed0.tsv" in proc.stdout + proc.stderr


def test_a_scenario_on_another_grid_learns_on_samples_of_its_own(ci_data, tmp_path):
    """A scenario that sets simulation.grid samples the base caches on its grid under its
    own folder and reruns every run on them; the base samples and runs are untouched."""
    work = copy_run(ci_data, tmp_path / "w")
    cfg = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    base_grid = rc.load_config(REPO / "config" / "ci.yaml")["simulation"]["grid"]
    grid = base_grid - 4
    cfg["scenarios"] = {
        "define": {"coarse": {"simulation": {"grid": grid}}, "gamma": {"planner": {"gamma": 0.3}}},
        "run": ["coarse"],
    }
    path = tmp_path / "ci_grid.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    res = work / "results/ci"
    before = tree_digest(res, skip=("scenarios", "logs", "benchmarks", "config.yaml"))

    def snake(*args, check=True):
        return run_snakemake(work, *args, "--configfile", str(path), check=check)

    full = rc.load_config([REPO / "config" / "ci.yaml", path])
    (scenario,) = sc.scenarios_to_run(full)
    assert scenario.own_samples(full) and not sc.build_scenario(
        full, "same", {"simulation": {"grid": base_grid}}
    ).own_samples(full)
    sequences = sorted(p.stem for p in (res / "samples").glob("*.npz"))
    jobs = job_counts(snake("-n", "--cores", "1").stdout)
    seeds = full["simulation"]["seeds"]
    assert jobs["scenario_samples"] == len(sequences)
    # every run the claims read: all but the time-aware planner's
    assert jobs["simulate_scenario"] == 2 * 8 * seeds

    run = "short/rnd/progress/seed0.tsv"
    snake(f"results/ci/scenarios/coarse/runs/{run}", "--cores", "2")
    own = res / "scenarios/coarse/samples"
    assert sorted(p.stem for p in own.glob("*.npz")) == sequences
    for name in sequences:
        mine, theirs = read_samples(own / f"{name}.npz"), read_samples(res / f"samples/{name}.npz")
        assert mine.meta["grid"] == grid and theirs.meta["grid"] == base_grid
        assert mine.segmentation.shape[1] == grid * grid
        assert np.array_equal(mine.frames, theirs.frames)
    mine = (res / f"scenarios/coarse/runs/{run}").read_bytes()
    assert mine != (res / f"runs/{run}").read_bytes()
    assert tree_digest(res, skip=("scenarios", "logs", "benchmarks", "config.yaml")) == before

    # a scenario on the experiment's grid has no samples of its own to make
    proc = snake(f"results/ci/scenarios/gamma/samples/{sequences[0]}.npz", "-n", check=False)
    assert proc.returncode != 0
    assert "gamma learns on the base experiment's samples" in proc.stdout + proc.stderr


def test_the_shipped_ablation_plans_only_the_runs_its_keys_affect(tmp_path):
    """A dry run of config/ablation.yaml: the default experiment's jobs, and for each
    scenario the runs AFFECTS says it changes (none for an analysis-only key)."""
    cfg = rc.load_config(REPO / "config" / "ablation.yaml")
    sim = cfg["simulation"]
    chosen = sc.scenarios_to_run(cfg)
    expected = sum(
        len(sc.rerun_combos(s)) * len(sim["graphs"]) * s.config["simulation"]["seeds"]
        for s in chosen
    )
    # the default experiment has 20 seeds, every scenario 10, compared with the default
    # graded on its first 10 (one more claims table, no run)
    assert sim["seeds"] == 20 and sc.scenario_seeds(cfg) == 10
    proc = run_snakemake(
        tmp_path, "-n", "--cores", "2", "--configfile", str(REPO / "config" / "ablation.yaml")
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = job_counts(proc.stdout)
    # per seed: 9 scenarios rerun the 16 groups the claims read (all 18 but the
    # time-aware planner's: 5 choices and the 4 of travel), 3 the 10 of RL-IAC, 2 two,
    # 3 the 6 that read progress (IAC, RL-IAC forward and backward driven by progress),
    # 6 none (other_seeds among them: seeds 10-19 of the default's own sweep);
    # planner_exact is not run
    assert jobs["simulate_scenario"] == expected == (9 * 16 + 3 * 10 + 2 * 2 + 3 * 6) * 10
    assert "scenarios/planner_exact/" not in proc.stdout
    # the sweep, and the further seeds of the default's row on seeds of its own
    extra = claim_runs(cfg)
    row_seeds = cfg["results"]["claim_seeds"]["fig7-backward-beats-forward"]["short"]
    assert len(extra) == 2 * (row_seeds - sim["seeds"]) > 0
    assert jobs["simulate"] == len(sim["graphs"]) * 9 * sim["seeds"] + len(extra)
    assert jobs["scenario_claims"] == len(chosen) + 1 == 24 and jobs["ablation"] == 1
    assert jobs["travel_sweep"] == 1
    assert "results/default/scenarios/default/tables/claims.tsv" in proc.stdout
    assert not (tmp_path / "results").exists()


def test_claim_seeds_go_with_the_experiments_seeds():
    """results.claim_seeds (the default experiment: one row on 400 seeds) holds in a
    scenario on the experiment's seeds (config/stability.yaml's seeds_1 reruns those
    400 too), not in one on fewer (the ablation's 10, and the default graded on them),
    unless the scenario sets it itself."""
    own = {"fig7-backward-beats-forward": {"short": 400}}
    ablation = rc.load_config(REPO / "config" / "ablation.yaml")
    assert ablation["results"]["claim_seeds"] == own
    for scenario in [*sc.scenarios_to_run(ablation), sc.base_at_seeds(ablation)]:
        assert scenario.config["simulation"]["seeds"] == 10, scenario.name
        assert scenario.config["results"]["claim_seeds"] == {}, scenario.name
        seeds = {parse_run_path(p).seed for p, _ in sc.scenario_runs(scenario, "r")}
        first = 10 if scenario.name == "other_seeds" else 0
        assert seeds == set(range(first, first + 10)), scenario.name
    (repeat,) = sc.scenarios_to_run(rc.load_config(REPO / "config" / "stability.yaml"))
    assert repeat.config["results"]["claim_seeds"] == own
    runs = dict(sc.scenario_runs(repeat, "r"))
    for strategy in ("rliac_forward", "rliac_backward"):
        assert runs[f"r/scenarios/seeds_1/runs/short/{strategy}/progress/seed399.tsv"] is True
        assert f"r/scenarios/seeds_1/runs/short/{strategy}/progress/seed400.tsv" not in runs
    assert "r/scenarios/seeds_1/runs/long/rliac_backward/progress/seed20.tsv" not in runs
    spec = {"results": {"claim_seeds": {"fig7-backward-beats-forward": 30}}}
    kept = sc.build_scenario(ablation, "thirty", spec)
    assert kept.config["results"]["claim_seeds"] == {"fig7-backward-beats-forward": 30}
    paths = [p.split("/runs/", 1)[1] for p, _ in sc.scenario_runs(kept, "r")]
    for g in ("short", "long"):
        assert f"{g}/rliac_backward/progress/seed29.tsv" in paths, g
        assert f"{g}/rliac_backward/progress/seed30.tsv" not in paths, g
    assert "short/rnd/progress/seed10.tsv" not in paths


def test_a_typo_in_a_scenario_stops_the_workflow_before_any_job(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(
        "experiment: bad\nscenarios:\n  define:\n    g:\n      planner: {gama: 0.3}\n  run: all\n"
    )
    proc = run_snakemake(tmp_path, "--cores", "1", "--configfile", str(path))
    assert proc.returncode != 0
    assert "unknown key 'scenarios.define.g.planner.gama'" in proc.stdout + proc.stderr
    assert not (tmp_path / "results").exists()


def test_a_seed_offset_scenario_repeats_every_run_with_other_seeds(ci_data, tmp_path):
    """config/stability.yaml's mechanism on the CI subset: a scenario that changes only
    simulation_seed reruns every run, with the seeds 100003 + k, and the ablation grades
    the claims on both sets of seeds side by side (how many paper verdicts change)."""
    work = copy_run(ci_data, tmp_path / "w")
    shipped = yaml.safe_load((REPO / "config" / "stability.yaml").read_text())
    cfg = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    cfg["scenarios"] = shipped["scenarios"]
    path = tmp_path / "ci_stability.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    res = work / "results/ci"
    base_before = tree_digest(res / "runs")
    targets = ["results/ci/tables/ablation.tsv"]
    proc = run_snakemake(work, *targets, "--cores", "2", "--configfile", str(path), check=True)
    assert "simulate_scenario" in proc.stdout + proc.stderr
    assert tree_digest(res / "runs") == base_before

    full = rc.load_config([REPO / "config" / "ci.yaml", path])
    (scenario,) = sc.scenarios_to_run(full)
    assert scenario.name == "seeds_1" and scenario.keys == ["simulation_seed"]
    every = sorted(p.relative_to(res / "runs") for p in (res / "runs").rglob("*.tsv"))
    # every run the claims read: all but the time-aware planner's
    base = [run for run in every if run.parts[1] != "rliac_time_aware"]
    assert len(base) == len(every) - 2 * full["simulation"]["seeds"]
    mine = res / "scenarios/seeds_1/runs"
    assert sorted(p.relative_to(mine) for p in mine.rglob("*.tsv")) == base
    for run in base:
        assert (mine / run).read_bytes() != (res / "runs" / run).read_bytes(), run
        k = int(run.stem.removeprefix("seed"))
        log = res / "logs/scenarios/seeds_1/simulate" / run.parent / f"{run.stem}.log"
        assert f"seed {rc.RUN_SEED_STRIDE + k}:" in log.read_text(), log
    table = read_ablation(res / "tables/ablation.tsv")
    assert list(dict.fromkeys(table.scenario)) == ["default", "seeds_1"]
    base_claims = read_claims(res / "tables/claims.tsv")
    own_claims = read_claims(res / "scenarios/seeds_1/tables/claims.tsv")
    assert list(table[table.scenario == "seeds_1"].verdict) == list(own_claims.verdict)
    assert list(table[table.scenario == "default"].verdict) == list(base_claims.verdict)
    paper = base_claims.scope == "paper"
    changed = int((base_claims.verdict[paper] != own_claims.verdict[paper]).sum())
    sentence = summary_sentences(table)[0]
    assert f"{int(paper.sum()) - changed} keep their default verdict" in sentence


def test_a_claim_row_on_seeds_of_its_own_on_the_ci_subset(ci_data, tmp_path):
    """results.claim_seeds on the finished CI experiment (2 seeds): one row on 4 seeds
    plans only the further seeds of the two groups it compares, grades that row on
    them and every other row on the 2 seeds as before, and `rliac results claims` on
    the runs folder, which then holds 4 seeds of those groups, writes the same table."""
    from rliac.cli import main

    work = copy_run(ci_data, tmp_path / "w")
    cfg = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    cfg["results"]["claim_seeds"] = {"fig7-backward-beats-forward": {"short": 4}}
    path = tmp_path / "ci_claim_seeds.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    res = work / "results/ci"
    before = tree_digest(res / "runs")
    target = "results/ci/tables/claims.tsv"
    plan = run_snakemake(work, target, "-n", "--cores", "1", "--configfile", str(path), check=True)
    assert job_counts(plan.stdout) == {"simulate": 4, "claims": 1}
    run_snakemake(work, target, "--cores", "2", "--configfile", str(path), check=True)
    after = tree_digest(res / "runs")
    assert {k: v for k, v in after.items() if k in before} == before  # the sweep untouched
    assert sorted(set(after) - set(before)) == sorted(
        f"short/{s}/progress/seed{k}.{ext}"
        for s in ("rliac_forward", "rliac_backward")
        for k in (2, 3)
        for ext in ("tsv", "mcap")
    )
    old = read_claims(ci_data / target)
    new = read_claims(work / target)
    own = (new.id == "fig7-backward-beats-forward") & (new.graph == "short")
    assert int(new.n[own].iloc[0]) == 4
    assert "graded on seeds 0-3 (results.claim_seeds)" in new.statistic[own].iloc[0]
    assert set(new.n[~own]) <= {0, 2}
    others = ["id", "graph", "effect", "ci_low", "ci_high", "p_value", "p_contra", "n"]
    pd.testing.assert_frame_equal(new.loc[~own, others], old.loc[~own, others])
    log = (res / "logs/results/claims.log").read_text()
    assert "fig7-backward-beats-forward (short): 4" in log
    out = tmp_path / "cli"
    args = ["results", "claims", "--runs", str(res / "runs"), "--config", str(path)]
    assert main([*args, "--graphs", str(res / "graphs"), "--out", str(out)]) == 0
    assert (out / "claims.tsv").read_bytes() == (work / target).read_bytes()
