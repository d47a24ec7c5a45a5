"""Camera poses: RGB-D odometry, ground-plane poses, trajectory errors, ground-pose table."""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rliac.data.synthetic import SyntheticSpec, render_sequence, sequence_names
from rliac.errors import ConfigError, DataError
from rliac.formats.frames import index_dataset, read_frame
from rliac.formats.ground_poses import HEADER, read_ground_poses, write_ground_poses
from rliac.formats.groundtruth import info_path, poses_path, read_info
from rliac.formats.trajectory import read_tum
from rliac.perception import trajectory_quality as tq
from rliac.perception.odometry import (
    OdometryParams,
    check_alignment,
    estimate_trajectory,
    estimate_up,
    ground_plane_poses,
    run_odometry,
)

SPEC = SyntheticSpec(
    rooms=1, frames_per_room=20, corridor_sequences=1, frames_per_corridor=10, width=320, height=240
)

# The test frames are 320x240, processed by default at full resolution (three pyramid
# levels: 80x60 would be the fourth, and levels narrower than 40 px are left out).
# Measured on SPEC (room1_1 / background_1): ATE 1.7 / 0.9 cm, orientation error at
# most 1.2 / 0.2 deg, RPE 1.8 / 3.0 mm and 0.09 / 0.06 deg per frame, ground-plane
# position error at most 2.6 / 1.3 cm and heading error 1.4 / 0.03 deg.  At half
# resolution (160x120): ATE 2.0 / 3.6 cm, orientation error at most 1.5 / 1.2 deg.
PARAMS = OdometryParams()
HALF = OdometryParams(scale=0.5)
ATE_MAX_M = 0.03
ROT_MAX_DEG = 2.0
XY_MAX_M = 0.04
ATE_HALF_MAX_M = 0.06
ROT_HALF_MAX_DEG = 3.0


@dataclasses.dataclass
class Seq:
    scene: str
    name: str
    frames: list
    truth: np.ndarray
    timestamps: np.ndarray
    info: dict


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("odometry")
    ds, gt = root / "dataset", root / "groundtruth"
    seqs = {}
    index = None
    for scene, name in sequence_names(SPEC):
        render_sequence(SPEC, scene, name, ds, gt)
    index = index_dataset(ds)
    for scene, name in sequence_names(SPEC):
        ts, truth = read_tum(poses_path(gt, scene, name))
        frames = [read_frame(f) for f in index[name].frames]
        seqs[name] = Seq(scene, name, frames, truth, ts, read_info(info_path(gt, scene, name)))
    return ds, seqs


@pytest.fixture(scope="module")
def results(data):
    _, seqs = data
    return {
        name: estimate_trajectory(s.frames, SPEC.intrinsics, PARAMS) for name, s in seqs.items()
    }


def _ate(poses, truth):
    return float(np.sqrt(np.mean(np.sum((poses[:, :3, 3] - truth[:, :3, 3]) ** 2, axis=1))))


def _with_depth(frames, i, depth):
    frames = list(frames)
    frames[i] = (frames[i][0], depth)
    return frames


# --------------------------------------------------------------------------- odometry


@pytest.mark.parametrize("name", ["room1_1", "background_1"])
def test_trajectory_matches_truth(data, results, name):
    seq = data[1][name]
    res = results[name]
    assert res.poses.shape == (len(seq.frames), 4, 4)
    assert np.array_equal(res.poses[0], np.eye(4))
    assert res.status == ("ok",) * (len(seq.frames) - 1)
    assert res.counts() == {"ok": len(seq.frames) - 1, "recovered": 0, "failed": 0}
    assert np.all(res.fitness > 0.8) and np.all(res.inlier_rmse_m < 0.025)
    assert np.array_equal(res.reference, np.arange(len(seq.frames) - 1))
    errors = tq.trajectory_errors(res.poses, seq.truth)
    assert errors.ate_rmse_m < ATE_MAX_M
    assert errors.rot_max_deg < ROT_MAX_DEG
    assert errors.rpe_trans_m < 0.01 and errors.rpe_rot_deg < 0.3
    # The camera really moved: the bound is small against the path.
    path = np.linalg.norm(np.diff(seq.truth[:, :3, 3], axis=0), axis=1).sum()
    assert path > 0.35


