"""Tests for the synthetic ground-truth files (rliac.formats.groundtruth)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from rliac.errors import DataError
from rliac.formats.frames import write_depth, write_rgb
from rliac.formats.groundtruth import (
    info_path,
    mask_path,
    poses_path,
    read_info,
    read_mask,
    write_info,
    write_mask,
)


def test_paths(tmp_path):
    assert mask_path(tmp_path, "kitchen_small", "kitchen_small_1", 12) == (
        tmp_path / "kitchen_small" / "kitchen_small_1" / "kitchen_small_1_12_mask.png"
    )
    assert poses_path(tmp_path, "desk", "desk_2") == tmp_path / "desk" / "desk_2_poses.txt"
    assert info_path(tmp_path, "desk", "desk_2") == tmp_path / "desk" / "desk_2_info.json"


def test_mask_round_trip(tmp_path):
    rng = np.random.default_rng(5)
    mask = rng.integers(0, 6, (24, 32), dtype=np.uint8)
    mask[0, 0] = 255
    path = mask_path(tmp_path, "desk", "desk_1", 1)
    write_mask(path, mask)
    back = read_mask(path)
    assert back.dtype == np.uint8 and back.shape == (24, 32)
    np.testing.assert_array_equal(back, mask)


def test_write_mask_refuses_bad_arrays(tmp_path):
    with pytest.raises(ValueError):
        write_mask(tmp_path / "m.png", np.zeros((4, 4), dtype=np.int64))
    with pytest.raises(ValueError):
        write_mask(tmp_path / "m.png", np.zeros((4, 4, 3), dtype=np.uint8))
    assert not list(tmp_path.iterdir())


def test_read_mask_errors(tmp_path):
    corrupt = tmp_path / "corrupt_mask.png"
    corrupt.write_bytes(bytes(range(256)))
    with pytest.raises(DataError, match="corrupt_mask.png"):
        read_mask(corrupt)
    colour = tmp_path / "colour_mask.png"
    write_rgb(colour, np.zeros((3, 3, 3), dtype=np.uint8))
    with pytest.raises(DataError, match="colour_mask.png"):
        read_mask(colour)
    wide = tmp_path / "wide_mask.png"
    write_depth(wide, np.zeros((3, 3), dtype=np.uint16))
    with pytest.raises(DataError, match="wide_mask.png"):
        read_mask(wide)
    with pytest.raises(DataError, match="missing_mask.png"):
        read_mask(tmp_path / "missing_mask.png")


def test_read_mask_accepts_plain_grayscale(tmp_path):
    path = tmp_path / "g.png"
    Image.fromarray(np.array([[0, 1], [2, 3]], dtype=np.uint8)).save(path)
    np.testing.assert_array_equal(read_mask(path), [[0, 1], [2, 3]])


def test_info_round_trip_sorted_indented(tmp_path):
    info = {
        "zeta": 1,
        "alpha": {"n_objects": np.int64(3), "scale": np.float32(0.5)},
        "list": np.arange(3),
    }
    path = info_path(tmp_path, "desk", "desk_1")
    write_info(path, info)
    text = path.read_text()
    assert text.index('"alpha"') < text.index('"list"') < text.index('"zeta"')
    assert '\n  "alpha": {\n    "n_objects": 3' in text
    assert read_info(path) == {
        "zeta": 1,
        "alpha": {"n_objects": 3, "scale": 0.5},
        "list": [0, 1, 2],
    }


def test_write_info_refuses_nan(tmp_path):
    with pytest.raises(ValueError):
        write_info(tmp_path / "i.json", {"x": float("nan")})
    assert not list(tmp_path.iterdir())


def test_read_info_errors(tmp_path):
    bad = tmp_path / "bad_info.json"
    bad.write_text("{not json")
    with pytest.raises(DataError, match="bad_info.json"):
        read_info(bad)
    array = tmp_path / "array_info.json"
    array.write_text(json.dumps([1, 2]))
    with pytest.raises(DataError, match="array_info.json"):
        read_info(array)
    with pytest.raises(DataError, match="absent_info.json"):
        read_info(tmp_path / "absent_info.json")
