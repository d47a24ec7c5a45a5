# Results: the paper's figures (6-9), the summary and claims tables, and the
# configuration, each marked for the HTML report (`snakemake --report report.html`).


rule claims:
    """The paper's claims, one row per claim and graph, graded over seeds."""
    input:
        runs=claims_run_targets(),
        # the corridor's share of the regions, for the novelty claim
        graphs=[layout.graph_path(config, g) for g in SIM["graphs"]],
    output:
        tsv=report(
            layout.table_path(config, "claims.tsv"),
            caption="../report/claims_tsv.rst",
            category="1. Claims",
            labels={"table": "claims (TSV)"},
        ),
        html=report(
            layout.table_path(config, "claims.html"),
            caption="../report/claims.rst",
            category="1. Claims",
            labels={"table": "claims"},
        ),
        # the verdict counts, read by the report's captions (next to claims.tsv)
        verdicts=layout.table_path(config, "claims_verdicts.rst"),
        learning_stops=report(
            layout.table_path(config, "learning_stops.tsv"),
            caption="../report/learning_stops.rst",
            category="5. Quality control",
            labels={"table": "learning stops"},
        ),
    log:
        layout.log_path(config, "results/claims"),
    benchmark:
        layout.benchmark_path(config, "results/claims")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        simulation=config["simulation"],
        results=config["results"],
        seed=config["seed"],
    script:
        "../scripts/claims_table.py"


rule summary:
    """Statistics over seeds of every graph x strategy x motivation."""
    input:
        runs=run_targets(),
    output:
        tsv=report(
            layout.table_path(config, "summary.tsv"),
            caption="../report/summary_tsv.rst",
            category="2. Summary",
            labels={"table": "summary (TSV)"},
        ),
        html=report(
            layout.table_path(config, "summary.html"),
            caption="../report/summary.rst",
            category="2. Summary",
            labels={"table": "summary"},
        ),
    log:
        layout.log_path(config, "results/summary"),
    benchmark:
        layout.benchmark_path(config, "results/summary")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        simulation=config["simulation"],
        results=config["results"],
    script:
        "../scripts/summary_table.py"


rule results_figure:
    """One of the paper's result figures (6: error per room, 7: error vs time,
    8: error vs frames, 9: intrinsic motivations)."""
    input:
        runs=lambda w: FIGURE_RUNS[w.fig],
    output:
        png=report(
            layout.figure_path(config, "{fig}_{name}.png"),
            caption="../report/results_figure.rst",
            category="3. Figures",
            labels={"figure": "{fig}"},
        ),
        pdf=layout.figure_path(config, "{fig}_{name}.pdf"),
    log:
        layout.log_path(config, "results/{fig}_{name}"),
    benchmark:
        layout.benchmark_path(config, "results/{fig}_{name}")
    wildcard_constraints:
        fig="fig[6-9]",
        name="|".join(FIGURE_NAMES[f].split("_", 1)[1] for f in FIGURE_NAMES),
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        figure=lambda w: w.fig,
        simulation=config["simulation"],
        results=config["results"],
    script:
        "../scripts/results_figure.py"


rule experiment_config:
    """The configuration of the experiment, every default filled in."""
    output:
        report(
            layout.config_path(config),
            caption="../report/config.rst",
            category="4. Configuration",
            labels={"file": "config.yaml"},
        ),
    log:
        layout.log_path(config, "results/config"),
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        # rerun when the configuration changes
        config=config,
    script:
        "../scripts/experiment_config.py"
