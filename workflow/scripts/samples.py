"""Snakemake adapter: learning samples of one sequence on the R x R grid."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.explore.jobs import samples_job
from rliac.logs import run_script


def main(snakemake, logger):
    samples_job(snakemake.input.cache, snakemake.params.grid, snakemake.output[0], logger=logger)


run_script(snakemake, main)
