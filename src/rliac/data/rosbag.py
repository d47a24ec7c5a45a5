"""A robot's own recording in: ROS bags read into the RGB-D Scenes v1 layout.

:func:`bag_to_dataset` reads one or more bags (ROS 2 MCAP or sqlite3 folders or files,
ROS 1 ``.bag`` files; all through the ``rosbags`` library, pure Python, no ROS
installation) and writes the frames into the layout every later stage reads
(:mod:`rliac.formats.frames`), so that the manifest, the odometry, the segmentation
and everything after run on them unchanged.

Topics (``BagTopics``)
    ``colour``: ``sensor_msgs/Image`` (``rgb8``, ``bgr8``, ``rgba8``, ``bgra8``,
    ``mono8``) or ``sensor_msgs/CompressedImage`` (PNG or JPEG); ``depth``:
    ``sensor_msgs/Image`` ``16UC1`` / ``mono16`` (millimetres) or ``32FC1``
    (metres: rounded to millimetres, NaN, infinite or non-positive values and values
    past 65.535 m become 0, "no measurement"), or a ``CompressedImage`` of the
    ``compressedDepth`` kind (PNG after its 12-byte header); ``camera_info``
    (``sensor_msgs/CameraInfo``, optional): the intrinsics (``K`` and the image
    size; the first message); ``odometry`` (``nav_msgs/Odometry``, optional).

Pairing and rate
    Every colour frame is paired with the depth frame nearest in time (header stamps)
    if it is within ``tolerance_s``; a depth frame serves one colour frame at most.
    With ``rate_hz``, pairs are kept no closer than ``1 / rate_hz`` seconds apart.

Rooms and corridor
    Nothing is guessed: ``sequences`` says which time ranges (seconds since the first
    colour frame of the bags, ``[start_s, end_s)``) make which sequence
    (``<scene>_<k>``, e.g. ``room1_1``) and which role (``room`` or ``corridor``). A
    pair in no range is left out (counted in the summary); overlapping ranges are an
    error.  Rooms read from a bag have no ``.mat`` labels: use ``groundtruth.source:
    segmentation``.

What is written (under ``out_root``, all at once: a failure leaves nothing)
    ``<scene>/<scene>_<k>/<scene>_<k>_<i>.png`` and ``..._<i>_depth.png``;
    ``<scene>/<scene>_<k>_odometry.tum``: where the bag has odometry, the pose of
    the odometry message nearest in time to each frame (TUM, :mod:`rliac.formats.trajectory`,
    timestamps the colour stamps), beside the Open3D odometry the workflow computes;
    ``bag.json``: the bags, topics, intrinsics and per-sequence frame stamps.

Errors (:class:`rliac.errors.DataError`, before anything is written): a topic not in
the bags (naming the topics they have, with their types), a message type or an
encoding that is not one of the above, colour and depth of different sizes, no pair
within the tolerance, no ``CameraInfo`` and no ``camera`` values, a file that cannot
be read to its end (truncated).
"""

from __future__ import annotations

import io
import json
import logging
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from rliac.atomic import atomic_dir
from rliac.errors import ConfigError, DataError
from rliac.formats.frames import Intrinsics, frame_paths, write_depth, write_rgb

log = logging.getLogger(__name__)

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
ODOMETRY = "nav_msgs/msg/Odometry"
COLOUR_ENCODINGS = ("rgb8", "bgr8", "rgba8", "bgra8", "mono8")
DEPTH_ENCODINGS = ("16UC1", "mono16", "32FC1")
ROLES = ("room", "corridor")


@dataclass(frozen=True)
class BagTopics:
    """The topics to read (configuration ``dataset.bag.topics``)."""

    colour: str
    depth: str
    camera_info: str | None = None
    odometry: str | None = None


@dataclass(frozen=True)
class TimeRange:
    """Frames of ``[start_s, end_s)`` (seconds since the first colour frame) make
    sequence ``sequence`` (``<scene>_<k>``) in role ``role``."""

    sequence: str
    role: str
    start_s: float
    end_s: float

    @property
    def scene(self) -> str:
        return self.sequence.rsplit("_", 1)[0]


