"""Atomic file and directory writes.

Outputs are written under a temporary name in the destination's own directory and
renamed into place only once complete, so a crash or an error never leaves a
half-written output behind (and Snakemake never mistakes one for a finished job).

A process killed outright (``kill -9``, a node lost) cannot remove its temporary
folder; :func:`atomic_dir` therefore names its temporary folders
``.<name>.<host>-<pid>.XXXXXXXX.tmp`` and, each time it writes ``<name>`` again,
first removes the temporary folders of earlier writes of the same output whose
process is gone (this host: the process no longer exists; another host: older than
:data:`FOREIGN_STALE_S`).
"""

from __future__ import annotations

import contextlib
import errno
import logging
import os
import re
import shutil
import socket
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

log = logging.getLogger(__name__)

#: Temporary folders made on another host are removed once this old (seconds).
FOREIGN_STALE_S = 24 * 3600.0

# What follows ".<name>." in a temporary folder's name: the writer's host and process
# id (absent in folders of earlier versions), mkdtemp's 8 random characters, the kind.
_LEFTOVER_RE = re.compile(
    r"(?:(?P<host>[A-Za-z0-9-]*)-(?P<pid>[0-9]+)\.)?[A-Za-z0-9_]{8}\.(?:tmp|old)"
)


#: Errors of the file system that, without a file name, are the write's (a full disk, a
#: quota, a file too large, a read-only file system, an I/O error).
_WRITE_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EIO})


def _name_destination(exc: BaseException, tmp: Path, path: Path) -> None:
    """Make an :class:`OSError` of a write to ``tmp`` name ``path``, the output the user
    knows: a file name under ``tmp`` is shown under ``path``, and a write error without
    a file name (a full disk in ``write()``) gets ``path``."""
    if not isinstance(exc, OSError):
        return
    if isinstance(exc.filename, str) and exc.filename.startswith(str(tmp)):
        exc.filename = str(path) + exc.filename[len(str(tmp)) :]
    elif exc.filename is None and exc.errno in _WRITE_ERRNOS:
        exc.filename = str(path)


def _mkdtemp(prefix: str, path: Path) -> Path:
    """A new temporary folder ``<prefix>XXXXXXXX.tmp`` next to ``path``; an error names
    ``path`` (the output the user knows), not the temporary name."""
    try:
        return Path(tempfile.mkdtemp(prefix=prefix, suffix=".tmp", dir=path.parent))
    except OSError as exc:
        exc.filename = str(path)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _host() -> str:
    """This machine's short host name, reduced to the characters of a folder name."""
    name = socket.gethostname().split(".")[0]
    return re.sub(r"[^A-Za-z0-9-]", "-", name) or "host"


def _alive(pid: int) -> bool:
    """Whether process ``pid`` exists on this machine."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # exists, owned by someone else
    except OverflowError:
        return False
    return True


def _is_stale(entry: os.DirEntry, match: re.Match[str], host: str) -> bool:
    """Whether the temporary folder ``entry`` was left by a writer that is gone."""
    if match["pid"] is None:
        return True  # written before folders carried their writer: none is running now
    if match["host"] == host:
        return not _alive(int(match["pid"]))
    try:
        age_s = time.time() - entry.stat(follow_symlinks=False).st_mtime
    except FileNotFoundError:
        return False
    return age_s > FOREIGN_STALE_S


def remove_leftovers(path: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary folders that killed writes of the folder ``path`` left.

    Only hidden folders ``.<name>.*.tmp`` / ``.<name>.*.old`` next to ``path`` whose
    writer is gone are removed (see the module docstring); returns them.
    """
    path = Path(path)
    prefix = f".{path.name}."
    host = _host()
    removed = []
    try:
        entries = list(os.scandir(path.parent))
    except FileNotFoundError:
        return removed
    for entry in entries:
        if not entry.name.startswith(prefix):
            continue
        match = _LEFTOVER_RE.fullmatch(entry.name[len(prefix) :])
        if match is None or not entry.is_dir(follow_symlinks=False):
            continue
        if _is_stale(entry, match, host):
            shutil.rmtree(entry.path, ignore_errors=True)
            if not os.path.lexists(entry.path):
                removed.append(Path(entry.path))
                log.warning("removed %s, left by an interrupted write of %s", entry.path, path)
    return removed


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it to ``path`` on success.

    The parent directory is created if needed.  On an exception the temporary file
    is removed and ``path`` is left untouched.  Keeps the file suffix so that
    libraries which pick a format from the extension still work.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd, name = tempfile.mkstemp(
            prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent
        )
    except OSError as exc:  # it names the temporary file: name the output instead
        exc.filename = str(path)
        raise
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        # mkstemp makes the file private (0600); give it the usual permissions
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        _name_destination(exc, tmp, path)
        raise


def _temporary_folder(path: Path) -> tuple[str, Path]:
    """A fresh temporary folder next to ``path`` (its parent made if need be, the
    leftovers of killed writes of ``path`` removed first) and the prefix of its name."""
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_leftovers(path)
    prefix = f".{path.name}.{_host()}-{os.getpid()}."
    return prefix, _mkdtemp(prefix, path)


@contextlib.contextmanager
def atomic_dir(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a fresh temporary directory next to ``path``; move it to ``path`` on success.

    An existing ``path`` is replaced only after the new content is complete.  On an
    exception the temporary directory is removed and ``path`` is left untouched.
    Temporary folders that killed earlier writes of ``path`` left are removed first
    (:func:`remove_leftovers`).
    """
    path = Path(path)
    prefix, tmp = _temporary_folder(path)
    try:
        yield tmp
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes the folder private (0700)
        if path.exists():
            old = Path(tempfile.mkdtemp(prefix=prefix, suffix=".old", dir=path.parent))
            os.replace(path, old / path.name)
            os.replace(tmp, path)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, path)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        _name_destination(exc, tmp, path)
        raise


@contextlib.contextmanager
def staging_dir(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a fresh temporary directory next to ``path``, removed on leaving (whatever
    is still in it), for a caller that moves its content into ``path`` itself.

    It is named like :func:`atomic_dir`'s temporary folders, so that one a killed
    process left is removed by the next write (:func:`remove_leftovers`).
    """
    prefix, tmp = _temporary_folder(Path(path))
    try:
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` atomically (UTF-8)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
