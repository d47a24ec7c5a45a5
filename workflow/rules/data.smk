# Data stage: the synthetic building (offline default) or UW RGB-D Scenes v1, and the
# dataset manifest that later stages read.

# the files of one rendered sequence, with its scene and name as wildcards
SYNTHETIC = synthetic_sequence_outputs("{scene}", "{sequence}")


rule synthesize_sequence:
    """Render one room sequence of the synthetic building in the RGB-D Scenes v1
    layout (frames and .mat boxes), with its exact object masks, camera poses and
    scene description."""
    output:
        frames=directory(SYNTHETIC["frames"]),
        labels=SYNTHETIC["labels"],
        masks=directory(SYNTHETIC["masks"]),
        poses=SYNTHETIC["poses"],
        info=SYNTHETIC["info"],
    log:
        layout.log_path(config, "synthesize/{scene}/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "synthesize/{scene}/{sequence}")
    wildcard_constraints:
        scene=r"room[0-9]+",
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1500,
        runtime=30,
    params:
        synthetic=config["synthetic"],
        # the roots, two folders above this sequence's outputs
        dataset_root=lambda w, output: str(Path(output.frames).parents[1]),
        groundtruth_root=lambda w, output: str(Path(output.masks).parents[1]),
    script:
        "../scripts/synthesize_sequence.py"


use rule synthesize_sequence as synthesize_corridor_sequence with:
    output:
        frames=directory(SYNTHETIC["frames"]),
        masks=directory(SYNTHETIC["masks"]),
        poses=SYNTHETIC["poses"],
        info=SYNTHETIC["info"],
    log:
        layout.log_path(config, "synthesize/{scene}/{sequence}"),
    benchmark:
        layout.benchmark_path(config, "synthesize/{scene}/{sequence}")
    # Corridor sequences have nothing salient and, like the dataset's own
    # `background` scene, no .mat labels file.
    wildcard_constraints:
        scene="background",


# On a cluster, the download runs where Snakemake was started (compute nodes often have
# no network).
localrules:
    download_rgbd_scenes,


rule download_rgbd_scenes:
    """Download UW RGB-D Scenes v1, verify its checksums, extract it safely into
    dataset.download_dir and check the configured sequences; the output is a receipt
    next to that folder (JSON: the archives, their sha256, the dataset's folder)."""
    output:
        DOWNLOAD_RECEIPT,
    log:
        layout.log_path(config, "download_rgbd_scenes"),
    benchmark:
        layout.benchmark_path(config, "download_rgbd_scenes")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=120,
    params:
        archives=config["dataset"]["archives"],
        # the folder whose receipt the output is: <download_dir>.download.json
        download_dir=lambda w, output: output[0].removesuffix(".download.json"),
        cache_dir=config["dataset"]["cache_dir"],
        timeout_s=config["dataset"]["timeout_s"],
    script:
        "../scripts/download_rgbd_scenes.py"


rule dataset_manifest:
    """Index the dataset, check every configured sequence and write the manifest."""
    input:
        dataset_inputs,
    output:
        MANIFEST,
    log:
        layout.log_path(config, "dataset_manifest"),
    benchmark:
        layout.benchmark_path(config, "dataset_manifest")
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        **MANIFEST_PARAMS,
    script:
        "../scripts/dataset_manifest.py"
