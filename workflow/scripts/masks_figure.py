"""Snakemake adapter: example frames of one sequence with their masks."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.formats.manifest import read_manifest
from rliac.logs import run_script
from rliac.perception.jobs import masks_figure_job


def main(snakemake, logger):
    manifest = read_manifest(snakemake.input.manifest)
    masks_figure_job(
        manifest.dataset_root,
        snakemake.wildcards.sequence,
        snakemake.input.segmentation,
        snakemake.input.groundtruth,
        snakemake.output[0],
    )


run_script(snakemake, main)
