# The default experiment with 20 runs per strategy and graph instead of the paper's 10.
# With 20 seeds, none of the claims' verdicts changed between two seed offsets (README,
# "Whether a verdict depends on the seeds"); with 10, one paper verdict did.
#
#   snakemake --cores 2 --configfile config/seeds20.yaml
#
# After the default experiment this makes only the runs of seeds 10-19 (a run's
# parameters do not include the number of seeds) and grades the claims, the summary and
# the figures on all 20; running plain `snakemake` again grades them on the first 10.
# With config/stability.yaml (`--configfile config/stability.yaml config/seeds20.yaml`)
# both seed offsets have 20 seeds; with config/ablation.yaml every scenario has 20 too,
# which doubles the ablation's runs.
experiment: default

simulation:
  seeds: 20