@dataclass
class BagSummary:
    """What :func:`bag_to_dataset` wrote."""

    intrinsics: Intrinsics
    frames: dict[str, int]  # sequence -> frames written
    pairs: int  # colour/depth pairs within the tolerance
    left_out: int  # pairs kept by the rate but in no time range
    odometry: bool
    stamps_s: dict[str, list[float]] = field(default_factory=dict)


def _check_ranges(sequences: Sequence[TimeRange]) -> None:
    import re

    if not sequences:
        raise ConfigError("dataset.bag.sequences: say which time ranges are which room or corridor")
    for r in sequences:
        if not re.fullmatch(r"[A-Za-z0-9_]+_[0-9]+", r.sequence):
            raise ConfigError(f"dataset.bag.sequences: {r.sequence!r} is not <scene>_<k>")
        if r.role not in ROLES:
            raise ConfigError(f"dataset.bag.sequences: {r.sequence}: role must be room or corridor")
        if not r.end_s > r.start_s:
            raise ConfigError(f"dataset.bag.sequences: {r.sequence}: end_s must exceed start_s")
    ordered = sorted(sequences, key=lambda r: r.start_s)
    for a, b in zip(ordered, ordered[1:], strict=False):
        if b.start_s < a.end_s:
            raise ConfigError(
                f"dataset.bag.sequences: the ranges of {a.sequence} and {b.sequence} overlap"
            )
    names = [r.sequence for r in sequences]
    if len(set(names)) != len(names):
        raise ConfigError("dataset.bag.sequences: a sequence is named twice")


def _open(paths: Sequence[Path]):
    from rosbags.highlevel import AnyReader

    for p in paths:
        if not p.exists():
            raise DataError(f"{p}: the bag does not exist")
    reader = AnyReader(list(paths))
    try:
        reader.open()
    except Exception as exc:  # rosbags' own errors, struct errors of a cut file, ...
        raise DataError(f"{', '.join(map(str, paths))}: cannot open the bag: {exc}") from exc
    return reader


def _connections(reader, topics: BagTopics, paths) -> dict[str, list]:
    have = {c.topic: c.msgtype for c in reader.connections}
    out: dict[str, list] = {}
    allowed = {
        "colour": (IMAGE, COMPRESSED),
        "depth": (IMAGE, COMPRESSED),
        "camera_info": (CAMERA_INFO,),
        "odometry": (ODOMETRY,),
    }
    for key, topic in vars(topics).items():
        if topic is None:
            continue
        if topic not in have:
            listing = ", ".join(f"{t} ({m})" for t, m in sorted(have.items())) or "none"
            raise DataError(
                f"{', '.join(map(str, paths))}: no topic {topic} (dataset.bag.topics.{key}); "
                f"the bag has: {listing}"
            )
        if have[topic] not in allowed[key]:
            raise DataError(
                f"topic {topic} (dataset.bag.topics.{key}) holds {have[topic]}, expected "
                f"{' or '.join(allowed[key])}"
            )
        out[key] = [c for c in reader.connections if c.topic == topic]
    return out


