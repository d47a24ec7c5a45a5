"""ROS bags in (rliac.data.rosbag): bags written here, with rosbags' own writers, from
the real RGB-D Scenes sample (read in place), read back into the same frames."""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pytest

from rliac.data.rosbag import BagTopics, TimeRange, bag_to_dataset, pair_frames
from rliac.errors import ConfigError, DataError
from rliac.formats.frames import index_dataset, read_frame, read_rgb
from rliac.formats.trajectory import read_tum
from tests.test_real_data import ROOT, SCENE, SEQUENCE

pytestmark = pytest.mark.skipif(
    not (ROOT / SCENE / SEQUENCE).is_dir() and os.environ.get("RLIAC_REQUIRE_REAL_DATA") != "1",
    reason=f"the real RGB-D Scenes sample is not at {ROOT}",
)

N = 12  # frames of the sample written into a bag
PERIOD_NS = 200_000_000  # 5 Hz
T0_NS = 1_700_000_000_000_000_000
K = (570.3, 0.0, 319.5, 0.0, 570.3, 239.5, 0.0, 0.0, 1.0)
TOPICS = BagTopics(colour="/camera/rgb", depth="/camera/depth", camera_info="/camera/info",
                   odometry="/odom")  # fmt: skip


def _sample(n: int = N) -> list[tuple[np.ndarray, np.ndarray]]:
    seq = index_dataset(ROOT)[SEQUENCE]
    return [read_frame(f) for f in seq.frames[:n]]


def _store(ros1: bool):
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)


def _header(ts, ros1: bool, ns: int, k: int):
    T = ts.types
    stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
    if ros1:
        return T["std_msgs/msg/Header"](seq=k, stamp=stamp, frame_id="camera")
    return T["std_msgs/msg/Header"](stamp=stamp, frame_id="camera")


def _messages(ts, ros1: bool, frames, *, depth="16UC1", colour="rgb8", info=True, odom=True):
    """``(topic, msgtype, stamp_ns, message)`` in time order."""
    T = ts.types
    out = []
    for k, (rgb, depth_mm) in enumerate(frames):
        t = T0_NS + k * PERIOD_NS
        h, w = depth_mm.shape
        if colour == "png":
            import io

            from PIL import Image

            buf = io.BytesIO()
            Image.fromarray(rgb).save(buf, format="PNG")
            cmsg = T["sensor_msgs/msg/CompressedImage"](
                header=_header(ts, ros1, t, k), format="png",
                data=np.frombuffer(buf.getvalue(), np.uint8),
            )  # fmt: skip
            out.append((TOPICS.colour, "sensor_msgs/msg/CompressedImage", t, cmsg))
        else:
            data = rgb if colour == "rgb8" else rgb[:, :, ::-1]
            h, w = rgb.shape[:2]
            out.append((TOPICS.colour, "sensor_msgs/msg/Image", t, T["sensor_msgs/msg/Image"](
                header=_header(ts, ros1, t, k), height=h, width=w, encoding=colour,
                is_bigendian=0, step=w * 3, data=np.ascontiguousarray(data).reshape(-1),
            )))  # fmt: skip
        h, w = depth_mm.shape
        if depth == "32FC1":
            m = (depth_mm.astype(np.float32) / np.float32(1000.0)).astype("<f4")
            m[depth_mm == 0] = np.nan
            raw, step = m.view(np.uint8).reshape(-1), w * 4
        else:
            raw, step = depth_mm.astype("<u2").view(np.uint8).reshape(-1), w * 2
        td = t + 5_000_000  # 5 ms after its colour frame
        out.append((TOPICS.depth, "sensor_msgs/msg/Image", td, T["sensor_msgs/msg/Image"](
            header=_header(ts, ros1, td, k), height=h, width=w, encoding=depth,
            is_bigendian=0, step=step, data=raw,
        )))  # fmt: skip
        if odom:
            P = T["geometry_msgs/msg/Point"](x=0.1 * k, y=0.0, z=0.0)
            Q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
            pose = T["geometry_msgs/msg/PoseWithCovariance"](
                pose=T["geometry_msgs/msg/Pose"](position=P, orientation=Q),
                covariance=np.zeros(36),
            )
            V = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
            twist = T["geometry_msgs/msg/TwistWithCovariance"](
                twist=T["geometry_msgs/msg/Twist"](linear=V, angular=V), covariance=np.zeros(36)
            )
            out.append((TOPICS.odometry, "nav_msgs/msg/Odometry", t, T["nav_msgs/msg/Odometry"](
                header=_header(ts, ros1, t, k), child_frame_id="base", pose=pose, twist=twist,
            )))  # fmt: skip
    if info:
        h, w = frames[0][1].shape
        roi = T["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
        )
        mats = {"D": np.zeros(5), "K": np.array(K), "R": np.eye(3).reshape(-1),
                "P": np.zeros(12)}  # fmt: skip
        if not ros1:
            mats = {k.lower(): v for k, v in mats.items()}
        msg = T["sensor_msgs/msg/CameraInfo"](
            header=_header(ts, ros1, T0_NS, 0), height=h, width=w, distortion_model="plumb_bob",
            binning_x=0, binning_y=0, roi=roi, **mats,
        )  # fmt: skip
        out.insert(0, (TOPICS.camera_info, "sensor_msgs/msg/CameraInfo", T0_NS, msg))
    return out


