"""Shared fixtures: the repository root and a way to run Snakemake on it."""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session", autouse=True)
def warm_worker_sockets():
    """The warm workers (rliac.worker) that the test session's workflows start get a
    socket folder of the session's own, and are stopped when the session ends."""
    from rliac.worker import DIR_ENV

    d = Path(tempfile.mkdtemp(prefix="rliac-wt-", dir="/tmp"))
    saved = os.environ.get(DIR_ENV)
    os.environ[DIR_ENV] = str(d)
    yield d
    for log in d.glob("*.sock.log"):
        for line in log.read_text().splitlines():
            if " up on " in line:
                with contextlib.suppress(ProcessLookupError, ValueError):
                    os.kill(int(line.split()[2]), signal.SIGTERM)
    if saved is None:
        os.environ.pop(DIR_ENV, None)
    else:
        os.environ[DIR_ENV] = saved
    shutil.rmtree(d, ignore_errors=True)


def snakemake_cmd() -> list[str]:
    exe = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or shutil.which(
        "snakemake"
    )
    assert exe, "snakemake is not installed in this environment"
    return [exe]


def run_snakemake(
    workdir: Path, *args: str, timeout: float = 600, check: bool = False
) -> subprocess.CompletedProcess:
    """Run the repository's workflow with ``workdir`` as its working directory."""
    cmd = snakemake_cmd() + ["-s", str(REPO / "Snakefile"), "-d", str(workdir), *args]
    env = dict(os.environ)
    env.setdefault("PYTHONHASHSEED", "0")
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if check and proc.returncode != 0:
        raise AssertionError(
            f"snakemake failed ({proc.returncode}):\n{proc.stdout[-4000:]}\n{proc.stderr[-8000:]}"
        )
    return proc


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


