"""Import Open3D on machines with or without the system libusb.

Open3D 0.20 links against ``libusb-1.0.so.0``.  Debian's ``libusb-1.0-0`` provides it
system-wide (the bootstrap script installs it when run as root).  Without root, the
PyPI package ``libusb-package`` ships the library; it is loaded with ``RTLD_GLOBAL``
before Open3D is imported so that the dynamic linker finds it.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
from types import ModuleType


@functools.cache
def _preload_libusb() -> str | None:
    """Make ``libusb-1.0`` resolvable; return where it came from (None: not found)."""
    if ctypes.util.find_library("usb-1.0"):
        return "system"
    try:
        import libusb_package
    except ImportError:  # pragma: no cover - libusb-package is a pinned dependency
        return None
    path = libusb_package.get_library_path()
    if path is None:  # pragma: no cover
        return None
    ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
    return str(path)


def import_open3d() -> ModuleType:
    """Return the ``open3d`` module, loading libusb first if the system lacks it."""
    _preload_libusb()
    import open3d

    return open3d
