"""Snakemake adapter: the ablation table, its figure and its sentences."""

import sys
from pathlib import Path

# Use the rliac package of this checkout (also when run in a conda environment).
sys.path.insert(0, str(Path(snakemake.scriptdir).parents[1] / "src"))

from rliac.analysis.ablation import ablation_job
from rliac.logs import run_script


def main(snakemake, logger):
    names = list(snakemake.params.names)
    ablation_job(
        dict(zip(names, snakemake.input.claims, strict=True)),
        dict(snakemake.params.changes),
        snakemake.output.tsv,
        snakemake.output.html,
        snakemake.output.sentences,
        [snakemake.output.png, snakemake.output.pdf],
        descriptions=dict(snakemake.params.descriptions),
        logger=logger,
    )


run_script(snakemake, main)
