"""Depth segmentation and evaluation masks, against the synthetic building's exact masks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rliac.data.synthetic import (
    SyntheticSpec,
    build_sequence_scene,
    render_sequence,
    sequence_names,
)
from rliac.errors import ConfigError
from rliac.formats.cache import NOT_SALIENT, SALIENT, UNKNOWN
from rliac.formats.frames import Box, Intrinsics, index_dataset, read_frame
from rliac.formats.grid import nearest_indices
from rliac.formats.groundtruth import mask_path, read_mask
from rliac.perception.evaluation_masks import (
    QC_COLUMNS,
    accumulate,
    groundtruth_from_boxes,
    groundtruth_from_instance_mask,
    precision_recall,
    write_qc_table,
)
from rliac.perception.segmentation import (
    KIND_FLOOR,
    KIND_SUPPORT,
    SegmentationParams,
    output_shape,
    segment,
    segment_with_planes,
)

SPEC = SyntheticSpec(
    rooms=3, frames_per_room=6, corridor_sequences=1, frames_per_corridor=4, width=320, height=240
)


@pytest.fixture(scope="module")
def building(tmp_path_factory):
    """Every frame of a small synthetic building: sequence -> list of (depth, mask, boxes)."""
    root = tmp_path_factory.mktemp("building")
    for scene, sequence in sequence_names(SPEC):
        render_sequence(SPEC, scene, sequence, root / "data", root / "gt")
    out = {}
    for name, seq in index_dataset(root / "data").items():
        frames = []
        for fr, boxes in zip(seq.frames, seq.boxes(), strict=True):
            _, depth = read_frame(fr)
            mask = read_mask(mask_path(root / "gt", seq.scene, seq.name, fr.index))
            frames.append((depth, mask, boxes))
        out[name] = frames
    return out


@pytest.fixture(scope="module")
def results(building):
    """Sequence -> list of (predicted mask, exact ground truth) at the output resolution."""
    k = SPEC.intrinsics
    out = {}
    for name, frames in building.items():
        pairs = []
        for depth, mask, _ in frames:
            pred = segment(depth, k)
            pairs.append((pred, groundtruth_from_instance_mask(mask, pred.shape)))
        out[name] = pairs
    return out


def _rooms(results):
    return {n: v for n, v in results.items() if n.startswith("room")}


# --------------------------------------------------------------------------- synthetic building


def test_mask_shape_and_values(results):
    for pairs in results.values():
        for pred, _ in pairs:
            assert pred.shape == (240, 320) and pred.dtype == np.uint8
            assert set(np.unique(pred)) <= {NOT_SALIENT, UNKNOWN, SALIENT}


def test_rooms_high_salient_precision_partial_recall(results):
    """With the authors' object-size rule (the defaults), nothing of the rooms' furniture
    (office chairs, side tables, the wall display, cabinets) passes for an object."""
    assert SegmentationParams().max_diagonal_m == 0.85
    assert SegmentationParams().max_height_m is None
    rooms = _rooms(results)
    assert len(rooms) == 3
    for name, pairs in rooms.items():
        a = accumulate(precision_recall(p, t) for p, t in pairs)
        # measured precision 1.00, recall 0.53-0.85 (the segmentation is partial)
        assert a["salient_precision"] >= 0.9, (name, a)
        assert 0.1 < a["salient_recall"] < 0.97, (name, a)
        assert a["not_salient_precision"] >= 0.98, (name, a)
        assert 0.1 < a["not_salient_recall"] < 0.9, (name, a)
    every = accumulate(precision_recall(p, t) for v in rooms.values() for p, t in v)
    assert every["salient_precision"] >= 0.95
    assert every["unknown_fraction"] > 0.3  # much is left undecided


def test_corridor_has_no_salient_pixels(results):
    pairs = results["background_1"]
    salient = sum(int((p == SALIENT).sum()) for p, _ in pairs)
    total = sum(p.size for p, _ in pairs)
    assert salient <= 0.001 * total
    # the floor and the walls are found
    assert np.mean([(p == NOT_SALIENT).mean() for p, _ in pairs]) > 0.3


def test_pixels_without_depth_are_unknown(building, results):
    for name, frames in building.items():
        for (depth, _, _), (pred, _) in zip(frames, results[name], strict=True):
            h, w = pred.shape
            d = depth[
                nearest_indices(depth.shape[0], h)[:, None],
                nearest_indices(depth.shape[1], w)[None, :],
            ]
            assert (pred[d == 0] == UNKNOWN).all()
            assert (pred[d > 3500] == UNKNOWN).all()  # beyond max_depth_m


def test_screen_is_not_salient():
    # frames across room3's whole arc: the wall display faces the camera on part of it
    spec = SyntheticSpec(rooms=3, frames_per_room=180, width=320, height=240)
    seq = build_sequence_scene(spec, "room3", "room3_1")
    seen = 0
    for i in range(0, seq.n_frames, 30):
        fr = seq.render(i)
        pred = segment(fr.depth_mm, SPEC.intrinsics)
        screen = fr.screen  # same resolution as the mask here (320x240)
        seen += int(screen.sum())
        assert not (pred[screen] == SALIENT).any()
        assert (pred[screen] == UNKNOWN).all()
    assert seen > 1000, "the display's screen should be visible in room3"


def test_planes_found(building):
    depth, _, _ = building["room1_1"][0]
    res = segment_with_planes(depth, SPEC.intrinsics)
    kinds = [p.kind for p in res.planes]
    assert KIND_FLOOR in kinds and KIND_SUPPORT in kinds
    assert res.up is not None and abs(np.linalg.norm(res.up) - 1) < 1e-9
    assert res.up[1] < -0.6  # the camera's -y axis, tilted (looking down 20-50 degrees)
    for p in res.planes:
        assert abs(np.linalg.norm(p.normal) - 1) < 1e-9 and p.area_m2 > 0
    floor = next(p for p in res.planes if p.kind == KIND_FLOOR)
    table = next(p for p in res.planes if p.kind == KIND_SUPPORT)
    assert 1.1 < floor.offset < 1.55  # camera height 1.2-1.45 m (+- 4 cm wobble)
    assert 0.65 < floor.offset - table.offset < 0.85  # table height 0.72-0.77 m


def test_deterministic(building):
    k = SPEC.intrinsics
    for depth, _, _ in building["room2_1"][:3]:
        a = segment(depth, k, seed=3)
        b = segment(depth.copy(), k, seed=3)
        assert a.tobytes() == b.tobytes()
    # another seed samples other hypotheses but finds the same objects and supports (a
    # wall at the depth limit, 3.3-3.5 m away, may be found by one seed only)
    c = segment(depth, k, seed=4)
    assert ((a == SALIENT) == (c == SALIENT)).mean() > 0.99
    assert (a == c).mean() > 0.85


# --------------------------------------------------------------------------- hand-made scene


def _table_with_box(width=320, height=240, box=True, tall=0.1, wide=0.1, below=0.5):
    """Depth (mm) of a horizontal plane ``below`` m below a camera pitched 30 degrees
    down, with a box ``wide`` m across, 10 cm deep and ``tall`` m high standing on it 1 m
    ahead; also the box's pixel mask."""
    k = Intrinsics.rgbd_scenes().scaled(width, height)
    u, v = np.meshgrid(np.arange(width), np.arange(height))
    ray_c = np.stack([(u - k.cx) / k.fx, (v - k.cy) / k.fy, np.ones_like(u, float)], -1)
    pitch = math.radians(30)
    # world: x right, y up, z forward (horizontal); camera y down, z forward, pitched down
    rot = np.array(
        [
            [1.0, 0, 0],
            [0, -math.cos(pitch), -math.sin(pitch)],
            [0, -math.sin(pitch), math.cos(pitch)],
        ]
    )  # world_from_camera
    ray_w = ray_c @ rot.T
    t_plane = np.where(ray_w[..., 1] < -1e-9, -below / np.minimum(ray_w[..., 1], -1e-9), np.inf)
    t = t_plane.copy()
    on_box = np.zeros((height, width), bool)
    if box:
        lo = np.array([-wide / 2, -below, 0.95])
        hi = np.array([wide / 2, -below + tall, 1.05])
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (lo - 0) / ray_w
            t2 = (hi - 0) / ray_w
        tmin = np.nanmax(np.minimum(t1, t2), axis=-1)
        tmax = np.nanmin(np.maximum(t1, t2), axis=-1)
        hit = (tmax >= tmin) & (tmin > 0) & (tmin < t)
        t = np.where(hit, tmin, t)
        on_box = hit
    z = t * ray_c[..., 2]
    depth = np.where(np.isfinite(z), np.round(z * 1000), 0)
    depth = np.clip(depth, 0, 65535).astype(np.uint16)
    return depth, on_box, k