def tree_digest(root: Path, skip: tuple[str, ...] = ()) -> dict[str, str]:
    """sha256 of every file under ``root`` (relative path -> digest), but those whose
    relative path starts with one of ``skip``."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file() and not any(str(p.relative_to(root)).startswith(s) for s in skip)
    }


@pytest.fixture(scope="session")
def ci_data(tmp_path_factory) -> Path:
    """A working directory in which the whole DAG of config/ci.yaml ran with 2 cores
    (``results/ci`` and Snakemake's records in ``.snakemake``). Shared by every test
    module; tests that change files work on a copy.

    Set ``RLIAC_CI_WORKDIR`` to such a working directory (one where ``snakemake --cores 2
    --configfile config/ci.yaml`` ran to the end) to test it instead of running the DAG
    again: a shortcut while developing, never used by CI."""
    reuse = os.environ.get("RLIAC_CI_WORKDIR")
    if reuse:
        work = Path(reuse)
        assert (work / "results/ci/tables/summary.tsv").exists(), f"{work}: no finished CI run"
        return work
    work = tmp_path_factory.mktemp("ci-data")
    run_snakemake(
        work, "--cores", "2", "--configfile", str(REPO / "config" / "ci.yaml"), check=True
    )
    return work


def copy_run(ci_data: Path, work: Path) -> Path:
    """A copy of a finished run (outputs and Snakemake's records) in ``work``, to rerun
    pieces of or to add to."""
    shutil.copytree(ci_data / "results", work / "results")
    shutil.copytree(
        ci_data / ".snakemake",
        work / ".snakemake",
        ignore=shutil.ignore_patterns("log*", "locks", "incomplete"),
    )
    return work


def job_counts(out: str) -> dict[str, int]:
    """The job counts of a Snakemake run's or dry run's summary table."""
    counts = {}
    for line in out.splitlines():
        parts = line.split()
        if (
            len(parts) == 2
            and parts[1].isdigit()
            and parts[0] not in ("total", "job")
            and not parts[0].endswith(":")  # a job's "jobid: 3" in a dry run
        ):
            counts[parts[0]] = int(parts[1])
    return counts


@pytest.fixture(scope="module")
def tiny_world():
    """The small hand-made building of tests/test_simulate.py, prepared: ``(graph,
    regions, evaluation)``."""
    import numpy as np

    from rliac.explore.simulate import prepare

    from .test_simulate import _graph, _samples, _table

    rng = np.random.default_rng(0)
    samples = {
        "ra_1": _samples("ra_1", rng, True),
        "rb_1": _samples("rb_1", rng, True),
        "corr_1": _samples("corr_1", rng, False),
    }
    g = _graph()
    regions, evaluation = prepare(g, {s: _table(s) for s in samples}, samples)
    return g, regions, evaluation


def simulate_world(world, strategy: str, motivation: str, cfg: dict, seed: int):
    """One run on a prepared world (:func:`tiny_world`) with the sections of the
    validated configuration ``cfg``: ``(table, planning records)``."""
    from rliac.explore.simulate import SimulationParams, simulate

    g, regions, evaluation = world
    return simulate(
        g,
        regions,
        evaluation,
        strategy,
        motivation,
        seed,
        SimulationParams.from_config(cfg["simulation"]),
        learner_config=cfg["learner"],
        progress_config=cfg["progress"],
        planner_config=cfg["planner"],
    )


@pytest.fixture
def tiny_job_inputs(tmp_path) -> dict:
    """The input files of an exploration job (``simulate_job``'s ``graph``, ``frames``,
    ``centroids``, ``samples``) of a tiny building written to ``tmp_path / "inputs"``: two
    rooms and a corridor, 2 regions each, in a row; learnable random samples."""
    dest = tmp_path / "inputs"
    dest.mkdir()
    from rliac.formats.graph import graph_from_dict, write_graph
    from rliac.formats.regions import RegionTable, write_regions
    from rliac.formats.samples import Samples, write_samples

    rng = np.random.default_rng(0)
    n, cells = 8, 16
    paths: dict = {"frames": [], "centroids": [], "samples": []}
    for seq in ("ra_1", "corr_1", "rb_1"):
        feats = rng.integers(0, 256, (n, cells, 39), dtype=np.uint8)
        truth = np.where(feats[:, :, 0] > 160, 255, 0).astype(np.uint8)
        truth[:] = 0 if seq == "corr_1" else truth
        role = "corridor" if seq == "corr_1" else "room"
        frames = np.arange(1, n + 1)
        write_samples(
            dest / f"{seq}.npz",
            Samples(frames, feats, truth.copy(), truth, {"sequence": seq, "role": role}),
        )
        f = pd.DataFrame(
            {
                "sequence": seq,
                "frame": frames,
                "region": (frames > n // 2).astype(int),
                "role": np.where(frames % 4 == 0, "eval", "train"),
            }
        )
        c = pd.DataFrame(
            {
                "sequence": seq,
                "region": [0, 1],
                "x_m": [0.0, 1.0],
                "y_m": [0.0, 0.0],
                "theta_rad": [0.0, 0.0],
                "frames": [4, 4],
                "train_frames": [3, 3],
                "eval_frames": [1, 1],
            }
        )
        write_regions(dest / f"{seq}_regions.tsv", dest / f"{seq}_centroids.tsv", RegionTable(f, c))
        paths["frames"].append(str(dest / f"{seq}_regions.tsv"))
        paths["centroids"].append(str(dest / f"{seq}_centroids.tsv"))
        paths["samples"].append(str(dest / f"{seq}.npz"))
    order = [("ra_1", 0, 0), ("ra_1", 1, 0), ("corr_1", 0, 2), ("corr_1", 1, 2)]
    order += [("rb_1", 0, 1), ("rb_1", 1, 1)]
    regions = []
    for i, (seq, region, learner) in enumerate(order):
        nb = {"up": None, "down": None, "left": i - 1 if i else None}
        nb["right"] = i + 1 if i + 1 < len(order) else None
        tt = {k: (4.0 if v is not None else None) for k, v in nb.items()}
        regions.append(
            {
                "id": i,
                "learner": learner,
                "corridor": seq == "corr_1",
                "centroid": [float(i), 0.0],
                "neighbours": nb,
                "travel_time_s": {**tt, "stay": 2.0},
                "frames": {"sequence": seq, "region": region},
            }
        )
    learners = [
        {"id": 0, "name": "ra", "corridor": False},
        {"id": 1, "name": "rb", "corridor": False},
        {"id": 2, "name": "corridor", "corridor": True},
    ]
    graph = {"regions": regions, "learners": learners, "variant": "short"}
    graph |= {"speed_m_s": 0.25, "learn_time_s": 1.0, "meta": {}}
    paths["graph"] = str(dest / "graph.json")
    write_graph(paths["graph"], graph_from_dict(graph))
    return paths
