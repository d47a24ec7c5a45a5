"""Snakemake adapter: the per-sequence cache read by the simulation."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.formats.manifest import read_manifest
from rliac.logs import run_script
from rliac.perception.jobs import cache_job


def main(snakemake, logger):
    manifest = read_manifest(snakemake.input.manifest)
    cache_job(
        manifest.dataset_root,
        snakemake.wildcards.sequence,
        snakemake.params.role,
        manifest.intrinsics,
        snakemake.input.tum,
        snakemake.input.segmentation,
        snakemake.input.groundtruth,
        snakemake.input.features,
        snakemake.output[0],
        format=snakemake.params.format,
        logger=logger,
    )


run_script(snakemake, main)
