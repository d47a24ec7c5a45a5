# Perception stage, one job per sequence: camera poses (odometry), three-state depth
# segmentation, 39 colour features, evaluation masks, regions, and the cache that the
# simulation reads; then quality-control tables and figures over all sequences.


rule odometry:
    """Frame-to-frame RGB-D odometry (Open3D) chained into the camera trajectory (TUM)
    and the robot's ground-plane poses (x, y, theta)."""
    input:
        unpack(sequence_inputs),
    output:
        tum=layout.sequence_path(config, "trajectory", "{sequence}"),
        ground=layout.sequence_path(config, "ground_poses", "{sequence}"),
        steps=layout.sequence_path(config, "odometry_steps", "{sequence}"),
    log:
        layout.log_path(config, "odometry/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "odometry/{sequence}")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=20,
    params:
        odometry=config["odometry"],
        # the frame rate of the synthetic camera (its velocity prior); None on real data
        fps=config["synthetic"]["fps"] if SOURCE == "synthetic" else None,
    script:
        "../scripts/odometry.py"


rule segmentation:
    """Salient / not salient / unknown per pixel from depth (support planes, walls,
    object clusters)."""
    input:
        unpack(sequence_inputs),
    output:
        layout.sequence_path(config, "segmentation", "{sequence}"),
    log:
        layout.log_path(config, "segmentation/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "segmentation/{sequence}")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=20,
    params:
        segmentation=config["segmentation"],
        # the feature grid only: the masks are sampled on it
        grid_width=config["features"]["width"],
        seed=config["seed"],
    script:
        "../scripts/segmentation.py"


rule features:
    """The 39 Make3D-like colour features of every frame."""
    input:
        unpack(sequence_inputs),
    output:
        layout.sequence_path(config, "features", "{sequence}"),
    log:
        layout.log_path(config, "features/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "features/{sequence}")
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
            str(layout.sequence_path(config, "segmentation", w.sequence))
            if config["groundtruth"]["source"] == "segmentation"
            else []
        ),
    output:
        layout.sequence_path(config, "groundtruth", "{sequence}"),
    log:
        layout.log_path(config, "groundtruth/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "groundtruth/{sequence}")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=20,
    params:
        segmentation=config["segmentation"],
        # the feature grid only: the masks are sampled on it
        grid_width=config["features"]["width"],
        seed=config["seed"],
        source=config["groundtruth"]["source"],
        role=lambda w: ROLE_OF[w.sequence],
    script:
        "../scripts/groundtruth.py"


rule regions:
    """Split a sequence into regions from its ground-plane poses; hold out the
    evaluation frames."""
    input:
        ground=layout.sequence_path(config, "ground_poses", "{sequence}"),
    output:
        frames=layout.sequence_path(config, "region_frames", "{sequence}"),
        centroids=layout.sequence_path(config, "region_centroids", "{sequence}"),
    log:
        layout.log_path(config, "regions/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "regions/{sequence}")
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
        tum=layout.sequence_path(config, "trajectory", "{sequence}"),
        segmentation=layout.sequence_path(config, "segmentation", "{sequence}"),
        groundtruth=layout.sequence_path(config, "groundtruth", "{sequence}"),
        features=layout.sequence_path(config, "features", "{sequence}"),
    output:
        layout.cache_path(config, "{sequence}"),
    log:
        layout.log_path(config, "cache/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "cache/{sequence}")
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
        tum=layout.sequence_paths(config, "trajectory", SEQUENCE_NAMES),
        ground=layout.sequence_paths(config, "ground_poses", SEQUENCE_NAMES),
        steps=layout.sequence_paths(config, "odometry_steps", SEQUENCE_NAMES),
    output:
        table=layout.qc_path(config, "odometry.tsv"),
        figure=report(
            layout.qc_path(config, "trajectories.png"),
            caption="../report/qc_trajectories.rst",
            category="5. Quality control",
            labels={"figure": "trajectories"},
        ),
    log:
        layout.log_path(config, "qc_odometry"),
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
        segmentation=layout.sequence_paths(config, "segmentation", SEQUENCE_NAMES),
        groundtruth=layout.sequence_paths(config, "groundtruth", SEQUENCE_NAMES),
    output:
        table=layout.qc_path(config, "segmentation.tsv"),
    log:
        layout.log_path(config, "qc_segmentation"),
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
        segmentation=layout.sequence_path(config, "segmentation", "{sequence}"),
        groundtruth=layout.sequence_path(config, "groundtruth", "{sequence}"),
    output:
        report(
            layout.sequence_path(config, "masks_figure", "{sequence}"),
            caption="../report/qc_masks.rst",
            category="5. Quality control",
            labels={"figure": "masks", "sequence": "{sequence}"},
        ),
    log:
        layout.log_path(config, "masks_figure/{sequence}"),
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/masks_figure.py"
