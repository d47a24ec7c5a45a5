"""Errors that reach the user.

Every error raised for bad input (a corrupt image, a missing file, a malformed
configuration) is a :class:`RliacError`.  Its message names the offending file or
configuration key; the ``rliac`` command prints it without a traceback and exits
with status 2.
"""

from __future__ import annotations


class RliacError(Exception):
    """Base class of every error caused by the user's input or environment."""


class ConfigError(RliacError):
    """A configuration file or key is invalid."""


class DataError(RliacError):
    """An input data file is missing, unreadable or malformed."""


class DownloadError(RliacError):
    """A download failed, or its content did not match the expected checksum."""
