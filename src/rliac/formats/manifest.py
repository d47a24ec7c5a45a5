"""The dataset manifest: which sequences an experiment uses and where they are.

``results/<experiment>/data/dataset.json`` is written once the data stage is done and is
the only thing later stages need to find their input frames::

    {
      "source": "synthetic",                     # or "rgbd-scenes"
      "dataset_root": "results/default/data/rgbd-scenes",   # RGB-D Scenes v1 layout
      "groundtruth_root": "results/default/data/groundtruth",  # null for real data
      "intrinsics": {"fx": 570.3, "fy": 570.3, "cx": 319.5, "cy": 239.5,
                     "width": 640, "height": 480},
      "groundtruth_source": "labels",            # or "segmentation" (groundtruth.source)
      "sequences": [
        {"scene": "room1", "sequence": "room1_1", "role": "room",
         "frames": 180, "width": 640, "height": 480, "labels": true},
        {"scene": "background", "sequence": "background_1", "role": "corridor", ...}
      ]
    }

``labels`` says whether the sequence has a ``.mat`` labels file; with
``groundtruth_source`` ``"labels"`` every real room sequence has one
(:func:`rliac.data.prepare.build_manifest` refuses it otherwise).  A manifest without
``groundtruth_source`` (written before the key existed) reads as ``"labels"``.

Paths are as the workflow sees them (relative to its working directory, unless they
were given as absolute paths in the configuration).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from rliac.atomic import write_text
from rliac.errors import DataError
from rliac.formats.frames import Intrinsics

ROLES = ("room", "corridor")


@dataclass(frozen=True)
class SequenceEntry:
    scene: str
    sequence: str
    role: str
    frames: int
    width: int
    height: int
    labels: bool


@dataclass(frozen=True)
class Manifest:
    source: str
    dataset_root: str
    groundtruth_root: str | None
    intrinsics: Intrinsics
    sequences: tuple[SequenceEntry, ...] = field(default_factory=tuple)
    groundtruth_source: str = "labels"

    def to_dict(self) -> dict[str, Any]:
        return {
            "source": self.source,
            "dataset_root": self.dataset_root,
            "groundtruth_root": self.groundtruth_root,
            "intrinsics": self.intrinsics.to_dict(),
            "groundtruth_source": self.groundtruth_source,
            "sequences": [asdict(s) for s in self.sequences],
        }

    def sequence(self, name: str) -> SequenceEntry:
        for s in self.sequences:
            if s.sequence == name:
                return s
        raise KeyError(name)


def write_manifest(path: str | Path, manifest: Manifest) -> None:
    """Write the manifest atomically as indented JSON."""
    write_text(path, json.dumps(manifest.to_dict(), indent=2, sort_keys=False) + "\n")


def read_manifest(path: str | Path) -> Manifest:
    """Read a manifest; :class:`DataError` naming the file if it is missing or malformed."""
    path = Path(path)
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
        seqs = tuple(SequenceEntry(**s) for s in d["sequences"])
        for s in seqs:
            if s.role not in ROLES:
                raise ValueError(f"role {s.role!r} of {s.sequence} is not one of {ROLES}")
        return Manifest(
            source=d["source"],
            dataset_root=d["dataset_root"],
            groundtruth_root=d.get("groundtruth_root"),
            intrinsics=Intrinsics.from_dict(d["intrinsics"]),
            sequences=seqs,
            groundtruth_source=d.get("groundtruth_source", "labels"),
        )
    except FileNotFoundError:
        raise DataError(f"dataset manifest not found: {path}") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise DataError(f"{path}: malformed dataset manifest: {exc}") from None
