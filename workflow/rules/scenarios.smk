# Scenarios (config `scenarios`, rliac.scenarios): a named set of overrides of the
# stages after perception. A scenario reruns, under results/<experiment>/scenarios/<name>/,
# the runs its overrides affect (the same job as `simulate`, with the scenario's merged
# configuration), grades the claims on them and on the base sweep's other runs, and the
# ablation puts the claims of the base experiment and of every scenario side by side.


use rule simulate as simulate_scenario with:
    output:
        table=f"{RESULTS}/scenarios/{{scenario}}/runs/{{graph}}/{{strategy}}/{{motivation}}/seed{{seed}}.tsv",
        log=f"{RESULTS}/scenarios/{{scenario}}/runs/{{graph}}/{{strategy}}/{{motivation}}/seed{{seed}}.mcap",
    log:
        f"{LOGS}/scenarios/{{scenario}}/simulate/{{graph}}/{{strategy}}/{{motivation}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH}/scenarios/{{scenario}}/simulate/{{graph}}/{{strategy}}/{{motivation}}/seed{{seed}}.tsv"
    params:
        simulation=lambda w: scenario_section(w, "simulation"),
        learner=lambda w: scenario_section(w, "learner"),
        progress=lambda w: scenario_section(w, "progress"),
        planner=lambda w: scenario_section(w, "planner"),
        seed=lambda w: run_seed(w),


use rule claims as scenario_claims with:
    input:
        runs=scenario_run_inputs,
        graphs=expand(f"{RESULTS}/graphs/{{graph}}.json", graph=SIM["graphs"]),
    output:
        tsv=f"{RESULTS}/scenarios/{{scenario}}/tables/claims.tsv",
        html=f"{RESULTS}/scenarios/{{scenario}}/tables/claims.html",
        verdicts=f"{RESULTS}/scenarios/{{scenario}}/tables/claims_verdicts.rst",
    log:
        f"{LOGS}/scenarios/{{scenario}}/claims.log",
    benchmark:
        f"{BENCH}/scenarios/{{scenario}}/claims.tsv"
    params:
        simulation=lambda w: scenario_section(w, "simulation"),
        results=lambda w: scenario_section(w, "results"),
        seed=config["seed"],


rule ablation:
    """The claims of the base experiment and of every scenario of scenarios.run side by
    side: table, figure and one generated sentence per claim."""
    input:
        claims=ablation_inputs(),
    output:
        tsv=report(
            f"{TABLES}/ablation.tsv",
            caption="../report/ablation_tsv.rst",
            category="6. Which choices decide which claims",
            labels={"result": "ablation (TSV)"},
        ),
        html=report(
            f"{TABLES}/ablation.html",
            caption="../report/ablation.rst",
            category="6. Which choices decide which claims",
            labels={"result": "ablation (table)"},
        ),
        # the sentences, read by the report's captions (next to ablation.tsv)
        sentences=f"{TABLES}/ablation_sentences.rst",
        png=report(
            f"{FIGURES}/ablation.png",
            caption="../report/ablation_figure.rst",
            category="6. Which choices decide which claims",
            labels={"result": "ablation (figure)"},
        ),
        pdf=f"{FIGURES}/ablation.pdf",
    log:
        f"{LOGS}/results/ablation.log",
    benchmark:
        f"{BENCH}/results/ablation.tsv"
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        names=[rliac.scenarios.BASE] + [s.name for s in SCENARIOS_RUN],
        changes={s.name: s.changes() for s in SCENARIOS_RUN},
        descriptions={s.name: s.description for s in SCENARIOS_RUN},
    script:
        "../scripts/ablation_table.py"
