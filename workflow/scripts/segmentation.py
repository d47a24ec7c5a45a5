"""Snakemake adapter: three-state depth segmentation of one sequence."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.formats.grid import FeatureGrid
from rliac.formats.manifest import read_manifest
from rliac.logs import run_script
from rliac.perception.jobs import segmentation_job
from rliac.perception.segmentation import SegmentationParams


def main(snakemake, logger):
    manifest = read_manifest(snakemake.input.manifest)
    segmentation_job(
        manifest.dataset_root,
        snakemake.wildcards.sequence,
        manifest.intrinsics,
        SegmentationParams.from_config(snakemake.params.segmentation),
        FeatureGrid(snakemake.params.grid_width),
        snakemake.output[0],
        seed=snakemake.params.seed,
        logger=logger,
    )


run_script(snakemake, main)
