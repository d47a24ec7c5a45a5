"""Where the workflow puts things, derived from the configuration.

Everything an experiment produces lives under ``results/<experiment>/``, so runs of
different configurations never overwrite each other.  Downloads are shared between
experiments (``dataset.download_dir``, ``dataset.cache_dir``).  The workflow's rules
(``workflow/rules/*.smk``) and the package build every path with these functions, so
that there is one layout; a rule passes a wildcard for a name it leaves open
(``layout.sequence_path(config, "segmentation", "{sequence}")``)::

    results/<experiment>/
        data/dataset.json                         manifest_path
        data/rgbd-scenes/, data/groundtruth/      synthetic_dataset_root, ..._groundtruth_root
        perception/, samples/, qc/masks/          sequence_path: a file per sequence
                                                  (SEQUENCE_FILES)
        cache/<sequence>.<cache.format>           cache_path
        graphs/<graph>.json, <graph>_region_map.dat
                                                  graph_path, region_map_path
        runs/                                     runs_dir
            <graph>/<strategy>/<motivation>/seed<k>.tsv (.mcap)
                                                  run_path
        tables/<name>, figures/<name>, qc/<name>  table_path, figure_path, qc_path
        scenarios/<name>/                         scenario_dir: its own runs/ and tables/
        config.yaml                               config_path
        logs/<rule>/..., benchmarks/<rule>/...    log_path, benchmark_path

Every function takes the configuration, except :func:`run_path`, which takes a runs
folder (:func:`runs_dir`, or any folder of run tables, as ``rliac results`` reads).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

PathLike = str | os.PathLike[str]

RESULTS = Path("results")


def experiment_dir(config: dict[str, Any]) -> Path:
    return RESULTS / config["experiment"]


def data_dir(config: dict[str, Any]) -> Path:
    return experiment_dir(config) / "data"


def manifest_path(config: dict[str, Any]) -> Path:
    """The dataset manifest (:mod:`rliac.formats.manifest`)."""
    return data_dir(config) / "dataset.json"


def synthetic_dataset_root(config: dict[str, Any]) -> Path:
    """The synthetic building, in the RGB-D Scenes v1 layout."""
    return data_dir(config) / "rgbd-scenes"


def synthetic_groundtruth_root(config: dict[str, Any]) -> Path:
    """Exact masks, poses and scene information of the synthetic building."""
    return data_dir(config) / "groundtruth"


def synthetic_sequence_files(config: dict[str, Any], scene: str, sequence: str) -> dict[str, Path]:
    """The files and folders of one rendered synthetic sequence: ``frames`` (folder),
    ``labels`` (``.mat`` boxes; not for the corridor's ``background`` scene, which, like
    the dataset's own, has none), ``masks`` (folder), ``poses`` and ``info``
    (:mod:`rliac.formats.frames`, :mod:`rliac.formats.groundtruth`)."""
    from rliac.formats.frames import labels_path
    from rliac.formats.groundtruth import info_path, poses_path

    root, gt_root = synthetic_dataset_root(config), synthetic_groundtruth_root(config)
    out = {
        "frames": root / scene / sequence,
        "masks": gt_root / scene / sequence,
        "poses": poses_path(gt_root, scene, sequence),
        "info": info_path(gt_root, scene, sequence),
    }
    if scene != "background":
        out["labels"] = labels_path(root, scene, sequence)
    return out


def real_dataset_search_root(config: dict[str, Any]) -> Path:
    """Folder searched for the RGB-D Scenes v1 scene folders (given, or the download)."""
    ds = config["dataset"]
    return Path(ds["root"]) if ds.get("root") else Path(ds["download_dir"])


def download_receipt(config: dict[str, Any]) -> Path:
    """The download job's receipt, ``<dataset.download_dir>.download.json``, beside the
    folder it extracted (:mod:`rliac.data.download`)."""
    return Path(f"{Path(config['dataset']['download_dir'])}.download.json")


# --- one file per sequence --------------------------------------------------------------

SEQUENCE_FILES: dict[str, str] = {
    # the odometry: camera trajectory (TUM, rliac.formats.trajectory), the robot's
    # ground-plane poses (rliac.formats.ground_poses), the implausible steps (JSON)
    "trajectory": "perception/poses/{sequence}.tum",
    "ground_poses": "perception/poses/{sequence}_ground.tsv",
    "odometry_steps": "perception/poses/{sequence}_steps.json",
    # per-frame arrays (rliac.formats.frame_arrays): three-state masks of the depth
    # segmentation, colour feature maps, evaluation masks
    "segmentation": "perception/segmentation/{sequence}.npz",
    "features": "perception/features/{sequence}.npz",
    "groundtruth": "perception/groundtruth/{sequence}.npz",
    # the frames' regions and the regions' centroids (rliac.formats.regions)
    "region_frames": "perception/regions/{sequence}_regions.tsv",
    "region_centroids": "perception/regions/{sequence}_centroids.tsv",
    # the learning samples (rliac.formats.samples)
    "samples": "samples/{sequence}.npz",
    # example frames with their masks (quality control)
    "masks_figure": "qc/masks/{sequence}.png",
}
"""What the workflow makes for each sequence, under ``results/<experiment>/``, by kind
(the cache, whose suffix follows ``cache.format``, is :func:`cache_path`)."""


def sequence_path(config: dict[str, Any], kind: str, sequence: str) -> Path:
    """The file of kind ``kind`` (:data:`SEQUENCE_FILES`) of ``sequence``:
    ``sequence_path(config, "segmentation", "desk_1")`` is
    ``results/<experiment>/perception/segmentation/desk_1.npz``."""
    try:
        pattern = SEQUENCE_FILES[kind]
    except KeyError:
        raise ValueError(
            f"no per-sequence file of kind {kind!r} (known: {', '.join(SEQUENCE_FILES)})"
        ) from None
    return experiment_dir(config) / pattern.format(sequence=sequence)


def sequence_paths(config: dict[str, Any], kind: str, sequences: list[str]) -> list[Path]:
    """:func:`sequence_path` of every sequence of ``sequences``, in order."""
    return [sequence_path(config, kind, s) for s in sequences]


def perception_dir(config: dict[str, Any]) -> Path:
    return experiment_dir(config) / "perception"


def cache_path(config: dict[str, Any], sequence: str) -> Path:
    """The sequence's cache, with the suffix of ``cache.format`` (:mod:`rliac.formats.cache`)."""
    from rliac.formats.cache import cache_suffix

    suffix = cache_suffix(config["cache"]["format"])
    return cache_dir(config) / f"{sequence}{suffix}"


def cache_dir(config: dict[str, Any]) -> Path:
    return experiment_dir(config) / "cache"


def qc_dir(config: dict[str, Any]) -> Path:
    return experiment_dir(config) / "qc"


def qc_path(config: dict[str, Any], name: str) -> Path:
    """A quality-control table or figure, ``qc/<name>`` (``odometry.tsv``, ...)."""
    return qc_dir(config) / name


# --- learning and exploration ------------------------------------------------------------


def graph_path(config: dict[str, Any], graph: str) -> Path:
    """The navigation graph of a corridor variant (:mod:`rliac.formats.graph`)."""
    return experiment_dir(config) / "graphs" / f"{graph}.json"


def region_map_path(config: dict[str, Any], graph: str) -> Path:
    """The same graph as the authors' ``region_map.dat``."""
    return experiment_dir(config) / "graphs" / f"{graph}_region_map.dat"


def run_name(graph: str, strategy: str, motivation: str, seed: int | str) -> str:
    """``<graph>/<strategy>/<motivation>/seed<k>``: a run's place in ``runs/``, in
    ``logs/simulate/`` and in ``benchmarks/simulate/``."""
    return f"{graph}/{strategy}/{motivation}/seed{seed}"


def runs_dir(config: dict[str, Any], scenario: str | None = None) -> Path:
    """The run tables of the sweep, or of a scenario's own runs (:func:`scenario_dir`)."""
    root = experiment_dir(config) if scenario is None else scenario_dir(config, scenario)
    return root / "runs"


def run_path(
    runs: PathLike,
    graph: str,
    strategy: str,
    motivation: str,
    seed: int | str,
    suffix: str = ".tsv",
) -> Path:
    """``<runs>/<graph>/<strategy>/<motivation>/seed<k>.tsv``: a run table
    (:mod:`rliac.formats.runs`), or with ``suffix=".mcap"`` the run's log; ``runs`` is a
    :func:`runs_dir`."""
    return Path(runs) / f"{run_name(graph, strategy, motivation, seed)}{suffix}"


# --- results -----------------------------------------------------------------------------

# the paper's result figures: id -> file stem under results/<experiment>/figures/
FIGURE_STEMS: dict[str, str] = {
    "fig6": "fig6_error_per_room",
    "fig7": "fig7_error_vs_time",
    "fig8": "fig8_error_vs_frames",
    "fig9": "fig9_motivations",
}


def table_path(config: dict[str, Any], name: str, scenario: str | None = None) -> Path:
    """A results table, ``tables/<name>`` (``summary.tsv``, ``claims.html``, ...), of the
    experiment or of a scenario (under its :func:`scenario_dir`)."""
    return tables_dir(config, scenario) / name


def tables_dir(config: dict[str, Any], scenario: str | None = None) -> Path:
    root = experiment_dir(config) if scenario is None else scenario_dir(config, scenario)
    return root / "tables"


def figures_dir(config: dict[str, Any]) -> Path:
    return experiment_dir(config) / "figures"


def figure_path(config: dict[str, Any], name: str) -> Path:
    """A figure, ``figures/<name>`` (``fig7_error_vs_time.png``, ...; see
    :data:`FIGURE_STEMS`)."""
    return figures_dir(config) / name


def navigation_graph_figure(config: dict[str, Any], graph: str, suffix: str) -> Path:
    """The drawing of a navigation graph (paper Fig. 4), ``suffix`` ``.png`` or ``.pdf``."""
    return figure_path(config, f"fig4_navigation_graph_{graph}{suffix}")


def config_path(config: dict[str, Any]) -> Path:
    """The experiment's configuration, every default filled in."""
    return experiment_dir(config) / "config.yaml"


def scenario_dir(config: dict[str, Any], name: str) -> Path:
    """``scenarios/<name>``: everything a scenario makes (:mod:`rliac.scenarios`), its
    runs (:func:`runs_dir`) and its tables (:func:`table_path`)."""
    return experiment_dir(config) / "scenarios" / name


def scenario_samples_path(config: dict[str, Any], name: str, sequence: str) -> Path:
    """The learning samples of ``sequence`` on the grid of the scenario ``name``, when it
    sets another ``simulation.grid`` than its experiment
    (:meth:`rliac.scenarios.Scenario.own_samples`):
    ``scenarios/<name>/samples/<sequence>.npz``."""
    return scenario_dir(config, name) / SEQUENCE_FILES["samples"].format(sequence=sequence)


# --- logs and benchmarks -----------------------------------------------------------------


def logs_dir(config: dict[str, Any]) -> Path:
    return experiment_dir(config) / "logs"


def log_path(config: dict[str, Any], *name: str) -> Path:
    """A job's log, ``logs/<name>.log``: ``log_path(config, "odometry", sequence)`` is
    ``logs/odometry/<sequence>.log``."""
    return logs_dir(config) / f"{'/'.join(name)}.log"


def benchmarks_dir(config: dict[str, Any]) -> Path:
    return experiment_dir(config) / "benchmarks"


def benchmark_path(config: dict[str, Any], *name: str) -> Path:
    """A job's time and memory (Snakemake's ``benchmark:``), ``benchmarks/<name>.tsv``,
    named as in :func:`log_path`."""
    return benchmarks_dir(config) / f"{'/'.join(name)}.tsv"
