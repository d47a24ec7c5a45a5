"""A synthetic building in the UW RGB-D Scenes v1 file format, with exact ground truth.

The real dataset cannot always be downloaded, so the offline default is a building of
``rooms`` rooms (one sequence each, ``room<r>/room<r>_1``) and ``corridor_sequences``
corridor sequences (``background/background_<k>``, like the dataset's ``background``
scene: nothing salient).  The scenes, camera paths and the Kinect noise model are
described in the modules of :mod:`rliac.data.synthetic`; in short: a small meeting
room with a table of everyday objects (categories ``bowl, cap, cereal_box,
coffee_mug, flashlight, soda_can``) and office chairs, seen by a Kinect on a robot that
drives along an arc around the table.  Camera distance and height, room and object
sizes, object counts, depth range and depth noise are calibrated on real RGB-D Scenes
frames (``benchmarks/bench_realism.py``).

Rooms differ in how hard their objects are to tell from the background by colour:
room ``r`` of ``n`` has ``difficulty = (r - 1) / (n - 1)`` (0.5 for a single room),
room1 the easiest (saturated objects on a plain neutral table) and room ``n`` the
hardest (objects coloured like the busy textures of the table, walls and floor).  Every
room is learnable from its frames; harder rooms need more of them
(``qc/learnability.tsv``, :mod:`rliac.explore.learnability`).

Files written
-------------
Dataset tree (:mod:`rliac.formats.frames`)::

    <dataset_root>/<scene>/<sequence>/<sequence>_<i>.png        RGB uint8
    <dataset_root>/<scene>/<sequence>/<sequence>_<i>_depth.png  depth uint16 mm, 0 = none
    <dataset_root>/<scene>/<sequence>.mat                        boxes (rooms only)

One box per frame and visible object (at least :func:`min_box_pixels` mask pixels):
category, ``instance`` = the object's instance id in the mask, tight 1-indexed
inclusive bounds of its mask pixels.  Corridor sequences have no ``.mat`` (as in the
dataset), so every frame reads back with no box.

Ground truth (:mod:`rliac.formats.groundtruth`, :mod:`rliac.formats.trajectory`):
exact instance masks (0 = no object), camera-to-world poses in TUM format with the
first camera as the world frame (OpenCV camera axes), and an info JSON with the room,
difficulty, intrinsics, ``world_from_first_camera`` (the first camera in the
gravity-aligned room frame, z up, floor at z = 0), the objects and the sensor model.

Frame ``i`` (1-based) has the timestamp ``(i - 1) / fps`` seconds.

Determinism: every random draw of a sequence comes from ``numpy.random.SeedSequence``
seeded with ``spec.seed`` and the sequence name (never global state), so a sequence's
files are identical whatever else is rendered, in any order or process.  The one
exception is the 116-byte text header of the ``.mat`` files, where SciPy writes the
creation time; the data after it is identical.
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage

from rliac.atomic import atomic_dir
from rliac.data.synthetic.camera_path import (
    CORRIDOR_STEP_M,
    MAX_ARC_STEP_DEG,
    corridor_trajectory,
    room_trajectory,
)
from rliac.data.synthetic.layout import build_corridor, build_room
from rliac.data.synthetic.render import RenderedFrame, SceneModel
from rliac.data.synthetic.sensor import (
    BASELINE_M,
    DISPARITY_STEP_PER_M,
    DISTORTION_PER_M,
    GRAZING_COS,
    MIN_DEPTH_M,
)
from rliac.errors import ConfigError
from rliac.formats.frames import (
    Box,
    Intrinsics,
    frame_paths,
    labels_path,
    write_boxes,
    write_depth,
    write_rgb,
)
from rliac.formats.groundtruth import info_path, mask_path, poses_path, write_info, write_mask
from rliac.formats.trajectory import write_tum
from rliac.progressbar import Progress

__all__ = [
    "SyntheticSpec",
    "SequenceScene",
    "boxes_from_mask",
    "build_sequence_scene",
    "min_box_pixels",
    "render_building",
    "render_frame",
    "render_sequence",
    "room_difficulty",
    "sequence_names",
]

FORMAT = "rliac-synthetic-v1"
ROOM_SCENE = "room"
CORRIDOR_SCENE = "background"


@dataclass(frozen=True)
class SyntheticSpec:
    """Size and seed of the synthetic building.

    Attributes
    ----------
    seed : int
        Base seed of every random draw.
    rooms : int
        Number of rooms (>= 1), one sequence each.
    frames_per_room : int
        Frames of each room sequence.
    corridor_sequences : int
        Number of corridor sequences (>= 0).
    frames_per_corridor : int
        Frames of each corridor sequence.
    width, height : int
        Image size (pixels); the intrinsics are the dataset's scaled to it.
    max_depth_m : float
        Farthest depth the simulated Kinect returns (m).
    fps : float
        Frame rate of the TUM timestamps (frames per second).
    """

    seed: int = 0
    rooms: int = 5
    frames_per_room: int = 180
    corridor_sequences: int = 2
    frames_per_corridor: int = 120
    width: int = 640
    height: int = 480
    max_depth_m: float = 5.0
    fps: float = 5.0

    def __post_init__(self) -> None:
        ints = {
            "seed": 0,
            "rooms": 1,
            "frames_per_room": 1,
            "corridor_sequences": 0,
            "frames_per_corridor": 1,
            "width": 32,
            "height": 24,
        }
        for key, minimum in ints.items():
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int | np.integer):
                raise ConfigError(f"synthetic.{key}: expected an integer, got {value!r}")
            if value < minimum:
                raise ConfigError(f"synthetic.{key}: must be >= {minimum}, got {value}")
        for key in ("max_depth_m", "fps"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise ConfigError(f"synthetic.{key}: expected a number, got {value!r}")
            if not math.isfinite(value):
                raise ConfigError(f"synthetic.{key}: must be finite, got {value!r}")
        if self.max_depth_m <= MIN_DEPTH_M:
            raise ConfigError(
                f"synthetic.max_depth_m: must be > {MIN_DEPTH_M}, got {self.max_depth_m}"
            )
        if self.fps <= 0:
            raise ConfigError(f"synthetic.fps: must be > 0, got {self.fps}")

    @classmethod
    def from_config(cls, d: Mapping[str, Any] | None) -> SyntheticSpec:
        """Spec from the ``synthetic`` configuration section (same key names).

        Missing keys take the schema's defaults (:func:`rliac.config.section_values`);
        ``None`` gives all of them.

        Raises
        ------
        ConfigError
            If a key is unknown or a value has the wrong type or range, naming
            ``synthetic.<key>``.
        """
        from rliac.config import section_values

        return cls(**section_values("synthetic", d))

    @property
    def intrinsics(self) -> Intrinsics:
        """The dataset's intrinsics scaled to ``width`` x ``height``."""
        return Intrinsics.rgbd_scenes().scaled(self.width, self.height)


