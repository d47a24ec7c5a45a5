"""Time of one default-horizon exploration run per strategy, against a baseline revision.

Uses the outputs of an experiment (run `snakemake --cores 2` first, or at least
`snakemake results/default/graphs/short.json results/default/samples/...`): the graph,
the region tables and the learning samples.  For every strategy it times one run
(motivation ``--motivation``, default `progress`; the config's horizon) with this
checkout's code and, in the same invocation, with the code of a baseline git revision
(``--baseline``, default ``HEAD``: the last commit), each in its own single-threaded
Python process.  It prints the wall and CPU (process) times, the frames learnt, the
ratios, and whether the two versions' run tables are byte-identical (a pure speed-up
must say ``identical``).  The two are measured strategy by strategy, one after the
other, so that both see the same load; the CPU ratio is the one to read on a shared
machine.  The baseline runs with its own ``config/config.yaml`` (unless ``--config``
names another file).  With ``--baseline none`` it times this checkout only, with the
`exact` planner as the baseline (what the paper's planner costs).

    python benchmarks/bench_simulation.py [--experiment default] [--graph short]
        [--baseline REV|none] [--seeds 3] [--strategies rnd iac ...]
        [--motivation progress|error|novelty|uncertainty] [--results DIR]
        [--baseline-results DIR]

``--baseline-results`` times the baseline on the outputs of another working directory
(its graphs, region tables and learning samples), e.g. samples made on another
``simulation.grid``: ``--baseline HEAD --baseline-results ../grid16/results`` then
measures what the other inputs cost with the same code.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = "config/config.yaml"


def _worker(args: argparse.Namespace) -> None:
    """Time the runs with the ``rliac`` found first on ``sys.path``; print JSON."""
    import numpy as np

    from rliac.config import load_config
    from rliac.explore.simulate import SimulationParams, prepare, simulate
    from rliac.formats.graph import read_graph
    from rliac.formats.regions import read_regions
    from rliac.formats.samples import read_samples

    cfg = load_config(args.config)
    res = Path(args.results) / args.experiment
    graph = read_graph(res / "graphs" / f"{args.graph}.json")
    tables, samples = {}, {}
    for p in sorted((res / "perception" / "regions").glob("*_regions.tsv")):
        seq = p.name[: -len("_regions.tsv")]
        tables[seq] = read_regions(p, p.with_name(f"{seq}_centroids.tsv"))
        samples[seq] = read_samples(res / "samples" / f"{seq}.npz")
    regions, evaluation = prepare(graph, tables, samples)
    sim = dict(cfg["simulation"])
    if args.budget:
        sim["time_budget_s"] = args.budget
    params = SimulationParams.from_config(sim)

    def run(strategy: str, planner: dict, seed: int, p=params) -> tuple[float, float, int, str]:
        t0, c0 = time.perf_counter(), time.process_time()
        table, _ = simulate(
            graph,
            regions,
            evaluation,
            strategy,
            args.motivation,
            seed,
            p,
            learner_config=cfg["learner"],
            progress_config=cfg["progress"],
            planner_config=planner,
        )
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        digest = hashlib.sha256(table.to_csv(float_format="%.17g").encode()).hexdigest()
        return wall, cpu, int(table.frames.iloc[-1]), digest

    # warm up (imports, numba's compiled kernels) on a short run
    short = SimulationParams.from_config({**sim, "time_budget_s": 200.0})
    run("rliac_backward", cfg["planner"], 0, short)
    out = {}
    for strategy in args.strategies:
        planner = dict(cfg["planner"])
        if strategy == "exact":
            strategy, planner["mode"] = "rliac_backward", "exact"
            key = "rliac_backward (exact planner)"
        else:
            key = strategy
        times, cpus, frames, digests = [], [], [], []
        for seed in range(args.seeds):
            s, c, f, h = run(strategy, planner, seed)
            times.append(s)
            cpus.append(c)
            frames.append(f)
            digests.append(h)
        out[key] = {
            "median_s": float(np.median(times)),
            "median_cpu_s": float(np.median(cpus)),
            "frames": float(np.mean(frames)),
            "tables": digests,
        }
    print(json.dumps(out))


def _export(rev: str, dest: Path) -> Path:
    """The package and schema of git revision ``rev`` under ``dest``; returns its ``src``."""
    data = subprocess.run(
        [
            "git",
            "-C",
            str(REPO),
            "archive",
            "--format=tar",
            rev,
            "src",
            "workflow/schemas",
            "config",
        ],
        check=True,
        capture_output=True,
    ).stdout
    tar_path = dest / "rev.tar"
    tar_path.write_bytes(data)
    with tarfile.open(tar_path) as tar:
        tar.extractall(dest, filter="tar")
    return dest / "src"


def _measure(
    src: Path | None, args: argparse.Namespace, strategies: list[str], results: str | None = None
) -> dict:
    """Time ``strategies`` with the package ``src`` (None: this checkout's) on the
    outputs under ``results`` (default ``args.results``)."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONHASHSEED="0")
    if src is not None:
        env["PYTHONPATH"] = str(src)
    cmd = [sys.executable, __file__, "--worker", "--strategies", *strategies]
    for key in ("experiment", "graph", "config", "results", "seeds", "budget", "motivation"):
        value = getattr(args, key)
        if key == "results" and results is not None:
            value = results
        if key == "config" and src is not None and value == DEFAULT_CONFIG:
            value = src.parent / DEFAULT_CONFIG  # the revision's own defaults
        if value is not None:
            cmd += [f"--{key}", str(value)]
    return run_worker(cmd, env, src)


def run_worker(cmd: list[str], env: dict[str, str], src: Path | None) -> dict:
    """Run a benchmark worker ``cmd`` from the checkout; its last stdout line, as JSON.
    ``src``: the package it runs (None: this checkout's), named if it fails."""
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=REPO)
    if proc.returncode != 0:
        raise SystemExit(f"benchmark worker failed ({src or 'this checkout'}):\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--experiment", default="default")
    ap.add_argument("--graph", default="short")
    ap.add_argument("--config", default=DEFAULT_CONFIG)
    ap.add_argument("--results", default="results", help="folder holding <experiment>/")
    ap.add_argument("--budget", type=float, help="simulated seconds (default: the config's)")
    ap.add_argument("--seeds", type=int, default=3, help="runs per strategy (the median)")
    ap.add_argument("--motivation", default="progress", help="intrinsic motivation of every run")
    ap.add_argument("--baseline", default="HEAD", help="git revision, or 'none'")
    ap.add_argument(
        "--baseline-results",
        help="folder holding the baseline's <experiment>/ (default: --results), e.g. "
        "learning samples made on another grid",
    )
    ap.add_argument(
        "--strategies",
        nargs="+",
        default=["rnd", "iac", "rnd_learn", "rliac_forward", "rliac_backward", "rliac_time_aware"],
    )
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        _worker(args)
        return
    graph = Path(args.results) / args.experiment / "graphs" / f"{args.graph}.json"
    if not (REPO / graph).exists() and not graph.exists():
        raise SystemExit(f"{graph} is missing: run the workflow first (see the docstring)")
    print(f"{args.experiment}, {args.graph} corridor, {args.seeds} seed(s) per strategy")
    if args.baseline == "none":
        now = _measure(None, args, ["exact", *args.strategies])
        base_s = now.pop("rliac_backward (exact planner)")["median_s"]
        print(f"{'run':<24} {'median s':>9} {'frames':>7} {'x exact':>8}")
        for key, v in now.items():
            print(
                f"{key:<24} {v['median_s']:9.2f} {v['frames']:7.0f} {v['median_s'] / base_s:8.2f}"
            )
        return
    base, now = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        src = _export(args.baseline, Path(tmp))
        for strategy in args.strategies:  # alternate, so that both see the same load
            base.update(_measure(src, args, [strategy], args.baseline_results))
            now.update(_measure(None, args, [strategy]))
    print(
        f"{'strategy':<20} {'baseline s':>10} {'cpu s':>7} {'frames':>7} {'now s':>8} "
        f"{'cpu s':>7} {'frames':>7} {'now / baseline':>14} {'cpu ratio':>9} {'tables':>9}"
    )
    for key in args.strategies:
        b, n = base[key], now[key]
        same = "identical" if b["tables"] == n["tables"] else "differ"
        print(
            f"{key:<20} {b['median_s']:10.2f} {b['median_cpu_s']:7.2f} {b['frames']:7.0f} "
            f"{n['median_s']:8.2f} {n['median_cpu_s']:7.2f} {n['frames']:7.0f} "
            f"{n['median_s'] / b['median_s']:14.2f} "
            f"{n['median_cpu_s'] / b['median_cpu_s']:9.2f} {same:>9}"
        )
    print(
        f"baseline: {args.baseline}"
        + (f" on {args.baseline_results}" if args.baseline_results else "")
        + f"; motivation {args.motivation}; medians of {args.seeds} "
        "run(s), one core each; cpu = process time (less sensitive to a shared machine); "
        "tables: whether the run tables are byte-identical"
    )


if __name__ == "__main__":
    main()
