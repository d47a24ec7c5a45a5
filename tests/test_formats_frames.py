"""Tests for the RGB-D Scenes reader and writers (rliac.formats.frames)."""

from __future__ import annotations

import re

import numpy as np
import pytest
import scipy.io
from PIL import Image

from rliac.errors import DataError
from rliac.formats.frames import (
    Box,
    FrameRef,
    Intrinsics,
    frame_paths,
    index_dataset,
    labels_path,
    read_boxes,
    read_depth,
    read_frame,
    read_rgb,
    write_boxes,
    write_depth,
    write_rgb,
)

RNG_SEED = 1234


def _make_sequence(root, scene, sequence, n, size=(6, 8), seed=0):
    """Write ``n`` random frames; return the (rgb, depth) arrays by index."""
    rng = np.random.default_rng(seed)
    h, w = size
    frames = {}
    for i in range(1, n + 1):
        rgb = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
        depth = rng.integers(0, 65536, (h, w), dtype=np.uint16)
        rgb_path, depth_path = frame_paths(root, scene, sequence, i)
        write_rgb(rgb_path, rgb)
        write_depth(depth_path, depth)
        frames[i] = (rgb, depth)
    return frames


# ----------------------------------------------------------------------- intrinsics


def test_intrinsics_default_and_scaled():
    k = Intrinsics.rgbd_scenes()
    assert (k.fx, k.fy, k.cx, k.cy, k.width, k.height) == (570.3, 570.3, 319.5, 239.5, 640, 480)
    half = k.scaled(320, 240)
    assert half.fx == pytest.approx(285.15)
    assert half.fy == pytest.approx(285.15)
    assert half.cx == pytest.approx(159.5)
    assert half.cy == pytest.approx(119.5)
    assert (half.width, half.height) == (320, 240)
    back = half.scaled(640, 480)
    assert back.cx == pytest.approx(319.5) and back.fx == pytest.approx(570.3)


def test_intrinsics_matrix_and_dict_round_trip():
    k = Intrinsics(fx=500.0, fy=510.0, cx=300.25, cy=200.75, width=600, height=400)
    np.testing.assert_array_equal(
        k.matrix(), [[500.0, 0.0, 300.25], [0.0, 510.0, 200.75], [0.0, 0.0, 1.0]]
    )
    assert k.matrix().dtype == np.float64
    assert Intrinsics.from_dict(k.to_dict()) == k


def test_intrinsics_from_dict_rejects_missing_key():
    from rliac.errors import ConfigError

    with pytest.raises(ConfigError, match="fy"):
        Intrinsics.from_dict({"fx": 1.0, "cx": 0.0, "cy": 0.0})


# ----------------------------------------------------------------------- images


def test_depth_round_trip_bit_exact(tmp_path):
    rng = np.random.default_rng(RNG_SEED)
    depth = rng.integers(0, 65536, (48, 64), dtype=np.uint16)
    depth[0, :4] = [0, 1, 255, 65535]  # byte-order sensitive values
    path = tmp_path / "d_depth.png"
    write_depth(path, depth)
    back = read_depth(path)
    assert back.dtype == np.uint16
    assert back.shape == depth.shape
    np.testing.assert_array_equal(back, depth)
    # The file really is a 16-bit grayscale PNG.
    with Image.open(path) as im:
        assert im.format == "PNG" and im.mode.startswith("I;16")


def test_depth_big_endian_input_round_trips(tmp_path):
    depth = np.arange(12, dtype=">u2").reshape(3, 4) * 1000
    write_depth(tmp_path / "be.png", depth)
    np.testing.assert_array_equal(read_depth(tmp_path / "be.png"), depth.astype(np.uint16))


def test_rgb_round_trip(tmp_path):
    rng = np.random.default_rng(RNG_SEED)
    rgb = rng.integers(0, 256, (30, 40, 3), dtype=np.uint8)
    path = tmp_path / "c.png"
    write_rgb(path, rgb)
    back = read_rgb(path)
    assert back.dtype == np.uint8 and back.shape == (30, 40, 3)
    np.testing.assert_array_equal(back, rgb)