def _stamp_ns(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def _messages(reader, conns: Iterable, paths) -> Iterable[tuple[Any, Any]]:
    """``(connection, message)`` in bag order; a bag that cannot be read to its end is a
    :class:`DataError`."""
    try:
        for conn, _t, raw in reader.messages(connections=list(conns)):
            yield conn, reader.deserialize(raw, conn.msgtype)
    except DataError:
        raise
    except Exception as exc:
        raise DataError(
            f"{', '.join(map(str, paths))}: the bag cannot be read to its end (truncated or "
            f"corrupt?): {type(exc).__name__}: {exc}"
        ) from exc


def _check_encoding(msg: Any, kind: str, topic: str) -> None:
    if msg.__msgtype__ == COMPRESSED:
        fmt = msg.format.lower()
        ok = (
            ("compresseddepth" in fmt and "png" in fmt)
            if kind == "depth"
            else ("png" in fmt or "jpeg" in fmt or "jpg" in fmt)
        )
        if not ok or (kind == "colour" and "compresseddepth" in fmt):
            raise DataError(f"topic {topic}: unknown {kind} compression format {msg.format!r}")
        return
    known = COLOUR_ENCODINGS if kind == "colour" else DEPTH_ENCODINGS
    if msg.encoding not in known:
        raise DataError(
            f"topic {topic}: unknown {kind} encoding {msg.encoding!r} (known: {', '.join(known)})"
        )


def intrinsics_of(info: Any) -> Intrinsics:
    """The pinhole intrinsics of a ``CameraInfo`` message (ROS 1 spells ``K``, ROS 2 ``k``)."""
    k = np.asarray(getattr(info, "k", None) if hasattr(info, "k") else info.K, np.float64)
    return Intrinsics(
        fx=float(k[0]), fy=float(k[4]), cx=float(k[2]), cy=float(k[5]),
        width=int(info.width), height=int(info.height),
    )  # fmt: skip


def pair_frames(
    colour_ns: np.ndarray, depth_ns: np.ndarray, tolerance_s: float, rate_hz: float | None = None
) -> list[tuple[int, int]]:
    """``(colour index, depth index)`` pairs: each colour stamp with the nearest depth
    stamp within ``tolerance_s``, each depth frame used once, then thinned to
    ``rate_hz`` (module documentation).  Stamps: int64 nanoseconds."""
    colour_ns = np.asarray(colour_ns, np.int64)
    depth_ns = np.asarray(depth_ns, np.int64)
    order = np.argsort(depth_ns, kind="stable")
    sorted_depth = depth_ns[order]
    tol = int(round(tolerance_s * 1e9))
    used: set[int] = set()
    pairs = []
    for i in np.argsort(colour_ns, kind="stable"):
        t = colour_ns[i]
        k = int(np.searchsorted(sorted_depth, t))
        best = None
        for j in (k - 1, k, k + 1):
            if 0 <= j < len(sorted_depth) and int(order[j]) not in used:
                d = abs(int(sorted_depth[j]) - int(t))
                if d <= tol and (best is None or d < best[0]):
                    best = (d, int(order[j]))
        if best is not None:
            used.add(best[1])
            pairs.append((int(i), best[1]))
    if rate_hz:
        step = int(round(1e9 / rate_hz))
        thinned, last = [], None
        for i, j in pairs:
            if last is None or colour_ns[i] - last >= step:
                thinned.append((i, j))
                last = colour_ns[i]
        pairs = thinned
    return pairs


def _pixels(msg: Any) -> tuple[np.ndarray, str]:
    """(rows, columns[, channels]) of an uncompressed Image, with its encoding."""
    enc = msg.encoding
    dtype = {"16UC1": "u2", "mono16": "u2", "32FC1": "f4"}.get(enc, "u1")
    dtype = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    channels = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4}.get(enc, 1)
    row = msg.width * channels * dtype.itemsize
    data = np.asarray(msg.data, np.uint8)
    if msg.step < row or len(data) < msg.step * msg.height:
        raise DataError(f"an {enc} image of {msg.width}x{msg.height} holds too few bytes")
    rows = data[: msg.step * msg.height].reshape(msg.height, msg.step)[:, :row]
    shape = (msg.height, msg.width, channels) if channels > 1 else (msg.height, msg.width)
    return np.ascontiguousarray(rows).view(dtype).reshape(shape), enc


def decode_colour(msg: Any) -> np.ndarray:
    """(H, W, 3) uint8 RGB of a colour message."""
    if msg.__msgtype__ == COMPRESSED:
        from PIL import Image

        with Image.open(io.BytesIO(bytes(msg.data))) as im:
            return np.asarray(im.convert("RGB"), np.uint8)
    px, enc = _pixels(msg)
    if enc == "mono8":
        return np.repeat(px[:, :, None], 3, axis=2)
    if enc.startswith("bgr"):
        px = px[:, :, 2::-1]
    return np.ascontiguousarray(px[:, :, :3], np.uint8)


