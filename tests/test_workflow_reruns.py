"""Stale results: the dataset manifest, and so everything after it, reruns when what it
was made from changes (the files of an extracted copy given as ``dataset.root``, that
folder, the sequences, the camera), shown by Snakemake's dry runs."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from rliac.formats.frames import Box, frame_paths, labels_path, write_boxes, write_depth, write_rgb

from .conftest import job_counts, run_snakemake

pytestmark = pytest.mark.slow

MANIFEST = "results/m/data/dataset.json"
ODOMETRY = [f"results/m/perception/poses/desk_1{s}" for s in (".tum", "_ground.tsv", "_steps.json")]


def _sequence(root: Path, scene: str, sequence: str, labels: bool, frames: int = 3) -> None:
    rng = np.random.default_rng(len(sequence))
    for i in range(1, frames + 1):
        rgb_path, depth_path = frame_paths(root, scene, sequence, i)
        write_rgb(rgb_path, rng.integers(0, 256, (480, 640, 3), dtype=np.uint8))
        write_depth(depth_path, rng.integers(500, 4000, (480, 640), dtype=np.uint16))
    if labels:
        boxes = [[Box("bowl", 1, 100, 200, 100, 250)] for _ in range(frames)]
        write_boxes(labels_path(root, scene, sequence), boxes)


def _config(path: Path, root: Path, **changes) -> None:
    cfg = {
        "experiment": "m",
        "dataset": {
            "source": "rgbd-scenes",
            "root": str(root),
            "room_sequences": ["desk_1"],
            "corridor_sequences": ["background_1"],
        },
    }
    for key, value in changes.items():
        section, _, name = key.partition(".")
        if name:
            cfg[section][name] = value
        else:
            cfg[section] = value
    path.write_text(yaml.safe_dump(cfg))


def test_manifest_and_its_dependants_rerun_when_the_dataset_changes(tmp_path):
    data = tmp_path / "data"
    _sequence(data, "desk", "desk_1", labels=True)
    _sequence(data, "desk", "desk_2", labels=True)
    _sequence(data, "background", "background_1", labels=False)
    cfg = tmp_path / "m.yaml"
    _config(cfg, data)

    def make_manifest() -> None:
        run_snakemake(tmp_path, MANIFEST, "--cores", "1", "--configfile", str(cfg), check=True)
        # stand-ins for the odometry outputs, newer than the manifest: up to date
        for name in ODOMETRY:
            path = tmp_path / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text("x")
            later = os.stat(tmp_path / MANIFEST).st_mtime + 10
            os.utime(path, (later, later))

    def planned() -> dict[str, int]:
        proc = run_snakemake(tmp_path, ODOMETRY[0], "-n", "--cores", "1", "--configfile", str(cfg))
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
        return job_counts(proc.stdout + proc.stderr)

    make_manifest()
    assert planned() == {}

    def add_labels() -> None:
        write_boxes(labels_path(data, "background", "background_1"), [[], [], []])

    def change_a_frame_in_place() -> None:
        # same name, other content, an older modification time, the folder untouched
        path = frame_paths(data, "desk", "desk_1", 2)[0]
        before = path.stat()
        path.write_bytes(path.read_bytes()[:-1] + b"\0\0")
        os.utime(path, ns=(before.st_atime_ns, before.st_mtime_ns - 10**12))

    def another_copy() -> None:
        shutil.copytree(data, tmp_path / "copy", copy_function=shutil.copy2)
        _config(cfg, tmp_path / "copy")

    def other_camera() -> None:
        camera = {"fx": 525.0, "fy": 525.0, "cx": 319.5, "cy": 239.5}
        _config(cfg, tmp_path / "copy", camera=camera)

    def other_sequences() -> None:
        _config(cfg, tmp_path / "copy", **{"dataset.room_sequences": ["desk_1", "desk_2"]})

    for change in (
        add_labels,
        change_a_frame_in_place,
        another_copy,
        other_camera,
        other_sequences,
    ):
        change()
        jobs = planned()
        assert jobs.get("dataset_manifest") == 1 and jobs.get("odometry") == 1, (change, jobs)
        make_manifest()
        assert planned() == {}, change
