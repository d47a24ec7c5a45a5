"""Tests for the per-sequence perception cache (rliac.formats.cache)."""

from __future__ import annotations

import dataclasses
import io
import json
import zipfile

import numpy as np
import pytest
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from mcap_protobuf.writer import Writer as ProtobufWriter
from scipy.spatial.transform import Rotation

from rliac.errors import DataError
from rliac.formats.cache import (
    CACHE_FIELDS,
    NOT_SALIENT,
    SALIENT,
    TOPICS,
    UNKNOWN,
    FrameRecord,
    cache_suffix,
    read_cache,
    write_cache,
)

H, W, FH, FW, C = 24, 32, 12, 16, 39
NO_GT = 3  # index of the frame without ground truth
META = {
    "scene": "desk_1",
    "sequence": "desk_1",
    "role": "train",
    "intrinsics": {"fx": 570.3, "fy": 570.3, "cx": 319.5, "cy": 239.5},
    "feature_names": [f"f{k}" for k in range(C)],
    "nested": [1, 2.5, None, True, "x"],
}
FORMATS = ["mcap", "npz"]


def _mask(rng, shape):
    return rng.choice(np.array([NOT_SALIENT, UNKNOWN, SALIENT], dtype=np.uint8), shape)


def make_frames(n=5, seed=0, equal_times=False):
    rng = np.random.default_rng(seed)
    frames = []
    for k in range(n):
        index = k + 1
        pose = np.eye(4)
        pose[:3, :3] = Rotation.random(random_state=rng).as_matrix()
        pose[:3, 3] = rng.uniform(-3.0, 3.0, 3)
        t = 1305031102.0 if equal_times else 1305031102.175304 + k / 30.0
        frames.append(
            FrameRecord(
                index=index,
                timestamp_s=t,
                rgb=rng.integers(0, 256, (H, W, 3), dtype=np.uint8),
                depth_mm=rng.integers(0, 65536, (H, W), dtype=np.uint16),
                segmentation=_mask(rng, (FH, FW)),
                groundtruth=None if index == NO_GT else _mask(rng, (FH, FW)),
                pose=pose,
                features=rng.integers(0, 256, (FH, FW, C), dtype=np.uint8),
            )
        )
    return frames


def _path(tmp_path, fmt, name="seq"):
    return tmp_path / f"{name}{cache_suffix(fmt)}"


def assert_same(cache, frames):
    n = len(frames)
    assert len(cache) == n
    assert cache.index.dtype == np.int64
    np.testing.assert_array_equal(cache.index, [f.index for f in frames])
    assert cache.timestamps_s.dtype == np.float64
    assert np.array_equal(cache.timestamps_s, [f.timestamp_s for f in frames])
    assert cache.poses.dtype == np.float64 and cache.poses.shape == (n, 4, 4)
    assert np.array_equal(cache.poses, np.stack([f.pose for f in frames]))  # bit-exact
    assert cache.has_groundtruth.dtype == np.bool_
    np.testing.assert_array_equal(
        cache.has_groundtruth, [f.groundtruth is not None for f in frames]
    )
    expected = {
        "rgb": (np.uint8, np.stack([f.rgb for f in frames])),
        "depth_mm": (np.uint16, np.stack([f.depth_mm for f in frames])),
        "segmentation": (np.uint8, np.stack([f.segmentation for f in frames])),
        "features": (np.uint8, np.stack([f.features for f in frames])),
        "groundtruth": (
            np.uint8,
            np.stack(
                [
                    f.groundtruth if f.groundtruth is not None else np.full((FH, FW), UNKNOWN)
                    for f in frames
                ]
            ),
        ),
    }
    for name, (dtype, want) in expected.items():
        got = getattr(cache, name)
        assert got.dtype == dtype, name
        assert got.shape == want.shape, name
        assert np.array_equal(got, want), name


@pytest.mark.parametrize("fmt", FORMATS)
def test_round_trip_bit_exact(tmp_path, fmt):
    frames = make_frames()
    path = _path(tmp_path, fmt)
    write_cache(path, META, iter(frames))  # a generator is enough
    cache = read_cache(path)
    assert_same(cache, frames)
    for key, value in META.items():
        assert cache.meta[key] == value
    assert cache.meta["num_frames"] == len(frames)
    assert cache.meta["image_size"] == [H, W]
    assert cache.meta["feature_size"] == [FH, FW]
    assert cache.meta["feature_channels"] == C
    assert cache.meta["mask_encoding"] == {"salient": 255, "not_salient": 0, "unknown": 128}
    assert json.loads(json.dumps(cache.meta)) == cache.meta
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]  # no temp files left


