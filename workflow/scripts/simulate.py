"""Snakemake adapter: one exploration run."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.explore.jobs import simulate_job
from rliac.logs import run_script


def main(snakemake, logger):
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
