"""Snakemake adapter: render one synthetic sequence (rliac.data.synthetic)."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))  # noqa: F821

from rliac.data.synthetic import SyntheticSpec, render_sequence
from rliac.logs import run_script


def main(snakemake, logger):
    spec = SyntheticSpec.from_config(snakemake.params.synthetic)
    render_sequence(
        spec,
        snakemake.wildcards.scene,
        snakemake.wildcards.sequence,
        snakemake.params.dataset_root,
        snakemake.params.groundtruth_root,
        logger=logger,
    )


run_script(snakemake, main)  # noqa: F821
