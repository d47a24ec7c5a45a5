"""The MCAP half of :mod:`rliac.formats.cache`: its protobuf schemas, writer and reader.

Imported by :func:`~rliac.formats.cache.write_cache` and
:func:`~rliac.formats.cache.read_cache` when a cache is MCAP, so that importing the
cache's constants (the mask encoding) does not import protobuf, mcap and zstandard.
The layout is documented in :mod:`rliac.formats.cache`.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import zstandard
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.PoseInFrame_pb2 import PoseInFrame
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory, timestamp_pb2
from google.protobuf.message import DecodeError
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.well_known import MessageEncoding
from mcap.writer import LIBRARY_IDENTIFIER, CompressionType
from mcap.writer import Writer as McapWriter
from mcap_protobuf.decoder import DecoderFactory
from mcap_protobuf.schema import build_file_descriptor_set

from rliac import __version__
from rliac.errors import DataError
from rliac.formats.cache import (
    _MCAP_MAGIC,
    _NO_CHUNK_LIMIT,
    _RAW_IMAGES,
    CACHE_FIELDS,
    CAMERA_FRAME,
    METADATA_NAME,
    TOPICS,
    UNKNOWN,
    WORLD_FRAME,
    FrameRecord,
    SequenceCache,
    _feature_names,
    _field_shapes,
    _Frame,
    _FrameChecker,
    _full_meta,
    _meta_shapes,
)

DECODE_ERRORS: tuple[type[Exception], ...] = (McapError, DecodeError, zstandard.ZstdError)
"""What a truncated or corrupt MCAP cache raises while it is read."""


# ---------------------------------------------------------------------------
# Custom protobuf schemas
# ---------------------------------------------------------------------------


def _build_custom_types() -> tuple[type, type]:
    fdp = descriptor_pb2.FieldDescriptorProto
    pool = descriptor_pool.DescriptorPool()
    pool.AddSerializedFile(timestamp_pb2.DESCRIPTOR.serialized_pb)
    file = descriptor_pb2.FileDescriptorProto(
        name="rliac/cache.proto",
        package="rliac",
        syntax="proto3",
        dependency=["google/protobuf/timestamp.proto"],
    )

    def message(name: str, fields: list[tuple[str, int, int, int]]) -> None:
        msg = file.message_type.add(name=name)
        for field_name, number, ftype, label in fields:
            field = msg.field.add(name=field_name, number=number, type=ftype, label=label)
            if ftype == fdp.TYPE_MESSAGE:
                field.type_name = ".google.protobuf.Timestamp"

    one, many = fdp.LABEL_OPTIONAL, fdp.LABEL_REPEATED
    message(
        "FrameInfo",
        [
            ("timestamp", 1, fdp.TYPE_MESSAGE, one),
            ("frame_index", 2, fdp.TYPE_UINT32, one),
            ("timestamp_s", 3, fdp.TYPE_DOUBLE, one),
            ("pose", 4, fdp.TYPE_DOUBLE, many),
            ("has_groundtruth", 5, fdp.TYPE_BOOL, one),
        ],
    )
    message(
        "FeatureMap",
        [
            ("timestamp", 1, fdp.TYPE_MESSAGE, one),
            ("frame_index", 2, fdp.TYPE_UINT32, one),
            ("width", 3, fdp.TYPE_UINT32, one),
            ("height", 4, fdp.TYPE_UINT32, one),
            ("channels", 5, fdp.TYPE_UINT32, one),
            ("encoding", 6, fdp.TYPE_STRING, one),
            ("names", 7, fdp.TYPE_STRING, many),
            ("data", 8, fdp.TYPE_BYTES, one),
        ],
    )
    pool.AddSerializedFile(file.SerializeToString())
    return (
        message_factory.GetMessageClass(pool.FindMessageTypeByName("rliac.FrameInfo")),
        message_factory.GetMessageClass(pool.FindMessageTypeByName("rliac.FeatureMap")),
    )


FrameInfo, FeatureMap = _build_custom_types()

_SCHEMA_NAMES = {
    TOPICS["frame"]: "rliac.FrameInfo",
    TOPICS["pose"]: "foxglove.PoseInFrame",
    TOPICS["tf"]: "foxglove.FrameTransform",
    TOPICS["rgb"]: "foxglove.RawImage",
    TOPICS["depth_mm"]: "foxglove.RawImage",
    TOPICS["segmentation"]: "foxglove.RawImage",
    TOPICS["groundtruth"]: "foxglove.RawImage",
    TOPICS["features"]: "rliac.FeatureMap",
}
_TOPIC_TYPES = {
    TOPICS["frame"]: FrameInfo,
    TOPICS["pose"]: PoseInFrame,
    TOPICS["tf"]: FrameTransform,
    TOPICS["rgb"]: RawImage,
    TOPICS["depth_mm"]: RawImage,
    TOPICS["segmentation"]: RawImage,
    TOPICS["groundtruth"]: RawImage,
    TOPICS["features"]: FeatureMap,
}


# ---------------------------------------------------------------------------
# Writing
# ---------------------------------------------------------------------------


class _McapOut:
    """Thin wrapper over :class:`mcap.writer.Writer` for protobuf messages."""

    def __init__(self, stream: Any) -> None:
        self.writer = McapWriter(
            stream, chunk_size=_NO_CHUNK_LIMIT, compression=CompressionType.ZSTD
        )
        self.writer.start(profile="", library=f"rliac/{__version__}; {LIBRARY_IDENTIFIER}")
        self.channels: dict[str, int] = {}
        schema_ids: dict[str, int] = {}
        for topic, msg_type in _TOPIC_TYPES.items():
            name = msg_type.DESCRIPTOR.full_name
            if name not in schema_ids:
                schema_ids[name] = self.writer.register_schema(
                    name=name,
                    encoding="protobuf",
                    data=build_file_descriptor_set(msg_type).SerializeToString(),
                )
            self.channels[topic] = self.writer.register_channel(
                topic=topic, message_encoding=MessageEncoding.Protobuf, schema_id=schema_ids[name]
            )

    def write(self, topic: str, message: Any, frame: _Frame) -> None:
        self.writer.add_message(
            channel_id=self.channels[topic],
            log_time=frame.timestamp_ns,
            publish_time=frame.timestamp_ns,
            sequence=frame.index,
            data=message.SerializeToString(),
        )

    def end_chunk(self) -> None:
        self.writer.flush()


def _raw_image(stamp: Any, image: np.ndarray, encoding: str, dtype: np.dtype) -> Any:
    height, width = image.shape[:2]
    channels = image.shape[2] if image.ndim == 3 else 1
    return RawImage(
        timestamp=stamp,
        frame_id=CAMERA_FRAME,
        width=width,
        height=height,
        encoding=encoding,
        step=width * channels * dtype.itemsize,
        data=image.astype(dtype, copy=False).tobytes(),
    )


def write_mcap(path: Path, meta: dict, frames: Iterable[FrameRecord]) -> None:
    """Write the frames and meta of a cache as MCAP to ``path`` (see :mod:`rliac.formats.cache`)."""
    checker = _FrameChecker()
    names: list[str] | None = None
    with open(path, "wb") as fh:
        out = _McapOut(fh)
        for record in frames:
            f = checker.check(record)
            if names is None:
                names = _feature_names(meta, f.features.shape[2])
            seconds, nanos = divmod(f.timestamp_ns, 10**9)
            stamp = timestamp_pb2.Timestamp(seconds=seconds, nanos=nanos)
            # The custom types live in their own descriptor pool: pass their stamp as a dict.
            own_stamp = {"seconds": seconds, "nanos": nanos}
            x, y, z, qx, qy, qz, qw = (float(v) for v in f.tum_row)
            out.write(
                TOPICS["frame"],
                FrameInfo(
                    timestamp=own_stamp,
                    frame_index=f.index,
                    timestamp_s=f.timestamp_s,
                    pose=f.pose.ravel().tolist(),
                    has_groundtruth=f.groundtruth is not None,
                ),
                f,
            )
            out.write(
                TOPICS["pose"],
                PoseInFrame(
                    timestamp=stamp,
                    frame_id=WORLD_FRAME,
                    pose=Pose(
                        position=Vector3(x=x, y=y, z=z),
                        orientation=Quaternion(x=qx, y=qy, z=qz, w=qw),
                    ),
                ),
                f,
            )
            out.write(
                TOPICS["tf"],
                FrameTransform(
                    timestamp=stamp,
                    parent_frame_id=WORLD_FRAME,
                    child_frame_id=CAMERA_FRAME,
                    translation=Vector3(x=x, y=y, z=z),
                    rotation=Quaternion(x=qx, y=qy, z=qz, w=qw),
                ),
                f,
            )
            out.end_chunk()
            images = [("rgb", f.rgb), ("depth_mm", f.depth_mm), ("segmentation", f.segmentation)]
            if f.groundtruth is not None:
                images.append(("groundtruth", f.groundtruth))
            for field, image in images:
                encoding, _, dtype = _RAW_IMAGES[field]
                out.write(TOPICS[field], _raw_image(stamp, image, encoding, dtype), f)
                out.end_chunk()
            h, w, c = f.features.shape
            out.write(
                TOPICS["features"],
                FeatureMap(
                    timestamp=own_stamp,
                    frame_index=f.index,
                    width=w,
                    height=h,
                    channels=c,
                    encoding="uint8",
                    names=names,
                    data=f.features.tobytes(),
                ),
                f,
            )
            out.end_chunk()
        if checker.shapes is None:
            raise ValueError("no frames to write")
        full_meta = _full_meta(meta, checker.shapes, checker.count)
        out.writer.add_metadata(METADATA_NAME, {k: json.dumps(v) for k, v in full_meta.items()})
        out.writer.finish()


# ---------------------------------------------------------------------------
# Reading
# ---------------------------------------------------------------------------


def read_mcap(path: Path, fh: Any, wanted: set[str]) -> SequenceCache:
    """Read an MCAP cache from the open file ``fh`` (of ``path``), the fields ``wanted``."""
    fh.seek(-len(_MCAP_MAGIC), os.SEEK_END)
    if fh.read() != _MCAP_MAGIC:
        raise DataError(f"{path}: MCAP file is truncated (it lacks the closing magic bytes)")
    fh.seek(0)
    reader = make_reader(fh, validate_crcs=True, decoder_factories=[DecoderFactory()])
    summary = reader.get_summary()
    if summary is None:
        raise DataError(f"{path}: MCAP file has no summary section (not finished writing?)")
    records = [m for m in reader.iter_metadata() if m.name == METADATA_NAME]
    if len(records) != 1:
        raise DataError(
            f"{path}: expected one MCAP metadata record named {METADATA_NAME!r}, "
            f"found {len(records)}; not an rliac cache"
        )
    try:
        meta = {k: json.loads(v) for k, v in records[0].metadata.items()}
    except json.JSONDecodeError as exc:
        raise DataError(f"{path}: metadata record {METADATA_NAME!r} is not JSON ({exc})") from None
    n, shapes = _meta_shapes(path, meta)

    channels = {ch.topic: ch for ch in summary.channels.values()}
    topics = [TOPICS["frame"]] + [TOPICS[f] for f in CACHE_FIELDS if f in wanted]
    for topic in topics:
        ch = channels.get(topic)
        if ch is None:
            if topic == TOPICS["groundtruth"]:
                continue
            raise DataError(f"{path}: MCAP file has no topic {topic}")
        schema = summary.schemas.get(ch.schema_id)
        if (
            ch.message_encoding != MessageEncoding.Protobuf
            or schema is None
            or schema.name != _SCHEMA_NAMES[topic]
        ):
            raise DataError(
                f"{path}: topic {topic} is not protobuf {_SCHEMA_NAMES[topic]} "
                f"(found {ch.message_encoding} {schema.name if schema else None})"
            )

    # Pass 1: the per-frame records (small chunks only).
    infos = []
    for _, _, message, info in reader.iter_decoded_messages(
        topics=[TOPICS["frame"]], log_time_order=True
    ):
        if len(info.pose) != 16 or info.frame_index != message.sequence:
            raise DataError(
                f"{path}: malformed {TOPICS['frame']} message (frame {message.sequence})"
            )
        infos.append(info)
    if len(infos) != n:
        raise DataError(f"{path}: {len(infos)} frames on {TOPICS['frame']}, meta says {n}")
    infos.sort(key=lambda m: m.frame_index)
    index = np.array([m.frame_index for m in infos], dtype=np.int64)
    if np.any(np.diff(index) <= 0):
        raise DataError(f"{path}: duplicate frame indices on {TOPICS['frame']}")
    position = {int(i): p for p, i in enumerate(index)}
    timestamps_s = np.array([m.timestamp_s for m in infos], dtype=np.float64)
    poses = np.array([list(m.pose) for m in infos], dtype=np.float64).reshape(n, 4, 4)
    has_gt = np.array([m.has_groundtruth for m in infos], dtype=np.bool_)

    # Pass 2: the requested images, straight into preallocated arrays.  Log-time order
    # makes the reader decompress one chunk at a time (with file order, mcap 1.6 reads
    # every matching chunk before yielding the first message).
    specs = _field_shapes(n, shapes)
    arrays: dict[str, np.ndarray | None] = {name: None for name in CACHE_FIELDS}
    seen: dict[str, np.ndarray] = {}
    by_topic = {TOPICS[name]: name for name in CACHE_FIELDS if name in wanted}
    for name in by_topic.values():
        shape, dtype = specs[name]
        fill = UNKNOWN if name == "groundtruth" else 0
        arrays[name] = np.full(shape, fill, dtype=dtype)
        seen[name] = np.zeros(n, dtype=np.bool_)
    if by_topic:
        for _, channel, message, decoded in reader.iter_decoded_messages(
            topics=list(by_topic), log_time_order=True
        ):
            name = by_topic[channel.topic]
            pos = position.get(message.sequence)
            if pos is None or seen[name][pos]:
                raise DataError(
                    f"{path}: {channel.topic} message for frame {message.sequence}, which is "
                    f"{'not in ' + TOPICS['frame'] if pos is None else 'duplicated'}"
                )
            seen[name][pos] = True
            arrays[name][pos] = _decode_image(
                path, name, channel.topic, decoded, message.sequence, specs[name][0][1:]
            )
    for name, got in seen.items():
        expected = has_gt if name == "groundtruth" else np.ones(n, dtype=np.bool_)
        if not np.array_equal(got, expected):
            bad = int(index[np.flatnonzero(got != expected)[0]])
            what = "missing" if expected[position[bad]] else "unexpected"
            raise DataError(f"{path}: topic {TOPICS[name]} is {what} for frame {bad}")
    return SequenceCache(
        meta=meta,
        index=index,
        timestamps_s=timestamps_s,
        has_groundtruth=has_gt,
        poses=poses,
        **arrays,
    )


def _decode_image(
    path: Path, name: str, topic: str, msg: Any, sequence: int, shape: tuple[int, ...]
) -> np.ndarray:
    """Check a RawImage / FeatureMap message against the frame shape; return its array."""
    height, width = shape[:2]
    if name == "features":
        channels, dtype, encoding = shape[2], np.dtype(np.uint8), "uint8"
        ok = msg.channels == channels and msg.frame_index == sequence
        step = width * channels
    else:
        encoding, channels, dtype = _RAW_IMAGES[name]
        ok = msg.step == width * channels * dtype.itemsize
        step = msg.step
    ok = ok and msg.width == width and msg.height == height and msg.encoding == encoding
    if not ok or len(msg.data) != step * height:
        raise DataError(
            f"{path}: {topic} message is {msg.width}x{msg.height} {msg.encoding!r} with "
            f"{len(msg.data)} bytes; expected {width}x{height} {encoding!r}"
        )
    return np.frombuffer(msg.data, dtype=dtype).reshape(shape)