@pytest.mark.parametrize("name", ["room1_1", "background_1"])
def test_half_resolution(data, name):
    seq = data[1][name]
    res = estimate_trajectory(seq.frames, SPEC.intrinsics, HALF)
    # At half resolution one step may fail the success test on some processors (Open3D's
    # vector code rounds differently: on an AMD Zen 3, 18 of room1_1's 19 steps succeed,
    # all 19 on an Intel Xeon); the frame is then skipped and bridged by the next step,
    # and the trajectory must still be accurate.
    assert res.n_ok >= len(seq.frames) - 2
    errors = tq.trajectory_errors(res.poses, seq.truth)
    assert errors.ate_rmse_m < ATE_HALF_MAX_M
    assert errors.rot_max_deg < ROT_HALF_MAX_DEG


def test_deterministic(data, results):
    seq = data[1]["background_1"]
    again = estimate_trajectory(iter(seq.frames), SPEC.intrinsics, PARAMS)
    assert np.array_equal(again.poses, results["background_1"].poses)
    assert np.array_equal(again.fitness, results["background_1"].fitness)


def test_intrinsics_scaled_to_frames(data, results):
    seq = data[1]["background_1"]
    res = estimate_trajectory(seq.frames, SPEC.intrinsics.scaled(640, 480), PARAMS)
    assert np.array_equal(res.poses, results["background_1"].poses)


def test_zero_depth_frame_is_detected(data, caplog):
    seq = data[1]["room1_1"]
    frames = _with_depth(seq.frames, 8, np.zeros_like(seq.frames[8][1]))
    with caplog.at_level(logging.INFO, logger="rliac.odometry"):
        res = estimate_trajectory(frames, SPEC.intrinsics, PARAMS)
    assert res.status[7] == "failed" and res.method[7] == "constant_velocity"
    assert res.n_failed == 1 and res.n_ok + res.n_recovered == len(frames) - 2
    assert res.reference[8] == 7  # frame 9 (index 8) is skipped as a reference
    assert "frame 9 against frame 8 failed" in caplog.text
    assert "1 failed" in caplog.text
    assert np.all(np.isfinite(res.poses))
    assert _ate(res.poses, seq.truth) < ATE_MAX_M
    assert np.linalg.norm(res.poses[8, :3, 3] - seq.truth[8, :3, 3]) < ATE_MAX_M


def test_foreign_frame_is_detected(data):
    room, corridor = data[1]["room1_1"], data[1]["background_1"]
    frames = list(room.frames)
    frames[8] = corridor.frames[5]
    res = estimate_trajectory(frames, SPEC.intrinsics, PARAMS)
    assert res.status[7] == "failed"
    assert not res.fitness[7] >= 0.2  # NaN when Open3D found no solution at all
    assert res.n_failed == 1
    assert _ate(np.delete(res.poses, 8, axis=0), np.delete(room.truth, 8, axis=0)) < ATE_MAX_M
    step = np.linalg.norm(res.poses[8, :3, 3] - res.poses[7, :3, 3])
    assert step < 0.1


def test_consecutive_failures_switch_reference(data):
    seq = data[1]["room1_1"]
    frames = list(seq.frames)
    for i in (8, 9, 10, 11):
        frames = _with_depth(frames, i, np.zeros_like(frames[i][1]))
    res = estimate_trajectory(
        frames, SPEC.intrinsics, dataclasses.replace(PARAMS, max_skipped_frames=1)
    )
    assert res.status[7:11] == ("failed",) * 4
    # Frames without depth never become references, so frame 13 goes back to frame 8.
    assert res.reference[11] == 7 and res.status[11] in ("ok", "recovered")
    assert np.all(np.isfinite(res.poses))


def test_exposure_change_does_not_break_a_step(data):
    # The camera's automatic exposure darkens one frame by a third (as between frames 4
    # and 5 of the real sample); depth is unchanged, so the step must stay accurate.
    seq = data[1]["room1_1"]
    frames = list(seq.frames)
    rgb, depth = frames[8]
    frames[8] = ((rgb.astype(np.float32) * 0.65).astype(np.uint8), depth)
    res = estimate_trajectory(frames, SPEC.intrinsics, PARAMS)
    assert res.n_failed == 0
    assert np.linalg.norm(res.poses[8, :3, 3] - seq.truth[8, :3, 3]) < ATE_MAX_M
    assert _ate(res.poses, seq.truth) < ATE_MAX_M