def decode_depth(msg: Any) -> np.ndarray:
    """(H, W) uint16 millimetres of a depth message (0 = no measurement)."""
    if msg.__msgtype__ == COMPRESSED:
        from PIL import Image

        with Image.open(io.BytesIO(bytes(msg.data)[12:])) as im:  # compressedDepth header
            return np.asarray(im, np.uint16)
    px, enc = _pixels(msg)
    if enc == "32FC1":
        m = px.astype(np.float64)
        ok = np.isfinite(m) & (m > 0) & (m * 1000.0 < 65535.5)
        return np.where(ok, np.rint(np.where(ok, m, 0.0) * 1000.0), 0).astype(np.uint16)
    return px.astype(np.uint16)


def _first_pass(reader, conns: dict[str, list], paths) -> dict[str, Any]:
    """Stamps of every colour and depth message (in bag order), the first CameraInfo,
    the odometry poses; encodings and image sizes checked."""
    topic_of = {c.id: key for key, cs in conns.items() for c in cs}
    stamps: dict[str, list[int]] = {"colour": [], "depth": []}
    sizes: dict[str, tuple[int, int] | None] = {"colour": None, "depth": None}
    info, odom_ns, odom_poses = None, [], []
    for conn, msg in _messages(reader, [c for cs in conns.values() for c in cs], paths):
        key = topic_of[conn.id]
        if key in stamps:
            if not stamps[key]:
                _check_encoding(msg, key, conn.topic)
            stamps[key].append(_stamp_ns(msg))
            if msg.__msgtype__ == IMAGE:
                size = (int(msg.width), int(msg.height))
                if sizes[key] is None:
                    sizes[key] = size
                elif sizes[key] != size:
                    raise DataError(f"topic {conn.topic}: images of {sizes[key]} and {size}")
        elif key == "camera_info" and info is None:
            info = msg
        elif key == "odometry":
            p = msg.pose.pose
            odom_ns.append(_stamp_ns(msg))
            odom_poses.append(
                [p.position.x, p.position.y, p.position.z,
                 p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w]
            )  # fmt: skip
    if sizes["colour"] and sizes["depth"] and sizes["colour"] != sizes["depth"]:
        raise DataError(
            f"colour frames are {sizes['colour'][0]}x{sizes['colour'][1]} but depth frames are "
            f"{sizes['depth'][0]}x{sizes['depth'][1]}: their sizes differ"
        )
    for key in stamps:
        if not stamps[key]:
            raise DataError(f"topic {conns[key][0].topic} ({key}) has no message")
    return {
        "colour_ns": np.array(stamps["colour"], np.int64),
        "depth_ns": np.array(stamps["depth"], np.int64),
        "info": info,
        "odom_ns": np.array(odom_ns, np.int64),
        "odom_poses": np.array(odom_poses, np.float64).reshape(-1, 7),
    }


def _assign(
    pairs: list[tuple[int, int]], colour_ns: np.ndarray, sequences: Sequence[TimeRange]
) -> tuple[dict[int, tuple[TimeRange, int]], int]:
    """Colour index -> (its time range, its frame number 1..N); and the pairs left out."""
    t0 = int(colour_ns.min())
    out: dict[int, tuple[TimeRange, int]] = {}
    counts = dict.fromkeys((r.sequence for r in sequences), 0)
    left_out = 0
    for i, _j in sorted(pairs, key=lambda p: colour_ns[p[0]]):
        t = (int(colour_ns[i]) - t0) / 1e9
        r = next((r for r in sequences if r.start_s <= t < r.end_s), None)
        if r is None:
            left_out += 1
            continue
        counts[r.sequence] += 1
        out[i] = (r, counts[r.sequence])
    empty = [s for s, n in counts.items() if n == 0]
    if empty:
        raise DataError(
            f"dataset.bag.sequences: no frame pair in the time range of {', '.join(empty)} "
            f"(the bag's colour frames span 0 to {(colour_ns.max() - t0) / 1e9:.3f} s)"
        )
    return out, left_out


