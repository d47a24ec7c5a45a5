"""RGB-D frames and object bounding boxes in the UW RGB-D Scenes (v1) layout.

File format
-----------
The dataset is a tree of scenes, each holding numbered sequences::

    <root>/<scene>/<scene>_<k>/<scene>_<k>_<i>.png         RGB, 8-bit, 3 channels
    <root>/<scene>/<scene>_<k>/<scene>_<k>_<i>_depth.png   depth, 16-bit, 1 channel
    <root>/<scene>/<scene>_<k>.mat                          bounding boxes (optional)

* ``<scene>`` may itself contain underscores (``kitchen_small``); a sequence name is
  ``<scene>_<k>`` with an integer ``k`` (``kitchen_small_1``) and frame files are
  ``<sequence>_<i>``, so names are split on their *last* underscore.
* Frame indices ``i`` start at 1 and are ordered numerically (``..._2`` before
  ``..._10``).
* Depth is in millimetres, 0 meaning "no measurement".
* The real data is 640x480; the intrinsics are configuration
  (:meth:`Intrinsics.rgbd_scenes` gives the dataset's nominal values).
* ``background/background_<k>/`` sequences contain no objects and have no ``.mat``.

The labels file is a MATLAB v5 (compressed) file with one variable ``bboxes``: a
1xN cell array, one cell per frame (in frame order).  Each cell is a 1xM struct
array (or an empty array for a frame without objects) with the fields

``category``
    char, the object category (``"bowl"``, ``"soda_can"``, ...);
``instance``
    number, the instance of that category;
``top``, ``bottom``, ``left``, ``right``
    numbers, 1-indexed *inclusive* pixel rows (top/bottom) and columns (left/right).
"""

from __future__ import annotations

import logging
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rliac.atomic import atomic_path
from rliac.errors import ConfigError, DataError

__all__ = [
    "Box",
    "FrameRef",
    "Intrinsics",
    "Sequence",
    "frame_paths",
    "index_dataset",
    "labels_path",
    "read_boxes",
    "read_depth",
    "read_frame",
    "read_rgb",
    "write_boxes",
    "write_depth",
    "write_rgb",
]

#: zlib level of written PNGs: fast, and any level reads back identically.
PNG_COMPRESS_LEVEL = 1
#: The text part of the MAT v5 header of written label files (116 bytes).
MAT_HEADER = b"MATLAB 5.0 MAT-file, Platform: posix, written by rliac".ljust(116, b" ")

log = logging.getLogger(__name__)

_BOX_FIELDS = ("category", "instance", "top", "bottom", "left", "right")
_SEQUENCE_RE = re.compile(r"^(?P<scene>.+)_(?P<k>\d+)$")

PathLike = str | os.PathLike[str]