def test_hand_made_box_on_plane():
    depth, on_box, k = _table_with_box()
    assert on_box.sum() > 200
    res = segment_with_planes(depth, k, SegmentationParams(output_width=320))
    pred = res.mask
    assert pred.shape == (240, 320)
    assert [p.kind for p in res.planes][:1] == [KIND_SUPPORT]
    assert abs(res.planes[0].offset - 0.5) < 0.01
    box_px = on_box
    assert (pred[box_px] == SALIENT).mean() > 0.6
    assert not (pred[~box_px] == SALIENT).any()
    plane_px = ~box_px & (depth > 0) & (depth <= 3500)
    assert (pred[plane_px] == NOT_SALIENT).mean() > 0.9
    # without the box nothing is salient
    empty, _, _ = _table_with_box(box=False)
    assert not (segment(empty, k) == SALIENT).any()


def test_tall_objects_are_salient_by_default():
    """The authors' rule sets no height limit: a 10 x 10 x 45 cm box standing on the
    table (diagonal 0.47 m) is an object, unless ``max_height_m`` is set below 0.45 m."""
    depth, on_box, k = _table_with_box(tall=0.45, below=0.75)
    assert on_box.sum() > 400
    pred = segment(depth, k, SegmentationParams(output_width=320))
    assert (pred[on_box] == SALIENT).mean() > 0.6
    strict = SegmentationParams(output_width=320, max_diagonal_m=0.6, max_height_m=0.38)
    assert not (segment(depth, k, strict) == SALIENT).any()
    # a box lying across the table, 0.9 m long (beyond the authors' 0.85 m), is none
    long_depth, long_box, _ = _table_with_box(wide=0.9)
    assert long_box.sum() > 1000
    assert not (segment(long_depth, k)[long_box] == SALIENT).any()
    assert (
        segment(long_depth, k, SegmentationParams(max_diagonal_m=1.0))[long_box] == SALIENT
    ).mean() > 0.5


