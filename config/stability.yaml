# Do the verdicts depend on the run seeds? The default experiment repeated with other
# seeds: a scenario that changes only simulation_seed reruns every run with the seeds
# simulation_seed * 100003 + k (rliac.config.run_seed), every other choice the default's.
# tables/ablation.tsv then has one column per repetition beside the default's, and the
# report's sentences name the claims whose verdict changes with the seeds.
#
#   snakemake --cores 2 --configfile config/stability.yaml
#
# It can be combined with the ablation (--configfile config/ablation.yaml
# config/stability.yaml): the scenarios of both run, side by side.
experiment: default

scenarios:
  define:
    seeds_1:
      description: the default experiment with other run seeds (simulation_seed 1)
      simulation_seed: 1
  run: all
