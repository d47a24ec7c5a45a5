"""Perception jobs on a tiny synthetic building: outputs, invariants, corrupt inputs."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import rliac.config
from rliac.data.synthetic import SyntheticSpec, render_sequence, sequence_names
from rliac.errors import DataError
from rliac.formats.cache import SALIENT, UNKNOWN, read_cache
from rliac.formats.frame_arrays import read_frame_arrays, write_frame_arrays
from rliac.formats.frames import Intrinsics, frame_paths, labels_path, read_boxes, write_boxes
from rliac.formats.grid import FeatureGrid
from rliac.formats.ground_poses import read_ground_poses
from rliac.formats.npz import savez_compressed
from rliac.formats.regions import read_regions
from rliac.formats.trajectory import read_tum
from rliac.perception import jobs
from rliac.perception.features import FeatureParams
from rliac.perception.odometry import OdometryParams
from rliac.perception.regions import RegionParams
from rliac.perception.segmentation import SegmentationParams

SPEC = SyntheticSpec(
    seed=1,
    rooms=1,
    frames_per_room=12,
    corridor_sequences=1,
    frames_per_corridor=6,
    width=160,
    height=120,
)
FEAT = FeatureParams(width=160, superpixels=150)
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def building(tmp_path_factory):
    root = tmp_path_factory.mktemp("building")
    for scene, seq in sequence_names(SPEC):
        render_sequence(SPEC, scene, seq, root / "ds", root / "gt")
    return root


@pytest.fixture(scope="module")
def outputs(building):
    """Every perception job run once on room1_1."""
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    ds, gt, out = building / "ds", building / "gt", building / "out"
    jobs.odometry_job(
        ds, "room1_1", k, OdometryParams(scale=1.0), out / "r.tum", out / "r_ground.tsv", fps=5
    )
    jobs.segmentation_job(ds, "room1_1", k, SegmentationParams(), FEAT, out / "seg.npz")
    jobs.features_job(ds, "room1_1", FEAT, out / "feat.npz")
    jobs.groundtruth_job(ds, gt, "room1_1", k, SegmentationParams(), FEAT, out / "gt.npz")
    poses = read_ground_poses(out / "r_ground.tsv")
    jobs.regions_job(
        "room1_1",
        "room",
        (poses.frame, poses.xy_theta),
        RegionParams(per_room=2, eval_frames=2),
        out / "reg.tsv",
        out / "cen.tsv",
    )
    jobs.cache_job(
        ds,
        "room1_1",
        "room",
        k,
        out / "r.tum",
        out / "seg.npz",
        out / "gt.npz",
        out / "feat.npz",
        out / "room1_1.mcap",
    )
    return out


def test_outputs_agree_frame_by_frame(outputs):
    ts, poses = read_tum(outputs / "r.tum")
    assert len(poses) == 12 and np.allclose(poses[0], np.eye(4))
    assert np.allclose(np.diff(ts), 0.2)
    seg = read_frame_arrays(outputs / "seg.npz")
    feat = read_frame_arrays(outputs / "feat.npz")
    gt = read_frame_arrays(outputs / "gt.npz")
    assert list(seg.frames) == list(feat.frames) == list(gt.frames) == list(range(1, 13))
    assert seg.arrays["segmentation"].shape == (12, 120, 160)
    assert feat.arrays["features"].shape == (12, 120, 160, 39)
    assert set(np.unique(seg.arrays["segmentation"])) <= {0, 128, 255}
    assert set(np.unique(gt.arrays["groundtruth"])) <= {0, 255}
    assert len(feat.meta["feature_names"]) == 39
    # the segmentation says salient only where there really is an object (high precision)
    s, g = seg.arrays["segmentation"], gt.arrays["groundtruth"]
    said = s == SALIENT
    assert said.sum() > 0
    assert (g[said] == SALIENT).mean() > 0.8


def test_regions_cover_every_frame(outputs):
    t = read_regions(outputs / "reg.tsv", outputs / "cen.tsv")
    assert sorted(t.frames.frame) == list(range(1, 13))
    assert (t.centroids.eval_frames == 2).all()


def test_cache_holds_everything_bit_exactly(outputs, building):
    c = read_cache(outputs / "room1_1.mcap")
    seg = read_frame_arrays(outputs / "seg.npz").arrays["segmentation"]
    feat = read_frame_arrays(outputs / "feat.npz").arrays["features"]
    _, poses = read_tum(outputs / "r.tum")
    assert np.array_equal(c.segmentation, seg)
    assert np.array_equal(c.features, feat)
    assert np.array_equal(c.poses, poses)
    assert c.meta["sequence"] == "room1_1" and c.meta["role"] == "room"
    assert c.has_groundtruth.all()


def test_corridor_groundtruth_has_nothing_salient(building, tmp_path):
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    jobs.groundtruth_job(
        building / "ds", None, "background_1", k, SegmentationParams(), FEAT, tmp_path / "g.npz"
    )
    g = read_frame_arrays(tmp_path / "g.npz").arrays["groundtruth"]
    assert not (g == SALIENT).any() and not (g == UNKNOWN).any()


def test_deterministic_outputs(building, outputs, tmp_path):
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    jobs.segmentation_job(building / "ds", "room1_1", k, SegmentationParams(), FEAT, tmp_path / "s")
    assert (tmp_path / "s").read_bytes() == (outputs / "seg.npz").read_bytes()


def test_masks_depend_on_the_feature_grid_only(building, outputs, tmp_path):
    """Segmentation and evaluation masks read the feature settings' grid (its width) and
    nothing else: other superpixels, colour space or method give the same bytes, and so
    does the grid alone; another width gives masks on another grid."""
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    ds, gt = building / "ds", building / "gt"
    other = FeatureParams(width=160, superpixels=40, colour_space="rgb", method="grid")
    for n, grid in enumerate([other, FeatureGrid(160)]):
        jobs.segmentation_job(ds, "room1_1", k, SegmentationParams(), grid, tmp_path / f"s{n}")
        assert (tmp_path / f"s{n}").read_bytes() == (outputs / "seg.npz").read_bytes()
        jobs.groundtruth_job(ds, gt, "room1_1", k, SegmentationParams(), grid, tmp_path / f"g{n}")
        assert (tmp_path / f"g{n}").read_bytes() == (outputs / "gt.npz").read_bytes()
    jobs.segmentation_job(ds, "room1_1", k, SegmentationParams(), FeatureGrid(80), tmp_path / "s")
    assert read_frame_arrays(tmp_path / "s").arrays["segmentation"].shape == (12, 60, 80)
    with pytest.raises(TypeError, match="FeatureGrid or FeatureParams"):
        jobs.segmentation_job(ds, "room1_1", k, SegmentationParams(), 160, tmp_path / "x")


def _copy(building, tmp_path):
    shutil.copytree(building / "ds", tmp_path / "ds")
    return tmp_path / "ds"


@pytest.mark.parametrize("stage", ["odometry", "segmentation", "features", "groundtruth"])
def test_a_corrupt_frame_is_named(building, tmp_path, stage):
    ds = _copy(building, tmp_path)
    rgb_p, depth_p = frame_paths(ds, "room1", "room1_1", 5)
    bad = rgb_p if stage == "features" else depth_p
    bad.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 40)
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    out = tmp_path / "out"
    with pytest.raises(DataError, match=bad.name):
        if stage == "odometry":
            jobs.odometry_job(ds, "room1_1", k, OdometryParams(), out / "t.tum", out / "g.tsv")
        elif stage == "segmentation":
            jobs.segmentation_job(ds, "room1_1", k, SegmentationParams(), FEAT, out / "s.npz")
        elif stage == "features":
            jobs.features_job(ds, "room1_1", FEAT, out / "f.npz")
        else:
            jobs.groundtruth_job(ds, None, "room1_1", k, SegmentationParams(), FEAT, out / "g.npz")
    assert not out.exists() or not any(out.iterdir()), "no half-written output"


def test_cache_refuses_inputs_of_another_length(outputs, building, tmp_path):
    seg = read_frame_arrays(outputs / "seg.npz")
    write_frame_arrays(
        tmp_path / "short.npz",
        seg.frames[:5],
        {"segmentation": seg.arrays["segmentation"][:5]},
        seg.meta,
    )
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    with pytest.raises(DataError, match="short.npz"):
        jobs.cache_job(
            building / "ds",
            "room1_1",
            "room",
            k,
            outputs / "r.tum",
            tmp_path / "short.npz",
            outputs / "gt.npz",
            outputs / "feat.npz",
            tmp_path / "c.mcap",
        )
    assert not (tmp_path / "c.mcap").exists()


def test_truncated_array_file_is_named(outputs, tmp_path):
    data = (outputs / "feat.npz").read_bytes()
    (tmp_path / "cut.npz").write_bytes(data[: len(data) // 2])
    with pytest.raises(DataError, match="cut.npz"):
        read_frame_arrays(tmp_path / "cut.npz")


def test_npz_writer_is_reproducible(tmp_path):
    a = np.arange(12).reshape(3, 4)
    for name in ("x.npz", "y.npz"):
        with open(tmp_path / name, "wb") as fh:
            savez_compressed(fh, a=a, b=a.astype(np.uint8))
    assert (tmp_path / "x.npz").read_bytes() == (tmp_path / "y.npz").read_bytes()
    with np.load(tmp_path / "x.npz") as z:
        assert np.array_equal(z["a"], a) and z["b"].dtype == np.uint8


def test_missing_sequence_is_named(building):
    with pytest.raises(DataError, match="room9_1"):
        jobs.open_sequence(building / "ds", "room9_1")


def test_a_room_without_labels_is_refused(building, tmp_path):
    ds = _copy(building, tmp_path)
    mat = labels_path(ds, "room1", "room1_1")
    mat.unlink()
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    out = tmp_path / "out" / "g.npz"
    with pytest.raises(DataError, match=r"room1/room1_1\.mat: labels file of room sequence"):
        jobs.groundtruth_job(
            ds, None, "room1_1", k, SegmentationParams(), FEAT, out, require_labels=True
        )
    assert not out.exists()


def test_labels_with_fewer_cells_are_refused(building, tmp_path):
    ds = _copy(building, tmp_path)
    mat = labels_path(ds, "room1", "room1_1")
    write_boxes(mat, read_boxes(mat)[:-1])
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    with pytest.raises(DataError, match=r"room1_1\.mat: has 11 frame cell\(s\)"):
        jobs.groundtruth_job(ds, None, "room1_1", k, SegmentationParams(), FEAT, tmp_path / "g")
    assert not (tmp_path / "g").exists()


def test_boxes_make_masks_of_the_objects(building, outputs, tmp_path):
    # Real-data path on the synthetic room: its .mat boxes and depth, no exact masks.
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    jobs.groundtruth_job(
        building / "ds", None, "room1_1", k, SegmentationParams(), FEAT, tmp_path / "b.npz"
    )
    boxes = read_frame_arrays(tmp_path / "b.npz")
    exact = read_frame_arrays(outputs / "gt.npz").arrays["groundtruth"]
    g = boxes.arrays["groundtruth"]
    assert "approximation" in boxes.meta["source"]
    salient = g == SALIENT
    assert salient.any()
    # Most of what the boxes call salient is an object in the exact masks.
    assert np.mean(exact[salient] == SALIENT) > 0.8


def test_groundtruth_from_the_segmentation(building, outputs, tmp_path):
    k = Intrinsics.rgbd_scenes().scaled(160, 120)
    ds = _copy(building, tmp_path)
    labels_path(ds, "room1", "room1_1").unlink()  # no labels needed
    seg = read_frame_arrays(outputs / "seg.npz")
    jobs.groundtruth_job(
        ds,
        None,
        "room1_1",
        k,
        SegmentationParams(),
        FEAT,
        tmp_path / "from_file.npz",
        source="segmentation",
        segmentation_path=outputs / "seg.npz",
        require_labels=True,
    )
    got = read_frame_arrays(tmp_path / "from_file.npz")
    assert np.array_equal(got.frames, seg.frames)
    assert np.array_equal(got.arrays["groundtruth"], seg.arrays["segmentation"])
    assert "depth segmentation" in got.meta["source"]
    # Without the segmentation file the masks are made again, with the same seeds.
    jobs.groundtruth_job(
        ds,
        None,
        "room1_1",
        k,
        SegmentationParams(),
        FEAT,
        tmp_path / "again.npz",
        source="segmentation",
    )
    again = read_frame_arrays(tmp_path / "again.npz").arrays["groundtruth"]
    assert np.array_equal(again, seg.arrays["segmentation"])
    # A segmentation of another sequence is refused, naming the file.
    jobs.segmentation_job(ds, "background_1", k, SegmentationParams(), FEAT, tmp_path / "bg.npz")
    with pytest.raises(DataError, match="bg.npz: frame numbers differ"):
        jobs.groundtruth_job(
            ds,
            None,
            "room1_1",
            k,
            SegmentationParams(),
            FEAT,
            tmp_path / "x.npz",
            source="segmentation",
            segmentation_path=tmp_path / "bg.npz",
        )
    assert not (tmp_path / "x.npz").exists()


@pytest.mark.parametrize("source", ["labels", "segmentation"])
def test_report_says_when_the_masks_come_from_the_segmentation(source):
    # The first page of the report, rendered as Snakemake renders it.
    from types import SimpleNamespace

    import jinja2
    from docutils.core import publish_parts

    text = (REPO / "workflow" / "report" / "workflow.rst").read_text()
    config = rliac.config.validate_config({"experiment": "x", "groundtruth": {"source": source}})
    env = jinja2.Environment(trim_blocks=True, lstrip_blocks=True)
    rst = env.from_string(text).render(snakemake=SimpleNamespace(config=config), files=[])
    html = publish_parts(rst, writer="html")["html_body"]
    notice = "Evaluation masks from the depth segmentation, not from labels"
    assert (notice in html) == (source == "segmentation")