def test_floor_objects_need_floor_supports_objects():
    depth, on_box, k = _table_with_box()
    far = np.minimum(depth.astype(np.float64) * 2, 65535).astype(np.uint16)  # 1 m below
    res = segment_with_planes(far, k)
    assert res.planes[0].kind == KIND_FLOOR
    assert not (res.mask == SALIENT).any()
    params = SegmentationParams(floor_supports_objects=True, max_depth_m=3.5)
    assert (segment(far, k, params)[on_box] == SALIENT).mean() > 0.5


# --------------------------------------------------------------------------- bad inputs


def test_bad_inputs_are_refused_clearly():
    k = SPEC.intrinsics
    good = np.full((240, 320), 1500, np.uint16)
    with pytest.raises(ValueError, match="uint16"):
        segment(good.astype(np.float32), k)
    with pytest.raises(ValueError, match="uint16"):
        segment(good.astype(np.uint8), k)
    with pytest.raises(ValueError, match="2-D"):
        segment(np.zeros((240, 320, 3), np.uint16), k)
    with pytest.raises(ValueError, match="320x240 images but depth_mm is 640x480"):
        segment(np.zeros((480, 640), np.uint16), k)
    with pytest.raises(ValueError, match="numpy array"):
        segment(good.tolist(), k)
    with pytest.raises(ValueError, match="Intrinsics"):
        segment(good, {"fx": 1})


def test_all_zero_depth_is_all_unknown():
    k = Intrinsics.rgbd_scenes()
    res = segment_with_planes(np.zeros((480, 640), np.uint16), k)
    assert res.mask.shape == (240, 320)
    assert (res.mask == UNKNOWN).all()
    assert res.planes == [] and res.up is None
    # a constant, far depth (beyond max_depth_m) too
    assert (segment(np.full((480, 640), 5000, np.uint16), k) == UNKNOWN).all()