def sequence_names(spec: SyntheticSpec) -> list[tuple[str, str]]:
    """``[(scene, sequence)]`` of the building: rooms in order, then the corridor."""
    rooms = [(f"{ROOM_SCENE}{r}", f"{ROOM_SCENE}{r}_1") for r in range(1, spec.rooms + 1)]
    corridor = [
        (CORRIDOR_SCENE, f"{CORRIDOR_SCENE}_{k}") for k in range(1, spec.corridor_sequences + 1)
    ]
    return rooms + corridor


def room_difficulty(room: int, rooms: int) -> float:
    """Colour difficulty in [0, 1] of room ``room`` (1-based) of ``rooms``."""
    return 0.5 if rooms == 1 else (room - 1) / (rooms - 1)


def min_box_pixels(width: int, height: int) -> int:
    """Fewest mask pixels an object needs for a box: 20 at 640x480, scaled by area (>= 4)."""
    return max(4, round(20 * width * height / (640 * 480)))


def _sequence_seed(spec: SyntheticSpec, sequence: str) -> list[int]:
    digest = hashlib.sha256(sequence.encode("utf-8")).digest()
    return [int(spec.seed), *np.frombuffer(digest[:16], dtype="<u4").tolist()]


def _rng(spec: SyntheticSpec, sequence: str, *key: int) -> np.random.Generator:
    return np.random.default_rng(
        np.random.SeedSequence(_sequence_seed(spec, sequence), spawn_key=key)
    )


