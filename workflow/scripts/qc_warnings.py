"""Snakemake adapter: the QC warnings table of the data and the navigation graphs."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.logs import run_script
from rliac.qc import qc_warnings_job


def main(snakemake, logger):
    qc_warnings_job(
        snakemake.input.manifest,
        list(snakemake.input.graphs),
        snakemake.output.table,
        snakemake.output.html,
        logger=logger,
    )


run_script(snakemake, main)
