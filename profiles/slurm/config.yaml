# Workflow profile for a SLURM cluster (Snakemake's SLURM executor plugin):
#
#   snakemake --workflow-profile profiles/slurm [--configfile config/ci.yaml]
#
# Run it from a login node of the cluster, in a checkout on a file system that every
# node sees (the job scripts, results/ and .snakemake/ must be shared; nothing needs a
# shared /tmp). Each job runs `python -m snakemake` from the same environment as the
# main process: sbatch gets --export=ALL, so activate the environment (or put
# .venv/bin first on PATH) before starting snakemake, and make sure the nodes see it.
#
# What to change for your site:
#   - slurm_partition (under default-resources): a partition of your cluster
#     (`sinfo -s`); `debug` is the partition of tools/local-slurm.sh.
#   - the account, if your site needs one: add `slurm_account: <account>` under
#     default-resources in a copy of this profile (`cp -r profiles/slurm
#     profiles/mysite`, then `--workflow-profile profiles/mysite`); it is not set
#     here because the plugin checks it with sacctmgr, which needs slurmdbd (the test
#     cluster has none). Note that `--default-resources` on the command line replaces
#     the whole default-resources list below. Without an account the plugin guesses
#     one from your recent jobs (sacct), else submits without.
#   - jobs: how many SLURM jobs are queued or running at a time. 4 fits the 2-core
#     test cluster; on a real cluster 50-200 is usual (the default experiment makes
#     35 SLURM jobs: 9 for its 180 simulations, 7 for perception; the CI subset 22).
#   - group-components (sweep): how many simulation runs one SLURM job makes, see
#     "Grouping" below.
#   - slurm-status-command: squeue, because the test cluster has no slurmdbd (sacct
#     would hang); finished jobs must stay visible to squeue until the next check:
#     MinJobAge >= 120 s (`scontrol show config`; SLURM's default is 300 s). On a site
#     with accounting you may delete the line (the plugin then uses sacct).
#   - slurm-init-seconds-before-status-checks: 2 s suits short test jobs; on a busy
#     cluster use 20-40 to query the scheduler less often.
#   - latency-wait: how long to wait for outputs to show up on a network file system.
#
# Grouping. Simulation jobs are short (CI: 2-7 s, default sweep: 1-41 s, mean 13 s)
# and numerous (180 in the default sweep); one SLURM job each overwhelms schedulers.
# `groups: simulate: sweep` with `group-components: sweep: N` makes one SLURM job
# (one sbatch) of every N simulate jobs; the per-sequence perception jobs are grouped
# too (`perception`: odometry ... samples of one sequence, 8 jobs, in one SLURM job).
# The plugin runs the jobs of a group one after another (its job step runs
# `--jobs 1`), hence `cores: 1`: Snakemake then asks for 1 CPU per group job,
# the memory of its largest member and the sum of its members' runtimes (20 x 3 min
# for a sweep group). A larger N makes fewer and longer SLURM jobs (aim at a few
# minutes each: the default sweep's runs take 13 s on average, the CI subset's 3 s);
# delete the `groups` entries to submit every job on its own. `cores` is also the
# most threads any job gets: raise it only for multi-threaded rules.
#
# Resources: measured with the `benchmark:` tables of a local run of the default
# experiment (config/config.yaml: 640x480, 180 frames per room, 180 runs) and of the
# CI subset (results/<experiment>/benchmarks/<rule>/..., max over jobs), and with the
# peak memory of whole SLURM jobs on the test cluster for rules without a benchmark.
#   mem_mb  = 2 x (max_rss + 300 MB), rounded up to 250 MB. The 300 MB are the two
#             Snakemake processes that run in every SLURM job (the job step and the
#             job itself), measured on the test cluster; on a cluster that enforces
#             memory with cgroups they count.
#   runtime = 2 x max s + 1 min (Snakemake's start-up in the job, numba compiling on
#             a cold cache), rounded up, in minutes.
#   threads = 1: every rule is single-threaded (mean_load <= 100 %).
# Largest measurements (default experiment; CI in brackets): synthesize 79 s / 275 MB
# (3 s / 169 MB), dataset_manifest 1 s / 67 MB, odometry 21 s / 346 MB, segmentation
# 21 s / 342 MB, features 34 s / 1350 MB (4 s / 331 MB), groundtruth 11 s / 289 MB,
# regions 5 s / 245 MB, cache 17 s / 803 MB, samples 5 s / 769 MB, simulate 41 s /
# 363 MB (6 s / 278 MB); whole SLURM jobs of navigation_graph, qc_odometry,
# qc_segmentation, masks_figure: <= 15 s / 620 MB. Rules not listed (the results
# stage: summary, claims, figures, ...) keep the resources of their rule, and
# default-resources fills in whatever a rule does not set.

executor: slurm
jobs: 4
cores: 1
latency-wait: 60
printshellcmds: false  # the one shell command, an exploration job, is a long JSON request
show-failed-logs: true
rerun-incomplete: true
keep-going: false

slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 2

default-resources:
  slurm_partition: debug
  mem_mb: 1000
  runtime: 10

groups:
  simulate: sweep
  simulate_scenario: sweep
  odometry: perception
  segmentation: perception
  features: perception
  groundtruth: perception
  regions: perception
  cache: perception
  masks_figure: perception
  samples: perception

group-components:
  sweep: 20

set-threads:
  synthesize_sequence: 1
  synthesize_corridor_sequence: 1
  dataset_manifest: 1
  odometry: 1
  segmentation: 1
  features: 1
  groundtruth: 1
  regions: 1
  cache: 1
  qc_odometry: 1
  qc_segmentation: 1
  masks_figure: 1
  samples: 1
  navigation_graph: 1
  simulate: 1
  simulate_scenario: 1
  scenario_claims: 1
  ablation: 1

set-resources:
  synthesize_sequence:
    mem_mb: 1250
    runtime: 4
  synthesize_corridor_sequence:
    mem_mb: 1250
    runtime: 4
  dataset_manifest:
    mem_mb: 750
    runtime: 2
  odometry:
    mem_mb: 1500
    runtime: 2
  segmentation:
    mem_mb: 1500
    runtime: 2
  features:
    mem_mb: 3500
    runtime: 3
  groundtruth:
    mem_mb: 1250
    runtime: 2
  regions:
    mem_mb: 1250
    runtime: 2
  cache:
    mem_mb: 2250
    runtime: 2
  qc_odometry:
    mem_mb: 1250
    runtime: 2
  qc_segmentation:
    mem_mb: 1250
    runtime: 2
  masks_figure:
    mem_mb: 1250
    runtime: 2
  samples:
    mem_mb: 2250
    runtime: 2
  navigation_graph:
    mem_mb: 1250
    runtime: 2
  simulate:
    mem_mb: 1500
    runtime: 3
  simulate_scenario:
    mem_mb: 1500
    runtime: 3
  scenario_claims:
    mem_mb: 2000
    runtime: 5
  ablation:
    mem_mb: 2000
    runtime: 5
