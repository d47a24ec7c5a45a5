# Perception stage, one job per sequence: camera poses (odometry), three-state depth
# segmentation, 39 colour features, evaluation masks, regions, and the cache that the
# simulation reads; then quality-control tables and figures over all sequences.


rule odometry:
    """Frame-to-frame RGB-D odometry (Open3D) chained into the camera trajectory (TUM)
    and the robot's ground-plane poses (x, y, theta)."""
    input:
        unpack(sequence_inputs),
    output:
        tum=f"{PERC}/poses/{{sequence}}.tum",
        ground=f"{PERC}/poses/{{sequence}}_ground.tsv",
        steps=f"{PERC}/poses/{{sequence}}_steps.json",
    log:
        f"{LOGS}/odometry/{{sequence}}.log",
    benchmark:
        f"{BENCH}/odometry/{{sequence}}.tsv"
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=20,
    params:
        odometry=config["odometry"],
    script:
        "../scripts/odometry.py"


rule segmentation:
    """Salient / not salient / unknown per pixel from depth (support planes, walls,
    object clusters)."""
    input:
        unpack(sequence_inputs),
    output:
        f"{PERC}/segmentation/{{sequence}}.npz",
    log:
        f"{LOGS}/segmentation/{{sequence}}.log",
    benchmark:
        f"{BENCH}/segmentation/{{sequence}}.tsv"
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=20,
    params:
        segmentation=config["segmentation"],
        features=config["features"],
        seed=config["seed"],
    script:
        "../scripts/segmentation.py"


rule features:
    """The 39 Make3D-like colour features of every frame."""
    input:
        unpack(sequence_inputs),
    output:
        f"{PERC}/features/{{sequence}}.npz",
    log:
        f"{LOGS}/features/{{sequence}}.log",
    benchmark:
        f"{BENCH}/features/{{sequence}}.tsv"
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=3000,
        runtime=20,
    params:
        features=config["features"],
    script:
        "../scripts/features.py"


rule groundtruth:
    """Evaluation masks: exact on the synthetic building; .mat boxes intersected with
    depth above the support plane on real data (an approximation); or, with
    groundtruth.source: segmentation, the depth segmentation itself."""
    input:
        unpack(sequence_inputs),
        # the segmentation, when the evaluation masks are taken from it
        segmentation=lambda w: (
            f"{PERC}/segmentation/{w.sequence}.npz"
            if config["groundtruth"]["source"] == "segmentation"
            else []
        ),
    output:
        f"{PERC}/groundtruth/{{sequence}}.npz",
    log:
        f"{LOGS}/groundtruth/{{sequence}}.log",
    benchmark:
        f"{BENCH}/groundtruth/{{sequence}}.tsv"
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=20,
    params:
        segmentation=config["segmentation"],
        features=config["features"],
        seed=config["seed"],
        source=config["groundtruth"]["source"],
        role=lambda w: ROLE_OF[w.sequence],
    script:
        "../scripts/groundtruth.py"


rule regions:
    """Split a sequence into regions from its ground-plane poses; hold out the
    evaluation frames."""
    input:
        ground=f"{PERC}/poses/{{sequence}}_ground.tsv",
    output:
        frames=f"{PERC}/regions/{{sequence}}_regions.tsv",
        centroids=f"{PERC}/regions/{{sequence}}_centroids.tsv",
    log:
        f"{LOGS}/regions/{{sequence}}.log",
    benchmark:
        f"{BENCH}/regions/{{sequence}}.tsv"
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        regions=config["regions"],
        role=lambda w: ROLE_OF[w.sequence],
    script:
        "../scripts/regions.py"


rule cache:
    """Frames, pose, masks and features of a sequence in one file (MCAP or NPZ) that the
    simulation reads instead of recomputing anything."""
    input:
        unpack(sequence_inputs),
        tum=f"{PERC}/poses/{{sequence}}.tum",
        segmentation=f"{PERC}/segmentation/{{sequence}}.npz",
        groundtruth=f"{PERC}/groundtruth/{{sequence}}.npz",
        features=f"{PERC}/features/{{sequence}}.npz",
    output:
        f"{CACHE}/{{sequence}}.{CACHE_FORMAT}",
    log:
        f"{LOGS}/cache/{{sequence}}.log",
    benchmark:
        f"{BENCH}/cache/{{sequence}}.tsv"
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=4000,
        runtime=20,
    params:
        format=CACHE_FORMAT,
        role=lambda w: ROLE_OF[w.sequence],
    script:
        "../scripts/cache.py"


rule qc_odometry:
    """Trajectory errors against the true poses (synthetic data) and a top view."""
    input:
        manifest=MANIFEST,
        tum=expand(f"{PERC}/poses/{{sequence}}.tum", sequence=SEQUENCE_NAMES),
        ground=expand(f"{PERC}/poses/{{sequence}}_ground.tsv", sequence=SEQUENCE_NAMES),
        steps=expand(f"{PERC}/poses/{{sequence}}_steps.json", sequence=SEQUENCE_NAMES),
    output:
        table=f"{QC}/odometry.tsv",
        figure=report(
            f"{QC}/trajectories.png",
            caption="../report/qc_trajectories.rst",
            category="5. Quality control",
            labels={"figure": "trajectories"},
        ),
    log:
        f"{LOGS}/qc_odometry.log",
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/qc_odometry.py"


rule qc_segmentation:
    """Precision and recall of the segmentation labels against the evaluation masks."""
    input:
        segmentation=expand(
            f"{PERC}/segmentation/{{sequence}}.npz", sequence=SEQUENCE_NAMES
        ),
        groundtruth=expand(
            f"{PERC}/groundtruth/{{sequence}}.npz", sequence=SEQUENCE_NAMES
        ),
    output:
        table=f"{QC}/segmentation.tsv",
    log:
        f"{LOGS}/qc_segmentation.log",
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    params:
        sequences=SEQUENCE_NAMES,
    script:
        "../scripts/qc_segmentation.py"


rule masks_figure:
    """A few frames of a sequence with their segmentation and evaluation masks."""
    input:
        unpack(sequence_inputs),
        segmentation=f"{PERC}/segmentation/{{sequence}}.npz",
        groundtruth=f"{PERC}/groundtruth/{{sequence}}.npz",
    output:
        report(
            f"{QC}/masks/{{sequence}}.png",
            caption="../report/qc_masks.rst",
            category="5. Quality control",
            labels={"figure": "masks", "sequence": "{sequence}"},
        ),
    log:
        f"{LOGS}/masks_figure/{{sequence}}.log",
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/masks_figure.py"
