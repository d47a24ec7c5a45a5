"""The navigation-graph job records the configured learn time (simulation.learn_time_s)."""

from __future__ import annotations

import json

import pytest

from rliac.errors import ConfigError
from rliac.explore.jobs import graph_job
from rliac.formats.graph import read_graph
from rliac.formats.regions import write_regions
from tests.test_building import CI, _table

ROOMS = ["room1_1", "room2_1", "room3_1"]
CORRIDORS = ["background_1"]


@pytest.fixture
def region_files(tmp_path):
    frames, centroids = [], []
    for seq, xy in CI.items():
        f, c = tmp_path / f"{seq}_regions.tsv", tmp_path / f"{seq}_centroids.tsv"
        write_regions(f, c, _table(seq, xy))
        frames.append(f)
        centroids.append(c)
    return frames, centroids


def _job(tmp_path, region_files, name, **kwargs):
    out = tmp_path / name
    out.mkdir()
    graph_job(
        "short",
        {},
        ROOMS,
        CORRIDORS,
        *region_files,
        out / "short.json",
        out / "short_region_map.dat",
        out / "short.png",
        **kwargs,
    )
    return out / "short.json"


def test_the_graph_records_the_learn_time_it_is_given(tmp_path, region_files):
    default = _job(tmp_path, region_files, "default")
    one = _job(tmp_path, region_files, "one", learn_time_s=1.0)
    slow = _job(tmp_path, region_files, "slow", learn_time_s=2.5)
    # the schema's default (1 s) leaves the file as it was
    assert one.read_bytes() == default.read_bytes()
    assert json.loads(default.read_text())["learn_time_s"] == 1.0
    assert read_graph(slow).learn_time_s == 2.5
    # only the learn time differs
    a, b = json.loads(default.read_text()), json.loads(slow.read_text())
    assert {k for k in a if a[k] != b[k]} == {"learn_time_s"}
    with pytest.raises(ConfigError, match="learn_time_s: must be positive"):
        _job(tmp_path, region_files, "zero", learn_time_s=0.0)
    assert not (tmp_path / "zero" / "short.json").exists()
