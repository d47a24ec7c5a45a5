"""The building's travel times against the authors' building, per kind of move, side by side.

For each navigation graph of an experiment (``results/<experiment>/graphs/<graph>.json``),
the median time of every kind of move (:func:`rliac.explore.travel.move_kinds`: inside a
room, through a door, along the corridor, stay) as the runs use them
(``simulation.travel_times``, ``move_time_s``, ``travel_scale`` of the configuration) and as
the graph's geometry gives them (the centroid distance over the speed), beside the
medians of the authors' ``region_map.dat`` (the paper's Fig. 4 building), their ratio and
whether it is within +-25 %.

    python benchmarks/bench_travel.py [--results results/default] [--config config/config.yaml]
        [--authors path/to/region_map.dat --corridor-model 5]

``--authors`` reads the authors' file (``cececr/RL-IAC-cpp``, ``region_map.dat``; its
corridor is the learner ``--corridor-model``, 5 there) and measures its medians;
without it, the medians documented in :data:`rliac.explore.travel.AUTHORS_MOVE_TIME_S`
are shown.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import yaml

from rliac.config import validate_config
from rliac.explore.environment import SimulationParams
from rliac.explore.travel import (
    AUTHORS_MOVE_TIME_S,
    KINDS,
    median_times_by_kind,
    travel_time_array,
)
from rliac.formats.graph import import_region_map, read_graph

ROOT = Path(__file__).resolve().parents[1]
TOLERANCE = 0.25


def authors_medians(path: Path, corridor_model: int) -> dict[str, float]:
    graph = import_region_map(path)
    regions = [dataclasses.replace(r, corridor=r.learner == corridor_model) for r in graph.regions]
    graph = dataclasses.replace(graph, regions=regions)
    return median_times_by_kind(graph, graph.travel_time_array())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", type=Path, default=ROOT / "results" / "default")
    ap.add_argument("--config", type=Path, default=ROOT / "config" / "config.yaml")
    ap.add_argument("--authors", type=Path, default=None)
    ap.add_argument("--corridor-model", type=int, default=5)
    args = ap.parse_args(argv)
    cfg = validate_config(yaml.safe_load(args.config.read_text()))
    sim = SimulationParams.from_config(cfg["simulation"])
    if args.authors is not None:
        ref, source = authors_medians(args.authors, args.corridor_model), str(args.authors)
    else:
        ref, source = dict(AUTHORS_MOVE_TIME_S), "documented medians (corridor: 12-16 s)"
    print(f"authors' building: {source}")
    print(f"runs: simulation.travel_times={sim.travel_times}, travel_scale={sim.travel_scale:g}")
    ok = True
    for path in sorted((args.results / "graphs").glob("*.json")):
        graph = read_graph(path, require_frames=False)
        runs = median_times_by_kind(
            graph, travel_time_array(graph, sim.travel_times, sim.move_time_s, sim.travel_scale)
        )
        geometry = median_times_by_kind(graph, travel_time_array(graph, "distance"))
        print(f"\n{path.stem} corridor ({graph.n_regions()} regions), median seconds per move")
        print(
            f"{'kind':<10}{'authors':>9}{'runs':>9}{'ratio':>8}{'':>4}{'geometry':>10}{'ratio':>8}"
        )
        for kind in KINDS:
            r, a, g = ref[kind], runs[kind], geometry[kind]
            within = abs(a / r - 1) <= TOLERANCE
            ok &= within or a != a  # a kind the graph lacks is not checked
            print(
                f"{kind:<10}{r:>9.1f}{a:>9.1f}{a / r:>8.2f}{'ok' if within else '--':>4}"
                f"{g:>10.1f}{g / r:>8.2f}"
            )
    print(
        f"\nevery kind of the runs within {TOLERANCE:.0%} of the authors': {'yes' if ok else 'no'}"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
