"""Snakemake adapter: the 39 colour features of every frame of one sequence."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.formats.manifest import read_manifest
from rliac.logs import run_script
from rliac.perception.features import FeatureParams
from rliac.perception.jobs import features_job


def main(snakemake, logger):
    manifest = read_manifest(snakemake.input.manifest)
    features_job(
        manifest.dataset_root,
        snakemake.wildcards.sequence,
        FeatureParams.from_config(snakemake.params.features),
        snakemake.output[0],
        logger=logger,
    )


run_script(snakemake, main)
