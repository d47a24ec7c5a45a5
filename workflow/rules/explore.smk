# Learning and exploration: learning samples per sequence, the building's navigation
# graphs (short and long corridor), and one simulation job per
# graph x strategy x motivation x seed.


rule samples:
    """Features and labels of every frame of a sequence on the R x R learning grid."""
    input:
        cache=f"{CACHE}/{{sequence}}.{CACHE_FORMAT}",
    output:
        f"{RESULTS}/samples/{{sequence}}.npz",
    log:
        f"{LOGS}/samples/{{sequence}}.log",
    benchmark:
        f"{BENCH}/samples/{{sequence}}.tsv"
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
        frames=expand(
            f"{PERC}/regions/{{sequence}}_regions.tsv", sequence=SEQUENCE_NAMES
        ),
        centroids=expand(
            f"{PERC}/regions/{{sequence}}_centroids.tsv", sequence=SEQUENCE_NAMES
        ),
    output:
        graph=f"{RESULTS}/graphs/{{graph}}.json",
        region_map=f"{RESULTS}/graphs/{{graph}}_region_map.dat",
        png=report(
            f"{FIGURES}/fig4_navigation_graph_{{graph}}.png",
            caption="../report/fig4.rst",
            category="3. Figures",
            labels={"figure": "fig4 ({graph} corridor)"},
        ),
        pdf=f"{FIGURES}/fig4_navigation_graph_{{graph}}.pdf",
    log:
        f"{LOGS}/navigation_graph/{{graph}}.log",
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        building=config["building"],
        rooms=ROOM_SEQUENCES,
        corridors=CORRIDOR_SEQUENCES,
    script:
        "../scripts/navigation_graph.py"


rule simulate:
    """One exploration run: a strategy driven by a motivation, from one seed."""
    input:
        graph=f"{RESULTS}/graphs/{{graph}}.json",
        frames=expand(
            f"{PERC}/regions/{{sequence}}_regions.tsv", sequence=SEQUENCE_NAMES
        ),
        centroids=expand(
            f"{PERC}/regions/{{sequence}}_centroids.tsv", sequence=SEQUENCE_NAMES
        ),
        samples=expand(f"{RESULTS}/samples/{{sequence}}.npz", sequence=SEQUENCE_NAMES),
    output:
        table=f"{RUNS}/{{graph}}/{{strategy}}/{{motivation}}/seed{{seed}}.tsv",
        log=f"{RUNS}/{{graph}}/{{strategy}}/{{motivation}}/seed{{seed}}.mcap",
    log:
        f"{LOGS}/simulate/{{graph}}/{{strategy}}/{{motivation}}/seed{{seed}}.log",
    benchmark:
        f"{BENCH}/simulate/{{graph}}/{{strategy}}/{{motivation}}/seed{{seed}}.tsv"
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    params:
        simulation=config["simulation"],
        learner=config["learner"],
        progress=config["progress"],
        planner=config["planner"],
        seed=lambda w: run_seed(w),
    script:
        "../scripts/simulate.py"


rule learnability:
    """Per room: the segmentation as a teacher, the ceiling of a forest trained on all
    training frames, and the learning curve in random frame orders (quality control)."""
    input:
        samples=expand(f"{RESULTS}/samples/{{sequence}}.npz", sequence=ROOM_SEQUENCES),
        frames=expand(
            f"{PERC}/regions/{{sequence}}_regions.tsv", sequence=ROOM_SEQUENCES
        ),
        centroids=expand(
            f"{PERC}/regions/{{sequence}}_centroids.tsv", sequence=ROOM_SEQUENCES
        ),
    output:
        table=f"{QC}/learnability.tsv",
        curves=f"{QC}/learnability_curves.tsv",
        figure=report(
            f"{QC}/learnability.png",
            caption="../report/qc_learnability.rst",
            category="5. Quality control",
            labels={"figure": "learnability"},
        ),
    log:
        f"{LOGS}/learnability.log",
    benchmark:
        f"{BENCH}/learnability.tsv"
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