@pytest.mark.parametrize(
    "array",
    [
        np.zeros((4, 4), dtype=np.float32),
        np.zeros((4, 4), dtype=np.int32),
        np.zeros((4, 4), dtype=np.uint8),
        np.zeros((4, 4, 1), dtype=np.uint16),
    ],
)
def test_write_depth_refuses_non_uint16(tmp_path, array):
    with pytest.raises(ValueError):
        write_depth(tmp_path / "x.png", array)
    assert not list(tmp_path.iterdir())


def test_write_rgb_refuses_bad_arrays(tmp_path):
    with pytest.raises(ValueError):
        write_rgb(tmp_path / "x.png", np.zeros((4, 4), dtype=np.uint8))
    with pytest.raises(ValueError):
        write_rgb(tmp_path / "x.png", np.zeros((4, 4, 3), dtype=np.uint16))


def test_corrupt_png_names_file(tmp_path):
    path = tmp_path / "broken.png"
    path.write_bytes(np.random.default_rng(0).integers(0, 256, 500, dtype=np.uint8).tobytes())
    with pytest.raises(DataError, match="broken.png"):
        read_rgb(path)
    with pytest.raises(DataError, match="broken.png"):
        read_depth(path)


def test_truncated_png_names_file(tmp_path):
    good = tmp_path / "good.png"
    write_rgb(good, np.random.default_rng(0).integers(0, 256, (64, 64, 3), dtype=np.uint8))
    data = good.read_bytes()
    bad = tmp_path / "truncated.png"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataError, match="truncated.png"):
        read_rgb(bad)


def test_missing_image_names_file(tmp_path):
    with pytest.raises(DataError, match="nothere.png"):
        read_rgb(tmp_path / "nothere.png")


def test_8bit_depth_refused(tmp_path):
    path = tmp_path / "gray_depth.png"
    Image.fromarray(np.full((4, 5), 7, dtype=np.uint8)).save(path)
    with pytest.raises(DataError, match="gray_depth.png"):
        read_depth(path)


def test_colour_depth_refused(tmp_path):
    path = tmp_path / "colour_depth.png"
    write_rgb(path, np.zeros((4, 5, 3), dtype=np.uint8))
    with pytest.raises(DataError, match="colour_depth.png"):
        read_depth(path)


@pytest.mark.parametrize(
    ("name", "array"),
    [
        ("gray.png", np.zeros((4, 5), dtype=np.uint8)),
        ("rgba.png", np.zeros((4, 5, 4), dtype=np.uint8)),
        ("sixteen.png", np.zeros((4, 5), dtype=np.uint16)),
    ],
)
def test_non_rgb_refused(tmp_path, name, array):
    path = tmp_path / name
    Image.fromarray(array).save(path)
    with pytest.raises(DataError, match=name):
        read_rgb(path)


def test_16bit_colour_refused_as_rgb(tmp_path):
    cv2 = pytest.importorskip("cv2")
    path = tmp_path / "rgb48.png"
    assert cv2.imwrite(str(path), np.full((4, 5, 3), 40000, dtype=np.uint16))
    with pytest.raises(DataError, match="rgb48.png"):
        read_rgb(path)
    with pytest.raises(DataError, match="rgb48.png"):
        read_depth(path)


def test_read_frame_size_mismatch_names_both(tmp_path):
    rgb_path, depth_path = tmp_path / "s_1.png", tmp_path / "s_1_depth.png"
    write_rgb(rgb_path, np.zeros((4, 6, 3), dtype=np.uint8))
    write_depth(depth_path, np.zeros((4, 5), dtype=np.uint16))
    frame = FrameRef(sequence="s", index=1, rgb_path=rgb_path, depth_path=depth_path)
    with pytest.raises(DataError) as info:
        read_frame(frame)
    assert "s_1.png" in str(info.value) and "s_1_depth.png" in str(info.value)


def test_read_frame_returns_both(tmp_path):
    frames = _make_sequence(tmp_path, "desk", "desk_1", 1)
    rgb_path, depth_path = frame_paths(tmp_path, "desk", "desk_1", 1)
    rgb, depth = read_frame(FrameRef("desk_1", 1, rgb_path, depth_path))
    np.testing.assert_array_equal(rgb, frames[1][0])
    np.testing.assert_array_equal(depth, frames[1][1])