# --------------------------------------------------------------------------- camera


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole camera intrinsics.

    Attributes
    ----------
    fx, fy : float
        Focal lengths in pixels.
    cx, cy : float
        Principal point in pixels, 0-indexed (the centre of the top-left pixel is
        ``(0, 0)``).
    width, height : int
        Image size in pixels that these intrinsics describe.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int = 640
    height: int = 480

    def __post_init__(self) -> None:
        for name in ("fx", "fy", "cx", "cy"):
            value = getattr(self, name)
            if not np.isfinite(value):
                raise ValueError(f"intrinsics: {name} must be finite, got {value!r}")
        if self.fx <= 0 or self.fy <= 0:
            raise ValueError(f"intrinsics: focal lengths must be > 0, got {self.fx}, {self.fy}")
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"intrinsics: image size must be > 0, got {self.width}x{self.height}")

    @classmethod
    def rgbd_scenes(cls) -> Intrinsics:
        """Nominal intrinsics of the RGB-D Scenes Kinect: f = 570.3 px, 640x480."""
        return cls(fx=570.3, fy=570.3, cx=319.5, cy=239.5, width=640, height=480)

    def scaled(self, width: int, height: int) -> Intrinsics:
        """Intrinsics of the same camera with its images resized to ``width`` x ``height``.

        Focal lengths scale with the resize factor; the principal point scales about
        the pixel corner, ``c' = (c + 0.5) * s - 0.5``, because it is 0-indexed.
        """
        if width <= 0 or height <= 0:
            raise ValueError(f"intrinsics: image size must be > 0, got {width}x{height}")
        sx = width / self.width
        sy = height / self.height
        return Intrinsics(
            fx=self.fx * sx,
            fy=self.fy * sy,
            cx=(self.cx + 0.5) * sx - 0.5,
            cy=(self.cy + 0.5) * sy - 0.5,
            width=int(width),
            height=int(height),
        )

    def matrix(self) -> np.ndarray:
        """Camera matrix ``K``, (3, 3) float64."""
        return np.array(
            [[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]],
            dtype=np.float64,
        )

    def to_dict(self) -> dict[str, float | int]:
        """Plain dictionary with keys ``fx, fy, cx, cy, width, height``."""
        return {
            "fx": float(self.fx),
            "fy": float(self.fy),
            "cx": float(self.cx),
            "cy": float(self.cy),
            "width": int(self.width),
            "height": int(self.height),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Intrinsics:
        """Inverse of :meth:`to_dict`; ``width``/``height`` default to 640x480.

        Raises
        ------
        ConfigError
            If a key is missing, unknown or has a value of the wrong type.
        """
        if not isinstance(d, Mapping):
            raise ConfigError(f"intrinsics: expected a mapping, got {type(d).__name__}")
        unknown = sorted(set(d) - {"fx", "fy", "cx", "cy", "width", "height"})
        if unknown:
            raise ConfigError(f"intrinsics: unknown key(s) {', '.join(map(str, unknown))}")
        values: dict[str, Any] = {}
        for key in ("fx", "fy", "cx", "cy"):
            if key not in d:
                raise ConfigError(f"intrinsics: missing key {key!r}")
            value = d[key]
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise ConfigError(f"intrinsics.{key}: expected a number, got {value!r}")
            values[key] = float(value)
        for key, default in (("width", 640), ("height", 480)):
            value = d.get(key, default)
            if isinstance(value, bool) or not isinstance(value, int | np.integer):
                raise ConfigError(f"intrinsics.{key}: expected an integer, got {value!r}")
            values[key] = int(value)
        try:
            return cls(**values)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None


# --------------------------------------------------------------------------- dataset


@dataclass(frozen=True)
class Box:
    """One labelled object bounding box, as stored in the ``.mat`` file.

    Attributes
    ----------
    category : str
        Object category, e.g. ``"coffee_mug"``.
    instance : int
        Instance number within the category.
    top, bottom : int
        First and last image row covered by the box, 1-indexed, inclusive.
    left, right : int
        First and last image column covered by the box, 1-indexed, inclusive.
    """

    category: str
    instance: int
    top: int
    bottom: int
    left: int
    right: int


@dataclass(frozen=True)
class FrameRef:
    """Location of one RGB-D frame on disk.

    Attributes
    ----------
    sequence : str
        Sequence name, e.g. ``"kitchen_small_1"``.
    index : int
        Frame index ``i`` (1-based) as it appears in the file names.
    rgb_path, depth_path : Path
        The colour and depth PNG files.
    """

    sequence: str
    index: int
    rgb_path: Path
    depth_path: Path


@dataclass(frozen=True)
class Sequence:
    """One sequence of the dataset.

    Attributes
    ----------
    scene : str
        Scene name, e.g. ``"kitchen_small"``.
    name : str
        Sequence name, e.g. ``"kitchen_small_1"``.
    directory : Path
        The directory holding the frames.
    frames : tuple of FrameRef
        Frames in increasing numeric index order.
    labels_path : Path or None
        The ``.mat`` bounding-box file, or None if the sequence has none.
    missing : tuple of int
        Frame indices absent between 1 and the last frame (gaps in the numbering; a
        warning, :meth:`gap_warning`, is logged when the sequence is indexed and counted
        in the QC warnings table, :mod:`rliac.qc`).
    """

    scene: str
    name: str
    directory: Path
    frames: tuple[FrameRef, ...]
    labels_path: Path | None
    missing: tuple[int, ...] = ()

    def __len__(self) -> int:
        return len(self.frames)

    def boxes(self) -> list[list[Box]]:
        """Bounding boxes of every frame, one list per frame in :attr:`frames` order.

        Cell ``j`` of the labels file belongs to ``frames[j]``.  Without a labels file
        every list is empty.

        Raises
        ------
        DataError
            If the labels file is malformed or has a different number of cells than
            the sequence has frames.
        """
        if self.labels_path is None:
            return [[] for _ in self.frames]
        boxes = read_boxes(self.labels_path)
        if len(boxes) != len(self.frames):
            raise DataError(
                f"{self.labels_path}: has {len(boxes)} frame cell(s) but sequence "
                f"{self.name} in {self.directory} has {len(self.frames)} frame(s)"
            )
        return boxes

    def gap_warning(self) -> str | None:
        """The warning about gaps in the frame numbering (:attr:`missing`), or None."""
        if not self.missing:
            return None
        last = self.frames[-1].index
        return (
            f"{self.directory}: gaps in the frame numbering of sequence {self.name}: "
            f"frame(s) {_ranges(list(self.missing))} of 1..{last} are missing "
            f"({self.name}_{self.missing[0]}.png and its depth image do not exist)"
        )


def frame_paths(root: PathLike, scene: str, sequence: str, index: int) -> tuple[Path, Path]:
    """Paths of frame ``index`` of ``sequence``: ``(rgb_path, depth_path)``."""
    directory = Path(root) / scene / sequence
    return (
        directory / f"{sequence}_{int(index)}.png",
        directory / f"{sequence}_{int(index)}_depth.png",
    )


def labels_path(root: PathLike, scene: str, sequence: str) -> Path:
    """Path of the bounding-box file of ``sequence``: ``<root>/<scene>/<sequence>.mat``."""
    return Path(root) / scene / f"{sequence}.mat"


def _ranges(numbers: list[int]) -> str:
    """``[3, 4, 5, 9]`` -> ``"3-5, 9"``."""
    parts: list[str] = []
    start = prev = numbers[0]
    for n in [*numbers[1:], None]:
        if n is not None and n == prev + 1:
            prev = n
            continue
        parts.append(str(start) if start == prev else f"{start}-{prev}")
        if n is not None:
            start = prev = n
    return ", ".join(parts)


def _natural_key(name: str) -> tuple[str, int]:
    match = _SEQUENCE_RE.match(name)
    return (match["scene"], int(match["k"])) if match else (name, -1)


def _index_sequence(scene: str, directory: Path, root: Path) -> Sequence | None:
    name = directory.name
    frame_re = re.compile(rf"^{re.escape(name)}_(\d+)(_depth)?\.png$")
    rgb: dict[int, Path] = {}
    depth: dict[int, Path] = {}
    for entry in directory.iterdir():
        match = frame_re.match(entry.name)
        if match is None or not entry.is_file():
            continue
        index = int(match[1])
        table = depth if match[2] else rgb
        if index in table:
            raise DataError(
                f"{entry}: frame {index} of sequence {name} also exists as {table[index]}"
            )
        table[index] = entry
    if not rgb and not depth:
        return None
    no_depth = sorted(set(rgb) - set(depth))
    if no_depth:
        expected = directory / f"{name}_{no_depth[0]}_depth.png"
        raise DataError(f"{rgb[no_depth[0]]}: RGB frame has no depth image ({expected})")
    no_rgb = sorted(set(depth) - set(rgb))
    if no_rgb:
        expected = directory / f"{name}_{no_rgb[0]}.png"
        raise DataError(f"{depth[no_rgb[0]]}: depth frame has no RGB image ({expected})")
    if 0 in rgb:
        raise DataError(f"{rgb[0]}: frame indices start at 1")
    frames = tuple(
        FrameRef(sequence=name, index=i, rgb_path=rgb[i], depth_path=depth[i]) for i in sorted(rgb)
    )
    missing = sorted(set(range(1, max(rgb) + 1)) - set(rgb))
    labels = labels_path(root, scene, name)
    seq = Sequence(
        scene=scene,
        name=name,
        directory=directory,
        frames=frames,
        labels_path=labels if labels.is_file() else None,
        missing=tuple(missing),
    )
    warning = seq.gap_warning()
    if warning:
        # counted in results/<experiment>/qc/warnings.tsv (rliac.qc)
        log.warning("%s", warning)
    return seq


def index_dataset(root: PathLike) -> dict[str, Sequence]:
    """Find every sequence under a dataset root.

    A sequence is a directory ``<root>/<scene>/<scene>_<k>`` containing at least one
    file ``<scene>_<k>_<i>.png`` or ``<scene>_<k>_<i>_depth.png``.  Other files and
    directories are ignored.

    Parameters
    ----------
    root : path
        Dataset root (the directory holding the scene directories).

    Returns
    -------
    dict of str to Sequence
        Sequences by name, ordered by scene name and then numerically by ``k``
        (``desk_2`` before ``desk_10``); frames within a sequence are ordered
        numerically by index.

    Raises
    ------
    DataError
        If ``root`` is not a directory or holds no sequence, if an RGB frame has no
        depth image or vice versa, or if a frame index appears twice (``_01`` and
        ``_1``).
    """
    root = Path(root)
    if not root.is_dir():
        raise DataError(f"{root}: dataset root does not exist or is not a directory")
    sequences: dict[str, Sequence] = {}
    try:
        scene_dirs = sorted(p for p in root.iterdir() if p.is_dir())
        for scene_dir in scene_dirs:
            scene = scene_dir.name
            for seq_dir in sorted(p for p in scene_dir.iterdir() if p.is_dir()):
                match = _SEQUENCE_RE.match(seq_dir.name)
                if match is None or match["scene"] != scene:
                    continue
                sequence = _index_sequence(scene, seq_dir, root)
                if sequence is not None:
                    sequences[sequence.name] = sequence
    except OSError as exc:
        raise DataError(f"{root}: cannot list dataset: {exc}") from None
    if not sequences:
        raise DataError(
            f"{root}: no sequence found (expected <scene>/<scene>_<k>/<scene>_<k>_<i>.png "
            "and ..._depth.png)"
        )
    return {name: sequences[name] for name in sorted(sequences, key=_natural_key)}


# --------------------------------------------------------------------------- images


def _open_image(path: PathLike, what: str) -> tuple[np.ndarray, str, str]:
    """Decode an image file completely.

    Returns
    -------
    pixels : np.ndarray
        As decoded by Pillow.
    mode : str
        Pillow mode (``"RGB"``, ``"L"``, ``"I;16"``, ...).
    rawmode : str
        Pixel layout in the file (``"RGB;16B"`` for 16-bit RGB, which Pillow
        silently reduces to 8-bit ``"RGB"``).
    """
    from PIL import Image, UnidentifiedImageError  # here: most importers read no image

    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: {what} file does not exist")
    try:
        with Image.open(path) as im:
            rawmode = im.mode
            if im.tile:
                args = im.tile[0].args
                if isinstance(args, str):
                    rawmode = args
                elif isinstance(args, tuple) and args and isinstance(args[0], str):
                    rawmode = args[0]
            im.load()
            mode = im.mode
            pixels = np.array(im)
    except (UnidentifiedImageError, Image.DecompressionBombError) as exc:
        raise DataError(f"{path}: not a readable {what} image ({exc})") from None
    except (OSError, ValueError, SyntaxError, EOFError) as exc:
        raise DataError(f"{path}: corrupt or unreadable {what} image ({exc})") from None
    return pixels, mode, rawmode


def read_rgb(path: PathLike) -> np.ndarray:
    """Read an 8-bit colour image.

    Parameters
    ----------
    path : path
        PNG (or any lossless format Pillow reads) with 8-bit RGB pixels.

    Returns
    -------
    np.ndarray
        (H, W, 3) uint8.

    Raises
    ------
    DataError
        If the file is missing, corrupt, or not 8-bit 3-channel RGB (grayscale,
        palette, RGBA and 16-bit images are refused).
    """
    pixels, mode, rawmode = _open_image(path, "RGB")
    if mode != "RGB" or "16" in rawmode:
        layout = rawmode if rawmode != mode else mode
        raise DataError(f"{path}: expected an 8-bit RGB image, found mode {layout}")
    return np.ascontiguousarray(pixels, dtype=np.uint8)


def read_depth(path: PathLike) -> np.ndarray:
    """Read a 16-bit depth image in millimetres.

    Parameters
    ----------
    path : path
        16-bit single-channel PNG.

    Returns
    -------
    np.ndarray
        (H, W) uint16 depth in millimetres, 0 = no measurement.

    Raises
    ------
    DataError
        If the file is missing, corrupt, not single-channel, or not 16-bit.
    """
    pixels, mode, rawmode = _open_image(path, "depth")
    if mode not in ("I;16", "I;16B", "I;16L") and not (mode == "I" and "16" in rawmode):
        raise DataError(
            f"{path}: expected a 16-bit single-channel depth image (millimetres), "
            f"found mode {rawmode}"
        )
    if pixels.ndim != 2:
        raise DataError(f"{path}: expected a single-channel depth image, shape {pixels.shape}")
    if pixels.dtype != np.uint16:
        if pixels.min(initial=0) < 0 or pixels.max(initial=0) > 65535:
            raise DataError(f"{path}: depth values outside the 16-bit range")
        pixels = pixels.astype(np.uint16)
    return np.ascontiguousarray(pixels, dtype=np.uint16)


def read_frame(frame: FrameRef) -> tuple[np.ndarray, np.ndarray]:
    """Read one RGB-D frame.

    Returns
    -------
    rgb : np.ndarray
        (H, W, 3) uint8.
    depth_mm : np.ndarray
        (H, W) uint16 millimetres, 0 = no measurement.

    Raises
    ------
    DataError
        If either file is bad, or the two images differ in size (naming both files).
    """
    rgb = read_rgb(frame.rgb_path)
    depth_mm = read_depth(frame.depth_path)
    if rgb.shape[:2] != depth_mm.shape:
        raise DataError(
            f"{frame.rgb_path} is {rgb.shape[1]}x{rgb.shape[0]} but {frame.depth_path} is "
            f"{depth_mm.shape[1]}x{depth_mm.shape[0]}: RGB and depth sizes differ"
        )
    return rgb, depth_mm


def write_rgb(path: PathLike, rgb: np.ndarray) -> None:
    """Write an 8-bit colour PNG atomically.

    Parameters
    ----------
    path : path
        Destination ``.png``.
    rgb : np.ndarray
        (H, W, 3) uint8.

    Raises
    ------
    ValueError
        If ``rgb`` is not (H, W, 3) uint8.
    """
    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"write_rgb: expected (H, W, 3) uint8, got {rgb.shape} {rgb.dtype}")
    from PIL import Image

    image = Image.fromarray(np.ascontiguousarray(rgb))
    with atomic_path(path) as tmp:
        image.save(tmp, format="PNG", compress_level=PNG_COMPRESS_LEVEL)


