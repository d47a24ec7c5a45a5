"""Saving matplotlib figures: atomically, and so that the same figure gives the same bytes.

Every figure of the workflow is written through :func:`save_figure`: each output under a
temporary name next to it, renamed into place only once complete (:mod:`rliac.atomic`),
in the format its suffix names, without creation dates and with the settings that reach
the file fixed, whatever the user's ``matplotlibrc`` says.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from rliac.atomic import atomic_path

if TYPE_CHECKING:
    from matplotlib.figure import Figure

PathLike = str | os.PathLike[str]

FORMATS = ("png", "pdf", "svg")

# no dates in the files: the same figure gives the same bytes
_METADATA: dict[str, dict[str, None]] = {
    "png": {},  # Agg writes no date, only the "Software" key (matplotlib's version)
    "pdf": {"CreationDate": None},
    "svg": {"Date": None},
}

# the settings read while a file is written; fixed so a user's matplotlibrc changes nothing
_SAVE_RC = {
    "savefig.bbox": "standard",  # not "tight": the figure's own size
    "savefig.transparent": False,
    "savefig.facecolor": "auto",
    "savefig.edgecolor": "auto",
    "svg.hashsalt": "rliac",  # SVG ids are hashed with a random salt unless this is set
    "svg.fonttype": "path",
    "pdf.fonttype": 3,
    "pdf.compression": 6,
}


def _format(path: Path) -> str:
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise ValueError(
            f"{path}: cannot save a figure as {path.suffix or 'a file without suffix'!r} "
            f"(expected one of {', '.join('.' + f for f in FORMATS)})"
        )
    return fmt


def save_figure(fig: Figure, outputs: Sequence[PathLike], dpi: float = 150) -> list[Path]:
    """Write ``fig`` to every path of ``outputs``, in the format its suffix names
    (``.png``, ``.pdf`` or ``.svg``), at ``dpi`` (raster parts of PDF/SVG too).

    Each file is written atomically: on an error no partial file is left behind and an
    existing file of that name is untouched. Every suffix is checked before anything is
    written (a :class:`ValueError` names a bad one). Output is byte-reproducible: the
    same figure gives the same bytes (no creation dates, SVG ids hashed with a fixed
    salt, the save-time settings fixed). The figure is not closed.

    Returns the paths written, in order."""
    import matplotlib as mpl

    paths = [Path(p) for p in outputs]
    formats = [_format(p) for p in paths]
    with mpl.rc_context(_SAVE_RC):
        for path, fmt in zip(paths, formats, strict=True):
            with atomic_path(path) as tmp:
                fig.savefig(tmp, format=fmt, dpi=dpi, metadata=_METADATA[fmt])
    return paths