@pytest.mark.parametrize("retry_all", [False, True])
def test_large_motion_and_wrong_prediction(data, caplog, retry_all):
    # Frames 1, 6, 6, 7: the first step spans 5 frames of motion (the hybrid estimate
    # from the prediction may land in another basin), the second repeats a frame, so
    # the constant-motion prediction is 5 frames of motion off.  No step fails, the
    # trajectory stays accurate, and retrying every step must not make any worse.
    seq = data[1]["room1_1"]
    frames = [seq.frames[0], seq.frames[5], seq.frames[5], seq.frames[6]]
    truth = np.array([seq.truth[0], seq.truth[5], seq.truth[5], seq.truth[6]])
    params = PARAMS
    if retry_all:
        params = dataclasses.replace(PARAMS, retry_intensity_residual=0.001)
    with caplog.at_level(logging.INFO, logger="rliac.odometry"):
        res = estimate_trajectory(frames, SPEC.intrinsics, params)
    assert res.n_failed == 0
    if retry_all:  # every step is checked again from other starts
        assert "frame 2 against frame 1: intensity residual" in caplog.text
    else:  # whether the first estimate needs a retry depends on the frames; none fails
        assert res.status[0] in ("ok", "recovered")
    step = np.linalg.inv(res.poses[1]) @ res.poses[2]
    # the repeated frame: (near) no motion, from a prediction 5 frames of motion off
    # (measured 2.9 mm on the synthetic room)
    assert np.linalg.norm(step[:3, 3]) < 0.005
    assert _ate(res.poses, truth) < ATE_MAX_M


def test_check_alignment(data):
    seq = data[1]["room1_1"]
    a, b = seq.frames[3], seq.frames[4]
    same = check_alignment(a, a, np.eye(4), SPEC.intrinsics)
    # (a few border pixels project a rounding error outside the image)
    assert same[0] > 0.995 and same[1] < 1e-6 and same[2] < 1e-6
    true = np.linalg.inv(seq.truth[3]) @ seq.truth[4]  # camera 4 -> camera 3
    good = check_alignment(b, a, true, SPEC.intrinsics)
    assert good[0] > 0.9 and good[1] < 0.02 and good[2] < 0.03  # measured 0.96, 0.016
    off = true.copy()
    off[:3, 3] += [0.05, 0.0, 0.0]
    bad = check_alignment(b, a, off, SPEC.intrinsics)
    assert bad[1] > good[1] and bad[2] > 2 * good[2]


def test_estimate_trajectory_rejects_bad_input(data):
    rgb, depth = data[1]["room1_1"].frames[0]
    with pytest.raises(ValueError, match="no frame"):
        estimate_trajectory([], SPEC.intrinsics)
    with pytest.raises(ValueError, match="uint16"):
        estimate_trajectory([(rgb, depth.astype(np.float32))], SPEC.intrinsics)
    with pytest.raises(ValueError, match="differs"):
        estimate_trajectory([(rgb, depth), (rgb[:-2], depth[:-2])], SPEC.intrinsics)


def test_run_odometry_writes_tum(data, results, tmp_path, caplog):
    ds, seqs = data
    out = tmp_path / "traj" / "room1_1.txt"
    with caplog.at_level(logging.INFO):
        res = run_odometry(
            ds,
            "room1_1",
            out,
            SPEC.intrinsics,
            PARAMS,
            fps=SPEC.fps,
            logger=logging.getLogger("rliac.test"),
        )
    assert "odometry room1_1: 20/20 frames" in caplog.text
    assert np.array_equal(res.poses, results["room1_1"].poses)
    ts, poses = read_tum(out)
    assert np.array_equal(ts, seqs["room1_1"].timestamps)
    np.testing.assert_allclose(poses, res.poses, rtol=0, atol=1e-12)
    run_odometry(ds, "background_1", out, SPEC.intrinsics)
    assert np.array_equal(read_tum(out)[0], np.arange(10.0))
    with pytest.raises(DataError, match="no sequence 'nope'"):
        run_odometry(ds, "nope", out, SPEC.intrinsics)


# --------------------------------------------------------------------------- parameters