def _camera(info: Any, camera: Mapping[str, Any] | None, paths) -> Intrinsics:
    if camera and all(camera.get(k) is not None for k in ("fx", "fy", "cx", "cy")):
        return Intrinsics(**{k: camera[k] for k in ("fx", "fy", "cx", "cy", "width", "height")
                             if camera.get(k) is not None})  # fmt: skip
    if info is None:
        raise DataError(
            f"{', '.join(map(str, paths))}: no CameraInfo (dataset.bag.topics.camera_info) and "
            "no camera values (config section camera: fx, fy, cx, cy): the intrinsics are unknown"
        )
    return intrinsics_of(info)


def bag_to_dataset(
    bags: Sequence[str | Path],
    out_root: str | Path,
    topics: BagTopics,
    sequences: Sequence[TimeRange],
    *,
    tolerance_s: float = 0.02,
    rate_hz: float | None = None,
    camera: Mapping[str, Any] | None = None,
) -> BagSummary:
    """Read the bags and write their frames under ``out_root`` (module documentation);
    ``camera``: the configuration's ``camera`` section, whose values win over
    ``CameraInfo`` when given."""
    paths = [Path(b) for b in bags]
    _check_ranges(sequences)
    if not (tolerance_s >= 0 and math.isfinite(tolerance_s)):
        raise ConfigError(f"dataset.bag.tolerance_s: expected a number >= 0, got {tolerance_s!r}")
    reader = _open(paths)
    try:
        conns = _connections(reader, topics, paths)
        first = _first_pass(reader, conns, paths)
        intrinsics = _camera(first["info"], camera, paths)
        pairs = pair_frames(first["colour_ns"], first["depth_ns"], tolerance_s, rate_hz)
        if not pairs:
            raise DataError(
                f"no depth frame within {tolerance_s} s of any colour frame "
                f"(dataset.bag.tolerance_s; topics {topics.colour} and {topics.depth})"
            )
        where, left_out = _assign(pairs, first["colour_ns"], sequences)
        depth_of = {i: j for i, j in pairs if i in where}
        with atomic_dir(out_root) as tmp:
            _write_frames(reader, conns, paths, tmp, where, depth_of, intrinsics)
            summary = _finish(tmp, paths, topics, intrinsics, first, where, len(pairs), left_out)
    finally:
        reader.close()
    return summary


def _write_frames(reader, conns, paths, root: Path, where, depth_of, intrinsics) -> None:
    """Second pass: decode the paired frames and write them."""
    wanted_depth = {j: i for i, j in depth_of.items()}
    pending_rgb: dict[int, np.ndarray] = {}
    pending_depth: dict[int, np.ndarray] = {}
    counter = {"colour": 0, "depth": 0}
    colour_ids = {c.id for c in conns["colour"]}
    for conn, msg in _messages(reader, conns["colour"] + conns["depth"], paths):
        key = "colour" if conn.id in colour_ids else "depth"
        k = counter[key]
        counter[key] += 1
        if key == "colour" and k in depth_of:
            i, rgb = k, decode_colour(msg)
            pending_rgb[i] = rgb
        elif key == "depth" and k in wanted_depth:
            i = wanted_depth[k]
            pending_depth[i] = decode_depth(msg)
        else:
            continue
        if i in pending_rgb and i in pending_depth:
            rgb, depth = pending_rgb.pop(i), pending_depth.pop(i)
            size = (intrinsics.width, intrinsics.height)
            for what, a in (("colour", rgb), ("depth", depth)):
                if (a.shape[1], a.shape[0]) != size:
                    raise DataError(
                        f"{what} frame {a.shape[1]}x{a.shape[0]} but the camera is "
                        f"{size[0]}x{size[1]} (CameraInfo or the camera section): sizes differ"
                    )
            r, n = where[i]
            rgb_path, depth_path = frame_paths(root, r.scene, r.sequence, n)
            write_rgb(rgb_path, rgb)
            write_depth(depth_path, depth)
    if pending_rgb or pending_depth:
        raise DataError("the bag ended before every paired frame was read")


