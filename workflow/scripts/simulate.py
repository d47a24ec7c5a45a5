"""Snakemake adapter: one exploration run (or, for a scenario, a copy of the base run
when the scenario's conditional keys decided nothing in it: rliac.scenarios), run by the
warm worker when there is one (rliac.worker), else in this process."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.logs import run_script


def main(snakemake, logger):
    keys = list(getattr(snakemake.params, "conditional", None) or [])
    if keys:
        from rliac.scenarios import reuse_base_run

        copied, reason = reuse_base_run(
            keys,
            snakemake.input.base_table,
            snakemake.input.base_log,
            snakemake.output.table,
            snakemake.output.log,
        )
        logger.info("%s", reason)
        if copied:
            return
    kwargs = dict(
        graph_path=str(snakemake.input.graph),
        frames_paths=[str(p) for p in snakemake.input.frames],
        centroids_paths=[str(p) for p in snakemake.input.centroids],
        samples_paths=[str(p) for p in snakemake.input.samples],
        strategy=snakemake.wildcards.strategy,
        motivation=snakemake.wildcards.motivation,
        seed=int(snakemake.params.seed),
        simulation=dict(snakemake.params.simulation),
        out_table=str(snakemake.output.table),
        out_log=str(snakemake.output.log),
        learner=dict(snakemake.params.learner),
        progress=dict(snakemake.params.progress),
        planner=dict(snakemake.params.planner),
    )
    from rliac.worker import submit  # the warm worker, when the workflow runs locally

    status = submit("simulate", kwargs, snakemake.log[0] if len(snakemake.log) else None)
    if status is not None:
        if status:
            raise SystemExit(status)
        return
    from rliac.explore.jobs import simulate_job  # the simulation's imports, only when it runs

    simulate_job(**kwargs, logger=logger)


run_script(snakemake, main)
