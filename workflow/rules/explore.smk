# Learning and exploration: learning samples per sequence, the building's navigation
# graphs (short and long corridor), and one simulation job per
# graph x strategy x motivation x seed.

# one run's wildcards, and its name in runs/, logs/ and benchmarks/ (rliac.layout)
RUN = ("{graph}", "{strategy}", "{motivation}", "{seed}")
RUN_NAME = layout.run_name(*RUN)


rule samples:
    """Features and labels of every frame of a sequence on the R x R learning grid."""
    input:
        cache=layout.cache_path(config, "{sequence}"),
    output:
        layout.sequence_path(config, "samples", "{sequence}"),
    log:
        layout.log_path(config, "samples/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "samples/{sequence}")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    params:
        grid=config["simulation"]["grid"],
    script:
        "../scripts/samples.py"


rule navigation_graph:
    """The building as a navigation graph (paper Fig. 4), from the region tables."""
    input:
        frames=layout.sequence_paths(config, "region_frames", SEQUENCE_NAMES),
        centroids=layout.sequence_paths(config, "region_centroids", SEQUENCE_NAMES),
    output:
        graph=layout.graph_path(config, "{graph}"),
        region_map=layout.region_map_path(config, "{graph}"),
        png=report(
            layout.navigation_graph_figure(config, "{graph}", ".png"),
            caption="../report/fig4.rst",
            category="3. Figures",
            labels={"figure": "fig4 ({graph} corridor)"},
        ),
        pdf=layout.navigation_graph_figure(config, "{graph}", ".pdf"),
    log:
        layout.log_path(config, "navigation_graph/{graph}"),
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        building=config["building"],
        learn_time_s=SIM["learn_time_s"],
        rooms=ROOM_SEQUENCES,
        corridors=CORRIDOR_SEQUENCES,
    script:
        "../scripts/navigation_graph.py"


rule simulate:
    """One exploration run: a strategy driven by a motivation, from one seed."""
    input:
        graph=layout.graph_path(config, "{graph}"),
        frames=layout.sequence_paths(config, "region_frames", SEQUENCE_NAMES),
        centroids=layout.sequence_paths(config, "region_centroids", SEQUENCE_NAMES),
        samples=layout.sequence_paths(config, "samples", SEQUENCE_NAMES),
    output:
        table=layout.run_path(layout.runs_dir(config), *RUN),
        log=layout.run_path(layout.runs_dir(config), *RUN, ".mcap"),
    log:
        layout.log_path(config, "simulate", RUN_NAME),
    benchmark:
        layout.benchmark_path(config, "simulate", RUN_NAME)
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        # the run and what it reads of the configuration (rliac.explore.run_command), so
        # the sweep's own keys (seeds, graphs...) change no run
        job=simulate_request,
    shell:
        # a command, not a `script:`: no job imports snakemake.script
        # (RLIAC_JOB_PYTHON, RLIAC_SIMULATE_COMMAND: common.smk)
        '"$RLIAC_JOB_PYTHON" "$RLIAC_SIMULATE_COMMAND" {params.job:q}'
        " --graph {input.graph:q} --frames {input.frames:q}"
        " --centroids {input.centroids:q} --samples {input.samples:q}"
        " --table {output.table:q} --mcap {output.log:q} --log {log:q}"


rule learnability:
    """Per room: the segmentation as a teacher, the ceiling of a forest trained on all
    training frames, and the learning curve in random frame orders (quality control)."""
    input:
        samples=layout.sequence_paths(config, "samples", ROOM_SEQUENCES),
        frames=layout.sequence_paths(config, "region_frames", ROOM_SEQUENCES),
        centroids=layout.sequence_paths(config, "region_centroids", ROOM_SEQUENCES),
    output:
        table=layout.qc_path(config, "learnability.tsv"),
        curves=layout.qc_path(config, "learnability_curves.tsv"),
        figure=report(
            layout.qc_path(config, "learnability.png"),
            caption="../report/qc_learnability.rst",
            category="5. Quality control",
            labels={"figure": "learnability"},
        ),
    log:
        layout.log_path(config, "learnability"),
    benchmark:
        layout.benchmark_path(config, "learnability")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        rooms=ROOM_SEQUENCES,
        learner=config["learner"],
        seed=config["seed"],
        seeds=SIM["seeds"],
    script:
        "../scripts/learnability.py"