def _parse(spec: SyntheticSpec, scene: str, sequence: str) -> tuple[str, int]:
    """("room", r) or ("corridor", k); ValueError for names not in the building."""
    for s, q in sequence_names(spec):
        if (s, q) == (scene, sequence):
            if s == CORRIDOR_SCENE:
                return "corridor", int(q.rsplit("_", 1)[1])
            return "room", int(s[len(ROOM_SCENE) :])
    raise ValueError(
        f"({scene!r}, {sequence!r}) is not a sequence of this building "
        f"({', '.join(q for _, q in sequence_names(spec))})"
    )


@dataclass
class SequenceScene:
    """A sequence ready to render: scene model, camera poses and per-frame exposure.

    Attributes
    ----------
    spec : SyntheticSpec
    scene, sequence : str
    kind : str
        ``"room"`` or ``"corridor"``.
    index : int
        Room number or corridor sequence number (1-based).
    model : SceneModel
    world_from_camera : ndarray, (N, 4, 4) float64
        Camera poses in the gravity-aligned scene frame (z up), OpenCV camera axes.
    exposure : ndarray, (N,) float64
        Colour camera gain of each frame.
    intrinsics : Intrinsics
    """

    spec: SyntheticSpec
    scene: str
    sequence: str
    kind: str
    index: int
    model: SceneModel
    world_from_camera: np.ndarray
    exposure: np.ndarray
    intrinsics: Intrinsics

    @property
    def n_frames(self) -> int:
        return len(self.world_from_camera)

    def render(self, i: int) -> RenderedFrame:
        """Render frame ``i`` (0-based) with its own noise generator."""
        rng = _rng(self.spec, self.sequence, 1, int(i))
        return self.model.render(
            self.world_from_camera[i],
            self.intrinsics,
            rng,
            float(self.exposure[i]),
            self.spec.max_depth_m,
        )


def build_sequence_scene(
    spec: SyntheticSpec, scene: str, sequence: str, intrinsics: Intrinsics | None = None
) -> SequenceScene:
    """Build the scene and the camera path of one sequence of the building."""
    kind, index = _parse(spec, scene, sequence)
    intrinsics = intrinsics or spec.intrinsics
    rng = _rng(spec, sequence, 0)
    if kind == "room":
        model = build_room(rng, room_difficulty(index, spec.rooms))
        n = spec.frames_per_room
        poses = room_trajectory(rng, model.meta, n)
    else:
        model = build_corridor(rng)
        n = spec.frames_per_corridor
        poses = corridor_trajectory(rng, model.meta, n)
    period = rng.uniform(60.0, 200.0)  # slow auto-exposure drift, period in frames
    exposure = 1.0 + 0.025 * np.sin(2 * np.pi * np.arange(n) / period + rng.uniform(0, 2 * np.pi))
    return SequenceScene(spec, scene, sequence, kind, index, model, poses, exposure, intrinsics)