def write_depth(path: PathLike, depth_mm: np.ndarray) -> None:
    """Write a 16-bit single-channel depth PNG atomically.

    Parameters
    ----------
    path : path
        Destination ``.png``.
    depth_mm : np.ndarray
        (H, W) uint16 depth in millimetres, 0 = no measurement.

    Raises
    ------
    ValueError
        If ``depth_mm`` is not a 2-D uint16 array (no implicit conversion: a float
        depth in metres must be converted by the caller).
    """
    depth_mm = np.asarray(depth_mm)
    if depth_mm.dtype.kind != "u" or depth_mm.dtype.itemsize != 2 or depth_mm.ndim != 2:
        raise ValueError(
            f"write_depth: expected (H, W) uint16 millimetres, got {depth_mm.shape} "
            f"{depth_mm.dtype}"
        )
    from PIL import Image

    native = np.ascontiguousarray(depth_mm, dtype=np.dtype("<u2"))
    image = Image.fromarray(native)
    if image.mode != "I;16":
        raise AssertionError(f"Pillow made mode {image.mode} from uint16")
    with atomic_path(path) as tmp:
        image.save(tmp, format="PNG", compress_level=PNG_COMPRESS_LEVEL)


# --------------------------------------------------------------------------- boxes


def _scalar(value: Any, field: str, where: str) -> int:
    arr = np.asarray(value)
    if arr.size != 1 or arr.dtype.kind not in "biuf":
        raise DataError(f"{where}: field {field!r} is not a number ({value!r})")
    number = float(arr.reshape(()))
    if not np.isfinite(number) or number != round(number):
        raise DataError(f"{where}: field {field!r} is not an integer ({number!r})")
    return int(round(number))


