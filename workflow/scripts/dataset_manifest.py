"""Snakemake adapter: check the experiment's sequences and write the dataset manifest.

Reads only its inputs and params (the source, the dataset's folder, the sequences and
the camera), so that Snakemake reruns it when any of them changes.
"""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))  # noqa: F821

from rliac.data.download import locate_dataset_root
from rliac.data.prepare import build_manifest
from rliac.formats.frames import Intrinsics
from rliac.formats.manifest import write_manifest
from rliac.logs import run_script


def main(snakemake, logger):
    params = snakemake.params
    if params.source == "synthetic":
        root = Path(params.root)
        gt_root = Path(params.groundtruth_root)
    else:
        root = locate_dataset_root(Path(params.root))
        gt_root = None
    manifest = build_manifest(
        params.source,
        root,
        gt_root,
        Intrinsics.from_dict(params.camera),
        [tuple(s) for s in params.sequences],
        groundtruth_source=params.groundtruth_source,
    )
    write_manifest(snakemake.output[0], manifest)
    logger.info("wrote %s (%d sequences)", snakemake.output[0], len(manifest.sequences))


run_script(snakemake, main)  # noqa: F821
