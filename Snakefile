# rliac: RL-IAC (Craye, Filliat & Goudou, IROS 2016) as a reproducible workflow.
# `snakemake --cores 2` runs the default experiment (config/config.yaml); choose another
# with `--configfile config/ci.yaml`; `snakemake --report report.html` builds the
# report. Stages live in workflow/rules/, one file each.

from pathlib import Path

from snakemake.utils import min_version

min_version("9.0")


# The default experiment; `--configfile FILE` is merged on top of it.
configfile: Path(workflow.basedir) / "config" / "config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/data.smk"
include: "workflow/rules/perception.smk"
include: "workflow/rules/explore.smk"
include: "workflow/rules/results.smk"
include: "workflow/rules/scenarios.smk"
include: "workflow/rules/qc.smk"


# Exploration jobs run by the warm worker (rliac.worker: forked children of a server
# that has loaded the simulation) when they run on this machine; RLIAC_WARM_WORKER=0
# turns it off. Never on a cluster's nodes.
onstart:
    rliac.worker.configure_environment(workflow.local_exec)


rule all:
    default_target: True
    input:
        MANIFEST,
        perception_targets(),
        layout.qc_path(config, "learnability.tsv"),
        layout.qc_path(config, "warnings.tsv"),
        run_targets(),
        results_targets(),
        scenario_targets(),
