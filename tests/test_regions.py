"""Regions from ground-plane poses: deterministic, contiguous places, held-out frames."""

from __future__ import annotations

import numpy as np
import pytest

from rliac.errors import ConfigError, DataError
from rliac.formats.regions import read_regions, write_regions
from rliac.perception.regions import RegionParams, split_regions


def _arc(n=120, radius=1.5, span=1.5 * np.pi):
    """A camera on an arc around a table at the origin, looking at it."""
    a = np.linspace(0, span, n)
    x, y = radius * np.cos(a), radius * np.sin(a)
    theta = np.arctan2(-y, -x)
    return np.column_stack([x, y, theta])


def test_regions_partition_the_arc_into_contiguous_pieces():
    xyt = _arc()
    t = split_regions("room1_1", np.arange(1, 121), xyt, 6, RegionParams(eval_frames=10))
    f = t.frames
    assert sorted(f.region.unique()) == list(range(6))
    # regions are numbered by first visit and each is one contiguous stretch of the arc
    firsts = [f.frame[f.region == r].min() for r in range(6)]
    assert firsts == sorted(firsts)
    for r in range(6):
        fr = np.sort(f.frame[f.region == r].to_numpy())
        assert np.all(np.diff(fr) == 1)
    # 10 eval frames per region, spread over it; the rest train
    assert (t.centroids.eval_frames == 10).all()
    assert (t.centroids.train_frames + t.centroids.eval_frames == t.centroids.frames).all()
    for r in range(6):
        ev = t.eval_frames(r)
        tr = t.train_frames(r)
        assert len(ev) == 10 and not set(ev) & set(tr)
    # centroids lie on the arc
    rad = np.hypot(t.centroids.x_m, t.centroids.y_m)
    assert np.all(rad > 1.2) and np.all(rad <= 1.5 + 1e-9)


def test_heading_separates_places_seen_in_opposite_directions():
    n = 60
    xyt = np.zeros((n, 3))
    xyt[:, 0] = np.linspace(0, 0.2, n)  # almost the same place
    xyt[n // 2 :, 2] = np.pi  # turned around halfway
    t = split_regions("s_1", np.arange(1, n + 1), xyt, 2, RegionParams(eval_frames=5))
    f = t.frames
    assert set(f.region[: n // 2]) == {0} and set(f.region[n // 2 :]) == {1}


def test_deterministic():
    rng = np.random.default_rng(3)
    xyt = _arc() + rng.normal(0, 0.05, (120, 3))
    a = split_regions("r_1", np.arange(1, 121), xyt, 5, RegionParams())
    b = split_regions("r_1", np.arange(1, 121), xyt, 5, RegionParams())
    assert a.frames.equals(b.frames) and a.centroids.equals(b.centroids)


def test_too_few_frames_is_refused_with_a_clear_message():
    with pytest.raises(DataError, match="regions.eval_frames"):
        split_regions("r_1", np.arange(1, 31), _arc(30), 6, RegionParams(eval_frames=10))


def test_round_trip_and_bad_files(tmp_path):
    t = split_regions("r_1", np.arange(1, 121), _arc(), 6, RegionParams())
    write_regions(tmp_path / "f.tsv", tmp_path / "c.tsv", t)
    back = read_regions(tmp_path / "f.tsv", tmp_path / "c.tsv")
    assert back.frames.equals(t.frames)
    assert np.allclose(back.centroids.x_m, t.centroids.x_m, atol=1e-8)
    (tmp_path / "bad.tsv").write_text("sequence\tframe\tregion\trole\nr_1\t1\t0\ttest\n")
    with pytest.raises(DataError, match="bad.tsv:2"):
        read_regions(tmp_path / "bad.tsv", tmp_path / "c.tsv")
    with pytest.raises(DataError, match="not found"):
        read_regions(tmp_path / "nope.tsv", tmp_path / "c.tsv")


def test_from_config_names_unknown_keys():
    assert RegionParams.from_config({"per_room": 5}).per_room == 5
    with pytest.raises(ConfigError, match="regions.per_rooms"):
        RegionParams.from_config({"per_rooms": 5})