def test_resolutions():
    depth, on_box, k = _table_with_box(640, 480)
    assert output_shape(480, 640) == (240, 320)
    for width in (160, 320, 640):
        params = SegmentationParams(output_width=width)
        pred = segment(depth, k, params)
        assert pred.shape == (width * 3 // 4, width)
        rows = nearest_indices(480, pred.shape[0])
        cols = nearest_indices(640, pred.shape[1])
        box = on_box[rows[:, None], cols[None, :]]
        assert (pred[box] == SALIENT).mean() > 0.5
        assert not (pred[~box] == SALIENT).any()
    full = segment(depth, k, SegmentationParams(processing_width=640))
    assert (full[on_box[1::2, 1::2]] == SALIENT).mean() > 0.5


def test_nearest_indices_pixel_centres():
    assert nearest_indices(640, 320).tolist() == list(range(1, 640, 2))
    assert nearest_indices(4, 4).tolist() == [0, 1, 2, 3]
    assert nearest_indices(3, 2).tolist() == [0, 2]
    assert nearest_indices(2, 4).tolist() == [0, 0, 1, 1]


# --------------------------------------------------------------------------- parameters


def test_params_from_config():
    p = SegmentationParams.from_config({"max_depth_m": 3.0, "processing_width": 120.0})
    assert p.max_depth_m == 3.0 and p.processing_width == 120
    assert SegmentationParams.from_config(None) == SegmentationParams()
    assert SegmentationParams.from_config(p.to_dict()) == p
    # the fixed fields (not configuration keys) pass through, checked by the class
    fixed = SegmentationParams.fixed_fields()
    assert "output_width" in fixed and "max_depth_m" not in fixed
    assert SegmentationParams.from_config({"output_width": 160.0}).output_width == 160
    with pytest.raises(ConfigError, match=r"^segmentation\.jump_slope: must be finite and >= 0"):
        SegmentationParams.from_config({"jump_slope": -1.0})
    with pytest.raises(ConfigError, match=r"^config: unknown key 'segmentation\.max_dept' \("):
        SegmentationParams.from_config({"max_dept": 3.0})
    with pytest.raises(ConfigError, match=r"segmentation\.ransac_iterations"):
        SegmentationParams.from_config({"ransac_iterations": "many"})
    with pytest.raises(ConfigError, match=r"segmentation\.floor_supports_objects"):
        SegmentationParams.from_config({"floor_supports_objects": 1})
    with pytest.raises(ConfigError, match=r"segmentation\.min_depth_m"):
        SegmentationParams.from_config({"min_depth_m": 4.0})
    with pytest.raises(ConfigError, match=r"segmentation\.normal_angle_deg"):
        SegmentationParams.from_config({"normal_angle_deg": -1})
    with pytest.raises(ConfigError, match="^config: invalid value for 'segmentation': expected"):
        SegmentationParams.from_config([1, 2])
    # max_height_m: a positive number, or None for no limit (the default)
    assert SegmentationParams.from_config({"max_height_m": None}).max_height_m is None
    assert SegmentationParams.from_config({"max_height_m": 0.38}).max_height_m == 0.38
    with pytest.raises(ConfigError, match=r"'segmentation\.max_height_m': 0 is less than or equal"):
        SegmentationParams.from_config({"max_height_m": 0})
    with pytest.raises(ConfigError, match=r"'segmentation\.max_height_m': 'tall' is not of type"):
        SegmentationParams.from_config({"max_height_m": "tall"})
    with pytest.raises(ConfigError, match=r"'segmentation\.max_diagonal_m': None is not of type"):
        SegmentationParams.from_config({"max_diagonal_m": None})


# --------------------------------------------------------------------------- evaluation masks


def test_groundtruth_from_instance_mask():
    m = np.zeros((4, 6), np.uint8)
    m[1, 1] = 3
    m[2:, 4:] = 1
    gt = groundtruth_from_instance_mask(m, (2, 3))
    # output pixel (i, j) reads input (2i + 1, 2j + 1)
    assert gt.tolist() == [[255, 0, 0], [0, 0, 255]]
    assert gt.dtype == np.uint8
    same = groundtruth_from_instance_mask(m, (4, 6))
    assert ((same == SALIENT) == (m > 0)).all()
    with pytest.raises(ValueError, match="uint8"):
        groundtruth_from_instance_mask(m.astype(np.int32), (2, 3))
    with pytest.raises(ValueError, match="out_shape"):
        groundtruth_from_instance_mask(m, (0, 3))


def test_groundtruth_from_boxes_matches_exact_masks(building):
    k = SPEC.intrinsics
    stats = []
    n_boxes = 0
    for name, frames in building.items():
        if not name.startswith("room"):
            assert all(not b for _, _, b in frames)
            continue
        for depth, mask, boxes in frames:
            n_boxes += len(boxes)
            shape = output_shape(*depth.shape)
            approx = groundtruth_from_boxes(depth, boxes, k, None, shape)
            assert set(np.unique(approx)) <= {NOT_SALIENT, UNKNOWN, SALIENT}
            exact = groundtruth_from_instance_mask(mask, shape)
            stats.append(precision_recall(approx, exact))
    assert n_boxes > 20
    a = accumulate(stats)
    assert a["salient_precision"] >= 0.97  # measured 1.00
    assert a["salient_recall"] >= 0.7  # measured 0.88-0.93
    assert a["not_salient_precision"] >= 0.99
    assert a["unknown_fraction"] < 0.1


def test_groundtruth_from_boxes_hand_made():
    depth, on_box, k = _table_with_box()
    rows, cols = np.nonzero(on_box)
    box = Box(
        "cereal_box",
        1,
        int(rows.min()) + 1,
        int(rows.max()) + 1,
        int(cols.min()) + 1,
        int(cols.max()) + 1,
    )
    gt = groundtruth_from_boxes(depth, [box], k, SegmentationParams(), (240, 320))
    assert (gt[on_box] == SALIENT).mean() > 0.8
    outside = np.ones_like(on_box)
    outside[box.top - 1 : box.bottom, box.left - 1 : box.right] = False
    assert (gt[outside] == NOT_SALIENT).all()
    assert not (gt[~on_box] == SALIENT).any()
    # no box: everything is not salient; a box without depth is unknown
    assert (groundtruth_from_boxes(depth, [], k, None, (240, 320)) == NOT_SALIENT).all()
    blank = np.zeros_like(depth)
    gt = groundtruth_from_boxes(blank, [box], k, None, (240, 320))
    assert (gt[box.top - 1 : box.bottom, box.left - 1 : box.right] == UNKNOWN).all()


def test_precision_recall_hand_made():
    pred = np.array([[255, 255, 128, 0], [0, 0, 128, 255]], np.uint8)
    truth = np.array([[255, 0, 255, 0], [0, 255, 0, 128]], np.uint8)
    s = precision_recall(pred, truth)
    # evaluated: 7 pixels; salient truth at (0,0), (0,2), (1,1); predicted salient (0,0), (0,1)
    assert s["evaluated"] == 7
    assert s["salient_precision"] == 0.5
    assert s["salient_recall"] == pytest.approx(1 / 3)
    # not salient: predicted (0,3), (1,0), (1,1) -> correct (0,3), (1,0); truth 4 pixels
    assert s["not_salient_precision"] == pytest.approx(2 / 3)
    assert s["not_salient_recall"] == 0.5
    assert s["unknown_fraction"] == pytest.approx(2 / 7)
    empty = precision_recall(np.full((2, 2), 128, np.uint8), np.zeros((2, 2), np.uint8))
    assert math.isnan(empty["salient_precision"]) and math.isnan(empty["salient_recall"])
    assert empty["not_salient_recall"] == 0.0
    both = accumulate([s, s])
    assert both["salient_precision"] == 0.5 and both["evaluated"] == 14
    with pytest.raises(ValueError, match="same shape"):
        precision_recall(pred, truth[:, :3])
    with pytest.raises(ValueError, match="values other than"):
        precision_recall(pred, truth + 1)


def test_write_qc_table(tmp_path):
    rows = [
        {
            "sequence": "room1_1",
            "frames": 6,
            "salient_precision": 0.98765,
            "salient_recall": math.nan,
            "extra": "x",
        },
        {"sequence": "background_1", "frames": 4, "salient_precision": math.nan},
    ]
    path = tmp_path / "qc" / "segmentation.tsv"
    write_qc_table(rows, path)
    lines = path.read_text().splitlines()
    assert lines[0].split("\t") == [
        "sequence",
        "frames",
        "salient_precision",
        "salient_recall",
        "extra",
    ]
    assert lines[1].split("\t") == ["room1_1", "6", "0.9877", "nan", "x"]
    assert lines[2].split("\t") == ["background_1", "4", "nan", "", ""]
    assert set(QC_COLUMNS) >= {"sequence", "salient_precision", "not_salient_recall"}
    with pytest.raises(ValueError, match="tab"):
        write_qc_table([{"sequence": "a\tb"}], tmp_path / "bad.tsv")