def write_bag(path: Path, frames, *, ros1: bool = False, storage: str = "mcap", **kw) -> Path:
    """A bag of ``frames`` written with rosbags' writer: ROS 1, or ROS 2 (mcap / sqlite3)."""
    ts = _store(ros1)
    msgs = _messages(ts, ros1, frames, **kw)
    if ros1:
        from rosbags.rosbag1 import Writer

        writer, ser = Writer(path), ts.serialize_ros1
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer, ser = Writer(path, version=9, storage_plugin=plugin), ts.serialize_cdr
    with writer:
        conns = {}
        for topic, msgtype, t, msg in msgs:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=ts)
            writer.write(conns[topic], t, ser(msg, msgtype))
    return path


RANGES = [TimeRange("room1_1", "room", 0.0, 1.1), TimeRange("background_1", "corridor", 1.1, 99)]


def _read_back(root: Path) -> dict[str, list]:
    return {name: [read_frame(f) for f in s.frames] for name, s in index_dataset(root).items()}


@pytest.mark.parametrize("kind", ["mcap", "sqlite3", "ros1", "ros1_png_32FC1", "mcap_bgr8"])
def test_a_bag_reads_back_into_the_samples_frames_bit_for_bit(tmp_path, kind):
    frames = _sample()
    kw = {}
    if kind == "ros1_png_32FC1":
        kw = {"colour": "png", "depth": "32FC1"}
    elif kind == "mcap_bgr8":
        kw = {"colour": "bgr8"}
    ros1 = kind.startswith("ros1")
    storage = "sqlite3" if kind == "sqlite3" else "mcap"
    bag = write_bag(tmp_path / ("rec.bag" if ros1 else "rec"), frames, ros1=ros1,
                    storage=storage, **kw)  # fmt: skip
    out = tmp_path / "dataset"
    summary = bag_to_dataset([bag], out, TOPICS, RANGES, tolerance_s=0.01)
    assert summary.frames == {"room1_1": 6, "background_1": N - 6} and summary.left_out == 0
    assert summary.intrinsics.fx == 570.3 and summary.intrinsics.cx == 319.5
    assert (summary.intrinsics.width, summary.intrinsics.height) == (640, 480)
    back = _read_back(out)
    got = back["room1_1"] + back["background_1"]
    for (rgb, depth), (rgb2, depth2) in zip(frames, got, strict=True):
        assert np.array_equal(rgb, rgb2) and rgb2.dtype == np.uint8
        assert np.array_equal(depth, depth2) and depth2.dtype == np.uint16
    # the bag's odometry, beside the frames
    ts, poses = read_tum(out / "room1" / "room1_1_odometry.tum")
    assert len(ts) == 6 and np.allclose(poses[:, 0, 3], 0.1 * np.arange(6))


def test_rate_subsampling_and_frames_outside_the_ranges(tmp_path):
    bag = write_bag(tmp_path / "rec", _sample(), odom=False)
    ranges = [TimeRange("room1_1", "room", 0.0, 1.5)]
    topics = BagTopics(colour=TOPICS.colour, depth=TOPICS.depth, camera_info=TOPICS.camera_info)
    s = bag_to_dataset([bag], tmp_path / "d", topics, ranges, rate_hz=2.5)
    # 5 Hz thinned to 2.5 Hz: frames 0, 2, 4, 6 in [0, 1.5) s; 2 more kept pairs left out
    assert s.frames == {"room1_1": 4} and s.left_out == 2 and not s.odometry
    first = read_rgb(tmp_path / "d" / "room1" / "room1_1" / "room1_1_3.png")
    assert np.array_equal(first, _sample(5)[4][0])


