"""The perception stage on real Kinect frames: the RGB-D Scenes v1 sample, read in place.

The sample is frames 1-40 of ``meeting_small_1`` (a hand-held Kinect walked around a
small meeting table with objects on it, chairs around it; no ``.mat`` labels, no
poses), outside the project: ``$RLIAC_REAL_SAMPLE``, else
``<checkout>/../shared/data/rgbd-scenes-v1-sample`` or ``/work/shared/data/...``.  It
is never copied.  Without it
these tests are skipped, unless ``RLIAC_REQUIRE_REAL_DATA=1`` (CI), where its absence
fails them.

Every job of the perception stage runs once on it (module fixture: reader, odometry,
segmentation, features, evaluation masks from the segmentation -- the sample has no
labels --, regions, cache), with the configuration's defaults; the tests then check
what real frames should give.  About 15 s on one core.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

import rliac.config
from rliac.data.prepare import build_manifest
from rliac.errors import DataError
from rliac.formats.cache import NOT_SALIENT, SALIENT, UNKNOWN, read_cache
from rliac.formats.frame_arrays import read_frame_arrays
from rliac.formats.frames import Intrinsics, index_dataset, read_frame
from rliac.formats.ground_poses import read_ground_poses
from rliac.formats.regions import read_regions
from rliac.formats.trajectory import read_tum
from rliac.perception import jobs
from rliac.perception.features import FeatureParams
from rliac.perception.odometry import OdometryParams, estimate_trajectory
from rliac.perception.regions import RegionParams
from rliac.perception.segmentation import KIND_WALL, SegmentationParams, segment_with_planes

REPO = Path(__file__).resolve().parents[1]
SEQUENCE = "meeting_small_1"
SCENE = "meeting_small"
N_FRAMES = 40


def _sample_root() -> Path:
    env = os.environ.get("RLIAC_REAL_SAMPLE")
    if env:
        return Path(env)
    places = [REPO.parent / "shared" / "data", Path("/work/shared/data")]
    for place in places:
        if (place / "rgbd-scenes-v1-sample").is_dir():
            return place / "rgbd-scenes-v1-sample"
    return places[0] / "rgbd-scenes-v1-sample"


ROOT = _sample_root()
if not (ROOT / SCENE / SEQUENCE).is_dir():
    reason = (
        f"the real RGB-D Scenes sample is not at {ROOT} (set RLIAC_REAL_SAMPLE to the folder "
        f"holding {SCENE}/{SEQUENCE}/)"
    )
    if os.environ.get("RLIAC_REQUIRE_REAL_DATA") == "1":
        raise RuntimeError(f"RLIAC_REQUIRE_REAL_DATA=1 but {reason}")
    pytestmark = pytest.mark.skip(reason=reason)

# The configuration's defaults, as the workflow uses them (segmentation and features
# from the schema, whatever they are when the test runs).
CONFIG = rliac.config.validate_config({"experiment": "real-sample"})
K = Intrinsics.rgbd_scenes()
SEG = SegmentationParams.from_config(CONFIG["segmentation"])
FEAT = FeatureParams.from_config(CONFIG["features"])
ODO = OdometryParams.from_config(CONFIG["odometry"])
SEED = CONFIG["seed"]

# A hand-held camera, carried by a person walking round a table, moves at most about
# 1 m/s and turns at most about 45 deg/s.  RGB-D Scenes v1 does not publish the frame
# rate of its sequences (the Kinect records at 30 Hz; the published sequences are
# sub-sampled): taken here at 5 frames/s, the rate of the project's synthetic
# sequences, which the sample's own median step (3 cm, 1.7 deg) fits for a slow walk.
# At 5 frames/s those speeds bound one step to 0.2 m and 9 degrees.  The sample's
# largest steps are 0.14 m and 5.4 degrees; a step sent into the wrong basin moves the
# camera by 5-15 cm and several degrees more.
FPS = 5.0
MAX_STEP_M = 1.0 / FPS
MAX_TURN_DEG = 45.0 / FPS


@pytest.fixture(scope="module")
def frames():
    seq = index_dataset(ROOT)[SEQUENCE]
    return [read_frame(f) for f in seq.frames]


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    """Every perception job, once, on the sample (outputs in a temporary folder)."""
    out = tmp_path_factory.mktemp("real")
    jobs.odometry_job(
        ROOT, SEQUENCE, K, ODO, out / "poses.tum", out / "ground.tsv", out / "steps.json"
    )
    jobs.segmentation_job(ROOT, SEQUENCE, K, SEG, FEAT, out / "seg.npz", seed=SEED)
    jobs.features_job(ROOT, SEQUENCE, FEAT, out / "feat.npz")
    jobs.groundtruth_job(
        ROOT,
        None,
        SEQUENCE,
        K,
        SEG,
        FEAT,
        out / "gt.npz",
        seed=SEED,
        source="segmentation",
        segmentation_path=out / "seg.npz",
        require_labels=True,
    )
    poses = read_ground_poses(out / "ground.tsv")
    # 40 frames hold 2 regions of 5 evaluation frames (a room's 180 frames hold the
    # default 6 regions of 10).
    regions = RegionParams.from_config({**CONFIG["regions"], "per_room": 2, "eval_frames": 5})
    jobs.regions_job(
        SEQUENCE,
        "room",
        (poses.frame, poses.xy_theta),
        regions,
        out / "regions.tsv",
        out / "centroids.tsv",
    )
    jobs.cache_job(
        ROOT,
        SEQUENCE,
        "room",
        K,
        out / "poses.tum",
        out / "seg.npz",
        out / "gt.npz",
        out / "feat.npz",
        out / f"{SEQUENCE}.{CONFIG['cache']['format']}",
    )
    return out


# --------------------------------------------------------------------------- reader


def test_reader(frames):
    seq = index_dataset(ROOT)[SEQUENCE]
    assert seq.scene == SCENE and len(seq) == N_FRAMES
    assert [f.index for f in seq.frames] == list(range(1, N_FRAMES + 1))
    assert seq.labels_path is None  # the sample has no .mat
    for rgb, depth in frames:
        assert rgb.shape == (480, 640, 3) and rgb.dtype == np.uint8
        assert depth.shape == (480, 640) and depth.dtype == np.uint16
    depth = np.stack([d for _, d in frames])
    # A Kinect at 1-2 m from a table: most pixels have depth (92 % here), in millimetres.
    assert 0.85 < np.mean(depth > 0) < 0.97
    median_m = np.median([np.median(d[d > 0]) for d in depth]) / 1000.0
    assert 1.0 < median_m < 2.0  # 1.44 m


def test_a_room_without_labels_is_refused(tmp_path):
    with pytest.raises(DataError, match=rf"{SCENE}/{SEQUENCE}\.mat: labels file of room"):
        build_manifest("rgbd-scenes", ROOT, None, K, [(SCENE, SEQUENCE, "room")])
    manifest = build_manifest(
        "rgbd-scenes",
        ROOT,
        None,
        K,
        [(SCENE, SEQUENCE, "room")],
        groundtruth_source="segmentation",
    )
    assert manifest.sequences[0].frames == N_FRAMES and not manifest.sequences[0].labels


# --------------------------------------------------------------------------- odometry


def test_odometry_declares_no_step_failed(out):
    steps = json.loads((out / "steps.json").read_text())
    assert steps["counts"]["failed"] == 0
    assert len(steps["status"]) == N_FRAMES - 1
    # Every kept step agrees with its reference frame as correct steps do.
    assert min(steps["fitness"]) > 0.8
    assert max(steps["inlier_rmse_m"]) < 0.02
    assert max(steps["intensity_residual"]) < 0.06


def test_trajectory_is_smooth(out):
    ts, poses = read_tum(out / "poses.tum")
    assert poses.shape == (N_FRAMES, 4, 4) and np.array_equal(poses[0], np.eye(4))
    steps = np.linalg.inv(poses[:-1]) @ poses[1:]
    move_m = np.linalg.norm(steps[:, :3, 3], axis=1)
    cos = np.clip((np.trace(steps[:, :3, :3], axis1=1, axis2=2) - 1) / 2, -1, 1)
    turn_deg = np.degrees(np.arccos(cos))
    assert move_m.max() < MAX_STEP_M and turn_deg.max() < MAX_TURN_DEG
    # The camera really moved (it walks a quarter of the way round the table).
    assert move_m.sum() > 0.8


def test_odometry_agrees_with_itself_over_two_frames(out, frames):
    # Without ground truth: registering every other frame directly must give the
    # motions that two consecutive steps compose to, or declare the step failed.  Over
    # two frames the camera moves twice as far (up to 9 degrees), beyond the reach of
    # some steps: a few may fail, none may be silently wrong.
    _, poses = read_tum(out / "poses.tum")
    skip = estimate_trajectory(frames[::2], K, ODO)
    direct = np.linalg.inv(skip.poses[:-1]) @ skip.poses[1:]
    even = poses[::2]
    composed = np.linalg.inv(even[:-1]) @ even[1:]
    d = np.linalg.inv(direct) @ composed
    err_m = np.linalg.norm(d[:, :3, 3], axis=1)
    cos = np.clip((np.trace(d[:, :3, :3], axis1=1, axis2=2) - 1) / 2, -1, 1)
    err_deg = np.degrees(np.arccos(cos))
    kept = np.array([s != "failed" for s in skip.status])
    # Measured: 16 of 19 kept, 0.4-11 mm and 0.01-0.4 deg apart (median 1 mm); a step in
    # the wrong basin is 3-16 cm off.
    assert kept.sum() >= 15
    assert err_m[kept].max() < 0.02 and err_deg[kept].max() < 1.0
    assert np.median(err_m[kept]) < 0.003


def test_ground_plane_poses(out):
    poses = read_ground_poses(out / "ground.tsv")
    assert np.array_equal(poses.frame, np.arange(1, N_FRAMES + 1))
    assert np.array_equal(poses.xy_theta[0], [0.0, 0.0, 0.0])
    # Walking round the table: the heading turns as the camera moves on the floor.
    assert np.ptp(poses.xy_theta[:, 2]) > np.radians(20)
    assert np.ptp(poses.xy_theta[:, 0]) + np.ptp(poses.xy_theta[:, 1]) > 0.3


# --------------------------------------------------------------------------- segmentation


def test_support_plane_found_in_most_frames(frames):
    seq = index_dataset(ROOT)[SEQUENCE]
    found = 0
    for f, (_, depth) in zip(seq.frames, frames, strict=True):
        result = segment_with_planes(depth, K, SEG, seed=jobs.frame_seed(SEED, SEQUENCE, f.index))
        found += any(p.kind != KIND_WALL for p in result.planes)
    assert found >= 0.9 * N_FRAMES  # found in all 40


def test_salient_share(out):
    seg = read_frame_arrays(out / "seg.npz").arrays["segmentation"]
    assert seg.shape[0] == N_FRAMES and set(np.unique(seg)) <= {NOT_SALIENT, UNKNOWN, SALIENT}
    salient = float(np.mean(seg == SALIENT))
    not_salient = float(np.mean(seg == NOT_SALIENT))
    # Measured on these 40 frames under the authors' object-size rule (diagonal 0.05-0.85
    # m, no height limit): 6.1 % of the pixels salient (per frame 0-12 %: the objects on
    # the table), 47 % not salient (table, floor, walls); 5.7 % with max_diagonal_m 0.6
    # and max_height_m 0.38.  The band allows for parameter choices of that order, not
    # for a segmentation that loses the objects (< 3 %) or takes the chairs (> 12 %).
    assert 0.03 < salient < 0.12
    assert 0.35 < not_salient < 0.6
    # The objects on the table are seen in most frames.
    per_frame = np.mean(seg == SALIENT, axis=(1, 2))
    assert np.mean(per_frame > 0.005) > 0.8


# --------------------------------------------------------------------------- features


def test_features(out):
    feat = read_frame_arrays(out / "feat.npz")
    f = feat.arrays["features"]
    assert f.shape == (N_FRAMES, 240, 320, 39) and f.dtype == np.uint8
    assert len(feat.meta["feature_names"]) == 39
    # Superpixel mean colours: few distinct values per frame, but real colour spread.
    first = f[0, :, :, :3].reshape(-1, 3)
    assert 50 < len(np.unique(first, axis=0)) < 1000
    assert first.std(axis=0).min() > 3.0


# --------------------------------------------------------------------------- regions, cache


def test_regions(out):
    table = read_regions(out / "regions.tsv", out / "centroids.tsv")
    assert set(table.frames.frame) == set(range(1, N_FRAMES + 1))
    assert len(table.centroids) == 2
    counts = table.frames.groupby(["region", "role"]).size()
    assert all(counts.xs("eval", level="role") == 5)


def test_cache_holds_the_sample(out, frames):
    cache = read_cache(out / f"{SEQUENCE}.{CONFIG['cache']['format']}")
    assert cache.meta["sequence"] == SEQUENCE and cache.meta["role"] == "room"
    assert "depth segmentation" in cache.meta["groundtruth_source"]
    assert len(cache.index) == N_FRAMES
    assert np.array_equal(cache.rgb[7], frames[7][0])
    assert np.array_equal(cache.depth_mm[7], frames[7][1])
    seg = read_frame_arrays(out / "seg.npz").arrays["segmentation"]
    assert np.array_equal(cache.segmentation, seg) and np.array_equal(cache.groundtruth, seg)
    _, poses = read_tum(out / "poses.tum")
    np.testing.assert_allclose(cache.poses, poses, rtol=0, atol=1e-9)