def test_params_from_config():
    assert OdometryParams.from_config({}) == OdometryParams()
    assert OdometryParams.from_config(None) == OdometryParams()
    p = OdometryParams.from_config({"iterations": [4, 2], "scale": 1, "method": "intensity"})
    assert p.iterations == (4, 2) and p.scale == 1.0 and p.factor == 1
    with pytest.raises(ConfigError, match=r"^config: unknown key 'odometry\.bogus' \(allowed here"):
        OdometryParams.from_config({"bogus": 1})
    with pytest.raises(ConfigError, match=r"odometry\.scale"):
        OdometryParams.from_config({"scale": 0.4})
    with pytest.raises(ConfigError, match=r"^config: invalid value for 'odometry\.method': 'icp'"):
        OdometryParams.from_config({"method": "icp"})
    with pytest.raises(ConfigError, match=r"odometry\.iterations"):
        OdometryParams.from_config({"iterations": []})
    with pytest.raises(ConfigError, match=r"odometry\.min_fitness"):
        OdometryParams.from_config({"min_fitness": 1.5})
    with pytest.raises(ConfigError, match=r"odometry\.retry_fitness"):
        OdometryParams.from_config({"retry_fitness": -0.1})
    with pytest.raises(ConfigError, match=r"odometry\.retry_intensity_residual"):
        OdometryParams.from_config({"retry_intensity_residual": 0})
    with pytest.raises(ConfigError, match=r"odometry\.depth_huber_delta_m"):
        OdometryParams.from_config({"depth_huber_delta_m": 0.1})
    with pytest.raises(ConfigError, match=r"odometry\.threads"):
        OdometryParams.from_config({"threads": True})
    with pytest.raises(ConfigError, match="^config: invalid value for 'odometry': expected a map"):
        OdometryParams.from_config([1])


# --------------------------------------------------------------------------- ground plane


def test_ground_plane_matches_truth(data, results):
    for name in ("room1_1", "background_1"):
        seq = data[1][name]
        res = results[name]
        w0 = np.array(seq.info["world_from_first_camera"])
        true_up = w0[:3, :3].T @ [0.0, 0.0, 1.0]
        up, source = estimate_up(res.poses, frames=seq.frames[:3], intrinsics=SPEC.intrinsics)
        assert source == "plane"
        assert math.degrees(math.acos(min(1.0, float(up @ true_up)))) < 1.0
        est = ground_plane_poses(res.poses, frames=seq.frames[:3], intrinsics=SPEC.intrinsics)
        truth = tq.truth_ground_plane(seq.truth, w0)
        assert est.shape == (len(seq.frames), 3) and np.array_equal(est[0], [0, 0, 0])
        assert np.abs(truth[0]).max() < 1e-12
        assert np.linalg.norm(est[:, :2] - truth[:, :2], axis=1).max() < XY_MAX_M
        dtheta = (est[:, 2] - truth[:, 2] + np.pi) % (2 * np.pi) - np.pi
        assert np.degrees(np.abs(dtheta)).max() < ROT_MAX_DEG
        # Relative motions agree too (frame-to-frame steps on the plane).
        steps = np.diff(est[:, :2], axis=0) - np.diff(truth[:, :2], axis=0)
        assert np.linalg.norm(steps, axis=1).max() < 0.015
        # The ground truth itself: the room frame's heading change equals theta.
        fwd = (w0 @ seq.truth)[:, :3, 2]
        heading = np.arctan2(fwd[:, 1], fwd[:, 0])
        d_true = (heading - heading[0] - truth[:, 2] + np.pi) % (2 * np.pi) - np.pi
        assert np.abs(d_true).max() < 1e-9


def _yawed(x_fwd, y_left, yaw, height=1.0, pitch_deg=15.0):
    """Camera-to-world poses (world = z up) for forward/left positions and yaws."""
    base = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # OpenCV cam in z-up
    poses = []
    for x, y, a in zip(x_fwd, y_left, yaw, strict=True):
        T = np.eye(4)
        T[:3, :3] = (
            Rotation.from_euler("z", a).as_matrix()
            @ base
            @ Rotation.from_euler("x", -pitch_deg, degrees=True).as_matrix()
        )
        T[:3, 3] = [x, y, height]
        poses.append(T)
    return np.array(poses)


