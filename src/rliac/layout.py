"""Where the workflow puts things, derived from the configuration.

Everything an experiment produces lives under ``results/<experiment>/``, so runs of
different configurations never overwrite each other.  Downloads are shared between
experiments (``dataset.download_dir``, ``dataset.cache_dir``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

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


def real_dataset_search_root(config: dict[str, Any]) -> Path:
    """Folder searched for the RGB-D Scenes v1 scene folders (given, or the download)."""
    ds = config["dataset"]
    return Path(ds["root"]) if ds.get("root") else Path(ds["download_dir"])


# the paper's result figures: id -> file stem under results/<experiment>/figures/
FIGURE_STEMS: dict[str, str] = {
    "fig6": "fig6_error_per_room",
    "fig7": "fig7_error_vs_time",
    "fig8": "fig8_error_vs_frames",
    "fig9": "fig9_motivations",
}
