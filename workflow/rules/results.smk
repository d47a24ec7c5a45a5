# Results: the paper's figures (6-9), the summary and claims tables, and the
# configuration, each marked for the HTML report (`snakemake --report report.html`).


rule claims:
    """The paper's claims, one row per claim and graph, graded over seeds."""
    input:
        runs=run_targets(),
        # the corridor's share of the regions, for the novelty claim
        graphs=expand(f"{RESULTS}/graphs/{{graph}}.json", graph=SIM["graphs"]),
    output:
        tsv=report(
            f"{TABLES}/claims.tsv",
            caption="../report/claims_tsv.rst",
            category="1. Claims",
            labels={"table": "claims (TSV)"},
        ),
        html=report(
            f"{TABLES}/claims.html",
            caption="../report/claims.rst",
            category="1. Claims",
            labels={"table": "claims"},
        ),
        # the verdict counts, read by the report's captions (next to claims.tsv)
        verdicts=f"{TABLES}/claims_verdicts.rst",
    log:
        f"{LOGS}/results/claims.log",
    benchmark:
        f"{BENCH}/results/claims.tsv"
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
            f"{TABLES}/summary.tsv",
            caption="../report/summary_tsv.rst",
            category="2. Summary",
            labels={"table": "summary (TSV)"},
        ),
        html=report(
            f"{TABLES}/summary.html",
            caption="../report/summary.rst",
            category="2. Summary",
            labels={"table": "summary"},
        ),
    log:
        f"{LOGS}/results/summary.log",
    benchmark:
        f"{BENCH}/results/summary.tsv"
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
            f"{FIGURES}/{{fig}}_{{name}}.png",
            caption="../report/results_figure.rst",
            category="3. Figures",
            labels={"figure": "{fig}"},
        ),
        pdf=f"{FIGURES}/{{fig}}_{{name}}.pdf",
    log:
        f"{LOGS}/results/{{fig}}_{{name}}.log",
    benchmark:
        f"{BENCH}/results/{{fig}}_{{name}}.tsv"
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
            f"{RESULTS}/config.yaml",
            caption="../report/config.rst",
            category="4. Configuration",
            labels={"file": "config.yaml"},
        ),
    log:
        f"{LOGS}/results/config.log",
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