@pytest.mark.parametrize("fmt", FORMATS)
def test_format_argument_and_other_suffix(tmp_path, fmt):
    frames = make_frames(2)
    path = tmp_path / "seq.cache"
    write_cache(path, {}, frames, format=fmt)
    assert_same(read_cache(path), frames)  # the reader recognises the content


def test_equal_timestamps_are_reassembled_by_index(tmp_path):
    frames = make_frames(4, equal_times=True)
    path = _path(tmp_path, "mcap")
    write_cache(path, {}, frames)
    assert_same(read_cache(path), frames)


def test_formats_are_interchangeable(tmp_path):
    frames = make_frames()
    write_cache(_path(tmp_path, "npz"), META, frames)
    from_npz = read_cache(_path(tmp_path, "npz"))
    write_cache(_path(tmp_path, "mcap"), from_npz.meta, from_npz.frames())
    from_mcap = read_cache(_path(tmp_path, "mcap"))
    assert_same(from_mcap, frames)
    assert from_mcap.meta == from_npz.meta


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("fields", [(), ("rgb",), ("groundtruth", "features"), "depth_mm"])
def test_fields_subset(tmp_path, fmt, fields):
    frames = make_frames()
    path = _path(tmp_path, fmt)
    write_cache(path, META, frames)
    cache = read_cache(path, fields=fields)
    wanted = {fields} if isinstance(fields, str) else set(fields)
    for name in CACHE_FIELDS:
        assert (getattr(cache, name) is not None) == (name in wanted), name
    assert np.array_equal(cache.poses, np.stack([f.pose for f in frames]))
    assert cache.meta["scene"] == "desk_1"
    if "groundtruth" in wanted:
        assert np.all(cache.groundtruth[NO_GT - 1] == UNKNOWN)
    with pytest.raises(ValueError, match="not loaded"):
        next(cache.frames())


def test_unknown_field_is_rejected(tmp_path):
    path = _path(tmp_path, "npz")
    write_cache(path, {}, make_frames(1))
    with pytest.raises(ValueError, match="unknown cache fields"):
        read_cache(path, fields=["poses", "rgb"])


