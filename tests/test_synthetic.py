"""The synthetic building: layout, formats, ground truth, sensor model, determinism."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from rliac.data import synthetic as syn
from rliac.data.synthetic import SyntheticSpec
from rliac.data.synthetic_scene import CATEGORIES, MIN_DEPTH_M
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
        assert 4 <= len(objects) <= 8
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
        assert (down @ [0, 0, -1] > np.cos(np.radians(35))).all()
        assert 0.9 <= in_room[:, 2, 3].min() and in_room[:, 2, 3].max() <= 1.25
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
    # the whole arc (the monitor faces the camera on part of it)
    seq = syn.build_sequence_scene(
        dataclasses.replace(TINY, frames_per_room=180), "room1", "room1_1"
    )
    errors, screen_px = [], 0
    for i in range(0, 180, 12):
        fr = seq.render(i)
        near = (fr.depth_mm > 0) & (fr.z_true_m < 1.5)
        errors.append(np.abs(fr.depth_mm[near] / 1000.0 - fr.z_true_m[near]))
        screen_px += int(fr.screen.sum())
        assert not fr.depth_mm[fr.screen].any()
        assert not fr.mask[fr.screen].any()  # the screen is not a ground-truth object
        # the mask is exact even where depth is missing
        assert (fr.mask > 0).sum() > (fr.mask[fr.depth_mm > 0] > 0).sum()
    err = np.concatenate(errors)
    assert err.size > 1000
    assert np.median(err) < 0.004
    assert np.percentile(err, 99) < 0.03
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
    spec = dataclasses.replace(TINY, rooms=3, frames_per_room=40)
    purity = []
    for r in (1, 2, 3):
        seq = syn.build_sequence_scene(spec, f"room{r}", f"room{r}_1")
        frames = [seq.render(i) for i in range(0, 40, 5)]
        purity.append(_colour_purity([f.rgb for f in frames], [f.mask for f in frames]))
    assert purity[0] > purity[1] + 0.05 > purity[2] + 0.1


def test_failure_leaves_no_partial_sequence(tmp_path, monkeypatch):
    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(syn, "write_boxes", boom)
    with pytest.raises(RuntimeError, match="disk full"):
        syn.render_sequence(TINY, "room1", "room1_1", tmp_path / "ds", tmp_path / "gt")
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


def test_spec_validation():
    assert SyntheticSpec.from_config({}) == SyntheticSpec()
    spec = SyntheticSpec.from_config({"rooms": 3, "width": 320, "height": 240, "fps": 10})
    assert (spec.rooms, spec.intrinsics.width, spec.intrinsics.fx) == (3, 320, 285.15)
    with pytest.raises(ConfigError, match="rooms"):
        SyntheticSpec(rooms=0)
    with pytest.raises(ConfigError, match="roomz"):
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
