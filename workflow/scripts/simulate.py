"""Snakemake adapter: one exploration run (or, for a scenario, a copy of the base run
when the scenario's conditional keys decided nothing in it: rliac.scenarios)."""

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
    from rliac.explore.jobs import simulate_job  # the simulation's imports, only when it runs

    simulate_job(
        snakemake.input.graph,
        snakemake.input.frames,
        snakemake.input.centroids,
        snakemake.input.samples,
        snakemake.wildcards.strategy,
        snakemake.wildcards.motivation,
        snakemake.params.seed,
        dict(snakemake.params.simulation),
        snakemake.output.table,
        snakemake.output.log,
        learner=dict(snakemake.params.learner),
        progress=dict(snakemake.params.progress),
        planner=dict(snakemake.params.planner),
        logger=logger,
    )


run_script(snakemake, main)