def test_ground_plane_convention():
    # A camera 1 m up, looking 15 deg down, moving forward, then left, then turning left.
    world = _yawed([0, 1, 1, 1.5], [0, 0, 1, 1.5], [0, 0, math.pi / 2, 3.0])
    # Express the poses in the first camera's frame, as the odometry does.
    poses = np.linalg.inv(world[0]) @ world
    up_first = world[0, :3, :3].T @ [0, 0, 1]
    xyt = ground_plane_poses(poses, up=up_first)
    np.testing.assert_allclose(xyt[:, :2], [[0, 0], [1, 0], [1, 1], [1.5, 1.5]], atol=1e-12)
    np.testing.assert_allclose(xyt[:, 2], [0, 0, math.pi / 2, 3.0], atol=1e-12)
    # Without frames: the camera centres span a plane, whose normal is the up direction.
    up, source = estimate_up(poses)
    assert source == "trajectory_plane"
    np.testing.assert_allclose(up, up_first, atol=1e-9)
    np.testing.assert_allclose(ground_plane_poses(poses), xyt, atol=1e-9)
    # Headings wrap to [-pi, pi).
    wrapped = ground_plane_poses(
        np.linalg.inv(world[0]) @ _yawed([0, 0], [0, 0], [0, 4.0]), up=up_first
    )
    assert wrapped[1, 2] == pytest.approx(4.0 - 2 * math.pi)


def test_ground_plane_fallbacks():
    world = _yawed([0, 1, 2, 3], [0, 0, 0, 0], [0, 0, 0, 0], pitch_deg=0.0)
    poses = np.linalg.inv(world[0]) @ world
    up, source = estimate_up(poses)
    assert source == "trajectory_line"
    np.testing.assert_allclose(up, [0, -1, 0], atol=1e-12)
    up, source = estimate_up(poses[:1])
    assert source == "camera_axes"
    with pytest.raises(ValueError, match="intrinsics"):
        estimate_up(poses, frames=[np.zeros((4, 4), np.uint16)])


# --------------------------------------------------------------------------- quality


def test_errors_of_hand_made_trajectories():
    truth = _yawed([0, 0.5, 1.0, 1.2], [0, 0.1, 0.3, 0.7], [0, 0.2, 0.5, 0.9])
    e = tq.trajectory_errors(truth, truth)
    assert e.ate_rmse_m == 0 and e.ate_aligned_rmse_m < 1e-12
    assert e.rpe_trans_m < 1e-12 and e.rpe_rot_deg < 1e-5 and e.rot_max_deg < 1e-5
    shifted = truth.copy()
    shifted[:, :3, 3] += [0.3, 0.0, 0.4]
    ate, aligned = tq.absolute_trajectory_error(shifted, truth)
    assert ate == pytest.approx(0.5) and aligned < 1e-12
    assert tq.relative_pose_error(shifted, truth)[0] < 1e-12
    # A rigidly moved copy has zero error after alignment only.
    M = np.eye(4)
    M[:3, :3] = Rotation.from_euler("zyx", [0.3, 0.1, -0.2]).as_matrix()
    M[:3, 3] = [1.0, -2.0, 0.5]
    moved = M @ truth
    assert tq.absolute_trajectory_error(moved, truth)[0] > 0.5
    assert tq.absolute_trajectory_error(moved, truth)[1] < 1e-12
    # One wrong step of 10 cm: every later centre is off by 10 cm.
    jump = np.eye(4)
    jump[:3, 3] = [0.1, 0.0, 0.0]
    broken = truth.copy()
    broken[2:] = jump @ broken[2:]
    ate, _ = tq.absolute_trajectory_error(broken, truth)
    assert ate == pytest.approx(0.1 * math.sqrt(2 / 4))
    rpe_t, rpe_r = tq.relative_pose_error(broken, truth)
    assert rpe_t == pytest.approx(0.1 / math.sqrt(3)) and rpe_r < 1e-5
    # Rotation errors in degrees.
    turned = truth.copy()
    turned[3, :3, :3] = turned[3, :3, :3] @ Rotation.from_euler("y", 2.0, degrees=True).as_matrix()
    assert tq.trajectory_errors(turned, truth).rot_max_deg == pytest.approx(2.0)
    assert tq.relative_pose_error(turned, truth)[1] == pytest.approx(2.0 / math.sqrt(3))
    with pytest.raises(ValueError, match="frames"):
        tq.absolute_trajectory_error(truth[:2], truth)


def test_umeyama_recovers_similarity():
    rng = np.random.default_rng(1)
    src = rng.normal(size=(30, 3))
    R = Rotation.from_euler("xyz", [0.4, -0.3, 1.2]).as_matrix()
    dst = 2.5 * src @ R.T + [1.0, 2.0, 3.0]
    R_e, t_e, s_e = tq.umeyama_alignment(src, dst, with_scale=True)
    np.testing.assert_allclose(R_e, R, atol=1e-12)
    np.testing.assert_allclose(t_e, [1.0, 2.0, 3.0], atol=1e-12)
    assert s_e == pytest.approx(2.5)
    mirrored = src * [1, 1, -1]
    assert np.linalg.det(tq.umeyama_alignment(src, mirrored)[0]) == pytest.approx(1.0)


