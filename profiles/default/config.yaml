# Workflow profile used by default (`snakemake` picks profiles/default up by itself).
# Machine-specific settings live here, not in config/.
cores: 2
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
keep-going: false
latency-wait: 5
default-resources:
  mem_mb: 1000
  runtime: 30
