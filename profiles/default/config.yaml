# Workflow profile used by default (`snakemake` picks profiles/default up by itself).
# Machine-specific settings live here, not in config/.
cores: 2
printshellcmds: false  # the one shell command, an exploration job, is a long JSON request
show-failed-logs: true
rerun-incomplete: true
keep-going: false
latency-wait: 5
default-resources:
  mem_mb: 1000
  runtime: 30
# Snakemake's own scheduling: with hundreds of simulation jobs ready (1480 in the
# ablation), every scheduling pass of the default ILP scheduler looks at all of them
# and their inputs, and the passes multiply as jobs finish (benchmarks/README.md,
# "Snakemake's own scheduler"). The jobs here are independent, with no temporary
# files for an ILP to weigh, so the greedy scheduler on a random 20 of the ready jobs
# per pass picks as well, for a fraction of the main process's time. The order in
# which runs execute never changes what they write (every run has its own seed).
scheduler: greedy
scheduler-subsample: 20