def test_qc_table_and_plot(data, results, tmp_path):
    seq = data[1]["room1_1"]
    res = results["room1_1"]
    row = tq.qc_row("room1_1", res.poses, seq.truth, res)
    path = tmp_path / "qc" / "odometry_qc.tsv"
    tq.write_qc_table([row, {**row, "sequence": "other", "failed": 2}], path)
    lines = path.read_text().splitlines()
    assert lines[0].split("\t") == list(tq.QC_COLUMNS)
    first = lines[1].split("\t")
    assert first[:2] == ["room1_1", "20"] and first[6:] == ["0", "0"]
    assert float(first[2]) == row["ate_rmse_m"] < ATE_MAX_M
    assert lines[2].split("\t")[6] == "2"
    with pytest.raises(ValueError, match="lacks"):
        tq.write_qc_table([{"sequence": "x"}], tmp_path / "bad.tsv")

    w0 = np.array(seq.info["world_from_first_camera"])
    est = ground_plane_poses(res.poses, frames=seq.frames[:2], intrinsics=SPEC.intrinsics)
    png = tmp_path / "plots" / "room1_1_top_view.png"
    tq.plot_top_view(est, tq.truth_ground_plane(seq.truth, w0), png, "room1_1 odometry")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.stat().st_size > 5000
    tq.plot_top_view(est, None, tmp_path / "only.png", "estimate only")
    assert (tmp_path / "only.png").is_file()
    assert not list(tmp_path.glob("plots/.*"))  # no temporary file left behind


# --------------------------------------------------------------------------- ground poses


def test_ground_poses_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    frames = np.array([1, 2, 3, 5, 10])
    ts = (frames - 1) / 5.0
    xyt = rng.normal(size=(5, 3))
    path = tmp_path / "g" / "room1_1_ground_poses.tsv"
    write_ground_poses(path, frames, ts, xyt)
    assert path.read_text().splitlines()[0] == HEADER
    back = read_ground_poses(path)
    assert len(back) == 5
    assert back.frame.dtype == np.int64 and np.array_equal(back.frame, frames)
    assert np.array_equal(back.timestamp_s, ts) and np.array_equal(back.xy_theta, xyt)
    write_ground_poses(path, [], [], np.zeros((0, 3)))
    assert len(read_ground_poses(path)) == 0


def test_ground_poses_errors(tmp_path):
    path = tmp_path / "g.tsv"
    write_ground_poses(path, [1, 2, 3], [0.0, 0.2, 0.4], np.zeros((3, 3)))
    lines = path.read_text().splitlines()
    bad = lines[:2] + ["3\t0.4\t0.0\tnot-a-number\t0.0"]
    path.write_text("\n".join(bad) + "\n")
    with pytest.raises(DataError, match=rf"{path}:3: not a number"):
        read_ground_poses(path)
    path.write_text("\n".join(lines[:2] + ["3\t0.4\t0.0"]) + "\n")
    with pytest.raises(DataError, match=rf"{path}:3: expected 5 tab-separated fields"):
        read_ground_poses(path)
    path.write_text("\n".join([lines[0], lines[2], lines[1]]) + "\n")
    with pytest.raises(DataError, match=rf"{path}:3: frame 1 must be"):
        read_ground_poses(path)
    path.write_text("\n".join([lines[0], "1.5\t0\t0\t0\t0"]) + "\n")
    with pytest.raises(DataError, match=rf"{path}:2: frame '1.5' is not an integer"):
        read_ground_poses(path)
    path.write_text("frame x y\n")
    with pytest.raises(DataError, match=rf"{path}:1: expected the header"):
        read_ground_poses(path)
    with pytest.raises(DataError, match="does not exist"):
        read_ground_poses(tmp_path / "missing.tsv")
    with pytest.raises(ValueError, match="increasing"):
        write_ground_poses(path, [2, 1], [0.0, 1.0], np.zeros((2, 3)))
    with pytest.raises(ValueError, match="finite"):
        write_ground_poses(path, [1], [math.nan], np.zeros((1, 3)))
    with pytest.raises(ValueError, match="shape"):
        write_ground_poses(path, [1, 2], [0.0, 1.0], np.zeros((2, 2)))