def _text(value: Any, field: str, where: str) -> str:
    if isinstance(value, str):
        return value
    arr = np.asarray(value)
    if arr.dtype.kind == "U":
        return "".join(str(s) for s in arr.ravel())
    if arr.size == 0 and arr.dtype.kind in "fO":  # an empty MATLAB char array ''
        return ""
    raise DataError(f"{where}: field {field!r} is not text ({value!r})")


def _cell_boxes(cell: Any, where: str) -> list[Box]:
    arr = np.asarray(cell)
    if arr.size == 0:
        return []
    if arr.dtype.names is None:
        raise DataError(f"{where}: expected a struct array of boxes, found {arr.dtype}")
    missing = [f for f in _BOX_FIELDS if f not in arr.dtype.names]
    if missing:
        raise DataError(f"{where}: box struct lacks field(s) {', '.join(missing)}")
    boxes = []
    for j, record in enumerate(arr.ravel()):
        at = f"{where}, box {j + 1}"
        box = Box(
            category=_text(record["category"], "category", at),
            instance=_scalar(record["instance"], "instance", at),
            top=_scalar(record["top"], "top", at),
            bottom=_scalar(record["bottom"], "bottom", at),
            left=_scalar(record["left"], "left", at),
            right=_scalar(record["right"], "right", at),
        )
        if box.top > box.bottom or box.left > box.right:
            raise DataError(
                f"{at}: empty box (top={box.top}, bottom={box.bottom}, "
                f"left={box.left}, right={box.right})"
            )
        boxes.append(box)
    return boxes


