"""Snakemake adapter: camera trajectory and ground-plane poses of one sequence."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.formats.manifest import read_manifest
from rliac.logs import run_script
from rliac.perception.jobs import odometry_job
from rliac.perception.odometry import OdometryParams


def main(snakemake, logger):
    manifest = read_manifest(snakemake.input.manifest)
    fps = snakemake.params.fps if manifest.source == "synthetic" else None
    odometry_job(
        manifest.dataset_root,
        snakemake.wildcards.sequence,
        manifest.intrinsics,
        OdometryParams.from_config(snakemake.params.odometry),
        snakemake.output.tum,
        snakemake.output.ground,
        snakemake.output.steps,
        fps=fps,
        logger=logger,
    )


run_script(snakemake, main)
