"""Index a dataset folder, check the sequences an experiment uses, build its manifest.

Labels
------
The evaluation masks of a real room sequence come from its bounding boxes
(``<root>/<scene>/<sequence>.mat``, :func:`rliac.formats.frames.read_boxes`), unless
the configuration says ``groundtruth.source: segmentation``.  Without them every
evaluation mask would hold nothing salient and every room error would be 1, so a room
sequence whose labels file is missing, or has another number of cells than the
sequence has frames, stops :func:`build_manifest` (``rliac prepare``, the workflow's
``dataset_manifest`` rule) and :func:`check_labels` (the workflow, before any job),
naming the file.  Corridor sequences (the dataset's ``background`` scene) have no
labels and need none.  A box that reaches outside the image is logged as a warning
(the masks clip it to the image) and counted in the QC warnings table (:mod:`rliac.qc`).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from rliac.errors import ConfigError, DataError
from rliac.formats.frames import (
    Box,
    Intrinsics,
    Sequence,
    index_dataset,
    labels_path,
    read_frame,
)
from rliac.formats.manifest import Manifest, SequenceEntry

log = logging.getLogger(__name__)

GROUNDTRUTH_SOURCES = ("labels", "segmentation")
"""Values of ``groundtruth.source``: the dataset's labels (exact masks on the synthetic
building, the ``.mat`` boxes on real data), or the depth segmentation of the frames."""


def _boxes_outside(boxes: list[list[Box]], width: int, height: int) -> list[tuple[int, Box]]:
    """``(frame cell, box)`` of every box reaching outside a ``width`` x ``height`` image."""
    return [
        (i + 1, b)
        for i, cell in enumerate(boxes)
        for b in cell
        if b.top < 1 or b.left < 1 or b.bottom > height or b.right > width
    ]


def check_sequence_labels(
    seq: Sequence, role: str, width: int, height: int, *, required: bool
) -> int:
    """Check the labels of one sequence; return its number of boxes.

    Parameters
    ----------
    seq : Sequence
        From :func:`rliac.formats.frames.index_dataset`.
    role : str
        ``"room"`` or ``"corridor"``; only rooms need labels.
    width, height : int
        Frame size, for the boxes-outside-the-image warning.
    required : bool
        Whether a room needs its labels file (real data with ``groundtruth.source:
        labels``).

    Raises
    ------
    DataError
        If a required labels file is missing, is malformed, or has another number of
        frame cells than the sequence has frames (naming the file).
    """
    if seq.labels_path is None:
        if required and role == "room":
            expected = labels_path(seq.directory.parents[1], seq.scene, seq.name)
            raise DataError(
                f"{expected}: labels file of room sequence '{seq.name}' does not exist; the "
                f"evaluation masks are made from its boxes (set groundtruth.source: "
                f"segmentation to evaluate against the depth segmentation instead)"
            )
        return 0
    boxes = seq.boxes()  # a malformed file, or one cell per frame not met, fails here
    warning = boxes_outside_warning(seq, boxes, width, height)
    if warning:
        # counted in results/<experiment>/qc/warnings.tsv (rliac.qc)
        log.warning("%s", warning[1])
    return sum(len(b) for b in boxes)


def boxes_outside_warning(
    seq: Sequence, boxes: list[list[Box]], width: int, height: int
) -> tuple[int, str] | None:
    """``(count, message)`` of the boxes of ``seq`` (``boxes``: :meth:`Sequence.boxes`)
    that reach outside a ``width`` x ``height`` image, or None if there is none."""
    outside = _boxes_outside(boxes, width, height)
    if not outside:
        return None
    cell, box = outside[0]
    return len(outside), (
        f"{seq.labels_path}: {len(outside)} box(es) reach outside the {width}x{height} "
        f"image, e.g. frame cell {cell}: {box.category} {box.instance} (top {box.top}, "
        f"bottom {box.bottom}, left {box.left}, right {box.right}); the masks clip them "
        "to the image"
    )


def build_manifest(
    source: str,
    dataset_root: str | Path,
    groundtruth_root: str | Path | None,
    intrinsics: Intrinsics,
    sequences: list[tuple[str, str, str]],
    *,
    check_all_frames: bool = False,
    groundtruth_source: str = "labels",
) -> Manifest:
    """Check that every ``(scene, sequence, role)`` exists under ``dataset_root``.

    Reads the first frame of every sequence (every frame with ``check_all_frames``) so that
    a corrupt file, a missing depth image or a size that does not match the intrinsics is
    reported now, naming the file, rather than in the middle of a later stage.  On real
    data (no ``groundtruth_root``) with ``groundtruth_source`` ``"labels"``, every room
    sequence needs its labels file, with one cell per frame (module docstring).
    """
    if groundtruth_source not in GROUNDTRUTH_SOURCES:
        raise ConfigError(
            f"groundtruth.source: expected one of {', '.join(GROUNDTRUTH_SOURCES)}, "
            f"got {groundtruth_source!r}"
        )
    required = groundtruth_root is None and groundtruth_source == "labels"
    index = index_dataset(dataset_root)
    entries = []
    for scene, name, role in sequences:
        if name not in index:
            known = ", ".join(sorted(index)) or "none"
            raise DataError(
                f"sequence '{name}' is not in the dataset at {dataset_root} "
                f"(sequences found: {known})"
            )
        seq = index[name]
        if seq.scene != scene:
            raise DataError(f"sequence '{name}' found in scene '{seq.scene}', expected '{scene}'")
        frames = seq.frames if check_all_frames else seq.frames[:1]
        height = width = 0
        for frame in frames:
            rgb, _depth = read_frame(frame)
            height, width = rgb.shape[:2]
        if (width, height) != (intrinsics.width, intrinsics.height):
            raise DataError(
                f"{seq.frames[0].rgb_path}: frames are {width}x{height} but the camera "
                f"intrinsics are for {intrinsics.width}x{intrinsics.height} (config key 'camera')"
            )
        n_boxes = check_sequence_labels(seq, role, width, height, required=required)
        log.info(
            "%s (%s): %d frames %dx%d, labels: %s",
            name,
            role,
            len(seq),
            width,
            height,
            f"{seq.labels_path} ({n_boxes} boxes)" if seq.labels_path else "none",
        )
        entries.append(
            SequenceEntry(
                scene=scene,
                sequence=name,
                role=role,
                frames=len(seq),
                width=width,
                height=height,
                labels=seq.labels_path is not None,
            )
        )
    return Manifest(
        source=source,
        dataset_root=str(dataset_root),
        groundtruth_root=None if groundtruth_root is None else str(groundtruth_root),
        intrinsics=intrinsics,
        sequences=tuple(entries),
        groundtruth_source=groundtruth_source,
    )


def check_labels(config: Mapping[str, Any]) -> None:
    """Stop a real-data experiment whose room sequences lack usable labels.

    For the workflow to call before any job (at parse time).  Does nothing for the
    synthetic building, with ``groundtruth.source: segmentation``, or while the dataset
    is still to be downloaded (no ``dataset.root``: :func:`build_manifest` checks the
    labels once it is there).  Otherwise reads the labels file of every room sequence
    (not the frames: their size is taken from the camera intrinsics).

    Raises
    ------
    DataError
        As :func:`check_sequence_labels`, or if a room sequence is not in the dataset.
    """
    import rliac.config
    from rliac.data.download import locate_dataset_root

    ds = config["dataset"]
    gt = config.get("groundtruth") or {}
    if ds["source"] == "synthetic" or gt.get("source", "labels") != "labels":
        return
    if not ds.get("root"):
        return
    root = locate_dataset_root(Path(ds["root"]))
    index = index_dataset(root)
    intrinsics = rliac.config.intrinsics(dict(config))
    for _scene, name, role in rliac.config.sequences(dict(config)):
        if role != "room":
            continue
        if name not in index:
            known = ", ".join(sorted(index)) or "none"
            raise DataError(
                f"sequence '{name}' is not in the dataset at {root} (sequences found: {known})"
            )
        check_sequence_labels(index[name], role, intrinsics.width, intrinsics.height, required=True)