def read_boxes(mat_path: PathLike) -> list[list[Box]]:
    """Read a labels ``.mat`` file.

    Parameters
    ----------
    mat_path : path
        MATLAB v5 file with a 1xN cell array ``bboxes`` (see the module docstring).

    Returns
    -------
    list of list of Box
        One list per cell (frame), possibly empty, in file order.

    Raises
    ------
    DataError
        If the file is missing, not a MAT file, lacks ``bboxes``, or a cell is not
        a struct array with the expected fields and integral coordinates.
    """
    import scipy.io  # here: most importers read no labels

    mat_path = Path(mat_path)
    if not mat_path.is_file():
        raise DataError(f"{mat_path}: labels file does not exist")
    try:
        # No squeeze_me: it would collapse a 1-frame file's cell array and a
        # one-box struct array into scalars.  Unsqueezed, every level is an array.
        content = scipy.io.loadmat(mat_path, squeeze_me=False, struct_as_record=True)
    except Exception as exc:  # scipy raises ValueError, TypeError, OSError, ...
        raise DataError(f"{mat_path}: not a readable MAT file ({exc})") from None
    if "bboxes" not in content:
        found = ", ".join(k for k in content if not k.startswith("__")) or "none"
        raise DataError(f"{mat_path}: no variable 'bboxes' (found: {found})")
    cells = np.asarray(content["bboxes"])
    if cells.dtype != object:
        if cells.size == 0:
            return []
        raise DataError(f"{mat_path}: 'bboxes' is not a cell array (dtype {cells.dtype})")
    if cells.ndim > 2 or (cells.ndim == 2 and min(cells.shape) > 1):
        raise DataError(f"{mat_path}: 'bboxes' is not a 1xN cell array (shape {cells.shape})")
    return [
        _cell_boxes(cell, f"{mat_path}: frame cell {i + 1}")
        for i, cell in enumerate(cells.ravel(order="F"))
    ]


