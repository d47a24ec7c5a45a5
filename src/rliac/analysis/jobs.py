"""One function per results rule: read the run tables, compute, write.

Called by the workflow scripts (``workflow/scripts/results_*.py``) and by the ``rliac``
command alike. ``results`` is the configuration's ``results`` section and ``simulation``
its ``simulation`` section (see config/README.md).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rliac.analysis import figures
from rliac.analysis.claims import ClaimParams, evaluate_claims, verdict_sentences, verdicts_rst
from rliac.analysis.report_tables import write_table_html
from rliac.analysis.runs import figure_runs, load_runs, parse_run_path
from rliac.analysis.summary import summarize
from rliac.atomic import write_text
from rliac.errors import ConfigError, DataError
from rliac.formats.result_tables import write_claims, write_summary

if TYPE_CHECKING:
    import pandas as pd

log = logging.getLogger(__name__)

PathLike = str | Path


OVERALL_ERRORS = ("error", "error_all_frames")
"""Values of ``results.overall_error``: the run-table column read as the overall error."""


def _load(run_paths: Sequence[PathLike], logger: logging.Logger, results: Mapping[str, Any]):
    """The run tables, with ``error`` the column that ``results.overall_error`` names."""
    t0 = time.perf_counter()
    runs = load_runs(run_paths)
    column = results.get("overall_error", "error")
    if column not in OVERALL_ERRORS:
        raise ConfigError(
            f"results.overall_error: expected one of {', '.join(OVERALL_ERRORS)}, got {column!r}"
        )
    if column != "error":
        for key, table in runs.items():
            if column not in table.columns:
                raise DataError(f"run {key}: no column {column} (results.overall_error)")
            table["error"] = table[column]
    logger.info(
        "read %d run tables in %.1f s (overall error: %s)",
        len(runs),
        time.perf_counter() - t0,
        column,
    )
    return runs


def summary_job(
    run_paths: Sequence[PathLike],
    simulation: Mapping[str, Any],
    results: Mapping[str, Any],
    out_tsv: PathLike,
    out_html: PathLike,
    *,
    logger: logging.Logger | None = None,
) -> None:
    """``summary.tsv`` (and its HTML view for the report): one row per graph x strategy x
    motivation, statistics over seeds."""
    logger = logger or log
    runs = _load(run_paths, logger, results)
    table = summarize(runs, float(simulation["time_budget_s"]), dict(results["error_threshold"]))
    write_summary(out_tsv, table)
    write_table_html(
        out_html,
        table,
        title="Summary of the exploration runs",
        caption=(
            "Per graph, strategy and motivation: mean and standard deviation over seeds of "
            "the area under the error-vs-time curve (divided by the horizon of "
            f"{simulation['time_budget_s']:g} s), the final error, the time to reach the "
            "error threshold, and the share of time spent in the corridor."
        ),
    )
    logger.info("summary: %d rows -> %s", len(table), out_tsv)


def claim_params(
    simulation: Mapping[str, Any],
    results: Mapping[str, Any],
    seed: int,
    graph_paths: Sequence[PathLike] = (),
) -> ClaimParams:
    """The claims' parameters from the configuration; ``graph_paths``: navigation graphs
    (``<graph>.json``, named by their file's stem), whose corridor share of regions the
    novelty claim needs. :class:`DataError` naming a graph file whose regions do not all
    say whether they are corridor."""
    from rliac.formats.graph import read_graph

    shares = {}
    for path in graph_paths:
        graph = read_graph(path, require_frames=False)
        unknown = [r.id for r in graph.regions if r.corridor is None]
        if unknown or not graph.regions:
            raise DataError(
                f"{path}: regions {unknown[:5]} do not say whether they are corridor; the "
                "claims need the corridor's share of the regions"
            )
        shares[Path(path).stem] = float(graph.corridor_array().mean())
    return ClaimParams.from_config(simulation, results, seed, shares)


def seed_blocks_job(
    run_paths: Sequence[PathLike],
    simulation: Mapping[str, Any],
    results: Mapping[str, Any],
    seed: int,
    block: int,
    out_tsv: PathLike,
    *,
    ids: Sequence[str] | None = None,
    graph_paths: Sequence[PathLike] = (),
    logger: logging.Logger | None = None,
) -> pd.DataFrame:
    """``claims_by_seed_block.tsv``: the claims (those of ``ids``, default all) graded on
    consecutive blocks of ``block`` seeds and on every seed
    (:func:`rliac.analysis.claims.claims_by_seed_block`); logs, per claim row, how many
    blocks give each verdict."""
    from rliac.analysis.claims import claims_by_seed_block
    from rliac.formats.tsv import write_tsv

    logger = logger or log
    runs = _load(run_paths, logger, results)
    params = claim_params(simulation, results, seed, graph_paths)
    try:
        table = claims_by_seed_block(runs, params, block, ids=ids)
    except ValueError as e:
        raise ConfigError(str(e)) from None
    write_tsv(table, out_tsv)
    blocks = table[table["block"] != "all"]
    for (cid, graph), rows in blocks.groupby(["id", "graph"], sort=False):
        every = table[(table["block"] == "all") & (table["id"] == cid) & (table["graph"] == graph)]
        counts = rows["verdict"].value_counts()
        logger.info(
            "%s (%s): %s over %d blocks of %d seeds; %s on all %d",
            cid,
            graph,
            ", ".join(f"{n} {v}" for v, n in counts.items()),
            len(rows),
            block,
            every["verdict"].iloc[0],
            int(every["n"].iloc[0]),
        )
    return table


def _log_seeds(runs: Mapping, params: ClaimParams, logger: logging.Logger) -> None:
    """Log the seeds the claim rows are graded on, and how many of the run tables given
    no row reads (seeds beyond ``simulation.seeds`` and ``results.claim_seeds``)."""
    from rliac.analysis.claims import claim_seed_runs

    if params.seeds is None:
        return
    own = ", ".join(f"{cid} ({g}): {n}" for cid, g, n in params.claim_seeds)
    seeds = params.seed_range(params.seeds)
    logger.info(
        "claim rows graded on seeds %d-%d (simulation.first_seed, simulation.seeds)%s",
        seeds[0],
        seeds[-1],
        f"; on seeds of their own (results.claim_seeds): {own}" if own else "",
    )
    graphs = sorted({k.graph for k in runs})
    read = set(claim_seed_runs(graphs, params))
    unread = [k for k in runs if k.seed not in seeds and k not in read]
    if unread:
        logger.info(
            "%d of %d run tables are of seeds that no claim row is graded on; left out",
            len(unread),
            len(runs),
        )


def write_learning_stops(
    runs: Mapping, params: ClaimParams, horizon_s: float, out_tsv: PathLike
) -> pd.DataFrame:
    """``learning_stops.tsv`` over the runs of the experiment's seeds."""
    from rliac.analysis.summary import learning_stops
    from rliac.formats.tsv import write_tsv

    if params.seeds is not None:
        seeds = set(params.seed_range(params.seeds))
        runs = {k: v for k, v in runs.items() if k.seed in seeds}
    table = learning_stops(runs, horizon_s)
    write_tsv(table, out_tsv, float_format="%.6g")
    return table


def claims_job(
    run_paths: Sequence[PathLike],
    simulation: Mapping[str, Any],
    results: Mapping[str, Any],
    seed: int,
    out_tsv: PathLike,
    out_html: PathLike,
    out_verdicts: PathLike | None = None,
    *,
    graph_paths: Sequence[PathLike] = (),
    out_learning_stops: PathLike | None = None,
    logger: logging.Logger | None = None,
) -> None:
    """``claims.tsv``, its HTML view for the report (the verdict counts first) and, if
    ``out_verdicts`` is given, the verdict counts as a reStructuredText paragraph (read
    by the report's captions): one row per claim of the paper and graph, graded.

    ``out_learning_stops``: also ``learning_stops.tsv``, whether the runs stop learning
    for good (:func:`rliac.analysis.summary.learning_stops`), over the runs of the
    experiment's seeds (``simulation.seeds`` from ``simulation.first_seed``)."""
    logger = logger or log
    runs = _load(run_paths, logger, results)
    params = claim_params(simulation, results, seed, graph_paths)
    _log_seeds(runs, params, logger)
    if out_learning_stops is not None:
        write_learning_stops(runs, params, float(simulation["time_budget_s"]), out_learning_stops)
        logger.info("learning stops -> %s", out_learning_stops)
    t0 = time.perf_counter()
    table = evaluate_claims(runs, params)
    logger.info("graded %d claim rows in %.1f s", len(table), time.perf_counter() - t0)
    sentences = verdict_sentences(table, params.multiple_testing)
    stand_in = "".join(
        f" The claims' arms of {named} are read from the runs of {read} (results.stand_in); "
        "the statistic of each row that reads them says so."
        for named, read in params.stand_in
    )
    write_claims(out_tsv, table)
    conf = f"{100 * params.confidence:g} %"
    write_table_html(
        out_html,
        table,
        title="The paper's claims, graded on this experiment",
        caption=(
            "One row per claim of the paper (Figs. 6-9) and graph; scope paper: as the "
            "paper states it, extension: the same statement on another graph. Effect: "
            "positive in the claim's direction (mostly 1 - the ratio of two means over "
            f"seeds), with its {conf} bootstrap confidence interval. A claim holds when "
            f"its test is significant (p_value < {params.alpha:g}), is contradicted when "
            f"the opposite is (p_contra < {params.alpha:g}), in both cases only if "
            f"p_adjusted < {params.alpha:g} too (correction for the number of rows: "
            f"{params.multiple_testing}), and is inconclusive "
            f"otherwise or with fewer than {params.min_seeds} seeds; 'much' and 'close "
            f"to' claims use the margin {params.margin:g}. The statistic column says how "
            "each claim is tested." + stand_in
        ),
        highlight="verdict",
        intro=sentences,
    )
    if out_verdicts is not None:
        write_text(out_verdicts, verdicts_rst(sentences))
    for row in table.itertuples():
        logger.info(
            "claim %s (%s, %s): %s, effect %.4g [%.4g, %.4g], p = %.4g, p_contra = %.4g, "
            "p_adjusted = %.4g",
            row.id,
            row.graph,
            row.scope,
            row.verdict,
            row.effect,
            row.ci_low,
            row.ci_high,
            row.p_value,
            row.p_contra,
            row.p_adjusted,
        )
    for named, read in params.stand_in:
        logger.info("stand-in: the claims read %s's arms from the runs of %s", named, read)
    for sentence in sentences:
        logger.info("%s", sentence)


def figure_job(
    figure: str,
    run_paths: Sequence[PathLike],
    simulation: Mapping[str, Any],
    results: Mapping[str, Any],
    outputs: Sequence[PathLike],
    *,
    logger: logging.Logger | None = None,
) -> None:
    """One of the paper's result figures: ``fig6`` (error per room vs frames in that
    room), ``fig7`` (error vs time), ``fig8`` (error vs frames), ``fig9``
    (motivations).

    It reads only the runs that :func:`rliac.analysis.runs.figure_runs` chooses for
    ``figure`` (the rule's inputs); other run tables among ``run_paths`` are left
    unread."""
    logger = logger or log
    chosen = set(figure_runs(figure, simulation, results))
    kept = [p for p in run_paths if parse_run_path(p) in chosen]
    if len(kept) < len(run_paths):
        logger.info(
            "%s: %d of %d run tables are not among its runs and are left out",
            figure,
            len(run_paths) - len(kept),
            len(run_paths),
        )
    runs = _load(kept, logger, results)
    outputs = [Path(p) for p in outputs]
    horizon_s = float(simulation["time_budget_s"])
    grid_s = float(results["grid_s"])
    graphs = list(simulation["graphs"])
    t0 = time.perf_counter()
    if figure == "fig6":
        f6 = results["fig6"]
        figures.plot_error_per_room(runs, (f6["graph"], f6["strategy"], f6["motivation"]), outputs)
    elif figure == "fig7":
        figures.plot_error_vs_time(
            runs, list(simulation["strategies"]), graphs, horizon_s, grid_s, outputs
        )
    elif figure == "fig8":
        figures.plot_error_vs_frames(runs, list(simulation["strategies"]), graphs, outputs)
    elif figure == "fig9":
        figures.plot_motivations(
            runs,
            simulation["motivation_strategy"],
            list(simulation["motivations"]),
            graphs,
            horizon_s,
            grid_s,
            outputs,
        )
    else:
        raise ValueError(f"unknown figure {figure!r} (fig6, fig7, fig8 or fig9)")
    logger.info("%s: %s in %.1f s", figure, ", ".join(map(str, outputs)), time.perf_counter() - t0)


def travel_sweep_job(
    run_scales: Mapping[str, float],
    simulation: Mapping[str, Any],
    results: Mapping[str, Any],
    seed: int,
    out_tsv: PathLike,
    out_claims: PathLike,
    outputs: Sequence[PathLike],
    *,
    logger: logging.Logger | None = None,
) -> None:
    """``travel_sweep.tsv``, ``travel_sweep_claims.tsv`` and the figure of the
    travel-cost sweep (:mod:`rliac.analysis.travel_sweep`). ``run_scales``: every run
    table read, with the travel scale it ran at; ``simulation`` the sweep scenarios'
    section (its ``seeds`` and ``first_seed`` are the seeds compared)."""
    from rliac.analysis.travel_sweep import plot_travel_sweep, travel_sweep
    from rliac.formats.tsv import write_tsv

    logger = logger or log
    by_scale: dict[float, list[str]] = {}
    for path, scale in run_scales.items():
        by_scale.setdefault(float(scale), []).append(str(path))
    if len(by_scale) < 2:
        raise ConfigError(
            "travel sweep: the runs of at least two travel scales are needed (scenarios "
            "setting only simulation.travel_scale, beside the default)"
        )
    runs = {scale: _load(paths, logger, results) for scale, paths in sorted(by_scale.items())}
    params = claim_params(simulation, results, seed)
    first = int(simulation.get("first_seed", 0))
    seeds = range(first, first + int(simulation["seeds"]))
    table, claims = travel_sweep(runs, params, float(simulation["time_budget_s"]), seeds)
    write_tsv(table, out_tsv, float_format="%.6g")
    write_claims(out_claims, claims)
    plot_travel_sweep(table, claims, outputs)
    for _, row in claims.iterrows():
        logger.info(
            "%s (%s): %s, %+.3f [%+.3f, %+.3f]",
            row["id"],
            row["graph"],
            row["verdict"],
            row["effect"],
            row["ci_low"],
            row["ci_high"],
        )
