"""Errors that reach the user.

Every error raised for bad input (a corrupt image, a missing file, a malformed
configuration) is a :class:`RliacError`.  Its message names the offending file or
configuration key; the ``rliac`` command prints it without a traceback and exits
with status 2.
"""

from __future__ import annotations

import os


class RliacError(Exception):
    """Base class of every error caused by the user's input or environment."""


class ConfigError(RliacError):
    """A configuration file or key is invalid."""


class DataError(RliacError):
    """An input data file is missing, unreadable or malformed."""


class DownloadError(RliacError):
    """A download failed, or its content did not match the expected checksum."""


def os_error_message(exc: OSError, replace: tuple[str, str] | None = None) -> str:
    """One line for an error of the file system: the path(s) and the cause.

    ``replace`` is ``(temporary, final)``: a path that starts with ``temporary`` (a
    staging folder) is shown under ``final``, where the user will look for it.
    """

    def shown(name: object) -> str:
        text = os.fsdecode(name) if isinstance(name, (str, bytes, os.PathLike)) else str(name)
        if replace is not None and text.startswith(replace[0]):
            text = replace[1] + text[len(replace[0]) :]
        return text

    cause = exc.strerror or str(exc) or type(exc).__name__
    if exc.filename is None:
        return cause
    if exc.filename2 is not None:
        return f"{shown(exc.filename)} -> {shown(exc.filename2)}: {cause}"
    return f"{shown(exc.filename)}: {cause}"
