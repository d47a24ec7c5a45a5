"""What an experiment reads of an extracted dataset, and a fingerprint of it.

The workflow's dataset manifest depends on the files of the configured sequences
(``<root>/<scene>/<sequence>/`` and ``<root>/<scene>/<sequence>.mat``).  Declared as
the rule's inputs, those folders and label files make Snakemake rerun the manifest when
one appears, disappears or is replaced; the :func:`fingerprint` of every file in them
(name, size and modification time, no content read, so it is cheap enough to compute
each time the workflow starts) is a parameter of the rule, so that a frame changed in
place, even with an older modification time, reruns it too.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable
from pathlib import Path

from rliac.data.download import locate_dataset_root
from rliac.errors import DataError

__all__ = ["dataset_root", "fingerprint", "sequence_paths"]

PathLike = str | os.PathLike[str]


def dataset_root(root: PathLike) -> Path:
    """The folder under ``root`` holding the scene folders, or ``root`` if none is found
    (the manifest then reports what is missing)."""
    try:
        return locate_dataset_root(Path(root))
    except DataError:
        return Path(root)


def sequence_paths(root: PathLike, sequences: Iterable[tuple[str, str, str]]) -> list[Path]:
    """The frame folders and label files of ``(scene, sequence, role)`` under the dataset
    ``root`` (see :func:`dataset_root`) that exist, in configuration order."""
    base = dataset_root(root)
    out = []
    for scene, sequence, _role in sequences:
        for path in (base / scene / sequence, base / scene / f"{sequence}.mat"):
            if path.exists():
                out.append(path)
    return out


def fingerprint(root: PathLike, sequences: Iterable[tuple[str, str, str]]) -> str:
    """sha256 (hex) of the name, size and modification time (ns) of every file of the
    sequences' folders and label files (:func:`sequence_paths`), and of the folder they
    were found in."""
    base = dataset_root(root)
    digest = hashlib.sha256(f"{base}\n".encode())
    for path in sequence_paths(root, sequences):
        files = [path] if path.is_file() else sorted(p for p in path.iterdir() if p.is_file())
        for file in files:
            st = file.stat()
            rel = file.relative_to(base).as_posix()
            digest.update(f"{rel}\t{st.st_size}\t{st.st_mtime_ns}\n".encode())
    return digest.hexdigest()
