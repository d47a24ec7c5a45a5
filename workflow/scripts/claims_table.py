"""Snakemake adapter: the paper's claims, graded on the sweep."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.analysis.jobs import claims_job
from rliac.logs import run_script


def main(snakemake, logger):
    claims_job(
        list(snakemake.input.runs),
        dict(snakemake.params.simulation),
        dict(snakemake.params.results),
        snakemake.params.seed,
        snakemake.output.tsv,
        snakemake.output.html,
        snakemake.output.verdicts,
        graph_paths=list(snakemake.input.graphs),
        out_learning_stops=snakemake.output.learning_stops,
        logger=logger,
    )


run_script(snakemake, main)
