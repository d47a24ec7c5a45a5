"""Snakemake adapter: trajectory errors and the top-view figure of every sequence."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.formats.manifest import read_manifest
from rliac.logs import run_script
from rliac.perception.jobs import odometry_qc_job


def main(snakemake, logger):
    manifest = read_manifest(snakemake.input.manifest)
    odometry_qc_job(
        manifest.groundtruth_root,
        [(s.scene, s.sequence) for s in manifest.sequences],
        snakemake.input.tum,
        snakemake.input.ground,
        snakemake.output.table,
        snakemake.output.figure,
        steps=snakemake.input.steps,
    )
    logger.info("wrote %s and %s", snakemake.output.table, snakemake.output.figure)


run_script(snakemake, main)
