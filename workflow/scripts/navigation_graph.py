"""Snakemake adapter: the navigation graph of one corridor variant and its figure."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.explore.jobs import graph_job
from rliac.logs import run_script


def main(snakemake, logger):
    graph_job(
        snakemake.wildcards.graph,
        dict(snakemake.params.building),
        list(snakemake.params.rooms),
        list(snakemake.params.corridors),
        snakemake.input.frames,
        snakemake.input.centroids,
        snakemake.output.graph,
        snakemake.output.region_map,
        snakemake.output.png,
        learn_time_s=snakemake.params.learn_time_s,
        logger=logger,
    )


run_script(snakemake, main)