def write_boxes(mat_path: PathLike, boxes: list[list[Box]]) -> None:
    """Write a labels ``.mat`` file atomically, in the dataset's own structure.

    Parameters
    ----------
    mat_path : path
        Destination ``.mat``.
    boxes : list of list of Box
        One list per frame; an empty list becomes an empty cell (``[]``).

    Notes
    -----
    ``bboxes`` is written as a 1xN cell array of 1xM struct arrays with the fields
    ``category`` (char) and ``instance, top, bottom, left, right`` (double), MAT v5
    with compression, as in the original dataset.
    """
    import scipy.io

    dtype = [(name, object) for name in _BOX_FIELDS]
    cells = np.empty((1, len(boxes)), dtype=object)
    for i, frame_boxes in enumerate(boxes):
        if len(frame_boxes) == 0:
            cells[0, i] = np.zeros((0, 0), dtype=np.float64)
            continue
        struct = np.empty((1, len(frame_boxes)), dtype=dtype)
        for j, box in enumerate(frame_boxes):
            if not isinstance(box, Box):
                raise TypeError(f"write_boxes: frame {i + 1} item {j + 1} is not a Box: {box!r}")
            struct[0, j] = (
                str(box.category),
                float(box.instance),
                float(box.top),
                float(box.bottom),
                float(box.left),
                float(box.right),
            )
        cells[0, i] = struct
    with atomic_path(mat_path) as tmp:
        scipy.io.savemat(tmp, {"bboxes": cells}, format="5", do_compression=True, oned_as="row")
        # SciPy writes the creation time into the 116-byte text header; a fixed header
        # makes the file depend on its content only (byte-identical reruns).
        with open(tmp, "r+b") as fh:
            fh.write(MAT_HEADER)