def test_the_camera_section_stands_in_for_a_missing_camera_info(tmp_path):
    bag = write_bag(tmp_path / "rec", _sample(4), info=False)
    topics = BagTopics(colour=TOPICS.colour, depth=TOPICS.depth)
    with pytest.raises(DataError, match="no CameraInfo .* and no camera values"):
        bag_to_dataset([bag], tmp_path / "d", topics, RANGES)
    assert not (tmp_path / "d").exists()
    cam = {"fx": 500.0, "fy": 500.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480}
    ranges = [TimeRange("room1_1", "room", 0.0, 10)]
    s = bag_to_dataset([bag], tmp_path / "d", topics, ranges, camera=cam)
    assert s.intrinsics.fx == 500.0 and s.frames == {"room1_1": 4}


def test_bad_bags_are_refused_before_anything_is_written(tmp_path):
    frames = _sample(4)
    bag = write_bag(tmp_path / "rec", frames)
    out = tmp_path / "d"
    bad = BagTopics(colour="/camera/color", depth=TOPICS.depth)
    with pytest.raises(DataError, match=r"no topic /camera/color .* the bag has: .*/camera/rgb"):
        bag_to_dataset([bag], out, bad, RANGES)
    with pytest.raises(DataError, match="no depth frame within 0.001 s"):
        bag_to_dataset([bag], out, TOPICS, RANGES, tolerance_s=0.001)
    mono = write_bag(tmp_path / "mono", frames, depth="mono8")
    with pytest.raises(DataError, match="unknown depth encoding 'mono8'"):
        bag_to_dataset([mono], out, TOPICS, RANGES)
    small = [(rgb, depth[:240, :320].copy()) for rgb, depth in frames]
    with pytest.raises(DataError, match="640x480 but depth frames are 320x240"):
        bag_to_dataset([write_bag(tmp_path / "small", small)], out, TOPICS, RANGES)
    with pytest.raises(ConfigError, match="overlap"):
        bag_to_dataset([bag], out, TOPICS, [TimeRange("a_1", "room", 0, 2),
                                           TimeRange("b_1", "room", 1, 3)])  # fmt: skip
    with pytest.raises(DataError, match="no frame pair in the time range of b_1"):
        bag_to_dataset([bag], out, TOPICS, [TimeRange("b_1", "room", 50, 60)])
    assert not out.exists()


@pytest.mark.parametrize("ros1", [False, True])
def test_a_truncated_bag_is_refused(tmp_path, ros1):
    bag = write_bag(tmp_path / ("rec.bag" if ros1 else "rec"), _sample(6), ros1=ros1)
    f = bag if ros1 else next(bag.glob("*.mcap"))
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataError, match="truncated|cannot open"):
        bag_to_dataset([bag], tmp_path / "d", TOPICS, RANGES)
    assert not (tmp_path / "d").exists()


def test_pairing_uses_each_depth_frame_once():
    c = np.array([0, 100, 200, 300]) * 1_000_000
    d = np.array([5, 8, 290]) * 1_000_000
    assert pair_frames(c, d, 0.02) == [(0, 0), (3, 2)]
    assert pair_frames(c, d, 0.2) == [(0, 0), (1, 1), (2, 2)]


@pytest.mark.slow
def test_time_to_read_a_bag_of_180_pairs(tmp_path):
    frames = _sample(40)
    bag = write_bag(tmp_path / "rec", [frames[k % 40] for k in range(180)])
    t = time.perf_counter()
    s = bag_to_dataset([bag], tmp_path / "d", TOPICS, [TimeRange("room1_1", "room", 0, 99)])
    elapsed = time.perf_counter() - t
    print(f"\n180 frame pairs read and written in {elapsed:.1f} s")
    assert s.frames == {"room1_1": 180}


def test_the_command_writes_a_dataset_the_manifest_stage_accepts(tmp_path, capsys):
    import json

    import rliac.config
    from rliac.data.prepare import build_manifest
    from rliac.data.rosbag import main

    bag = write_bag(tmp_path / "rec", _sample(6))
    out = tmp_path / "dataset"
    args = [str(bag), str(out), "--colour", TOPICS.colour, "--depth", TOPICS.depth]
    args += ["--camera-info", TOPICS.camera_info, "--odometry", TOPICS.odometry]
    args += ["--range", "room1_1:room:0:0.5", "--range", "background_1:corridor:0.5:9"]
    assert main(args) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["experiment"] == "dataset"
    cfg = rliac.config.validate_config(printed)
    manifest = build_manifest(
        "rgbd-scenes", out, None, rliac.config.intrinsics(cfg), rliac.config.sequences(cfg),
        check_all_frames=True, groundtruth_source="segmentation",
    )  # fmt: skip
    assert [(e.sequence, e.role, e.frames) for e in manifest.sequences] == [
        ("room1_1", "room", 3),
        ("background_1", "corridor", 3),
    ]
