"""Snakemake adapter: one of the paper's result figures (6, 7, 8 or 9)."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.analysis.jobs import figure_job
from rliac.logs import run_script


def main(snakemake, logger):
    figure_job(
        snakemake.params.figure,
        list(snakemake.input.runs),
        dict(snakemake.params.simulation),
        dict(snakemake.params.results),
        [snakemake.output.png, snakemake.output.pdf],
        logger=logger,
    )


run_script(snakemake, main)
