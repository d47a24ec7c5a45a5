"""Time of one default-horizon exploration run, and of its parts.

Uses the outputs of the default experiment (run `snakemake --cores 2` first, or at
least `snakemake results/default/runs/short/rliac_backward/progress/seed0.tsv`):
the short-corridor graph, the region tables and the learning samples.  Prints the
wall time of one run of each strategy (goal: <= 20 s on one core) and, as a baseline
measured in the same run, the same RL-IAC run with the planner in `exact` mode (value
iteration instead of the 1000 simulated episodes), so the ratio shows what the
paper's planner costs.

    python benchmarks/bench_simulation.py [--experiment default] [--graph short]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from rliac.config import load_config
from rliac.explore.simulate import SimulationParams, prepare, simulate
from rliac.formats.graph import read_graph
from rliac.formats.regions import read_regions
from rliac.formats.samples import read_samples


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--experiment", default="default")
    ap.add_argument("--graph", default="short")
    ap.add_argument("--config", default="config/config.yaml")
    ap.add_argument("--budget", type=float, help="simulated seconds (default: the config's)")
    args = ap.parse_args()
    cfg = load_config(args.config)
    res = Path("results") / args.experiment
    graph_path = res / "graphs" / f"{args.graph}.json"
    if not graph_path.exists():
        raise SystemExit(f"{graph_path} is missing: run the workflow first (see the docstring)")
    graph = read_graph(graph_path)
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
    print(f"{args.graph} corridor: {graph.n_regions()} regions, budget {params.time_budget_s} s")

    def run(strategy: str, planner: dict) -> tuple[float, int]:
        t0 = time.perf_counter()
        table, _ = simulate(
            graph,
            regions,
            evaluation,
            strategy,
            "progress",
            0,
            params,
            learner_config=cfg["learner"],
            progress_config=cfg["progress"],
            planner_config=planner,
        )
        return time.perf_counter() - t0, int(table.frames.iloc[-1])

    run("rnd", cfg["planner"])  # warm up (numba compilation, imports)
    exact = {**cfg["planner"], "mode": "exact"}
    base_s, base_frames = run("rliac_backward", exact)
    print(f"{'run':<34} {'seconds':>8} {'frames':>7} {'x baseline':>10}")
    print(f"{'baseline: rliac_backward, exact':<34} {base_s:8.2f} {base_frames:7d} {1.0:10.2f}")
    for strategy in cfg["simulation"]["strategies"]:
        s, frames = run(strategy, cfg["planner"])
        print(f"{strategy:<34} {s:8.2f} {frames:7d} {s / base_s:10.2f}")
    print("goal: <= 20 s per default-horizon run on one core")


if __name__ == "__main__":
    main()
