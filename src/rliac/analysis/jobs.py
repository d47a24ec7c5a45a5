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
from typing import Any

from rliac.analysis import figures
from rliac.analysis.claims import ClaimParams, evaluate_claims
from rliac.analysis.report_tables import write_table_html
from rliac.analysis.runs import load_runs
from rliac.analysis.summary import summarize
from rliac.errors import ConfigError, DataError
from rliac.formats.result_tables import write_claims, write_summary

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


def claim_params(simulation: Mapping[str, Any], results: Mapping[str, Any], seed: int):
    """The claims' parameters from the configuration."""
    fig6 = results["fig6"]
    return ClaimParams(
        horizon_s=float(simulation["time_budget_s"]),
        alpha=float(results["alpha"]),
        fig6_combo=(fig6["graph"], fig6["strategy"], fig6["motivation"]),
        fig6_frames=fig6["frames"],
        bootstrap=int(results["bootstrap"]),
        seed=int(seed),
    )


def claims_job(
    run_paths: Sequence[PathLike],
    simulation: Mapping[str, Any],
    results: Mapping[str, Any],
    seed: int,
    out_tsv: PathLike,
    out_html: PathLike,
    *,
    logger: logging.Logger | None = None,
) -> None:
    """``claims.tsv`` (and its HTML view): one row per claim of the paper, tested."""
    logger = logger or log
    runs = _load(run_paths, logger, results)
    params = claim_params(simulation, results, seed)
    table = evaluate_claims(runs, params)
    write_claims(out_tsv, table)
    verdicts = table["verdict"].value_counts().to_dict()
    write_table_html(
        out_html,
        table,
        title="The paper's claims, tested on this experiment",
        caption=(
            "One row per claim of the paper (Figs. 6-9) and graph. The statistic column says "
            f"how the claim is tested over seeds; a claim holds when p < {params.alpha:g}. "
            "Verdicts: " + ", ".join(f"{v} {k}" for k, v in sorted(verdicts.items())) + "."
        ),
        highlight="verdict",
    )
    for row in table.itertuples():
        logger.info("claim %s (%s): %s, p = %s", row.id, row.graph, row.verdict, row.p_value)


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
    (motivations)."""
    logger = logger or log
    runs = _load(run_paths, logger, results)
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
