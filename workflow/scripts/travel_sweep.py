"""Snakemake adapter: the travel-cost sweep (RL-IAC against the others at every travel scale)."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.analysis.jobs import travel_sweep_job
from rliac.logs import run_script


def main(snakemake, logger):
    travel_sweep_job(
        dict(snakemake.params.run_scales),
        dict(snakemake.params.simulation),
        dict(snakemake.params.results),
        snakemake.params.seed,
        snakemake.output.tsv,
        snakemake.output.claims,
        [snakemake.output.png, snakemake.output.pdf],
        logger=logger,
    )


run_script(snakemake, main)
