"""Snakemake adapter: download and extract UW RGB-D Scenes v1 (rliac.data.download)."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))  # noqa: F821

from rliac.data.download import Archive, fetch_dataset
from rliac.logs import run_script


def main(snakemake, logger):
    archives = [Archive(a["url"], a.get("sha256")) for a in snakemake.params.archives]
    fetch_dataset(
        archives,
        Path(snakemake.output[0]),
        Path(snakemake.params.cache_dir),
        timeout_s=snakemake.params.timeout_s,
        logger=logger,
    )


run_script(snakemake, main)  # noqa: F821
