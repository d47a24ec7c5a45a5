"""Snakemake adapter: regions of one sequence from its ground-plane poses."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.formats.ground_poses import read_ground_poses
from rliac.logs import run_script
from rliac.perception.jobs import regions_job
from rliac.perception.regions import RegionParams


def main(snakemake, logger):
    poses = read_ground_poses(snakemake.input.ground)
    regions_job(
        snakemake.wildcards.sequence,
        snakemake.params.role,
        (poses.frame, poses.xy_theta),
        RegionParams.from_config(snakemake.params.regions),
        snakemake.output.frames,
        snakemake.output.centroids,
        logger=logger,
    )


run_script(snakemake, main)
