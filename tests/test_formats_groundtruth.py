"""Ground truth: the synthetic building's files (rliac.formats.groundtruth), and the labels
a real room sequence needs (rliac.data.prepare, rliac.formats.manifest)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from rliac.errors import ConfigError, DataError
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


# --------------------------------------------------------------------------- real labels
#
# A real RGB-D Scenes room sequence needs its .mat labels (one cell per frame): without
# them every evaluation mask would hold nothing salient and every room error would be 1.


def _real_dataset(root, frames=3, size=(32, 24)):
    """A tiny dataset in the RGB-D Scenes v1 layout: room meeting_1 with boxes, corridor
    background_1 without."""
    from rliac.formats.frames import Box, frame_paths, labels_path, write_boxes

    w, h = size
    rng = np.random.default_rng(0)
    for scene, seq in (("meeting", "meeting_1"), ("background", "background_1")):
        for i in range(1, frames + 1):
            rgb_p, depth_p = frame_paths(root, scene, seq, i)
            write_rgb(rgb_p, rng.integers(0, 256, (h, w, 3), dtype=np.uint8))
            write_depth(depth_p, np.full((h, w), 1500, np.uint16))
    box = Box("coffee_mug", 1, 5, 12, 6, 14)
    write_boxes(labels_path(root, "meeting", "meeting_1"), [[box]] * frames)
    return labels_path(root, "meeting", "meeting_1")


SEQUENCES = [("meeting", "meeting_1", "room"), ("background", "background_1", "corridor")]


def _manifest(root, **kw):
    from rliac.data.prepare import build_manifest
    from rliac.formats.frames import Intrinsics

    k = Intrinsics.rgbd_scenes().scaled(32, 24)
    return build_manifest("rgbd-scenes", root, None, k, SEQUENCES, **kw)


def _config(root, source="labels"):
    import rliac.config

    return rliac.config.validate_config(
        {
            "experiment": "x",
            "camera": {"fx": 28.5, "fy": 28.5, "cx": 15.5, "cy": 11.5},
            "dataset": {
                "source": "rgbd-scenes",
                "root": str(root),
                "room_sequences": ["meeting_1"],
                "corridor_sequences": ["background_1"],
            },
            "groundtruth": {"source": source},
        }
    )


def test_labels_of_a_room_are_read(tmp_path):
    mat = _real_dataset(tmp_path)
    manifest = _manifest(tmp_path)
    room, corridor = manifest.sequences
    assert room.labels and not corridor.labels and room.frames == 3
    assert manifest.groundtruth_source == "labels"
    assert mat.is_file()


def test_missing_labels_of_a_room_stop_prepare(tmp_path):
    from rliac.data.prepare import check_labels

    mat = _real_dataset(tmp_path)
    mat.unlink()
    with pytest.raises(DataError, match=r"meeting/meeting_1\.mat: labels file of room"):
        _manifest(tmp_path)
    with pytest.raises(DataError, match=r"meeting_1\.mat.*groundtruth\.source: segmentation"):
        check_labels(_config(tmp_path))
    # Evaluating against the depth segmentation needs no labels.
    manifest = _manifest(tmp_path, groundtruth_source="segmentation")
    assert manifest.groundtruth_source == "segmentation" and not manifest.sequences[0].labels
    check_labels(_config(tmp_path, "segmentation"))


def test_labels_with_fewer_cells_than_frames_stop_prepare(tmp_path):
    from rliac.data.prepare import check_labels
    from rliac.formats.frames import Box, write_boxes

    mat = _real_dataset(tmp_path)
    write_boxes(mat, [[Box("bowl", 1, 2, 9, 2, 9)]] * 2)  # 2 cells for 3 frames
    with pytest.raises(DataError, match=r"meeting_1\.mat: has 2 frame cell\(s\) but .* 3 frame"):
        _manifest(tmp_path)
    with pytest.raises(DataError, match=r"meeting_1\.mat: has 2 frame cell"):
        check_labels(_config(tmp_path))


def test_boxes_outside_the_image_are_a_warning(tmp_path, caplog):
    from rliac.formats.frames import Box, write_boxes

    mat = _real_dataset(tmp_path)
    inside = Box("bowl", 1, 2, 9, 2, 9)
    write_boxes(mat, [[inside], [inside, Box("cap", 2, 20, 30, 1, 10)], []])  # bottom 30 > 24
    with caplog.at_level("WARNING", logger="rliac.data.prepare"):
        _manifest(tmp_path)
    assert "meeting_1.mat: 1 box(es) reach outside the 32x24 image" in caplog.text
    assert "frame cell 2: cap 2 (top 20, bottom 30" in caplog.text
    caplog.clear()
    write_boxes(mat, [[inside]] * 3)
    with caplog.at_level("WARNING", logger="rliac.data.prepare"):
        _manifest(tmp_path)
    assert "outside" not in caplog.text


def test_check_labels_skips_what_it_cannot_or_need_not_check(tmp_path):
    import rliac.config
    from rliac.data.prepare import check_labels

    check_labels(rliac.config.validate_config({"experiment": "x"}))  # synthetic
    mat = _real_dataset(tmp_path)
    check_labels(_config(tmp_path))
    mat.unlink()
    cfg = _config(tmp_path)
    cfg["dataset"]["root"] = None  # still to be downloaded: prepare checks later
    check_labels(cfg)
    cfg = _config(tmp_path)
    cfg["dataset"]["room_sequences"] = ["meeting_2"]
    with pytest.raises(DataError, match="sequence 'meeting_2' is not in the dataset"):
        check_labels(cfg)


def test_manifest_records_the_groundtruth_source(tmp_path):
    from rliac.formats.manifest import read_manifest, write_manifest

    _real_dataset(tmp_path / "ds")
    manifest = _manifest(tmp_path / "ds", groundtruth_source="segmentation")
    write_manifest(tmp_path / "m.json", manifest)
    back = read_manifest(tmp_path / "m.json")
    assert back == manifest and back.groundtruth_source == "segmentation"
    d = json.loads((tmp_path / "m.json").read_text())
    del d["groundtruth_source"]  # a manifest written before the key existed
    (tmp_path / "old.json").write_text(json.dumps(d))
    assert read_manifest(tmp_path / "old.json").groundtruth_source == "labels"
    with pytest.raises(ConfigError, match=r"groundtruth\.source"):
        _manifest(tmp_path / "ds", groundtruth_source="boxes")