# ----------------------------------------------------------------------- layout


def test_frame_and_labels_paths(tmp_path):
    rgb, depth = frame_paths(tmp_path, "kitchen_small", "kitchen_small_1", 7)
    assert rgb == tmp_path / "kitchen_small" / "kitchen_small_1" / "kitchen_small_1_7.png"
    assert depth == tmp_path / "kitchen_small" / "kitchen_small_1" / "kitchen_small_1_7_depth.png"
    mat = labels_path(tmp_path, "kitchen_small", "kitchen_small_1")
    assert mat == tmp_path / "kitchen_small" / "kitchen_small_1.mat"


def test_index_numeric_frame_order(tmp_path):
    _make_sequence(tmp_path, "desk", "desk_1", 12)
    seqs = index_dataset(tmp_path)
    assert list(seqs) == ["desk_1"]
    seq = seqs["desk_1"]
    assert len(seq) == 12
    assert [f.index for f in seq.frames] == list(range(1, 13))
    assert seq.frames[9].rgb_path.name == "desk_1_10.png"
    assert seq.frames[9].depth_path.name == "desk_1_10_depth.png"
    assert all(f.sequence == "desk_1" for f in seq.frames)
    assert seq.labels_path is None
    assert seq.boxes() == [[] for _ in range(12)]


def test_index_warns_about_gaps_in_frame_numbering(tmp_path, caplog):
    _make_sequence(tmp_path, "desk", "desk_1", 9)
    for i in (3, 4, 5, 8):
        for path in frame_paths(tmp_path, "desk", "desk_1", i):
            path.unlink()
    _make_sequence(tmp_path, "table", "table_1", 3)
    with caplog.at_level("WARNING", logger="rliac.formats.frames"):
        index = index_dataset(tmp_path)
    assert [f.index for f in index["desk_1"].frames] == [1, 2, 6, 7, 9]
    assert index["desk_1"].missing == (3, 4, 5, 8)
    assert index["table_1"].missing == ()
    warnings = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert len(warnings) == 1
    assert "desk_1" in warnings[0] and "3-5, 8 of 1..9" in warnings[0]
    assert str(tmp_path / "desk" / "desk_1") in warnings[0]


def test_index_scene_with_underscores(tmp_path):
    _make_sequence(tmp_path, "kitchen_small", "kitchen_small_1", 2)
    _make_sequence(tmp_path, "table_small", "table_small_2", 1)
    _make_sequence(tmp_path, "table_small", "table_small_10", 1)
    _make_sequence(tmp_path, "background", "background_1", 1)
    write_boxes(labels_path(tmp_path, "kitchen_small", "kitchen_small_1"), [[], []])
    seqs = index_dataset(tmp_path)
    assert list(seqs) == ["background_1", "kitchen_small_1", "table_small_2", "table_small_10"]
    kitchen = seqs["kitchen_small_1"]
    assert kitchen.scene == "kitchen_small"
    assert kitchen.directory == tmp_path / "kitchen_small" / "kitchen_small_1"
    assert kitchen.labels_path == tmp_path / "kitchen_small" / "kitchen_small_1.mat"
    assert seqs["table_small_10"].scene == "table_small"
    assert seqs["background_1"].labels_path is None


def test_index_ignores_unrelated_files(tmp_path):
    _make_sequence(tmp_path, "desk", "desk_1", 2)
    seq_dir = tmp_path / "desk" / "desk_1"
    (seq_dir / "desk_1_1_mask.png").write_bytes(b"not an image")
    (seq_dir / "desk_1_3.jpg").write_bytes(b"x")
    (seq_dir / "notes.txt").write_text("hello")
    (seq_dir / "desk_2_1.png").write_bytes(b"x")  # another sequence's name
    (tmp_path / "desk" / "other").mkdir()
    (tmp_path / "README").write_text("x")
    seqs = index_dataset(tmp_path)
    assert list(seqs) == ["desk_1"]
    assert [f.index for f in seqs["desk_1"].frames] == [1, 2]


