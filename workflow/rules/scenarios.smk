# Scenarios (config `scenarios`, rliac.scenarios): a named set of overrides of the
# stages after perception. A scenario reruns, under results/<experiment>/scenarios/<name>/,
# the runs its overrides affect (the same job as `simulate`, with the scenario's merged
# configuration), grades the claims on them and on the base sweep's other runs, and the
# ablation puts the claims of the base experiment and of every scenario side by side.
# A run whose only overrides are conditional keys (rliac.scenarios.CONDITIONAL) also
# reads the base run: the job copies it when its log says those keys decided nothing.
# A scenario that sets another simulation.grid samples the base caches on it, under its
# own folder (scenario_samples); every other scenario learns on the base samples.


use rule samples as scenario_samples with:
    input:
        cache=layout.cache_path(config, "{sequence}"),
    output:
        layout.scenario_samples_path(config, "{scenario}", "{sequence}"),
    log:
        layout.log_path(config, "scenarios/{scenario}/samples/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "scenarios/{scenario}/samples/{sequence}")
    params:
        grid=lambda w: scenario_grid(w),


use rule simulate as simulate_scenario with:
    input:
        unpack(scenario_base_run),  # base_table, base_log, or nothing
        graph=layout.graph_path(config, "{graph}"),
        frames=layout.sequence_paths(config, "region_frames", SEQUENCE_NAMES),
        centroids=layout.sequence_paths(config, "region_centroids", SEQUENCE_NAMES),
        samples=scenario_samples_inputs,  # the base experiment's, or its own grid's
    output:
        table=layout.run_path(layout.runs_dir(config, "{scenario}"), *RUN),
        log=layout.run_path(layout.runs_dir(config, "{scenario}"), *RUN, ".mcap"),
    log:
        layout.log_path(config, "scenarios/{scenario}/simulate", RUN_NAME),
    benchmark:
        layout.benchmark_path(config, "scenarios/{scenario}/simulate", RUN_NAME)
    params:
        # the scenario's merged configuration, its own simulation_seed
        # (config/stability.yaml changes only it) and its conditional keys
        job=simulate_request,


use rule claims as scenario_claims with:
    input:
        runs=scenario_run_inputs,
        graphs=[layout.graph_path(config, g) for g in SIM["graphs"]],
    output:
        tsv=layout.table_path(config, "claims.tsv", "{scenario}"),
        html=layout.table_path(config, "claims.html", "{scenario}"),
        verdicts=layout.table_path(config, "claims_verdicts.rst", "{scenario}"),
        learning_stops=layout.table_path(config, "learning_stops.tsv", "{scenario}"),
    log:
        layout.log_path(config, "scenarios/{scenario}/claims"),
    benchmark:
        layout.benchmark_path(config, "scenarios/{scenario}/claims")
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
            layout.table_path(config, "ablation.tsv"),
            caption="../report/ablation_tsv.rst",
            category="6. Which choices decide which claims",
            labels={"result": "ablation (TSV)"},
        ),
        html=report(
            layout.table_path(config, "ablation.html"),
            caption="../report/ablation.rst",
            category="6. Which choices decide which claims",
            labels={"result": "ablation (table)"},
        ),
        # the sentences, read by the report's captions (next to ablation.tsv)
        sentences=layout.table_path(config, "ablation_sentences.rst"),
        png=report(
            layout.figure_path(config, "ablation.png"),
            caption="../report/ablation_figure.rst",
            category="6. Which choices decide which claims",
            labels={"result": "ablation (figure)"},
        ),
        pdf=layout.figure_path(config, "ablation.pdf"),
    log:
        layout.log_path(config, "results/ablation"),
    benchmark:
        layout.benchmark_path(config, "results/ablation")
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


rule travel_sweep:
    """The travel-cost sweep (beyond the paper): RL-IAC against RND, IAC and RND+learn
    at every travel scale of the scenarios that set only simulation.travel_scale, and
    the claim that RL-IAC's advantage over RND grows with travel cost."""
    input:
        runs=lambda w: list(travel_sweep_runs()),
    output:
        tsv=report(
            layout.table_path(config, "travel_sweep.tsv"),
            caption="../report/travel_sweep.rst",
            category="6. Which choices decide which claims",
            labels={"result": "travel-cost sweep (TSV)"},
        ),
        claims=report(
            layout.table_path(config, "travel_sweep_claims.tsv"),
            caption="../report/travel_sweep.rst",
            category="6. Which choices decide which claims",
            labels={"result": "travel-cost sweep (claim)"},
        ),
        png=report(
            layout.figure_path(config, "travel_sweep.png"),
            caption="../report/travel_sweep.rst",
            category="6. Which choices decide which claims",
            labels={"result": "travel-cost sweep (figure)"},
        ),
        pdf=layout.figure_path(config, "travel_sweep.pdf"),
    log:
        layout.log_path(config, "results/travel_sweep"),
    benchmark:
        layout.benchmark_path(config, "results/travel_sweep")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    params:
        run_scales=lambda w: travel_sweep_runs(),
        simulation=lambda w: dict(travel_sweep_scenarios()[0].config["simulation"]),
        results=config["results"],
        seed=config["seed"],
    script:
        "../scripts/travel_sweep.py"