def test_mcap_is_foxglove_compatible(tmp_path):
    frames = make_frames()
    path = _path(tmp_path, "mcap")
    write_cache(path, META, frames)
    with open(path, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary.chunk_indexes
        assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
        schemas = {ch.topic: summary.schemas[ch.schema_id].name for ch in summary.channels.values()}
        assert schemas == {
            "/rliac/frame": "rliac.FrameInfo",
            "/camera/pose": "foxglove.PoseInFrame",
            "/tf": "foxglove.FrameTransform",
            "/camera/rgb": "foxglove.RawImage",
            "/camera/depth": "foxglove.RawImage",
            "/saliency/segmentation": "foxglove.RawImage",
            "/saliency/groundtruth": "foxglove.RawImage",
            "/saliency/features": "rliac.FeatureMap",
        }
        assert all(ch.message_encoding == "protobuf" for ch in summary.channels.values())
        assert all(s.encoding == "protobuf" for s in summary.schemas.values())
        counts = {
            summary.channels[cid].topic: n
            for cid, n in summary.statistics.channel_message_counts.items()
        }
        assert counts["/saliency/groundtruth"] == len(frames) - 1
        assert all(counts[t] == len(frames) for t in TOPICS.values() if "groundtruth" not in t)
        assert "rliac" in reader.get_header().library
        (record,) = [m for m in reader.iter_metadata() if m.name == "rliac"]
        assert json.loads(record.metadata["scene"]) == "desk_1"

        by_frame = {f.index: f for f in frames}
        seen = set()
        for _, channel, message, decoded in reader.iter_decoded_messages():
            frame = by_frame[message.sequence]
            seen.add(channel.topic)
            stamp = decoded.timestamp.seconds * 10**9 + decoded.timestamp.nanos
            assert abs(message.log_time - frame.timestamp_s * 1e9) < 1e3
            assert stamp == message.log_time
            if channel.topic == "/camera/rgb":
                assert (decoded.encoding, decoded.width, decoded.height) == ("rgb8", W, H)
                assert decoded.step == 3 * W
                assert decoded.data == frame.rgb.tobytes()
            elif channel.topic == "/camera/depth":
                assert decoded.encoding == "16UC1" and decoded.step == 2 * W
                assert decoded.data == frame.depth_mm.astype("<u2").tobytes()
            elif channel.topic == "/saliency/segmentation":
                assert decoded.encoding == "mono8" and (decoded.width, decoded.height) == (FW, FH)
                assert decoded.data == frame.segmentation.tobytes()
            elif channel.topic == "/saliency/groundtruth":
                assert decoded.encoding == "mono8"
                assert decoded.data == frame.groundtruth.tobytes()
            elif channel.topic == "/camera/pose":
                assert decoded.frame_id == "world"
                p = decoded.pose.position
                q = decoded.pose.orientation
                assert [p.x, p.y, p.z] == frame.pose[:3, 3].tolist()
                rot = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
                np.testing.assert_allclose(rot, frame.pose[:3, :3], rtol=0, atol=1e-12)
            elif channel.topic == "/tf":
                assert (decoded.parent_frame_id, decoded.child_frame_id) == ("world", "camera")
                t = decoded.translation
                assert [t.x, t.y, t.z] == frame.pose[:3, 3].tolist()
            elif channel.topic == "/saliency/features":
                assert (decoded.width, decoded.height, decoded.channels) == (FW, FH, C)
                assert decoded.encoding == "uint8" and decoded.frame_index == frame.index
                assert list(decoded.names) == META["feature_names"]
                assert decoded.data == frame.features.tobytes()
            elif channel.topic == "/rliac/frame":
                assert decoded.frame_index == frame.index
                assert decoded.timestamp_s == frame.timestamp_s
                assert list(decoded.pose) == frame.pose.ravel().tolist()
                assert decoded.has_groundtruth == (frame.groundtruth is not None)
        assert seen == set(TOPICS.values())


def test_mcap_topics_have_their_own_chunks(tmp_path):
    path = _path(tmp_path, "mcap")
    write_cache(path, {}, make_frames())
    with open(path, "rb") as fh:
        summary = make_reader(fh).get_summary()
    small = {
        cid
        for cid, ch in summary.channels.items()
        if ch.topic in ("/rliac/frame", "/camera/pose", "/tf")
    }
    for chunk in summary.chunk_indexes:
        ids = set(chunk.message_index_offsets)
        assert ids <= small or len(ids) == 1


# --- errors -----------------------------------------------------------------------------


def test_missing_file(tmp_path):
    path = tmp_path / "nope.mcap"
    with pytest.raises(DataError, match="nope.mcap.*does not exist"):
        read_cache(path)


@pytest.mark.parametrize("fmt", FORMATS)
def test_truncated_file(tmp_path, fmt):
    path = _path(tmp_path, fmt)
    write_cache(path, META, make_frames())
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataError, match=path.name + ".*truncated"):
        read_cache(path)


@pytest.mark.parametrize("fmt", FORMATS)
def test_corrupt_body(tmp_path, fmt):
    path = _path(tmp_path, fmt)
    write_cache(path, META, make_frames())
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid : mid + 64] = bytes(64)
    path.write_bytes(bytes(data))
    with pytest.raises(DataError, match=path.name):
        read_cache(path)


@pytest.mark.parametrize("name", ["random.mcap", "random.npz", "empty.mcap"])
def test_random_bytes(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(b"" if name.startswith("empty") else np.random.default_rng(1).bytes(5000))
    with pytest.raises(DataError, match=name):
        read_cache(path)


def test_mcap_header_with_garbage(tmp_path):
    path = tmp_path / "garbage.mcap"
    path.write_bytes(b"\x89MCAP0\r\n" + np.random.default_rng(2).bytes(3000))
    with pytest.raises(DataError, match="garbage.mcap"):
        read_cache(path)


def test_npz_lacking_a_key(tmp_path):
    path = _path(tmp_path, "npz")
    write_cache(path, META, make_frames())
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files if k != "poses"}
    bad = tmp_path / "bad.npz"
    np.savez_compressed(bad, **arrays)
    with pytest.raises(DataError, match=r"bad\.npz.*poses"):
        read_cache(bad)


def test_npz_with_wrong_shape(tmp_path):
    path = _path(tmp_path, "npz")
    write_cache(path, META, make_frames())
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["features"] = arrays["features"][:, :, :, :5]
    bad = tmp_path / "bad.npz"
    np.savez_compressed(bad, **arrays)
    with pytest.raises(DataError, match=r"bad\.npz.*features"):
        read_cache(bad)


