"""One function per learning / exploration rule: read the inputs, compute, write.

Called by the workflow scripts and by the ``rliac`` command alike.  Every exploration
run is a process of its own, so this module imports only what :func:`simulate_job`
needs: the building (its schema's defaults, its figure) is imported by the job that
draws the graph.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np

from rliac.errors import ConfigError, DataError
from rliac.explore.simulate import SimulationParams, prepare, simulate
from rliac.formats.cache import SALIENT, UNKNOWN, read_cache
from rliac.formats.graph import export_region_map, read_graph, write_graph
from rliac.formats.regions import read_regions
from rliac.formats.runlog import write_run_log
from rliac.formats.runs import write_run_table
from rliac.formats.samples import Samples, read_samples, to_grid, write_samples

log = logging.getLogger(__name__)


def samples_job(cache_path: str | Path, grid: int, out_path: str | Path, *, logger=None) -> None:
    """Features and masks of a sequence's cache sampled on the ``grid`` x ``grid`` grid."""
    logger = logger or log
    c = read_cache(cache_path, fields=["segmentation", "groundtruth", "features"])
    h, w = c.segmentation.shape[1:]
    if grid > min(h, w):
        raise ConfigError(
            f"simulation.grid = {grid} is finer than the feature maps ({w}x{h}) of {cache_path}"
        )
    s = Samples(
        frames=np.asarray(c.index, np.int64),
        features=to_grid(c.features, grid),
        segmentation=to_grid(c.segmentation, grid),
        groundtruth=to_grid(c.groundtruth, grid),
        meta={
            "sequence": c.meta.get("sequence"),
            "role": c.meta.get("role"),
            "grid": grid,
            "feature_names": c.meta.get("feature_names"),
        },
    )
    write_samples(out_path, s)
    lab = s.segmentation != UNKNOWN
    logger.info(
        "%s: %d frames, %d cells each, %.0f%% labelled by the segmentation, %.1f%% salient",
        s.meta["sequence"],
        len(s.frames),
        grid * grid,
        100 * lab.mean(),
        100 * (s.segmentation == SALIENT).mean(),
    )


def _tables(frames_paths, centroids_paths) -> dict[str, Any]:
    tables = {}
    for fp, cp in zip(frames_paths, centroids_paths, strict=True):
        t = read_regions(fp, cp)
        seqs = t.frames.sequence.unique()
        if len(seqs) != 1:
            raise DataError(f"{fp}: a region table must hold one sequence, not {list(seqs)}")
        tables[str(seqs[0])] = t
    return tables


def graph_job(
    variant: str,
    building: dict[str, Any],
    rooms: list[str],
    corridors: list[str],
    frames_paths: list[str | Path],
    centroids_paths: list[str | Path],
    out_graph: str | Path,
    out_region_map: str | Path,
    out_figure: str | Path,
    *,
    learn_time_s: float = 1.0,
    logger=None,
) -> None:
    """Build, check, write and draw the navigation graph of one corridor variant;
    ``learn_time_s`` (``simulation.learn_time_s``, the schema's default 1 s) is the
    learn action's time that the graph records."""
    from rliac.building import build_graph, default_building, plot_graph

    logger = logger or log
    tables = _tables(frames_paths, centroids_paths)
    spec = default_building(rooms, corridors)
    for key, value in building.items():
        if value is None:
            continue  # null: the default layout
        if key == "corridor":
            spec["corridor"] = {**spec["corridor"], **value}
        else:
            spec[key] = value
    graph = build_graph(tables, spec, variant, learn_time_s=learn_time_s)  # validated
    write_graph(out_graph, graph)
    export_region_map(graph, out_region_map)
    plot_graph(graph, Path(out_figure).with_suffix(""), f"Navigation graph, {variant} corridor")
    n_corr = sum(bool(r.corridor) for r in graph.regions)
    logger.info(
        "%s corridor: %d regions (%d in the corridor), %d learners",
        variant,
        graph.n_regions(),
        n_corr,
        len(graph.learners),
    )


def load_world(
    graph_path: str | Path,
    frames_paths: list[str | Path],
    centroids_paths: list[str | Path],
    samples_paths: list[str | Path],
) -> tuple[Any, list, dict]:
    """The inputs of an exploration run, read and prepared: ``(graph, regions,
    evaluation)`` (:func:`rliac.explore.simulate.prepare`)."""
    graph = read_graph(graph_path)
    tables = _tables(frames_paths, centroids_paths)
    samples = {}
    for p in samples_paths:
        s = read_samples(p)
        samples[str(s.meta["sequence"])] = s
    regions, evaluation = prepare(graph, tables, samples)
    return graph, regions, evaluation


def simulate_job(
    graph_path: str | Path,
    frames_paths: list[str | Path],
    centroids_paths: list[str | Path],
    samples_paths: list[str | Path],
    strategy: str,
    motivation: str,
    seed: int,
    simulation: dict[str, Any],
    out_table: str | Path,
    out_log: str | Path,
    *,
    learner: dict[str, Any] | None = None,
    progress: dict[str, Any] | None = None,
    planner: dict[str, Any] | None = None,
    logger=None,
    world: tuple[Any, list, dict] | None = None,
) -> None:
    """One exploration run -> its run table (TSV) and its log (MCAP).

    ``world``: the inputs already read (:func:`load_world` of the same paths, by the
    warm worker, :mod:`rliac.worker`); the run only reads it."""
    logger = logger or log
    if world is None:
        world = load_world(graph_path, frames_paths, centroids_paths, samples_paths)
    graph, regions, evaluation = world
    params = SimulationParams.from_config(simulation)
    table, records = simulate(
        graph,
        regions,
        evaluation,
        strategy,
        motivation,
        seed,
        params,
        learner_config=learner,
        progress_config=progress,
        planner_config=planner,
        logger=logger,
    )
    write_run_table(out_table, table)
    write_run_log(
        out_log,
        table,
        records,
        [r.centroid for r in graph.regions],
        decided=table.attrs.get("decided"),
    )
