"""The Snakemake workflow: lint, dry runs of every configuration, refusal of bad
configurations before any job, and the data stage of the CI configuration executed."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from rliac.formats.frames import index_dataset, read_frame
from rliac.formats.groundtruth import mask_path, read_mask
from rliac.formats.manifest import read_manifest

from .conftest import REPO, copy_run, job_counts, run_snakemake, tree_digest

CONFIGS = ["config.yaml", "ci.yaml", "rgbd-scenes.yaml"]


def test_lint_is_clean(tmp_path):
    proc = run_snakemake(tmp_path, "--lint")
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.parametrize(
    "cmd",
    [
        ["ruff", "check", "src", "tests", "workflow/scripts", "benchmarks"],
        ["ruff", "format", "--check", "src", "tests", "workflow/scripts", "benchmarks"],
        ["snakefmt", "--check", "Snakefile", "workflow"],
    ],
    ids=["ruff-check", "ruff-format", "snakefmt"],
)
def test_code_style_is_clean(cmd):
    import subprocess
    import sys

    exe = Path(sys.executable).parent / cmd[0]
    if not exe.exists():
        pytest.skip(f"{cmd[0]} is not installed in this environment")
    proc = subprocess.run([str(exe), *cmd[1:]], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]


@pytest.mark.parametrize(
    ("name", "jobs"),
    [
        (
            "config.yaml",
            {"synthesize_sequence": 5, "synthesize_corridor_sequence": 2, "dataset_manifest": 1},
        ),
        (
            "ci.yaml",
            {"synthesize_sequence": 3, "synthesize_corridor_sequence": 1, "dataset_manifest": 1},
        ),
        ("rgbd-scenes.yaml", {"download_rgbd_scenes": 1, "dataset_manifest": 1}),
    ],
)
def test_dry_run_lists_the_data_jobs(tmp_path, name, jobs):
    proc = run_snakemake(
        tmp_path, "-n", "--cores", "2", "--configfile", str(REPO / "config" / name)
    )
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout + proc.stderr
    for rule, count in jobs.items():
        assert any(line.split() == [rule, str(count)] for line in out.splitlines()), (
            f"{rule} x{count} not in the job stats:\n{out[-3000:]}"
        )
    assert not (tmp_path / "results").exists()


def test_real_dataset_with_root_skips_the_download(tmp_path):
    cfg = yaml.safe_load((REPO / "config" / "rgbd-scenes.yaml").read_text())
    cfg["dataset"]["root"] = str(tmp_path / "extracted")
    (tmp_path / "extracted").mkdir()  # a root that does not exist is refused
    # an empty copy has no labels, which stop a run before any job unless the evaluation
    # masks come from the segmentation
    cfg["groundtruth"] = {"source": "segmentation"}
    path = tmp_path / "real.yaml"
    path.write_text(yaml.safe_dump(cfg))
    proc = run_snakemake(tmp_path, "-n", "--cores", "1", "--configfile", str(path))
    assert proc.returncode == 0, proc.stderr
    assert "download_rgbd_scenes" not in proc.stdout + proc.stderr


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("experiment: bad\nsynthetic:\n  romos: 3\n", "synthetic.romos"),
        ("experiment: bad\nsynthetic:\n  rooms: 0\n", "synthetic.rooms"),
        ("experiment: bad\nsynthetic:\n  width: wide\n", "synthetic.width"),
        ("experiment: bad\ndataset:\n  sourc: synthetic\n", "dataset.sourc"),
    ],
)
def test_bad_config_stops_before_any_job(tmp_path, text, key):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    proc = run_snakemake(tmp_path, "--cores", "1", "--configfile", str(path))
    assert proc.returncode != 0
    assert f"'{key}'" in proc.stdout + proc.stderr
    assert not (tmp_path / "results").exists()


def test_ci_data_stage_reads_back(ci_data):
    manifest = read_manifest(ci_data / "results/ci/data/dataset.json")
    cfg = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())["synthetic"]
    names = [s.sequence for s in manifest.sequences]
    assert names == [f"room{r}_1" for r in range(1, cfg["rooms"] + 1)] + [
        f"background_{k}" for k in range(1, cfg["corridor_sequences"] + 1)
    ]
    assert manifest.intrinsics.width == cfg["width"]
    index = index_dataset(ci_data / manifest.dataset_root)
    gt_root = ci_data / manifest.groundtruth_root
    for entry in manifest.sequences:
        seq = index[entry.sequence]
        want = cfg["frames_per_room"] if entry.role == "room" else cfg["frames_per_corridor"]
        assert len(seq) == entry.frames == want
        boxes = seq.boxes()
        for frame, frame_boxes in zip(seq.frames, boxes, strict=True):
            rgb, depth = read_frame(frame)
            assert rgb.shape == (cfg["height"], cfg["width"], 3) and rgb.dtype == np.uint8
            assert depth.dtype == np.uint16
            assert depth.max() <= cfg["max_depth_m"] * 1000
            mask = read_mask(mask_path(gt_root, entry.scene, entry.sequence, frame.index))
            # every box is the bounding box of its object's exact mask
            for box in frame_boxes:
                rows, cols = np.nonzero(mask == box.instance)
                assert (box.top, box.bottom) == (rows.min() + 1, rows.max() + 1)
                assert (box.left, box.right) == (cols.min() + 1, cols.max() + 1)
            if entry.role == "corridor":
                assert not frame_boxes and not mask.any()
    logs = list((ci_data / "results/ci/logs/synthesize").rglob("*.log"))
    assert len(logs) == len(names)
    assert all("frame" in p.read_text() for p in logs), "the generator logs its progress"


def test_ci_data_stage_is_deterministic_across_cores(ci_data, tmp_path):
    run_snakemake(
        tmp_path, "--cores", "1", "--configfile", str(REPO / "config" / "ci.yaml"), check=True
    )
    skip = ("logs/", "benchmarks/")
    a = tree_digest(ci_data / "results/ci", skip)
    b = tree_digest(tmp_path / "results/ci", skip)
    assert a.keys() == b.keys()
    assert [k for k in a if a[k] != b[k]] == []


def _remake(work: Path, target: str, check: bool = False):
    """Ask the CI experiment in ``work`` for one output by its path, with 1 core."""
    return run_snakemake(
        work, target, "--cores", "1", "--configfile", str(REPO / "config" / "ci.yaml"), check=check
    )


def test_rerun_one_sequence_by_its_output_path(ci_data, tmp_path):
    work = tmp_path / "w"
    shutil.copytree(ci_data / "results", work / "results")
    target = work / "results/ci/data/rgbd-scenes/room2/room2_1"
    before = tree_digest(target)
    shutil.rmtree(target)
    proc = _remake(work, "results/ci/data/rgbd-scenes/room2/room2_1", check=True)
    assert "synthesize_sequence" in proc.stdout + proc.stderr
    assert tree_digest(target) == before


def test_manifest_is_valid_json_with_relative_paths(ci_data):
    d = json.loads((ci_data / "results/ci/data/dataset.json").read_text())
    assert not Path(d["dataset_root"]).is_absolute()
    assert d["source"] == "synthetic"


def test_ci_perception_outputs(ci_data):
    from rliac.formats.cache import read_cache
    from rliac.formats.regions import read_regions

    res = ci_data / "results/ci"
    manifest = read_manifest(res / "data/dataset.json")
    cfg = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    for entry in manifest.sequences:
        s = entry.sequence
        cache = read_cache(res / f"cache/{s}.mcap", fields=["segmentation", "features"])
        assert len(cache.index) == entry.frames
        assert cache.features.shape[-1] == 39
        assert cache.meta["role"] == entry.role
        t = read_regions(
            res / f"perception/regions/{s}_regions.tsv",
            res / f"perception/regions/{s}_centroids.tsv",
        )
        k = cfg["regions"]["per_room" if entry.role == "room" else "per_corridor"]
        assert t.frames.region.nunique() == k
        assert (res / f"qc/masks/{s}.png").stat().st_size > 0
        for stage in ("odometry", "segmentation", "features", "cache"):
            assert (res / f"logs/{stage}/{s}.log").exists()
            assert (res / f"benchmarks/{stage}/{s}.tsv").exists()
    import pandas as pd

    odo = pd.read_csv(res / "qc/odometry.tsv", sep="\t")
    assert (odo.ate_rmse_m < 0.15).all(), odo
    seg = pd.read_csv(res / "qc/segmentation.tsv", sep="\t")
    rooms = seg[seg.sequence.str.startswith("room")]
    assert (rooms.salient_precision > 0.8).all(), seg


def test_rerun_one_cache_by_its_output_path(ci_data, tmp_path):
    work = copy_run(ci_data, tmp_path / "w")
    target = work / "results/ci/cache/room1_1.mcap"
    before = target.read_bytes()
    target.write_bytes(before[: len(before) // 3])  # a truncated cache...
    from rliac.errors import DataError
    from rliac.formats.cache import read_cache

    with pytest.raises(DataError, match="room1_1.mcap"):
        read_cache(target)
    target.unlink()  # ...is remade by its own rule alone
    proc = _remake(work, "results/ci/cache/room1_1.mcap", check=True)
    out = proc.stdout + proc.stderr
    assert "rule cache:" in out or "localrule cache:" in out
    assert "rule features:" not in out and "localrule features:" not in out
    assert target.read_bytes() == before


def test_ci_runs_every_strategy_and_motivation_on_both_graphs(ci_data):
    from rliac.config import load_config
    from rliac.formats.graph import read_graph
    from rliac.formats.runs import BASE_COLUMNS, read_run_table

    res = ci_data / "results/ci"
    sim = load_config(REPO / "config" / "ci.yaml")["simulation"]
    combos = [(s, "progress") for s in sim["strategies"]] + [
        (sim["motivation_strategy"], m) for m in sim["motivations"] if m != "progress"
    ]
    assert len(combos) == 9
    from collections import defaultdict

    final = defaultdict(list)
    for g in sim["graphs"]:
        graph = read_graph(res / f"graphs/{g}.json")
        n_corr = sum(bool(r.corridor) for r in graph.regions)
        assert n_corr == 2 if g == "short" else 0.4 <= n_corr / graph.n_regions() <= 0.6
        assert (res / f"figures/fig4_navigation_graph_{g}.png").stat().st_size > 0
        assert (res / f"figures/fig4_navigation_graph_{g}.pdf").stat().st_size > 0
        for strategy, motivation in combos:
            for k in range(sim["seeds"]):
                run = res / f"runs/{g}/{strategy}/{motivation}/seed{k}"
                t = read_run_table(run.with_suffix(".tsv"))
                assert list(t.columns[: len(BASE_COLUMNS)]) == BASE_COLUMNS
                assert t.time_s.is_monotonic_increasing
                assert t.time_s.iloc[-1] >= sim["time_budget_s"]
                assert t.error.iloc[0] == 1.0 and t.error.iloc[-1] <= 1.0
                # the error changes only when a learner is updated
                changed = t.error.diff().fillna(0).to_numpy() != 0
                assert set(t.action[changed]) <= {"learn"}
                assert run.with_suffix(".mcap").read_bytes()[:8] == b"\x89MCAP0\r\n"
                final[(g, strategy, motivation)].append(t.error.iloc[-1])
    # strategies that learn a lot always make progress, within the CI's short budget
    for g in sim["graphs"]:
        for strategy in ("rnd_learn", "rliac_backward"):
            assert min(final[(g, strategy, "progress")]) < 1.0


def test_rerun_one_simulation_by_its_output_path(ci_data, tmp_path):
    work = copy_run(ci_data, tmp_path / "w")
    target = work / "results/ci/runs/long/rnd_learn/progress/seed1.tsv"
    before = target.read_bytes()
    target.unlink()
    proc = _remake(work, "results/ci/runs/long/rnd_learn/progress/seed1.tsv", check=True)
    out = proc.stdout + proc.stderr
    assert "1 of 1 steps (100%) done" in out
    assert target.read_bytes() == before


def test_more_seeds_or_fewer_strategies_rerun_no_existing_run(ci_data, tmp_path):
    """The sweep's keys (rliac.config.SWEEP_KEYS) are not a run's parameters: a third
    seed makes only the third seed's runs, and a sweep without one strategy reruns
    nothing; a key a run reads (the horizon) reruns every run."""
    import re

    from rliac.config import SWEEP_KEYS, load_config, run_section, sweep_combos

    work = copy_run(ci_data, tmp_path / "w")
    shipped = yaml.safe_load((REPO / "config" / "ci.yaml").read_text())
    sim = load_config(REPO / "config" / "ci.yaml")["simulation"]
    assert set(SWEEP_KEYS) <= set(sim) and not set(SWEEP_KEYS) & set(run_section(sim))

    def planned(**simulation) -> tuple[dict[str, int], set[str]]:
        cfg = dict(shipped, simulation=dict(shipped["simulation"], **simulation))
        path = tmp_path / "more.yaml"
        path.write_text(yaml.safe_dump(cfg, sort_keys=False))
        proc = run_snakemake(work, "-n", "--cores", "2", "--configfile", str(path))
        assert proc.returncode == 0, proc.stderr[-3000:]
        runs = set(re.findall(r"output: results/ci/runs/(\S+)\.tsv,", proc.stdout))
        return job_counts(proc.stdout), runs

    n = sim["seeds"]
    jobs, runs = planned(seeds=n + 1)
    combos = sweep_combos(load_config(REPO / "config" / "ci.yaml"))
    new = {f"{g}/{s}/{m}/seed{n}" for g in sim["graphs"] for s, m in combos}
    assert runs == new and jobs["simulate"] == len(new)
    assert jobs["claims"] == 1 and jobs["summary"] == 1  # the tables read every run
    jobs, runs = planned(strategies=[s for s in sim["strategies"] if s != "iac"])
    assert "simulate" not in jobs and runs == set()
    jobs, runs = planned(time_budget_s=sim["time_budget_s"] + 1)
    assert jobs["simulate"] == len(combos) * len(sim["graphs"]) * n


def test_ci_results_outputs(ci_data):
    from rliac.config import load_config
    from rliac.formats.result_tables import VERDICTS, read_claims, read_summary

    res = ci_data / "results/ci"
    cfg = load_config(REPO / "config" / "ci.yaml")
    summary = read_summary(res / "tables/summary.tsv")
    sim = cfg["simulation"]
    assert len(summary) == len(sim["graphs"]) * 9
    assert (summary.seeds == sim["seeds"]).all()
    claims = read_claims(res / "tables/claims.tsv")
    assert set(claims.verdict) <= set(VERDICTS)
    assert "not tested" not in set(claims.verdict)  # the CI sweep has every run a claim needs
    for name in ("claims", "summary"):
        assert "<table>" in (res / f"tables/{name}.html").read_text()
    for stem in ("fig6_error_per_room", "fig7_error_vs_time", "fig8_error_vs_frames"):
        assert (res / f"figures/{stem}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (res / f"figures/{stem}.pdf").read_bytes()[:5] == b"%PDF-"
    assert load_config(res / "config.yaml") == cfg
    log = (res / "logs/results/claims.log").read_text()
    assert "read 36 run tables" in log


def test_rerun_only_one_figure_by_its_output_path(ci_data, tmp_path):
    work = copy_run(ci_data, tmp_path / "w")
    png = work / "results/ci/figures/fig9_motivations.png"
    before = png.read_bytes()
    png.unlink()
    proc = _remake(work, "results/ci/figures/fig9_motivations.png", check=True)
    out = proc.stdout + proc.stderr
    assert "1 of 1 steps (100%) done" in out and "results_figure" in out
    assert png.read_bytes() == before


def test_a_corrupt_run_table_stops_the_results_with_its_name(ci_data, tmp_path):
    work = copy_run(ci_data, tmp_path / "w")
    bad = work / "results/ci/runs/short/iac/progress/seed0.tsv"
    bad.write_text("step\ttime_s\n0\tnot-a-number\n")
    claims = work / "results/ci/tables/claims.tsv"
    proc = _remake(work, "results/ci/tables/claims.tsv")
    assert proc.returncode != 0
    out = proc.stdout + proc.stderr
    assert "runs/short/iac/progress/seed0.tsv" in out
    assert not claims.exists()  # no half-written or stale table is left
    assert not list(claims.parent.glob(".*claims*"))