def test_index_missing_depth_names_file(tmp_path):
    _make_sequence(tmp_path, "desk", "desk_1", 3)
    frame_paths(tmp_path, "desk", "desk_1", 2)[1].unlink()
    with pytest.raises(DataError, match=r"desk_1_2\.png"):
        index_dataset(tmp_path)


def test_index_missing_rgb_names_file(tmp_path):
    _make_sequence(tmp_path, "desk", "desk_1", 3)
    frame_paths(tmp_path, "desk", "desk_1", 3)[0].unlink()
    with pytest.raises(DataError, match=r"desk_1_3_depth\.png"):
        index_dataset(tmp_path)


def test_index_missing_root(tmp_path):
    with pytest.raises(DataError, match="no_such_root"):
        index_dataset(tmp_path / "no_such_root")


def test_index_empty_root(tmp_path):
    (tmp_path / "desk" / "desk_1").mkdir(parents=True)
    with pytest.raises(DataError, match=re.escape(str(tmp_path))):
        index_dataset(tmp_path)


def test_index_duplicate_index(tmp_path):
    _make_sequence(tmp_path, "desk", "desk_1", 1)
    seq_dir = tmp_path / "desk" / "desk_1"
    (seq_dir / "desk_1_01.png").write_bytes((seq_dir / "desk_1_1.png").read_bytes())
    with pytest.raises(DataError, match="desk_1_0?1"):
        index_dataset(tmp_path)


# ----------------------------------------------------------------------- boxes


def test_boxes_round_trip_with_empty_and_single(tmp_path):
    boxes = [
        [Box("bowl", 1, 10, 20, 30, 40), Box("soda_can", 2, 100, 180, 5, 60)],
        [],
        [Box("coffee_mug", 3, 1, 480, 1, 640)],  # exactly one box -> single struct
        [],
    ]
    path = tmp_path / "desk_1.mat"
    write_boxes(path, boxes)
    assert read_boxes(path) == boxes
    # The file has the dataset's structure for MATLAB and squeeze_me readers.
    raw = scipy.io.loadmat(path)
    assert raw["bboxes"].shape == (1, 4)
    assert raw["bboxes"][0, 0].shape == (1, 2)
    assert raw["bboxes"][0, 1].shape == (0, 0)  # MATLAB []
    assert raw["bboxes"][0, 1].dtype.names is None
    assert set(raw["bboxes"][0, 0].dtype.names) == {
        "category",
        "instance",
        "top",
        "bottom",
        "left",
        "right",
    }
    assert raw["bboxes"][0, 0]["top"][0, 0].dtype == np.float64
    squeezed = scipy.io.loadmat(path, squeeze_me=True, struct_as_record=True)["bboxes"]
    assert squeezed[2].shape == ()  # single struct
    assert str(squeezed[2]["category"]) == "coffee_mug"


def test_boxes_one_frame_file(tmp_path):
    path = tmp_path / "one.mat"
    write_boxes(path, [[Box("cap", 4, 2, 3, 4, 5)]])
    assert read_boxes(path) == [[Box("cap", 4, 2, 3, 4, 5)]]
    write_boxes(path, [[]])
    assert read_boxes(path) == [[]]


def test_boxes_types(tmp_path):
    path = tmp_path / "t.mat"
    write_boxes(path, [[Box("cap", 4, 2, 3, 4, 5)]])
    (box,) = read_boxes(path)[0]
    assert type(box.instance) is int and type(box.top) is int and type(box.category) is str


def _savemat_real_structure(path, frames):
    """Write ``bboxes`` the way the dataset's MATLAB code does, independently of rliac."""
    cells = np.empty((1, len(frames)), dtype=object)
    dtype = [(f, object) for f in ("category", "instance", "top", "bottom", "left", "right")]
    for i, frame in enumerate(frames):
        if not frame:
            cells[0, i] = np.array([])
            continue
        struct = np.empty((1, len(frame)), dtype=dtype)
        for j, (cat, inst, top, bottom, left, right) in enumerate(frame):
            struct[0, j] = (cat, float(inst), float(top), float(bottom), float(left), float(right))
        cells[0, i] = struct
    scipy.io.savemat(path, {"bboxes": cells}, do_compression=True)


