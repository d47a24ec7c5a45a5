"""Index a dataset folder, check the sequences an experiment uses, build its manifest."""

from __future__ import annotations

import logging
from pathlib import Path

from rliac.errors import DataError
from rliac.formats.frames import Intrinsics, index_dataset, read_frame
from rliac.formats.manifest import Manifest, SequenceEntry

log = logging.getLogger(__name__)


def build_manifest(
    source: str,
    dataset_root: str | Path,
    groundtruth_root: str | Path | None,
    intrinsics: Intrinsics,
    sequences: list[tuple[str, str, str]],
    *,
    check_all_frames: bool = False,
) -> Manifest:
    """Check that every ``(scene, sequence, role)`` exists under ``dataset_root``.

    Reads the first frame of every sequence (every frame with ``check_all_frames``) so that
    a corrupt file, a missing depth image or a size that does not match the intrinsics is
    reported now, naming the file, rather than in the middle of a later stage.
    """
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
        n_boxes = len(seq.boxes())  # parses the .mat: a malformed label file fails here
        log.info(
            "%s (%s): %d frames %dx%d, labels: %s",
            name,
            role,
            len(seq),
            width,
            height,
            seq.labels_path if seq.labels_path else "none",
        )
        del n_boxes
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
    )