def _finish(root: Path, paths, topics, intrinsics, first, where, n_pairs, left_out) -> BagSummary:
    """Odometry beside the frames, ``bag.json``, the summary."""
    from rliac.formats.trajectory import tum_rows_to_poses, write_tum

    by_seq: dict[str, list[tuple[int, int]]] = {}
    for i, (r, n) in where.items():
        by_seq.setdefault(r.sequence, []).append((n, i))
    colour_ns = first["colour_ns"]
    stamps = {s: [float(colour_ns[i]) / 1e9 for _, i in sorted(v)] for s, v in by_seq.items()}
    has_odom = len(first["odom_ns"]) > 0
    if has_odom:
        order = np.argsort(first["odom_ns"], kind="stable")
        o_ns, o_rows = first["odom_ns"][order], first["odom_poses"][order]
        for seq, v in by_seq.items():
            scene = seq.rsplit("_", 1)[0]
            ts = np.array([colour_ns[i] for _, i in sorted(v)], np.int64)
            k = np.clip(np.searchsorted(o_ns, ts), 1, max(len(o_ns) - 1, 1))
            k = np.minimum(k, len(o_ns) - 1)
            prev = np.maximum(k - 1, 0)
            k = np.where(np.abs(o_ns[prev] - ts) <= np.abs(o_ns[k] - ts), prev, k)
            write_tum(root / scene / f"{seq}_odometry.tum", ts / 1e9, tum_rows_to_poses(o_rows[k]))
    meta = {
        "bags": [str(p) for p in paths],
        "topics": vars(topics),
        "intrinsics": vars(intrinsics),
        "pairs": n_pairs,
        "left_out": left_out,
        "odometry": has_odom,
        "stamps_s": stamps,
    }
    (root / "bag.json").write_text(json.dumps(meta, indent=1) + "\n")
    frames = {s: len(v) for s, v in by_seq.items()}
    log.info("%d frame pairs, %d in no time range; written: %s", n_pairs, left_out, frames)
    return BagSummary(intrinsics, frames, n_pairs, left_out, has_odom, stamps)


__all__ = [
    "BagSummary",
    "BagTopics",
    "TimeRange",
    "bag_to_dataset",
    "decode_colour",
    "decode_depth",
    "intrinsics_of",
    "pair_frames",
]


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m rliac.data.rosbag BAG [BAG ...] OUT --colour T --depth T
    [--camera-info T] [--odometry T] --range SEQUENCE:ROLE:START_S:END_S ...``: the
    bags into the RGB-D Scenes v1 layout under OUT; prints the configuration to run
    the workflow on it."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m rliac.data.rosbag", description=main.__doc__)
    ap.add_argument("bags", nargs="+", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--colour", required=True)
    ap.add_argument("--depth", required=True)
    ap.add_argument("--camera-info")
    ap.add_argument("--odometry")
    ap.add_argument(
        "--range",
        action="append",
        required=True,
        dest="ranges",
        help="SEQUENCE:ROLE:START_S:END_S, seconds since the first colour frame",
    )
    ap.add_argument("--tolerance-s", type=float, default=0.02)
    ap.add_argument("--rate-hz", type=float)
    a = ap.parse_args(argv)  # fmt: skip
    ranges = []
    for text in a.ranges:
        parts = text.split(":")
        if len(parts) != 4:
            ap.error(f"--range {text!r}: expected SEQUENCE:ROLE:START_S:END_S")
        ranges.append(TimeRange(parts[0], parts[1], float(parts[2]), float(parts[3])))
    topics = BagTopics(a.colour, a.depth, a.camera_info, a.odometry)
    s = bag_to_dataset(a.bags, a.out, topics, ranges, tolerance_s=a.tolerance_s, rate_hz=a.rate_hz)
    rooms = [r.sequence for r in ranges if r.role == "room"]
    corridors = [r.sequence for r in ranges if r.role == "corridor"]
    cam = {k: getattr(s.intrinsics, k) for k in ("fx", "fy", "cx", "cy")}
    dataset = {"source": "rgbd-scenes", "root": str(a.out)}
    dataset |= {"room_sequences": rooms, "corridor_sequences": corridors}
    cfg = {"experiment": a.out.name, "dataset": dataset, "groundtruth": {"source": "segmentation"}}
    print(json.dumps({**cfg, "camera": cam}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
