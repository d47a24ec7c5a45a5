"""What the package decides for the workflow's rules and the ``rliac`` command alike: the
configuration that runs (Snakemake's merge), the seeds of the runs and of the
perception stage, and which runs the sweep and each figure read."""

from __future__ import annotations

import argparse

import pytest
import yaml

import rliac.config as rc
from rliac.analysis.runs import (
    RunKey,
    figure_combos,
    figure_runs,
    parse_run_path,
    run_path,
    sweep_runs,
)
from rliac.errors import ConfigError

from .conftest import REPO, run_snakemake

# --- seeds ---------------------------------------------------------------------------------

# (master seed, graph, strategy, run k) -> the run's seed, recorded by running the
# derivation of workflow/rules/common.smk before it moved into the package
# (`int(config["seed"]) * 100003 + int(wildcards.seed)`, the same for every graph and
# strategy)
RECORDED = {
    (0, "short", "rnd", 0): 0,
    (0, "long", "rliac_backward", 3): 3,
    (0, "short", "iac", 9): 9,
    (1, "short", "rnd", 0): 100003,
    (1, "long", "rliac_backward", 3): 100006,
    (1, "short", "iac", 9): 100012,
    (7, "short", "rnd", 0): 700021,
    (7, "long", "rliac_backward", 3): 700024,
    (7, "short", "iac", 9): 700030,
}


@pytest.mark.parametrize(("master", "graph", "strategy", "k"), list(RECORDED))
def test_run_seeds_are_those_of_before_for_the_same_seed_value(master, graph, strategy, k):
    """With simulation_seed at the old master seed's value, every run has the seed it had
    (the default, 0 for both, gives byte-identical runs)."""
    cfg = rc.validate_config({"experiment": "x", "simulation_seed": master})
    assert rc.run_seed(cfg, k) == RECORDED[(master, graph, strategy, k)]


def test_the_default_configuration_keeps_every_seed():
    cfg = rc.load_config([])  # config/config.yaml, what `snakemake` runs
    assert cfg["seed"] == 0  # the perception stage's, as before
    assert [rc.run_seed(cfg, k) for k in range(10)] == list(range(10))


def test_the_run_seed_depends_on_the_simulation_seed_only():
    a = rc.validate_config({"experiment": "x", "seed": 5})
    b = rc.validate_config({"experiment": "x", "simulation_seed": 5})
    assert rc.run_seed(a, 2) == 2  # the perception seed does not change the runs
    assert rc.run_seed(b, 2) == 5 * rc.RUN_SEED_STRIDE + 2
    with pytest.raises(ConfigError, match="run's number"):
        rc.run_seed(a, -1)


def test_the_workflow_takes_the_run_seed_from_the_package():
    text = (REPO / "workflow/rules/common.smk").read_text()
    body = text[text.index("def run_seed(wildcards):") :].split("\n\n")[0]
    assert "rliac.config.run_seed(config, int(wildcards.seed))" in body
    assert "100003" not in text


def test_rliac_simulate_passes_the_seed_the_rule_passes(monkeypatch, tmp_path):
    """`rliac simulate --seed K --config FILE` runs with the seed the rule gives run K of
    FILE's sweep."""
    import rliac.cli as cli
    import rliac.explore.jobs as jobs

    cfg = tmp_path / "c.yaml"
    cfg.write_text("experiment: x\nsimulation_seed: 3\n")
    seen = {}

    def fake_job(graph, frames, cents, samples, strategy, motivation, seed, *a, **k):
        seen["seed"] = seed

    monkeypatch.setattr(jobs, "simulate_job", fake_job)
    regions = tmp_path / "regions"
    regions.mkdir()
    (regions / "room1_1_regions.tsv").write_text("")
    (regions / "room1_1_centroids.tsv").write_text("")
    args = argparse.Namespace(
        config=cfg,
        regions_dir=regions,
        samples_dir=tmp_path,
        graph=tmp_path / "g.json",
        strategy="rnd",
        motivation="progress",
        seed=4,
        out=tmp_path / "seed4.tsv",
    )
    cli._cmd_simulate(args)
    assert seen["seed"] == rc.run_seed(rc.load_config(cfg), 4) == 3 * 100003 + 4


# --- the configuration that runs -----------------------------------------------------------