def test_other_zip_or_mcap_is_not_a_cache(tmp_path):
    path = tmp_path / "other.npz"
    np.savez(path, a=np.zeros(3))
    with pytest.raises(DataError, match="other.npz"):
        read_cache(path)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("hello.txt", "hi")
    (tmp_path / "zip.npz").write_bytes(buf.getvalue())
    with pytest.raises(DataError, match="zip.npz"):
        read_cache(tmp_path / "zip.npz")
    with open(tmp_path / "plain.mcap", "wb") as fh, ProtobufWriter(fh) as writer:
        writer.write_message("/camera/rgb", RawImage(width=1, height=1, encoding="mono8"), 0, 0)
    with pytest.raises(DataError, match="plain.mcap.*not an rliac cache"):
        read_cache(tmp_path / "plain.mcap")


def _bad(frames, k, **changes):
    frames = list(frames)
    frames[k] = dataclasses.replace(frames[k], **changes)
    return frames


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize(
    ("k", "changes", "pattern"),
    [
        (2, {"rgb": np.zeros((H, W + 1, 3), np.uint8)}, "frame 3: rgb"),
        (1, {"depth_mm": np.zeros((H, W), np.uint8)}, "frame 2: depth_mm.*dtype"),
        (4, {"features": np.zeros((FH, FW, C - 1), np.uint8)}, "frame 5: features"),
        (1, {"segmentation": np.full((FH, FW), 7, np.uint8)}, "frame 2: segmentation.*value 7"),
        (0, {"groundtruth": np.zeros((FH + 1, FW), np.uint8)}, "frame 1: groundtruth"),
        (3, {"pose": np.diag([2.0, 1.0, 1.0, 1.0])}, "frame 4: pose"),
        (3, {"index": 2}, "frame 2: indices must be strictly increasing"),
        (1, {"timestamp_s": float("nan")}, "frame 2: timestamp_s"),
    ],
)
def test_invalid_frames_leave_no_file(tmp_path, fmt, k, changes, pattern):
    path = _path(tmp_path, fmt)
    with pytest.raises(ValueError, match=pattern):
        write_cache(path, META, _bad(make_frames(), k, **changes))
    assert list(tmp_path.iterdir()) == []


def test_invalid_arguments(tmp_path):
    frames = make_frames(2)
    with pytest.raises(ValueError, match="no frames"):
        write_cache(tmp_path / "a.mcap", {}, [])
    with pytest.raises(ValueError, match="JSON"):
        write_cache(tmp_path / "a.mcap", {"x": np.zeros(2)}, frames)
    with pytest.raises(ValueError, match="feature_names"):
        write_cache(tmp_path / "a.mcap", {"feature_names": ["a", "b"]}, frames)
    with pytest.raises(ValueError, match="suffix"):
        write_cache(tmp_path / "a.txt", {}, frames)
    with pytest.raises(ValueError, match="does not match"):
        write_cache(tmp_path / "a.mcap", {}, frames, format="npz")
    with pytest.raises(ValueError, match="unknown cache format"):
        cache_suffix("hdf5")
    assert list(tmp_path.iterdir()) == []
    assert cache_suffix() == cache_suffix("mcap") == ".mcap" and cache_suffix("NPZ") == ".npz"


@pytest.mark.parametrize("fmt", FORMATS)
def test_overwrite_only_on_success(tmp_path, fmt):
    path = _path(tmp_path, fmt)
    old = make_frames(2, seed=5)
    write_cache(path, {"v": 1}, old)
    before = path.read_bytes()
    bad = _bad(make_frames(), 3, rgb=np.zeros((H + 2, W, 3), np.uint8))
    with pytest.raises(ValueError):
        write_cache(path, {"v": 2}, bad)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]
    new = make_frames(4, seed=6)
    write_cache(path, {"v": 3}, new)
    cache = read_cache(path)
    assert cache.meta["v"] == 3
    assert_same(cache, new)


def test_mcap_writer_streams(tmp_path):
    """Each frame reaches the (temporary) file before the next one is asked for."""
    sizes = []

    def gen():
        for frame in make_frames():
            sizes.append(sum(p.stat().st_size for p in tmp_path.iterdir()))
            yield frame

    path = _path(tmp_path, "mcap")
    write_cache(path, {}, gen())
    assert len(sizes) == 5
    per_frame = H * W * 3  # at least the RGB image of every frame written so far
    assert all(
        later - earlier > per_frame for earlier, later in zip(sizes[:-1], sizes[1:], strict=True)
    )
    assert_same(read_cache(path), make_frames())
