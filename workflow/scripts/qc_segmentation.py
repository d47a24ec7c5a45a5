"""Snakemake adapter: precision / recall of the segmentation of every sequence."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.logs import run_script
from rliac.perception.jobs import segmentation_qc_job


def main(snakemake, logger):
    segmentation_qc_job(
        snakemake.params.sequences,
        snakemake.input.segmentation,
        snakemake.input.groundtruth,
        snakemake.output.table,
    )
    logger.info("wrote %s", snakemake.output.table)


run_script(snakemake, main)
