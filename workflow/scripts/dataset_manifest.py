"""Snakemake adapter: check the experiment's sequences and write the dataset manifest."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))  # noqa: F821

import rliac.config
import rliac.layout as layout
from rliac.data.download import locate_dataset_root
from rliac.data.prepare import build_manifest
from rliac.formats.manifest import write_manifest
from rliac.logs import run_script


def main(snakemake, logger):
    config = snakemake.config
    if config["dataset"]["source"] == "synthetic":
        root = layout.synthetic_dataset_root(config)
        gt_root = layout.synthetic_groundtruth_root(config)
    else:
        root = locate_dataset_root(layout.real_dataset_search_root(config))
        gt_root = None
    manifest = build_manifest(
        config["dataset"]["source"],
        root,
        gt_root,
        rliac.config.intrinsics(config),
        rliac.config.sequences(config),
    )
    write_manifest(snakemake.output[0], manifest)
    logger.info("wrote %s (%d sequences)", snakemake.output[0], len(manifest.sequences))


run_script(snakemake, main)  # noqa: F821
