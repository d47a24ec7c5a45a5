"""Snakemake adapter: the configuration of the experiment, every default filled in."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.config import write_config
from rliac.logs import run_script


def main(snakemake, logger):
    write_config(snakemake.output[0], dict(snakemake.config))
    logger.info("configuration -> %s", snakemake.output[0])


run_script(snakemake, main)
