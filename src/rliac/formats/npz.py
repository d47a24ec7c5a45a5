"""Reproducible ``.npz`` files.

``numpy.savez_compressed`` stamps every member with the current time, so the same
arrays give different bytes on every run.  :func:`savez_compressed` writes the same
format (a zip of ``.npy`` members, deflated; ``numpy.load`` reads it) with a fixed
timestamp, so equal arrays give byte-identical files.
"""

from __future__ import annotations

import zipfile
from typing import IO, Any

import numpy as np

_EPOCH = (1980, 1, 1, 0, 0, 0)


def savez_compressed(fh: IO[bytes], **arrays: Any) -> None:
    """Write ``arrays`` to the binary file ``fh`` as a compressed, reproducible ``.npz``."""
    with zipfile.ZipFile(fh, mode="w", compression=zipfile.ZIP_DEFLATED, allowZip64=True) as zf:
        for name, value in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            with zf.open(info, mode="w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)