def render_frame(
    spec: SyntheticSpec,
    scene: str,
    sequence: str,
    index: int,
    *,
    intrinsics: Intrinsics | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Render frame ``index`` (1-based, as in the file names) of one sequence.

    Builds the sequence's scene each call (use :func:`build_sequence_scene` and
    :meth:`SequenceScene.render` to render many frames); identical to the files that
    :func:`render_sequence` writes.

    Returns
    -------
    rgb : ndarray, (H, W, 3) uint8
    depth_mm : ndarray, (H, W) uint16
        Millimetres, 0 = no measurement.
    mask : ndarray, (H, W) uint8
        Object instance per pixel, 0 = none.
    """
    seq = build_sequence_scene(spec, scene, sequence, intrinsics)
    if not 1 <= index <= seq.n_frames:
        raise IndexError(f"{sequence} has frames 1..{seq.n_frames}, not {index}")
    fr = seq.render(index - 1)
    return fr.rgb, fr.depth_mm, fr.mask


def boxes_from_mask(mask: np.ndarray, objects: list[dict], min_pixels: int) -> list[Box]:
    """Tight boxes of the objects visible in one mask.

    Parameters
    ----------
    mask : ndarray, (H, W) uint8
        Object instance per pixel, 0 = none.
    objects : list of dict
        Objects with ``instance`` and ``category``.
    min_pixels : int
        Objects with fewer mask pixels get no box.

    Returns
    -------
    list of Box
        In instance order; 1-indexed inclusive rows (top, bottom) and columns (left, right).
    """
    counts = np.bincount(mask.ravel(), minlength=256)
    slices = ndimage.find_objects(mask)
    out = []
    for obj in objects:
        k = int(obj["instance"])
        if counts[k] < min_pixels or k > len(slices) or slices[k - 1] is None:
            continue
        rows, cols = slices[k - 1]
        out.append(
            Box(str(obj["category"]), k, rows.start + 1, rows.stop, cols.start + 1, cols.stop)
        )
    return out


def _info(seq: SequenceScene) -> dict[str, Any]:
    spec, model = seq.spec, seq.model
    meta = model.meta
    poses = seq.world_from_camera
    heights = poses[:, 2, 3]
    fwd = poses[:, :3, 2]
    tilt = np.degrees(np.arcsin(np.clip(-fwd[:, 2], -1, 1)))
    info: dict[str, Any] = {
        "format": FORMAT,
        "scene": seq.scene,
        "sequence": seq.sequence,
        "kind": seq.kind,
        "room": seq.scene if seq.kind == "room" else CORRIDOR_SCENE,
        "room_index": seq.index if seq.kind == "room" else None,
        "corridor_index": seq.index if seq.kind == "corridor" else None,
        "difficulty": meta["difficulty"],
        "difficulty_order": "room1 easiest, linear in the room number",
        "seed": spec.seed,
        "frames": seq.n_frames,
        "fps": spec.fps,
        "intrinsics": seq.intrinsics.to_dict(),
        "max_depth_m": spec.max_depth_m,
        "world_from_first_camera": poses[0].tolist(),
        "world_frame": "gravity-aligned room frame, z up, floor at z = 0 (m)",
        "camera_frame": "OpenCV: x right, y down, z forward",
        "camera_height_m": float(heights.mean()),
        "camera_height_range_m": [float(heights.min()), float(heights.max())],
        "camera_tilt_deg": float(tilt.mean()),
        "room_size_m": meta["room_size_m"],
        "objects": model.objects,
        "min_box_pixels": min_box_pixels(seq.intrinsics.width, seq.intrinsics.height),
        "sensor": {
            "depth_sigma_m": "0.0012 + 0.0019 * (z - 0.4)**2",
            "disparity_step_per_m": DISPARITY_STEP_PER_M,
            "disparity_distortion_per_m": DISTORTION_PER_M,
            "min_depth_m": MIN_DEPTH_M,
            "baseline_m": BASELINE_M,
            "grazing_cos": GRAZING_COS,
            "screen_depth": "none (0)",
        },
        "path": (
            {
                "kind": "arc around the table",
                "arc_sweep_deg": math.degrees(meta["arc_sweep"]),
                "max_arc_step_deg": MAX_ARC_STEP_DEG,
            }
            if seq.kind == "room"
            else {"kind": "along the corridor (+x)", "step_m": CORRIDOR_STEP_M}
        ),
    }
    if seq.kind == "room":
        info["table"] = meta["table"]
        info["supports"] = meta["supports"]
    return info


def render_sequence(
    spec: SyntheticSpec,
    scene: str,
    sequence: str,
    dataset_root,
    gt_root,
    *,
    intrinsics: Intrinsics | None = None,
    logger: logging.Logger | None = None,
) -> None:
    """Render every frame of one sequence and write its dataset and ground-truth files.

    The frame folder and the mask folder are written through :func:`rliac.atomic.atomic_dir`
    and the labels, poses and info files atomically, the latter inside the folders'
    transactions, so a failure leaves no partial sequence behind.

    Parameters
    ----------
    spec : SyntheticSpec
    scene, sequence : str
        One of :func:`sequence_names`.
    dataset_root, gt_root : path
        Roots of the dataset tree and of the ground-truth tree.
    intrinsics : Intrinsics, optional
        Defaults to ``spec.intrinsics``; its size sets the image size.
    logger : logging.Logger, optional
        Receives progress lines.
    """
    logger = logger or logging.getLogger("rliac.synthetic")
    seq = build_sequence_scene(spec, scene, sequence, intrinsics)
    rgb0, depth0 = frame_paths(dataset_root, scene, sequence, 1)
    mask0 = mask_path(gt_root, scene, sequence, 1)
    min_px = min_box_pixels(seq.intrinsics.width, seq.intrinsics.height)
    logger.info(
        "rendering %s/%s: %d frames at %dx%d (%s, %d parts, %d objects)",
        scene,
        sequence,
        seq.n_frames,
        seq.intrinsics.width,
        seq.intrinsics.height,
        seq.kind,
        len(seq.model.parts),
        len(seq.model.objects),
    )
    boxes: list[list[Box]] = []
    # The labels, poses and info files are written under pending names inside the
    # transaction of the two folders and renamed into place once both are committed.
    finals = [poses_path(gt_root, scene, sequence), info_path(gt_root, scene, sequence)]
    if seq.kind == "room":
        finals.append(labels_path(dataset_root, scene, sequence))
    pending = [p.with_name(f".{p.stem}.pending{p.suffix}") for p in finals]
    try:
        with (
            atomic_dir(rgb0.parent) as img_dir,
            atomic_dir(mask0.parent) as gt_dir,
            Progress(seq.n_frames, f"synthesize {sequence}", logger) as progress,
        ):
            for i in range(seq.n_frames):
                fr = seq.render(i)
                rgb_p, depth_p = frame_paths(dataset_root, scene, sequence, i + 1)
                write_rgb(img_dir / rgb_p.name, fr.rgb)
                write_depth(img_dir / depth_p.name, fr.depth_mm)
                write_mask(gt_dir / mask_path(gt_root, scene, sequence, i + 1).name, fr.mask)
                boxes.append(boxes_from_mask(fr.mask, seq.model.objects, min_px))
                progress.update()
            write_tum(
                pending[0],
                np.arange(seq.n_frames) / spec.fps,
                _relative_poses(seq.world_from_camera),
            )
            write_info(pending[1], _info(seq))
            if seq.kind == "room":
                write_boxes(pending[2], boxes)
    except BaseException:
        for p in pending:
            p.unlink(missing_ok=True)
        raise
    for p, final in zip(pending, finals, strict=True):
        os.replace(p, final)


def _relative_poses(world_from_camera: np.ndarray) -> np.ndarray:
    """First-camera-from-camera poses (N, 4, 4) float64 from world poses (N, 4, 4)."""
    rel = np.einsum("ij,njk->nik", np.linalg.inv(world_from_camera[0]), world_from_camera)
    rel[0] = np.eye(4)
    rel[:, 3] = [0.0, 0.0, 0.0, 1.0]
    rel[:, :3, :3] = _orthonormalise(rel[:, :3, :3])
    return rel


def _orthonormalise(rot: np.ndarray) -> np.ndarray:
    """Nearest rotations (N, 3, 3) to nearly orthonormal matrices (N, 3, 3)."""
    u, _, vt = np.linalg.svd(rot)
    return u @ vt


def render_building(
    spec: SyntheticSpec, dataset_root, gt_root, *, logger: logging.Logger | None = None
) -> None:
    """Render every sequence of :func:`sequence_names` (see :func:`render_sequence`)."""
    for scene, sequence in sequence_names(spec):
        render_sequence(spec, scene, sequence, Path(dataset_root), Path(gt_root), logger=logger)