def test_read_boxes_on_savemat_file(tmp_path):
    path = tmp_path / "table_1.mat"
    _savemat_real_structure(
        path,
        [
            [("flashlight", 1, 200, 260, 300, 380)],
            [],
            [("cereal_box", 2, 5, 90, 400, 470), ("cap", 1, 100, 140, 20, 70)],
        ],
    )
    assert read_boxes(path) == [
        [Box("flashlight", 1, 200, 260, 300, 380)],
        [],
        [Box("cereal_box", 2, 5, 90, 400, 470), Box("cap", 1, 100, 140, 20, 70)],
    ]


def test_read_boxes_single_frame_savemat(tmp_path):
    path = tmp_path / "x_1.mat"
    _savemat_real_structure(path, [[("bowl", 2, 1, 2, 3, 4)]])
    assert read_boxes(path) == [[Box("bowl", 2, 1, 2, 3, 4)]]


def test_read_boxes_integer_typed_fields(tmp_path):
    path = tmp_path / "ints.mat"
    struct = np.empty(
        (1, 1),
        dtype=[(f, object) for f in ("category", "instance", "top", "bottom", "left", "right")],
    )
    struct[0, 0] = ("bowl", np.uint8(1), np.uint16(3), np.uint16(9), np.int32(2), np.int32(8))
    cells = np.empty((1, 1), dtype=object)
    cells[0, 0] = struct
    scipy.io.savemat(path, {"bboxes": cells})
    assert read_boxes(path) == [[Box("bowl", 1, 3, 9, 2, 8)]]


def test_sequence_boxes_with_labels(tmp_path):
    _make_sequence(tmp_path, "desk", "desk_1", 3)
    boxes = [[Box("bowl", 1, 1, 2, 1, 2)], [], [Box("cap", 1, 2, 4, 3, 5)]]
    write_boxes(labels_path(tmp_path, "desk", "desk_1"), boxes)
    assert index_dataset(tmp_path)["desk_1"].boxes() == boxes


def test_sequence_boxes_count_mismatch(tmp_path):
    _make_sequence(tmp_path, "desk", "desk_1", 3)
    write_boxes(labels_path(tmp_path, "desk", "desk_1"), [[], []])
    seq = index_dataset(tmp_path)["desk_1"]
    with pytest.raises(DataError, match=r"desk_1\.mat"):
        seq.boxes()


def test_read_boxes_malformed(tmp_path):
    garbage = tmp_path / "garbage.mat"
    garbage.write_bytes(b"\x00\x01not a mat file" * 20)
    with pytest.raises(DataError, match="garbage.mat"):
        read_boxes(garbage)

    novar = tmp_path / "novar.mat"
    scipy.io.savemat(novar, {"other": np.zeros(3)})
    with pytest.raises(DataError, match="novar.mat.*bboxes"):
        read_boxes(novar)

    nofield = tmp_path / "nofield.mat"
    cells = np.empty((1, 1), dtype=object)
    struct = np.empty((1, 1), dtype=[("category", object), ("top", object)])
    struct[0, 0] = ("bowl", 1.0)
    cells[0, 0] = struct
    scipy.io.savemat(nofield, {"bboxes": cells})
    with pytest.raises(DataError, match="nofield.mat.*bottom"):
        read_boxes(nofield)

    with pytest.raises(DataError, match="absent.mat"):
        read_boxes(tmp_path / "absent.mat")


def test_read_boxes_refuses_inverted_box(tmp_path):
    path = tmp_path / "inv.mat"
    _savemat_real_structure(path, [[("bowl", 1, 20, 10, 3, 4)]])
    with pytest.raises(DataError, match="inv.mat"):
        read_boxes(path)


def test_write_boxes_is_atomic_on_error(tmp_path):
    path = tmp_path / "labels.mat"
    write_boxes(path, [[Box("bowl", 1, 1, 2, 3, 4)]])
    before = path.read_bytes()
    with pytest.raises(TypeError):
        write_boxes(path, [["not a box"]])
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["labels.mat"]
