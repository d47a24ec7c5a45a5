"""Snakemake adapter: the learnability of every room (teacher, ceiling, learning curve)."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.explore.learnability import learnability_job
from rliac.logs import run_script


def main(snakemake, logger):
    learnability_job(
        snakemake.params.rooms,
        snakemake.input.samples,
        snakemake.input.frames,
        snakemake.input.centroids,
        snakemake.params.learner,
        snakemake.params.seed,
        snakemake.params.seeds,
        snakemake.output.table,
        snakemake.output.curves,
        snakemake.output.figure,
        logger=logger,
    )


run_script(snakemake, main)
