"""Every ``rliac`` twin of a workflow rule writes byte-for-byte what its rule wrote in
the CI workdir (config/ci.yaml's whole DAG, the session fixture ``ci_data``).

Each test runs the subcommand in the workdir (the rules' working directory, so that the
relative paths the rules see are the same), on the rule's own inputs, into a fresh
folder, and compares every file the rule made with the subcommand's.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rliac.cli import main

from .conftest import REPO

CI = REPO / "config" / "ci.yaml"
RES = Path("results/ci")  # relative to the workdir, as the rules see it
DATA = RES / "data/rgbd-scenes"
GT = RES / "data/groundtruth"
PERC = RES / "perception"
ROOM, CORRIDOR = "room2_1", "background_1"


def first_difference(a: bytes, b: bytes) -> str:
    n = next((i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y), min(len(a), len(b)))
    return f"{len(a)} vs {len(b)} bytes, first difference at byte {n}"


def assert_same_files(made: dict[Path, Path]) -> None:
    """``rule's file -> the twin's file``: identical bytes, each."""
    assert made
    for rule_file, twin_file in made.items():
        assert rule_file.is_file(), f"the rule's {rule_file} is missing"
        assert twin_file.is_file(), f"the twin did not write {twin_file}"
        a, b = rule_file.read_bytes(), twin_file.read_bytes()
        assert a == b, f"{twin_file} differs from the rule's {rule_file}: {first_difference(a, b)}"


def _files(folder: Path) -> list[Path]:
    # but Snakemake's own marker of a directory output
    return sorted(
        p.relative_to(folder)
        for p in folder.rglob("*")
        if p.is_file() and p.name != ".snakemake_timestamp"
    )


def assert_same_trees(rule_dir: Path, twin_dir: Path) -> None:
    rule_files, twin_files = _files(rule_dir), _files(twin_dir)
    assert twin_files == rule_files
    assert_same_files({rule_dir / p: twin_dir / p for p in rule_files})


@pytest.fixture
def work(ci_data, monkeypatch, tmp_path):
    """The CI workdir as the current directory, and a fresh output folder."""
    monkeypatch.chdir(ci_data)
    return ci_data, tmp_path


def rliac(*args: str | Path) -> None:
    assert main([str(a) for a in args]) == 0, args


def scene(sequence: str) -> str:
    return sequence.rsplit("_", 1)[0]


@pytest.mark.parametrize("sequence", [ROOM, CORRIDOR])
def test_synthesize_sequence(work, sequence):
    ci, out = work
    rliac(
        "synthesize",
        "--config",
        CI,
        "--sequence",
        sequence,
        "--dataset-root",
        out / "data",
        "--groundtruth-root",
        out / "gt",
    )
    s = scene(sequence)
    assert_same_trees(ci / DATA / s / sequence, out / "data" / s / sequence)
    assert_same_trees(ci / GT / s / sequence, out / "gt" / s / sequence)
    made = {
        ci / GT / s / f"{sequence}_{k}": out / "gt" / s / f"{sequence}_{k}"
        for k in ("poses.txt", "info.json")
    }
    if sequence == ROOM:
        made[ci / DATA / s / f"{sequence}.mat"] = out / "data" / s / f"{sequence}.mat"
    assert_same_files(made)


def test_prepare_dataset_manifest(work):
    ci, out = work
    rliac("prepare", "--config", CI, "--out", out / "dataset.json")
    assert_same_files({ci / RES / "data/dataset.json": out / "dataset.json"})


@pytest.mark.parametrize("sequence", [ROOM, CORRIDOR])
def test_odometry(work, sequence):
    ci, out = work
    rliac(
        "odometry",
        "--dataset-root",
        DATA,
        "--sequence",
        sequence,
        "--config",
        CI,
        "--fps",
        "5",
        "--out",
        out / f"{sequence}.tum",
    )
    assert_same_files(
        {
            ci / PERC / f"poses/{sequence}.tum": out / f"{sequence}.tum",
            ci / PERC / f"poses/{sequence}_ground.tsv": out / f"{sequence}_ground.tsv",
        }
    )


@pytest.mark.parametrize("sequence", [ROOM, CORRIDOR])
def test_segment(work, sequence):
    ci, out = work
    args = ["--dataset-root", DATA, "--sequence", sequence, "--config", CI]
    rliac("segment", *args, "--seed", "0", "--out", out / "seg.npz")
    assert_same_files({ci / PERC / f"segmentation/{sequence}.npz": out / "seg.npz"})


@pytest.mark.parametrize("sequence", [ROOM, CORRIDOR])
def test_features(work, sequence):
    ci, out = work
    args = ["--dataset-root", DATA, "--sequence", sequence, "--config", CI]
    rliac("features", *args, "--out", out / "features.npz")
    assert_same_files({ci / PERC / f"features/{sequence}.npz": out / "features.npz"})


@pytest.mark.parametrize("sequence", [ROOM, CORRIDOR])
def test_groundtruth(work, sequence):
    ci, out = work
    args = ["--dataset-root", DATA, "--sequence", sequence, "--config", CI]
    rliac("groundtruth", *args, "--groundtruth-root", GT, "--seed", "0", "--out", out / "gt.npz")
    assert_same_files({ci / PERC / f"groundtruth/{sequence}.npz": out / "gt.npz"})


@pytest.mark.parametrize(("sequence", "role"), [(ROOM, "room"), (CORRIDOR, "corridor")])
def test_regions(work, sequence, role):
    ci, out = work
    ground = PERC / f"poses/{sequence}_ground.tsv"
    args = ["--ground", ground, "--sequence", sequence, "--role", role, "--config", CI]
    rliac("regions", *args, "--out-dir", out)
    assert_same_files(
        {
            ci / PERC / f"regions/{sequence}_{t}.tsv": out / f"{sequence}_{t}.tsv"
            for t in ("regions", "centroids")
        }
    )


@pytest.mark.parametrize(("sequence", "role"), [(ROOM, "room"), (CORRIDOR, "corridor")])
def test_cache_build(work, sequence, role):
    ci, out = work
    rliac(
        "cache",
        "build",
        "--dataset-root",
        DATA,
        "--sequence",
        sequence,
        "--config",
        CI,
        "--role",
        role,
        "--trajectory",
        PERC / f"poses/{sequence}.tum",
        "--segmentation",
        PERC / f"segmentation/{sequence}.npz",
        "--groundtruth",
        PERC / f"groundtruth/{sequence}.npz",
        "--features",
        PERC / f"features/{sequence}.npz",
        "--out",
        out / f"{sequence}.mcap",
    )
    assert_same_files({ci / RES / f"cache/{sequence}.mcap": out / f"{sequence}.mcap"})


@pytest.mark.parametrize("sequence", [ROOM, CORRIDOR])
def test_samples(work, sequence):
    ci, out = work
    grid = json.loads(json.dumps(_config()["simulation"]["grid"]))
    cache = RES / f"cache/{sequence}.mcap"
    rliac("samples", "--cache", cache, "--grid", grid, "--out", out / f"{sequence}.npz")
    assert_same_files({ci / RES / f"samples/{sequence}.npz": out / f"{sequence}.npz"})


def _config() -> dict:
    from rliac.config import load_config

    return load_config(CI)


@pytest.mark.parametrize("graph", ["short", "long"])
def test_graph_build(work, graph):
    ci, out = work
    args = ["--regions-dir", PERC / "regions", "--variant", graph, "--config", CI]
    rliac("graph", "build", *args, "--out", out / f"{graph}.json")
    made = {
        ci / RES / f"graphs/{graph}.json": out / f"{graph}.json",
        ci / RES / f"graphs/{graph}_region_map.dat": out / f"{graph}_region_map.dat",
        ci / RES / f"figures/fig4_navigation_graph_{graph}.png": out / f"{graph}.png",
    }
    if (out / f"{graph}.pdf").exists():
        made[ci / RES / f"figures/fig4_navigation_graph_{graph}.pdf"] = out / f"{graph}.pdf"
    assert_same_files(made)


@pytest.mark.parametrize(
    ("graph", "strategy", "motivation", "seed"),
    [("short", "rliac_backward", "progress", 1), ("long", "iac", "progress", 0)],
)
def test_simulate(work, graph, strategy, motivation, seed):
    ci, out = work
    rliac(
        "simulate",
        "--graph",
        RES / f"graphs/{graph}.json",
        "--regions-dir",
        PERC / "regions",
        "--samples-dir",
        RES / "samples",
        "--strategy",
        strategy,
        "--motivation",
        motivation,
        "--seed",
        seed,
        "--config",
        CI,
        "--out",
        out / "run.tsv",
    )
    run = ci / RES / f"runs/{graph}/{strategy}/{motivation}/seed{seed}"
    assert_same_files(
        {run.with_suffix(".tsv"): out / "run.tsv", run.with_suffix(".mcap"): out / "run.mcap"}
    )


def test_learnability(work):
    ci, out = work
    args = ["--regions-dir", PERC / "regions", "--samples-dir", RES / "samples", "--config", CI]
    rliac("learnability", *args, "--out-dir", out)
    names = ["learnability.tsv", "learnability_curves.tsv", "learnability.png"]
    assert_same_files({ci / RES / "qc" / n: out / n for n in names})


def test_qc_warnings(work):
    ci, out = work
    graphs = [RES / f"graphs/{g}.json" for g in _config()["simulation"]["graphs"]]
    rliac(
        "qc",
        "warnings",
        "--manifest",
        RES / "data/dataset.json",
        "--graph",
        *graphs,
        "--out-dir",
        out,
    )
    assert_same_files({ci / RES / "qc" / n: out / n for n in ("warnings.tsv", "warnings.html")})


@pytest.mark.parametrize(
    ("what", "names"),
    [
        ("summary", ["tables/summary.tsv", "tables/summary.html"]),
        (
            "claims",
            ["tables/claims.tsv", "tables/claims.html", "tables/claims_verdicts.rst"],
        ),
        ("fig6", ["figures/fig6_error_per_room.png", "figures/fig6_error_per_room.pdf"]),
        ("fig7", ["figures/fig7_error_vs_time.png", "figures/fig7_error_vs_time.pdf"]),
        ("fig8", ["figures/fig8_error_vs_frames.png", "figures/fig8_error_vs_frames.pdf"]),
        ("fig9", ["figures/fig9_motivations.png", "figures/fig9_motivations.pdf"]),
    ],
)
def test_results(work, what, names):
    ci, out = work
    rliac("results", what, "--runs", RES / "runs", "--config", CI, "--out", out)
    assert_same_files({ci / RES / n: out / Path(n).name for n in names})


def test_config_check_show_is_the_experiment_config(work, capsys):
    ci, _ = work
    capsys.readouterr()
    rliac("config", "check", CI, "--show")
    first, shown = capsys.readouterr().out.split("\n", 1)
    assert first == f"{CI}: valid"
    written = (ci / RES / "config.yaml").read_text(encoding="utf-8").splitlines(keepends=True)
    # the rule's file is the same YAML under two comment lines
    assert [line[0] for line in written[:2]] == ["#", "#"]
    assert shown == "".join(written[2:])