def test_files_merge_onto_the_base_as_snakemake_merges_them(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text(
        yaml.safe_dump(
            {"experiment": "b", "synthetic": {"rooms": 4, "width": 320}, "simulation": {"seeds": 3}}
        )
    )
    one = tmp_path / "one.yaml"
    one.write_text(yaml.safe_dump({"synthetic": {"rooms": 2}, "simulation": {"graphs": ["long"]}}))
    two = tmp_path / "two.yaml"
    two.write_text(yaml.safe_dump({"experiment": "t", "simulation": {"graphs": ["short"]}}))
    merged = rc.merge_files([one, two], base=base)
    assert merged == {
        "experiment": "t",
        "synthetic": {"rooms": 2, "width": 320},
        "simulation": {"seeds": 3, "graphs": ["short"]},
    }
    # in Snakemake's order: the files' keys first (it starts from them, merges the base
    # into them, then them again), the base's other keys after them
    assert list(merged) == ["simulation", "synthetic", "experiment"]
    assert list(merged["simulation"]) == ["graphs", "seeds"]
    assert list(merged["synthetic"]) == ["rooms", "width"]
    assert rc.merge_files([one], base=None) == yaml.safe_load(one.read_text())


def test_a_file_without_an_experiment_takes_the_default_s(tmp_path):
    """As with `snakemake --configfile FILE`, a key FILE leaves out comes from
    config/config.yaml."""
    f = tmp_path / "f.yaml"
    f.write_text("synthetic: {rooms: 3}\n")
    cfg = rc.load_config(f)
    assert (
        cfg["experiment"] == yaml.safe_load((REPO / "config/config.yaml").read_text())["experiment"]
    )
    assert cfg["synthetic"]["rooms"] == 3
    with pytest.raises(ConfigError, match="experiment"):
        rc.load_config(f, base=None)


@pytest.mark.slow
def test_rliac_config_check_shows_what_snakemake_runs(tmp_path, capsys):
    """The configuration the workflow writes (rule experiment_config, every default
    filled in) for `--configfile A B` is the one `rliac config check A B --show` prints."""
    from rliac.cli import main

    a = tmp_path / "a.yaml"
    a.write_text(
        "experiment: merged\nsimulation_seed: 4\nsynthetic: {rooms: 3, width: 160, height: 120}\n"
        "simulation: {seeds: 2, graphs: [short]}\n"
    )
    b = tmp_path / "b.yaml"
    b.write_text(
        "planner: {episodes: 20}\nsimulation: {graphs: [long]}\nresults: {fig6: {graph: long}}\n"
    )
    run_snakemake(
        tmp_path,
        "results/merged/config.yaml",
        "--cores",
        "1",
        "--configfile",
        str(a),
        str(b),
        check=True,
    )
    ran = yaml.safe_load((tmp_path / "results/merged/config.yaml").read_text())
    assert main(["config", "check", str(a), str(b), "--show"]) == 0
    shown = yaml.safe_load(capsys.readouterr().out.split("\n", 1)[1])
    assert shown == ran
    assert ran["simulation"]["graphs"] == ["long"] and ran["synthetic"]["rooms"] == 3


def test_a_bad_merged_configuration_names_the_key(tmp_path):
    f = tmp_path / "f.yaml"
    f.write_text("planner: {mode: time_aware}\n")
    with pytest.raises(ConfigError, match=r"f\.yaml: invalid value for 'planner\.mode'"):
        rc.load_config(f)


# --- which runs ---------------------------------------------------------------------------


def _sim(**over):
    cfg = rc.validate_config({"experiment": "x", "simulation": {"seeds": 2, **over}})
    return cfg["simulation"], cfg["results"]


def test_the_sweep_and_the_figures_runs():
    sim, res = _sim()
    runs = sweep_runs(sim)
    combos = rc.sweep_combos({"simulation": sim})
    assert len(runs) == len(sim["graphs"]) * len(combos) * 2 == len(set(runs))
    assert runs[0] == RunKey("short", "rnd", "progress", 0)
    assert set(figure_runs("fig6", sim, res)) == {
        RunKey("short", "rnd_learn", "progress", k) for k in range(2)
    }
    fig7 = figure_runs("fig7", sim, res)
    assert fig7 == figure_runs("fig8", sim, res)
    assert {k.motivation for k in fig7} == {"progress"}
    assert {k.strategy for k in fig7} == set(sim["strategies"])
    fig9 = figure_combos("fig9", sim, res)
    assert {s for _, s, _ in fig9} == {"rliac_backward"}
    assert {m for _, _, m in fig9} == set(sim["motivations"])
    for fig in ("fig6", "fig7", "fig9"):
        assert set(figure_runs(fig, sim, res)) <= set(runs), fig
    with pytest.raises(ValueError, match="fig5"):
        figure_combos("fig5", sim, res)


def test_run_paths_are_what_the_analysis_parses():
    key = RunKey("long", "rliac_forward", "novelty", 7)
    path = run_path("results/x/runs", key)
    assert path == "results/x/runs/long/rliac_forward/novelty/seed7.tsv"
    assert parse_run_path(path) == key


@pytest.mark.parametrize("fig", ["fig6", "fig7", "fig8", "fig9"])
def test_each_figure_draws_from_the_runs_chosen_for_it(tmp_path, fig):
    """The figure job, given only the runs figure_runs chooses, draws its figure: the
    choice the rules make is all the figure reads."""
    from rliac.analysis.jobs import figure_job
    from rliac.formats.runs import write_run_table

    from .fake_runs import fake_run

    sim, res = _sim(time_budget_s=300)
    paths = []
    for key in figure_runs(fig, sim, res):
        path = run_path(tmp_path / "runs", key)
        (tmp_path / "runs" / key.graph / key.strategy / key.motivation).mkdir(
            parents=True, exist_ok=True
        )
        write_run_table(path, fake_run(key.seed + 10 * len(paths)))
        paths.append(path)
    out = [tmp_path / f"{fig}.png", tmp_path / f"{fig}.pdf"]
    figure_job(fig, paths, sim, res, out)
    assert all(p.stat().st_size > 0 for p in out)
