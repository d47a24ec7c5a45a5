"""The synthetic building: layout, formats, ground truth, sensor model, determinism."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from rliac.data import synthetic as syn
from rliac.data.synthetic import SyntheticSpec
from rliac.data.synthetic.camera_path import CAMERA_ABOVE_TABLE_M
from rliac.data.synthetic.objects import CATEGORIES, OBJECTS_PER_ROOM
from rliac.data.synthetic.sensor import (
    DISPARITY_STEP_PER_M,
    DISTORTION_PER_M,
    MIN_DEPTH_M,
    depth_sigma_m,
)
from rliac.errors import ConfigError
from rliac.formats.frames import index_dataset, read_frame
from rliac.formats.groundtruth import info_path, mask_path, poses_path, read_info, read_mask
from rliac.formats.trajectory import read_tum

TINY = SyntheticSpec(
    seed=0,
    rooms=2,
    frames_per_room=8,
    corridor_sequences=1,
    frames_per_corridor=6,
    width=160,
    height=120,
)


@pytest.fixture(scope="module")
def building(tmp_path_factory):
    root = tmp_path_factory.mktemp("synthetic")
    ds, gt = root / "dataset", root / "groundtruth"
    syn.render_building(TINY, ds, gt)
    return ds, gt


def _bbox(mask: np.ndarray, k: int) -> tuple[int, int, int, int]:
    rows, cols = np.nonzero(mask == k)
    return rows.min() + 1, rows.max() + 1, cols.min() + 1, cols.max() + 1


def test_sequence_names():
    assert syn.sequence_names(TINY) == [
        ("room1", "room1_1"),
        ("room2", "room2_1"),
        ("background", "background_1"),
    ]
    spec = dataclasses.replace(TINY, rooms=3, corridor_sequences=0)
    assert [q for _, q in syn.sequence_names(spec)] == ["room1_1", "room2_1", "room3_1"]


def test_layout_sizes_and_depth(building):
    ds, _ = building
    seqs = index_dataset(ds)
    assert set(seqs) == {"room1_1", "room2_1", "background_1"}
    assert len(seqs["room1_1"]) == 8 and len(seqs["background_1"]) == 6
    assert seqs["room1_1"].labels_path is not None
    assert seqs["background_1"].labels_path is None
    n_zero = 0
    for seq in seqs.values():
        for fr in seq.frames:
            rgb, depth_mm = read_frame(fr)
            assert rgb.shape == (120, 160, 3) and rgb.dtype == np.uint8
            assert depth_mm.shape == (120, 160) and depth_mm.dtype == np.uint16
            valid = depth_mm[depth_mm > 0]
            assert valid.size > 0.3 * depth_mm.size
            assert valid.max() <= TINY.max_depth_m * 1000
            assert valid.min() >= MIN_DEPTH_M * 1000 - 5
            n_zero += int((depth_mm == 0).sum())
            assert rgb.std() > 10  # not a flat image
    assert n_zero > 0


def test_boxes_match_masks(building):
    ds, gt = building
    seqs = index_dataset(ds)
    min_px = syn.min_box_pixels(TINY.width, TINY.height)
    n_boxes = 0
    for name in ("room1_1", "room2_1"):
        seq = seqs[name]
        info = read_info(info_path(gt, seq.scene, name))
        objects = {o["instance"]: o for o in info["objects"]}
        assert OBJECTS_PER_ROOM[0] <= len(objects) <= OBJECTS_PER_ROOM[1]
        assert {o["category"] for o in objects.values()} <= set(CATEGORIES)
        for fr, boxes in zip(seq.frames, seq.boxes(), strict=True):
            mask = read_mask(mask_path(gt, seq.scene, name, fr.index))
            assert mask.shape == (120, 160)
            assert set(np.unique(mask).tolist()) <= {0, *objects}
            counts = np.bincount(mask.ravel(), minlength=256)
            expected = {k for k in objects if counts[k] >= min_px}
            assert {b.instance for b in boxes} == expected
            for b in boxes:
                assert b.category == objects[b.instance]["category"]
                assert (b.top, b.bottom, b.left, b.right) == _bbox(mask, b.instance)
            n_boxes += len(boxes)
    assert n_boxes > 0
    corridor = seqs["background_1"]
    assert all(b == [] for b in corridor.boxes())
    for fr in corridor.frames:
        assert not read_mask(mask_path(gt, "background", "background_1", fr.index)).any()


def test_poses_are_smooth_and_gravity_aligned(building):
    _, gt = building
    for scene, seq in syn.sequence_names(TINY):
        t_s, poses = read_tum(poses_path(gt, scene, seq))
        n = TINY.frames_per_room if scene != "background" else TINY.frames_per_corridor
        assert len(poses) == n
        np.testing.assert_allclose(t_s, np.arange(n) / TINY.fps)
        np.testing.assert_allclose(poses[0], np.eye(4), atol=1e-12)
        rel = np.einsum("nji,njk->nik", poses[:-1], poses[1:])  # R_i^T R_{i+1}
        step_m = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
        angle_deg = np.degrees(
            np.arccos(np.clip((np.trace(rel[:, :3, :3], axis1=1, axis2=2) - 1) / 2, -1, 1))
        )
        assert step_m.max() < 0.1 and step_m.min() > 0.005
        assert angle_deg.max() < 4.0
        info = read_info(info_path(gt, scene, seq))
        world = np.array(info["world_from_first_camera"])
        in_room = world @ poses
        down = in_room[:, :3, 1]  # camera y axis in the z-up room frame
        assert (down @ [0, 0, -1] > np.cos(np.radians(50))).all()  # looking down at most 50
        # 0.45-0.7 m above a table of 0.72-0.77 m, +- 4 cm of wobble
        lo, hi = 0.72 + CAMERA_ABOVE_TABLE_M[0] - 0.05, 0.77 + CAMERA_ABOVE_TABLE_M[1] + 0.05
        assert lo <= in_room[:, 2, 3].min() and in_room[:, 2, 3].max() <= hi
        if scene != "background":
            above = in_room[:, 2, 3].mean() - info["table"]["centre_m"][2]
            assert CAMERA_ABOVE_TABLE_M[0] - 0.01 < above < CAMERA_ABOVE_TABLE_M[1] + 0.01
        assert info["camera_height_m"] == pytest.approx(in_room[:, 2, 3].mean(), abs=1e-6)


def test_info_difficulty_and_intrinsics(building):
    _, gt = building
    d = [read_info(info_path(gt, f"room{r}", f"room{r}_1"))["difficulty"] for r in (1, 2)]
    assert d == [0.0, 1.0]
    info = read_info(info_path(gt, "background", "background_1"))
    assert info["kind"] == "corridor" and info["objects"] == []
    assert info["intrinsics"] == TINY.intrinsics.to_dict()
    assert syn.room_difficulty(1, 1) == 0.5


def test_depth_agrees_with_geometry_and_screen_has_none():
    # the whole arc (the wall display faces the camera on part of it)
    seq = syn.build_sequence_scene(
        dataclasses.replace(TINY, frames_per_room=180), "room1", "room1_1"
    )
    errors, screen_px = [], 0
    for i in range(0, 180, 12):
        fr = seq.render(i)
        near = (fr.depth_mm > 0) & (fr.z_true_m < 1.5)
        z = fr.z_true_m[near].astype(np.float64)
        # the sensor model's standard deviation: noise, distortion and quantisation
        step = DISPARITY_STEP_PER_M * z * z
        sigma = np.sqrt(depth_sigma_m(z) ** 2 + (DISTORTION_PER_M * z * z) ** 2 + step**2 / 12)
        errors.append((fr.depth_mm[near] / 1000.0 - z) / sigma)
        screen_px += int(fr.screen.sum())
        assert not fr.depth_mm[fr.screen].any()
        assert not fr.mask[fr.screen].any()  # the screen is not a ground-truth object
        # the mask is exact even where depth is missing
        assert (fr.mask > 0).sum() > (fr.mask[fr.depth_mm > 0] > 0).sum()
    err = np.concatenate(errors)
    assert err.size > 1000
    # errors in units of the model's standard deviation: unbiased, about 1, no outliers
    assert abs(np.median(err)) < 0.3
    assert 0.6 < 1.4826 * np.median(np.abs(err - np.median(err))) < 1.4
    assert np.percentile(np.abs(err), 99) < 4.0
    assert screen_px > 0


def test_depth_noise_grows_with_distance():
    seq = syn.build_sequence_scene(
        dataclasses.replace(TINY, frames_per_room=20), "room2", "room2_1"
    )
    near, far = [], []
    for i in range(0, 20, 2):
        fr = seq.render(i)
        ok = fr.depth_mm > 0
        err = fr.depth_mm / 1000.0 - fr.z_true_m
        near.append(err[ok & (fr.z_true_m < 1.2)])
        far.append(err[ok & (fr.z_true_m > 2.8)])
    assert np.std(np.concatenate(far)) > 2 * np.std(np.concatenate(near))


def test_render_frame_matches_files(building):
    ds, gt = building
    rgb, depth_mm, mask = syn.render_frame(TINY, "room2", "room2_1", 3)
    fr = index_dataset(ds)["room2_1"].frames[2]
    rgb_f, depth_f = read_frame(fr)
    np.testing.assert_array_equal(rgb, rgb_f)
    np.testing.assert_array_equal(depth_mm, depth_f)
    np.testing.assert_array_equal(mask, read_mask(mask_path(gt, "room2", "room2_1", 3)))


def _files(root):
    return {p.relative_to(root): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_deterministic_and_seed_dependent(tmp_path, building):
    ds, gt = building
    # the same sequence alone, in another folder: byte-identical files
    syn.render_sequence(TINY, "room2", "room2_1", tmp_path / "a", tmp_path / "ga")
    a, ref = _files(tmp_path / "a"), _files(ds / "room2")
    assert {p.relative_to("room2") for p in a} == set(ref)
    for rel, data in a.items():
        other = ref[rel.relative_to("room2")]
        if rel.suffix == ".mat":  # SciPy writes the creation time into the text header
            assert data[128:] == other[128:]
        else:
            assert data == other, rel
    ga = _files(tmp_path / "ga")
    gref = {p: d for p, d in _files(gt).items() if p.parts[0] == "room2"}
    assert ga == gref
    # another seed: another room
    other = dataclasses.replace(TINY, seed=1)
    rgb0, _, _ = syn.render_frame(TINY, "room1", "room1_1", 1)
    rgb1, _, _ = syn.render_frame(other, "room1", "room1_1", 1)
    assert np.abs(rgb0.astype(int) - rgb1).mean() > 5


def _colour_purity(rgbs, masks, bins=8):
    """Mean over object pixels of P(object | quantised colour): 1 = colours unique to objects."""
    rgb = np.concatenate([r.reshape(-1, 3) for r in rgbs]).astype(int) * bins // 256
    m = np.concatenate([k.ravel() for k in masks]) > 0
    code = (rgb[:, 0] * bins + rgb[:, 1]) * bins + rgb[:, 2]
    n_obj = np.bincount(code[m], minlength=bins**3).astype(float)
    n_bg = np.bincount(code[~m], minlength=bins**3).astype(float)
    return float((n_obj**2 / np.maximum(n_obj + n_bg, 1)).sum() / n_obj.sum())


def test_rooms_differ_in_colour_difficulty():
    """Objects stand out less, in colour and in saturation, in harder rooms."""
    import cv2

    spec = dataclasses.replace(TINY, rooms=3, frames_per_room=40)
    purity, contrast = [], []
    for r in (1, 2, 3):
        seq = syn.build_sequence_scene(spec, f"room{r}", f"room{r}_1")
        frames = [seq.render(i) for i in range(0, 40, 5)]
        purity.append(_colour_purity([f.rgb for f in frames], [f.mask for f in frames]))
        sat = [cv2.cvtColor(f.rgb, cv2.COLOR_RGB2HSV)[..., 1] / 255.0 for f in frames]
        obj = np.mean([s_[f.mask > 0].mean() for s_, f in zip(sat, frames, strict=True)])
        bg = np.mean([s_[f.mask == 0].mean() for s_, f in zip(sat, frames, strict=True)])
        contrast.append(obj - bg)
    # measured: purity 0.91, 0.91, 0.79; saturation contrast 0.61, 0.52, 0.09
    assert purity[2] < min(purity[:2]) - 0.05
    assert contrast[0] > contrast[1] + 0.05 > contrast[2] + 0.1


def test_object_hues_keep_their_margin_from_the_room_palette():
    """Object colours never share a hue with the room's palette (every room stays
    learnable); from the easiest to the hardest room the palette has more hues, the
    objects more hues and the margin shrinks; it is at most 0.45 of the palette's widest
    hue gap (evenly spread palettes)."""
    import colorsys

    from rliac.data.synthetic.materials import (
        OBJECT_HUES,
        PALETTE_HUES,
        free_hue,
        hue_distance,
        room_style,
    )
    from rliac.data.synthetic.materials import object_hue_margin as margin

    assert margin(0.0) > margin(1.0) > 0
    for d, k in ((0.0, 0), (1.0, 1)):
        n_palette, n_objects = PALETTE_HUES[k], OBJECT_HUES[k]
        rng = np.random.default_rng(7)
        style = room_style(rng, d)
        assert (len(style.hues), len(style.object_hues)) == (n_palette, n_objects)
        hues = [colorsys.rgb_to_hsv(*style.object_colour(rng))[0] for _ in range(200)]
        assert len(np.unique(np.round(hues, 6))) == n_objects
        gaps = [hue_distance(h, style.hues).min() for h in hues]
        widest = np.diff(np.sort(np.append(style.hues, style.hues.min() + 1))).max()
        assert min(gaps) >= min(margin(d), 0.45 * widest) - 1e-6
    rng = np.random.default_rng(0)
    even = np.arange(5) / 5  # gaps of 0.2: a margin of 0.12 cannot be kept
    free = np.array([free_hue(rng, even, 0.12) for _ in range(500)])
    assert min(hue_distance(h, even).min() for h in free) >= 0.09 - 1e-9
    assert np.histogram(free, bins=5, range=(0, 1))[0].min() > 50  # every gap is used


def test_failure_leaves_no_partial_sequence(tmp_path, monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(syn.building, "write_boxes", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        syn.render_sequence(TINY, "room1", "room1_1", tmp_path / "ds", tmp_path / "gt")
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


def test_spec_validation():
    assert SyntheticSpec.from_config({}) == SyntheticSpec()
    spec = SyntheticSpec.from_config({"rooms": 3, "width": 320, "height": 240, "fps": 10})
    assert (spec.rooms, spec.intrinsics.width, spec.intrinsics.fx) == (3, 320, 285.15)
    with pytest.raises(ConfigError, match="rooms"):
        SyntheticSpec(rooms=0)
    with pytest.raises(ConfigError, match=r"^config: unknown key 'synthetic\.roomz' \(allowed"):
        SyntheticSpec.from_config({"roomz": 3})
    with pytest.raises(ConfigError, match="frames_per_room"):
        SyntheticSpec.from_config({"frames_per_room": 2.5})
    with pytest.raises(ConfigError, match="max_depth_m"):
        SyntheticSpec.from_config({"max_depth_m": 0.2})
    with pytest.raises(ConfigError, match="rooms"):
        SyntheticSpec.from_config({"rooms": True})
    with pytest.raises(ValueError, match="not a sequence"):
        syn.build_sequence_scene(TINY, "room3", "room3_1")


def test_info_is_json_with_objects(building):
    _, gt = building
    info = json.loads(info_path(gt, "room1", "room1_1").read_text())
    for o in info["objects"]:
        assert set(o) >= {"instance", "category", "colour_rgb", "size_m", "position_m"}
        assert all(0.02 < s < 0.4 for s in o["size_m"][:2])


def test_same_files_in_another_process(tmp_path):
    import hashlib
    import subprocess
    import sys

    code = (
        "import hashlib, sys\n"
        "from rliac.data.synthetic import SyntheticSpec, render_frame\n"
        f"spec = SyntheticSpec(**{dataclasses.asdict(TINY)!r})\n"
        "rgb, depth, mask = render_frame(spec, 'room2', 'room2_1', 5)\n"
        "print(hashlib.sha256(rgb.tobytes() + depth.tobytes() + mask.tobytes()).hexdigest())\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={"PYTHONHASHSEED": "123", "PATH": ""},
    ).stdout.strip()
    rgb, depth, mask = syn.render_frame(TINY, "room2", "room2_1", 5)
    assert out == hashlib.sha256(rgb.tobytes() + depth.tobytes() + mask.tobytes()).hexdigest()


# Statistics of the real RGB-D Scenes frames 1-40 of meeting_small_1 (the sample in
# ../shared/data/rgbd-scenes-v1-sample), measured by benchmarks/bench_realism.py: the
# mean over frames of the median depth (m), of the share of pixels with depth, of the
# share the depth segmentation labels salient, and the share of object pixels (estimated:
# pixels standing on a support, over that estimate's recall on synthetic frames).
REAL_MEETING_SMALL_1 = {
    "median_depth_m": 1.54,
    "with_depth": 0.924,
    "salient_segmentation": 0.061,
    "salient_exact": 0.089,
}


def test_frames_are_like_real_frames():
    """The building is calibrated on real frames: each statistic of 4 frames spread over
    each room of a 3-room building at 640x480 is within +-30 % of the real sample's."""
    from rliac.perception.evaluation_masks import groundtruth_from_instance_mask
    from rliac.perception.segmentation import segment

    spec = SyntheticSpec(rooms=3, frames_per_room=180, corridor_sequences=0)
    stats = []
    for r in (1, 2, 3):
        seq = syn.build_sequence_scene(spec, f"room{r}", f"room{r}_1")
        for i in (0, 60, 120, 179):
            fr = seq.render(i)
            seg = segment(fr.depth_mm, spec.intrinsics)
            exact = groundtruth_from_instance_mask(fr.mask, seg.shape)
            stats.append(
                {
                    "median_depth_m": np.median(fr.depth_mm[fr.depth_mm > 0]) / 1000,
                    "with_depth": (fr.depth_mm > 0).mean(),
                    "salient_segmentation": (seg == 255).mean(),
                    "salient_exact": (exact == 255).mean(),
                }
            )
    for key, real in REAL_MEETING_SMALL_1.items():
        synthetic = np.mean([s[key] for s in stats])
        assert abs(synthetic / real - 1) <= 0.3, (key, synthetic, real)
