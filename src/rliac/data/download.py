"""Download, verify and unpack the UW RGB-D Scenes v1 dataset.

The dataset is laid out as ``<root>/<scene>/<scene>_<k>/<scene>_<k>_<i>.png`` (with
``_depth.png`` next to each colour frame) and ``<root>/<scene>/<scene>_<k>.mat`` for
the labels.  Its archives (URLs and sha256 checksums come from the configuration,
key ``dataset.archives``) are downloaded into a cache directory, verified, unpacked
into one staging tree and moved into place atomically, so that a failure at any step
never leaves a half-downloaded file or a half-extracted tree behind.

Extraction is defensive.  Every member of an archive is checked before anything is
written: only regular files and folders are extracted (no symbolic or hard links: the
dataset has none, and links are how a crafted archive writes outside the extraction
folder, e.g. CVE-2025-4517, which defeats the ``'data'`` filter of Python < 3.11.13), no
absolute paths, no ``..``, no device files, and every member's resolved destination
must lie inside the extraction folder; a tar archive must end with its end-of-archive
marker (an archive cut short between two members is refused).  The ``'data'`` filter
is applied on top (Python 3.11.4 and newer; on older 3.11 releases, which lack
extraction filters, members get the same changes of mode and owner here).  A download
never deletes or overwrites what it did not write: the extraction folder must be absent,
empty or an earlier extraction (it holds :data:`MARKER`, the record of the files it
wrote), which is then updated file by file from that record, the files added since kept;
the download cache must not lie inside it.  A compressed archive is read to its end, so
that its checksum (gzip's CRC-32 and length) is verified before anything is written.

Without network access, download the archives by other means and put them in the
cache directory (they are picked up there), or extract them and set the
configuration key ``dataset.root`` to the folder that holds the scene folders.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import http.client
import json
import logging
import lzma
import math
import os
import posixpath
import re
import shutil
import socket
import stat
import tarfile
import urllib.error
import urllib.parse
import urllib.request
import zipfile
import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from rliac.atomic import atomic_path, staging_dir, write_text
from rliac.errors import ConfigError, DataError, DownloadError, os_error_message
from rliac.formats.frames import index_dataset
from rliac.progressbar import Progress

__all__ = [
    "MARKER",
    "ROOT_CONFIG_KEY",
    "Archive",
    "archive_file_name",
    "download",
    "fetch_dataset",
    "locate_dataset_root",
    "safe_extract",
    "sha256sum",
]

#: Configuration key that points at an already extracted copy of the dataset.
ROOT_CONFIG_KEY = "dataset.root"
#: File that marks a folder as an extraction made here (JSON: the archives, their sha256,
#: the dataset root inside the folder and every file written, with its size and mtime);
#: only such a folder is ever updated, and only the files listed are replaced.
MARKER = ".rliac-download.json"

_LOG = logging.getLogger(__name__)
_CHUNK = 1 << 20
_MB = 1_000_000
_USER_AGENT = "rliac/0.1 (dataset download; Python urllib)"
_SHA256_RE = re.compile(r"[0-9a-f]{64}")
_DRIVE_RE = re.compile(r"[A-Za-z]:")
#: How many folder levels below the extracted folder are searched for the dataset root.
_MAX_ROOT_DEPTH = 3
#: Folders that archivers add and that never hold the dataset.
_IGNORED_DIRS = frozenset({"__MACOSX"})


@dataclass(frozen=True)
class Archive:
    """One archive of the dataset: where to download it and its expected checksum.

    ``sha256`` is a 64-digit hexadecimal string (case and surrounding blanks are
    ignored, an optional ``sha256:`` prefix is accepted) or ``None``: the archive is
    then not verified and a warning logs its computed checksum, to be put in the
    configuration.  An invalid value raises :class:`~rliac.errors.ConfigError`.
    """

    url: str
    sha256: str | None

    def __post_init__(self) -> None:
        if not isinstance(self.url, str) or not self.url.strip():
            raise ConfigError(f"dataset archive URL must be a non-empty string, got {self.url!r}")
        object.__setattr__(self, "url", self.url.strip())
        object.__setattr__(self, "sha256", _normalize_sha256(self.sha256, self.url))

    @property
    def file_name(self) -> str:
        """Name of the archive in the download cache (the last component of the URL path)."""
        return archive_file_name(self.url)


def _normalize_sha256(value: str | None, url: str) -> str | None:
    """Return ``value`` as 64 lower-case hex digits, or ``None`` when not given."""
    if value is None:
        return None
    if not isinstance(value, str):
        raise ConfigError(f"sha256 of {url} must be a string or null, got {value!r}")
    digest = value.strip().lower()
    digest = digest.removeprefix("sha256:").strip()
    if not digest:
        return None
    if not _SHA256_RE.fullmatch(digest):
        raise ConfigError(
            f"sha256 of {url} must be 64 hexadecimal digits (or null to skip the check), "
            f"got {value!r}"
        )
    return digest


def archive_file_name(url: str) -> str:
    """File name under which the archive at ``url`` is cached: the last URL path component.

    Raises :class:`~rliac.errors.ConfigError` when the URL path does not end with a
    usable file name.
    """
    path = urllib.parse.urlsplit(url).path
    name = urllib.parse.unquote(posixpath.basename(path))
    if not name or name in {".", ".."} or any(c in name for c in "/\\\x00"):
        raise ConfigError(
            f"cannot derive an archive file name from the URL {url!r}: its path must end "
            "with the archive's file name (e.g. .../rgbd-scenes.tar)"
        )
    return name


def sha256sum(path: str | os.PathLike[str]) -> str:
    """Return the sha256 of the file at ``path`` as 64 lower-case hex digits."""
    with open(path, "rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


def _fmt_size(n_bytes: int) -> str:
    """Human-readable size in MB."""
    return f"{n_bytes / _MB:.1f} MB"


# --------------------------------------------------------------------------- download


class _TransferError(DownloadError):
    """The server could not be reached or did not deliver the whole file."""


class _SaveError(DownloadError):
    """The file system refused the downloaded file (full, read-only, ...)."""


def _offline_hint(pairs: Sequence[tuple[str, Path]]) -> str:
    """Explain how to provide the archives without network access."""
    if len(pairs) == 1:
        url, dest = pairs[0]
        return (
            f"To work offline, download {url} yourself and put it at {dest}, or extract it "
            f"and set the configuration key `{ROOT_CONFIG_KEY}` to the extracted folder "
            "(the one that holds the scene folders)."
        )
    lines = [
        "To work offline, download the archives yourself and put each one where it will "
        "be picked up:"
    ]
    for url, dest in pairs:
        lines.append(f"  {url}\n    -> {dest}")
    lines.append(
        f"or extract them and set the configuration key `{ROOT_CONFIG_KEY}` to the extracted "
        "folder (the one that holds the scene folders)."
    )
    return "\n".join(lines)


def _describe(exc: BaseException, timeout_s: float) -> str:
    """Say in words why a network operation failed."""
    reason: object = exc.reason if isinstance(exc, urllib.error.URLError) else exc
    if isinstance(reason, TimeoutError):
        return f"timed out (no answer within {timeout_s:g} s)"
    if isinstance(reason, ConnectionRefusedError):
        return "connection refused (the server is down or the port is wrong)"
    if isinstance(reason, socket.gaierror):
        return f"the host name could not be resolved ({reason}); is the network up?"
    if isinstance(reason, str):
        return reason
    if isinstance(reason, BaseException):
        text = str(reason)
        return f"{type(reason).__name__}: {text}" if text else type(reason).__name__
    return str(reason)


def _open_url(url: str, timeout_s: float) -> http.client.HTTPResponse:
    """Open ``url`` for reading; raise :class:`_TransferError` saying what failed."""
    request = urllib.request.Request(url, headers={"User-Agent": _USER_AGENT})
    try:
        return urllib.request.urlopen(request, timeout=timeout_s)  # noqa: S310 (URL from config)
    except urllib.error.HTTPError as exc:
        exc.close()
        raise _TransferError(
            f"Could not download {url}: the server answered HTTP {exc.code} {exc.reason}."
        ) from None
    except ValueError as exc:
        raise DownloadError(f"Could not download {url}: invalid URL ({exc}).") from None
    except (OSError, http.client.HTTPException) as exc:
        raise _TransferError(f"Could not download {url}: {_describe(exc, timeout_s)}.") from exc


def _content_length(response: http.client.HTTPResponse) -> int | None:
    """The announced size of the response body, if any."""
    value = response.headers.get("Content-Length")
    try:
        length = int(value) if value is not None else None
    except ValueError:
        return None
    return length if length is not None and length >= 0 else None


def _stream(
    url: str, out_path: Path, name: str, timeout_s: float, log: logging.Logger
) -> tuple[str, int]:
    """Stream ``url`` into ``out_path``; return the sha256 and size of what was received.

    ``name`` (the final file name) labels the progress lines.
    """
    digest = hashlib.sha256()
    size = 0
    with _open_url(url, timeout_s) as response:
        length = _content_length(response)
        log.info(
            "downloading %s (%s) to %s",
            url,
            _fmt_size(length) if length is not None else "size unknown",
            out_path.parent,
        )
        progress = (
            Progress(
                total=max(1, math.ceil(length / _MB)),
                desc=f"download {name}",
                logger=log,
                unit="MB",
            )
            if length
            else None
        )
        with progress or contextlib.nullcontext(), open(out_path, "wb") as out:
            while True:
                try:
                    chunk = response.read(_CHUNK)
                except (OSError, http.client.HTTPException) as exc:
                    raise _TransferError(
                        f"Could not download {url}: the transfer failed after {size} bytes: "
                        f"{_describe(exc, timeout_s)}."
                    ) from exc
                if not chunk:
                    break
                out.write(chunk)
                digest.update(chunk)
                size += len(chunk)
                if progress is not None:
                    step = min(size // _MB, progress.total) - progress.done
                    if step > 0:
                        progress.update(step)
            if length is not None and size != length:
                raise _TransferError(
                    f"Could not download {url}: the transfer ended after {size} of {length} bytes."
                )
            if progress is not None and progress.done < progress.total:
                progress.update(progress.total - progress.done)
    return digest.hexdigest(), size


def _download(
    url: str,
    dest: Path,
    expected: str | None,
    timeout_s: float,
    log: logging.Logger,
    *,
    archive: bool = False,
) -> tuple[Path, str]:
    """:func:`download` without the offline hint on transfer errors; also returns the sha256.

    With ``archive`` and no ``expected`` checksum, the file must be a complete tar or
    zip archive (:func:`_incomplete`): a transfer that the server ends early without
    having announced a length is refused rather than cached as complete.
    """
    if dest.is_file():
        actual = sha256sum(dest)
        if expected is None:
            problem = _incomplete(dest) if archive else None
            if problem is None:
                log.warning(
                    "using %s as it is: no sha256 is configured for %s, so it is not "
                    "verified. Its sha256 is %s; put it in the configuration to verify it.",
                    dest,
                    url,
                    actual,
                )
                return dest, actual
            log.warning("%s is not a complete archive (%s); downloading it again", dest, problem)
        elif actual == expected:
            log.info("%s is already downloaded (sha256 verified); not downloading it again", dest)
            return dest, actual
        else:
            log.warning(
                "%s exists but its sha256 is %s, not the expected %s; downloading it again",
                dest,
                actual,
                expected,
            )
    tmp = dest
    try:
        with atomic_path(dest) as tmp:
            actual, size = _stream(url, tmp, dest.name, timeout_s, log)
            if expected is not None and actual != expected:
                raise DownloadError(
                    f"Checksum mismatch for {url}: expected sha256 {expected}, got {actual} "
                    f"({size} bytes received); the download was discarded. If the archive "
                    "was changed on purpose, put its new sha256 in the configuration."
                )
            if expected is None and archive:
                problem = _incomplete(tmp)
                if problem is not None:
                    raise _TransferError(
                        f"Could not download {url}: the {size} bytes received are not a "
                        "complete archive, so the transfer probably ended early; the "
                        f"download was discarded. ({problem.replace(str(tmp), dest.name)})"
                    )
    except OSError as exc:  # the transfer's own errors are DownloadErrors: this is the disk
        cause = os_error_message(exc, (str(tmp), str(dest)))
        if exc.filename is None:
            cause = f"{dest}: {cause}"
        raise _SaveError(
            f"Could not save the download of {url}: {cause}; nothing was kept."
        ) from exc
    if expected is None:
        log.warning(
            "downloaded %s to %s without verification: no sha256 is configured for it. "
            "Its sha256 is %s; put it in the configuration to verify later downloads.",
            url,
            dest,
            actual,
        )
    else:
        log.info("downloaded %s (%s, sha256 verified)", dest, _fmt_size(size))
    return dest, actual


def download(
    url: str,
    dest: Path,
    sha256: str | None,
    *,
    timeout_s: float = 60,
    logger: logging.Logger | None = None,
) -> Path:
    """Download ``url`` to ``dest``, verify its sha256 and return ``dest``.

    The file is streamed to a temporary name in ``dest``'s directory and renamed only
    once complete and verified.  If ``dest`` already exists with the expected
    checksum (or ``sha256`` is ``None``), nothing is downloaded.  With ``sha256`` set
    to ``None`` the file is not verified and a warning logs its computed checksum.

    Raises :class:`~rliac.errors.DownloadError` on a checksum mismatch (naming the URL
    and both checksums; the temporary file is removed) and when the server cannot be
    reached or fails (naming the URL, the reason and how to provide the file
    offline).
    """
    log = logger or _LOG
    dest = Path(dest)
    expected = _normalize_sha256(sha256, url)
    try:
        return _download(url, dest, expected, timeout_s, log)[0]
    except _TransferError as exc:
        raise DownloadError(f"{exc}\n{_offline_hint([(url, dest)])}") from exc


# --------------------------------------------------------------------------- extraction


#: Whether :mod:`tarfile` has extraction filters (PEP 706: Python 3.11.4 and newer). Without
#: them, members are checked and sanitised here (:func:`_sanitised`) instead.
_HAS_DATA_FILTER = hasattr(tarfile, "data_filter")


class _UnsafeMemberError(getattr(tarfile, "FilterError", tarfile.TarError)):
    """A tar member refused before the standard ``'data'`` filter is even applied."""

    def __init__(self, tarinfo: tarfile.TarInfo, reason: str) -> None:
        self.tarinfo = tarinfo
        super().__init__(f"{tarinfo.name!r} {reason}")


#: What refuses a member during extraction: the filters' errors, ours among them (without
#: filters only ours, whose base is then every tar error).
_REFUSED = tarfile.FilterError if _HAS_DATA_FILTER else _UnsafeMemberError


def _unsafe_member_name(name: str) -> str | None:
    """Why an archive member name is unsafe to extract, or ``None`` if it is fine."""
    if not name:
        return "has an empty name"
    if "\x00" in name:
        return "has a NUL byte in its name"
    norm = name.replace("\\", "/")
    if norm.startswith("/"):
        return "has an absolute path"
    if _DRIVE_RE.match(norm):
        return "has a drive letter"
    if ".." in norm.split("/"):
        return "has a '..' component in its path"
    return None


def _within(path: str, root: str) -> bool:
    """Whether the resolved ``path`` is ``root`` or inside it."""
    return os.path.commonpath([path, root]) == root


def _outside(name: str, target: str) -> str | None:
    """Why member ``name`` would be written outside the folder ``target``, or ``None``.

    ``target`` is a resolved path; the member's destination is resolved the same way
    (following any link already on disk), so a destination reached through a link is
    caught as well as one reached through its name.
    """
    destination = os.path.realpath(os.path.join(target, name.replace("\\", "/")))
    if not _within(destination, target):
        return f"would be written to {destination}, outside the extraction folder"
    return None


def _tar_member_problem(member: tarfile.TarInfo, target: str) -> str | None:
    """Why the tar ``member`` is refused, or ``None``.

    Only regular files and folders are extracted: the dataset has no links, and links
    are how an archive writes outside the extraction folder (CVE-2025-4517: a chain of
    symbolic links whose resolved path runs past PATH_MAX defeats the ``'data'`` filter
    of Python < 3.11.13), so every symbolic and hard link is refused.
    """
    problem = _unsafe_member_name(member.name)
    if problem is not None:
        return problem
    if member.issym():
        return (
            f"is a symbolic link (to {member.linkname!r}); the dataset's archives hold no "
            "links, so links are refused"
        )
    if member.islnk():
        return (
            f"is a hard link (to {member.linkname!r}); the dataset's archives hold no "
            "links, so links are refused"
        )
    if not (member.isreg() or member.isdir()):
        return "is a special file (device, FIFO or other), not a file or a folder"
    return _outside(member.name, target)


def _check_again(member: tarfile.TarInfo, root: str) -> None:
    """Refuse ``member`` (:class:`_UnsafeMemberError`) if it is unsafe to write into the
    resolved folder ``root`` now, just before it is written."""
    problem = _tar_member_problem(member, root)
    if problem is not None:
        raise _UnsafeMemberError(member, problem)


def _tar_filter(member: tarfile.TarInfo, dest: str) -> tarfile.TarInfo | None:
    """Check ``member`` again just before it is written, then apply the ``'data'`` filter.

    (The ``'data'`` filter alone would silently strip a leading ``/``.)
    """
    _check_again(member, os.path.realpath(dest))
    return tarfile.data_filter(member, dest)


def _sanitised(member: tarfile.TarInfo) -> tarfile.TarInfo:
    """A copy of the checked file or folder ``member`` changed as the ``'data'`` filter
    changes it, for Pythons without extraction filters (< 3.11.4): no setuid, setgid or
    sticky bit and no write bit for group or others; a file its owner may read and write,
    executable by none if not by its owner; a folder ``rwxr-xr-x`` (the filter leaves a
    folder's mode to the umask); no owner from the archive (files belong to whoever
    extracts)."""
    safe = copy.copy(member)
    if member.isdir():
        safe.mode = 0o755
    else:
        mode = member.mode & 0o755
        if not mode & 0o100:
            mode &= ~0o111
        safe.mode = mode | 0o600
    safe.uid, safe.gid = os.getuid(), os.getgid()
    safe.uname = safe.gname = ""
    return safe


def _checked_again(members: Iterator[tarfile.TarInfo], root: str) -> Iterator[tarfile.TarInfo]:
    """``members`` checked again just before each is written (as :func:`_tar_filter`
    does), then sanitised (:func:`_sanitised`): the extraction without filters."""
    for member in members:
        _check_again(member, root)
        yield _sanitised(member)


def _is_zip(archive: Path) -> bool:
    """Whether ``archive`` starts like a zip file."""
    with open(archive, "rb") as f:
        return f.read(2) == b"PK"


def _is_file_system(exc: BaseException) -> bool:
    """Whether ``exc`` is an error of the file system (full, read-only, ...) rather than
    of the archive's content (:mod:`gzip`'s and :mod:`tarfile`'s errors carry no errno)."""
    return isinstance(exc, OSError) and exc.errno is not None


def _file_system(archive: Path, exc: OSError, staging: Path, dest: Path) -> DownloadError:
    """The error for an extraction that the file system stopped (the archive is fine)."""
    cause = os_error_message(exc, (str(staging), str(dest)))
    return DownloadError(
        f"Could not extract {archive} into {dest}: {cause}. Nothing was extracted; the "
        "archive itself was not found at fault."
    )


def _corrupt(archive: Path, exc: BaseException) -> DownloadError:
    """The error for an archive that cannot be read."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return DownloadError(
        f"Could not extract {archive}: {text}. The archive is corrupt, truncated or not a "
        "tar or zip archive; delete it and download it again."
    )


def _refused(archive: Path, name: str, problem: str) -> DownloadError:
    """The error for an archive with an unsafe member."""
    return DownloadError(
        f"Refusing to extract {archive}: unsafe member {name!r}: it {problem}. "
        "Nothing was extracted."
    )


_READ_ERRORS = (tarfile.TarError, EOFError, OSError, zlib.error, lzma.LZMAError)


def _open_tar(archive: Path, raw) -> tarfile.TarFile:
    """Open the tar ``archive`` (any compression) read from the binary file ``raw``."""
    try:
        return tarfile.open(fileobj=raw, mode="r:*")
    except _READ_ERRORS as exc:
        if _is_file_system(exc):
            raise DownloadError(f"Could not read {archive}: {os_error_message(exc)}.") from exc
        raise DownloadError(
            f"Could not extract {archive}: it is not a readable tar or zip archive "
            "(corrupt, truncated or of an unsupported kind); delete it and download it "
            "again."
        ) from exc


def _read_tar_members(
    tf: tarfile.TarFile, archive: Path, raw, progress: Progress | None = None
) -> list[tarfile.TarInfo]:
    """Every member of ``tf``, after checking that the archive is complete.

    :mod:`tarfile` stops without a word at the first block that is not a member
    header, so an archive cut short exactly between two members, or followed by
    garbage, would otherwise look complete with members missing: the block after the
    last member must be the end-of-archive marker (a block of zeros).
    """
    members: list[tarfile.TarInfo] = []
    try:
        for member in tf:
            members.append(member)
            if progress is not None:
                step = min(raw.tell() // _MB, progress.total) - progress.done
                if step > 0:
                    progress.update(step)
        end = tf.offset
        tf.fileobj.seek(end)
        block = tf.fileobj.read(tarfile.BLOCKSIZE)
        while tf.fileobj.read(_CHUNK):  # to the end: the decompressor checks the trailer
            pass
    except _READ_ERRORS as exc:
        if _is_file_system(exc):
            raise DownloadError(f"Could not read {archive}: {os_error_message(exc)}.") from exc
        raise _corrupt(archive, exc) from exc
    if len(block) != tarfile.BLOCKSIZE or block.count(0) != tarfile.BLOCKSIZE:
        after = f"after its member {members[-1].name!r}" if members else "at its start"
        found = "the archive ends there" if not block else "what follows is not a member"
        raise DownloadError(
            f"Could not extract {archive}: it is cut short or damaged {after} (byte {end}: "
            f"{found}, where a member or the end-of-archive marker should be). Delete it "
            "and download it again."
        )
    return members


class _Layout:
    """The files and folders of the members seen so far, to refuse a member that lies
    under a file member or that is a folder where another member is a file (or the
    reverse): extracting it would fail half-way."""

    def __init__(self) -> None:
        self.files: set[str] = set()
        self.folders: set[str] = set()

    def problem(self, name: str, is_dir: bool) -> str | None:
        norm = posixpath.normpath(name.replace("\\", "/"))
        parts = norm.split("/")
        for i in range(1, len(parts)):
            parent = "/".join(parts[:i])
            if parent in self.files:
                return f"lies under {parent!r}, which the archive holds as a file"
            self.folders.add(parent)
        if is_dir and norm in self.files:
            return "is a folder where the archive also holds a file of that name"
        if not is_dir and norm in self.folders:
            return "is a file where the archive also holds a folder of that name"
        (self.folders if is_dir else self.files).add(norm)
        return None


def _extract_tar(archive: Path, target: Path, dest: Path, log: logging.Logger) -> None:
    """Extract the tar ``archive`` (any compression) into the existing folder ``target``
    (a staging folder that becomes ``dest``, the name used in messages).

    Every member is read and checked (:func:`_tar_member_problem`, :class:`_Layout`) and
    the archive's end and checksum are checked before anything is written.
    """
    root = os.path.realpath(target)
    with open(archive, "rb") as raw:
        tf = _open_tar(archive, raw)
        size = os.fstat(raw.fileno()).st_size
        with tf:
            with Progress(
                total=max(1, math.ceil(size / _MB)),
                desc=f"check {archive.name}",
                logger=log,
                unit="MB",
            ) as progress:
                members = _read_tar_members(tf, archive, raw, progress)
                if progress.done < progress.total:
                    progress.update(progress.total - progress.done)
            layout = _Layout()
            for member in members:
                problem = _tar_member_problem(member, root) or layout.problem(
                    member.name, member.isdir()
                )
                if problem is not None:
                    raise _refused(archive, member.name, problem)
            with Progress(
                total=len(members), desc=f"extract {archive.name}", logger=log, unit="file"
            ) as progress:

                def counted() -> Iterator[tarfile.TarInfo]:
                    for member in members:
                        yield member
                        progress.update()

                try:
                    if _HAS_DATA_FILTER:
                        tf.extractall(target, members=counted(), filter=_tar_filter)
                    else:
                        tf.extractall(target, members=_checked_again(counted(), root))
                except _REFUSED as exc:
                    member = getattr(exc, "tarinfo", None)
                    name = member.name if member is not None else "?"
                    detail = str(exc)
                    if not detail.startswith(repr(name)):
                        detail = f"{name!r}: {detail}"
                    raise DownloadError(
                        f"Refusing to extract {archive}: unsafe member {detail}. "
                        "Nothing was extracted."
                    ) from exc
                except _READ_ERRORS as exc:
                    if _is_file_system(exc):
                        raise _file_system(archive, exc, target, dest) from exc
                    raise _corrupt(archive, exc) from exc


def _zip_member_problem(info: zipfile.ZipInfo, target: str) -> str | None:
    """Why the zip member ``info`` is refused, or ``None`` (files and folders only)."""
    problem = _unsafe_member_name(info.filename)
    if problem is not None:
        return problem
    kind = stat.S_IFMT(info.external_attr >> 16)
    if kind == stat.S_IFLNK:
        return "is a symbolic link; the dataset's archives hold no links, so links are refused"
    if kind not in (0, stat.S_IFREG, stat.S_IFDIR):
        return "is a special file (device, FIFO or socket), not a file or a folder"
    return _outside(info.filename, target)


def _extract_zip(archive: Path, target: Path, dest: Path, log: logging.Logger) -> None:
    """Extract the zip ``archive`` into the existing folder ``target`` (a staging folder
    that becomes ``dest``, the name used in messages).

    Every member is checked before anything is written; symbolic links (which
    :mod:`zipfile` would write as plain files) are refused like those of tar archives.
    Each member's CRC-32 is checked as it is written.
    """
    root = os.path.realpath(target)
    try:
        with zipfile.ZipFile(archive) as zf:
            members = zf.infolist()
            layout = _Layout()
            for info in members:
                problem = _zip_member_problem(info, root) or layout.problem(
                    info.filename, info.is_dir()
                )
                if problem is not None:
                    raise _refused(archive, info.filename, problem)
            with Progress(
                total=len(members), desc=f"extract {archive.name}", logger=log, unit="file"
            ) as progress:
                for info in members:
                    zf.extract(info, target)
                    progress.update()
    except DownloadError:
        raise
    except (
        zipfile.BadZipFile,
        zipfile.LargeZipFile,
        EOFError,
        OSError,
        zlib.error,
        lzma.LZMAError,
        NotImplementedError,
        RuntimeError,
    ) as exc:
        if _is_file_system(exc):
            raise _file_system(archive, exc, target, dest) from exc
        raise _corrupt(archive, exc) from exc


def _incomplete(archive: Path) -> str | None:
    """Why ``archive`` is not a complete, readable tar or zip archive, or ``None``.

    Reads the zip's central directory, or every tar header and the end-of-archive
    marker (for a compressed tar this decompresses it); writes nothing.
    """
    try:
        if _is_zip(archive):
            try:
                with zipfile.ZipFile(archive):
                    return None
            except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, EOFError) as exc:
                return str(exc) or type(exc).__name__
        with open(archive, "rb") as raw:
            with _open_tar(archive, raw) as tf:
                _read_tar_members(tf, archive, raw)
    except DownloadError as exc:
        return str(exc)
    return None


def _extract_into(archive: Path, target: Path, dest: Path, log: logging.Logger) -> None:
    """Extract ``archive`` (tar of any compression, or zip) into the existing ``target``,
    a staging folder that becomes ``dest`` (the name used in messages)."""
    if not archive.is_file():
        raise DownloadError(f"Archive {archive} does not exist or is not a file.")
    log.info("extracting %s (%s)", archive, _fmt_size(archive.stat().st_size))
    if _is_zip(archive):
        _extract_zip(archive, target, dest, log)
    else:
        _extract_tar(archive, target, dest, log)


def _check_target(dest_dir: Path) -> dict | None:
    """Refuse ``dest_dir`` unless it is absent, empty or an earlier extraction made here.

    Returns the earlier extraction's record (:data:`MARKER`, with the files it wrote), or
    ``None`` for an absent or empty folder.  Anything else is left alone, so that a
    mistyped folder never loses what it held.
    """
    if not os.path.lexists(dest_dir):
        return None
    if dest_dir.is_symlink() or not dest_dir.is_dir():
        kind = "a symbolic link" if dest_dir.is_symlink() else "not a folder"
        raise DownloadError(
            f"Refusing to extract into {dest_dir}: it exists and is {kind}; nothing was "
            "changed. Give a new or empty folder."
        )
    try:
        entries = sorted(os.listdir(dest_dir))
    except OSError as exc:
        raise DownloadError(f"Cannot read the folder {dest_dir}: {exc.strerror}.") from None
    if not entries:
        return None
    if MARKER in entries and (dest_dir / MARKER).is_file():
        return _read_marker(dest_dir)
    shown = ", ".join(entries[:5]) + (f" and {len(entries) - 5} more" if len(entries) > 5 else "")
    raise DownloadError(
        f"Refusing to extract into {dest_dir}: the folder is not empty (it holds {shown}) "
        f"and is not an earlier extraction of the dataset (it has no {MARKER}); nothing "
        "was changed, as extracting would replace it. Give a new or empty folder, or, if "
        f"it holds an extracted copy of the dataset, set `{ROOT_CONFIG_KEY}` to it instead "
        "of downloading."
    )


def _read_marker(dest_dir: Path) -> dict:
    """The record :data:`MARKER` of the earlier extraction in ``dest_dir``.

    It must list the files that extraction wrote (``files``: relative path -> ``[size,
    mtime_ns]``): without that list (a record of an earlier version) the download cannot
    tell its files from the user's, so the folder is refused.
    """
    path = dest_dir / MARKER
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DownloadError(
            f"Refusing to extract into {dest_dir}: its record {path} cannot be read ({exc}); "
            "nothing was changed."
        ) from None
    files = record.get("files") if isinstance(record, dict) else None
    if not isinstance(files, dict):
        raise DownloadError(
            f"Refusing to extract into {dest_dir}: its record {path} does not list the files "
            "the earlier extraction wrote (an extraction by an earlier version), so they "
            "cannot be told from files added since; nothing was changed. Move the folder "
            f"away or delete it yourself, or set `{ROOT_CONFIG_KEY}` to it instead of "
            "downloading."
        )
    return record


def _record(
    folder: Path, archives: Sequence[dict[str, str | None]], root: str
) -> dict[str, object]:
    """The record (:data:`MARKER`) of the extraction in ``folder``: the archives, the
    dataset root, every file written (relative path -> ``[size, mtime_ns]``) and folder."""
    files: dict[str, list[int]] = {}
    folders: list[str] = []
    for here, dirs, names in os.walk(folder):
        rel = Path(here).relative_to(folder)
        folders += [(rel / d).as_posix() for d in dirs]
        for name in names:
            st = os.lstat(os.path.join(here, name))
            files[(rel / name).as_posix()] = [st.st_size, st.st_mtime_ns]
    files.pop(MARKER, None)
    return {
        "extracted_by": __name__,
        "archives": list(archives),
        "dataset_root": root,
        "files": dict(sorted(files.items())),
        "folders": sorted(folders),
    }


def _write_record(folder: Path, record: dict[str, object]) -> None:
    """Write ``record`` as the :data:`MARKER` of ``folder`` (atomically)."""
    write_text(folder / MARKER, json.dumps(record, indent=1, sort_keys=True) + "\n")


def _tree(folder: Path) -> tuple[set[str], set[str]]:
    """Relative paths of everything in ``folder`` that is not a folder (files, links)
    and of its folders (links are not followed)."""
    files: set[str] = set()
    folders: set[str] = set()
    for here, dirs, names in os.walk(folder):
        rel = Path(here).relative_to(folder)
        for d in list(dirs):
            if os.path.islink(os.path.join(here, d)):
                dirs.remove(d)
                files.add((rel / d).as_posix())
            else:
                folders.add((rel / d).as_posix())
        files.update((rel / name).as_posix() for name in names)
    return files, folders


def _ours(dest_dir: Path, record: dict, present: set[str]) -> set[str]:
    """The files of ``present`` that the extraction of ``record`` wrote and that are
    unchanged since (a regular file of the recorded size and modification time; a file
    listed in ``previous_files``, the record of an update cut short, counts as well)."""
    ours = set()
    for listing in (record.get("files", {}), record.get("previous_files", {})):
        for rel, stamp in listing.items():
            if rel not in present or rel in ours:
                continue
            try:
                st = os.lstat(dest_dir / rel)
            except OSError:
                continue
            if stat.S_ISREG(st.st_mode) and [st.st_size, st.st_mtime_ns] == list(stamp):
                ours.add(rel)
    return ours


def _shown_list(paths: Sequence[str], limit: int = 10) -> str:
    """``paths`` joined by commas, the first ``limit`` of them."""
    more = f" and {len(paths) - limit} more" if len(paths) > limit else ""
    return ", ".join(paths[:limit]) + more


def _install(staging: Path, dest_dir: Path, old: dict | None, record: dict, log) -> None:
    """Move the extraction in ``staging`` (its record ``record``) to ``dest_dir``.

    An absent or empty ``dest_dir`` (``old`` is ``None``) is replaced by ``staging`` at
    once.  An earlier extraction (``old`` its record) is updated file by file: its own
    unchanged files are removed or replaced, every other file (the user's, or one of its
    own changed since) is kept and named in a warning; a new file that would overwrite
    one of those is refused, naming it, before anything is changed.
    """
    if old is None:
        _write_record(staging, record)
        os.replace(staging, dest_dir)
        return
    present, present_dirs = _tree(dest_dir)
    present.discard(MARKER)
    ours = _ours(dest_dir, old, present)
    kept = sorted(present - ours)
    new_files, new_dirs = record["files"], set(record["folders"])
    old_dirs = set(old.get("folders", []))
    blocked = sorted(
        {f for f in new_files if f in kept}
        | {d for d in new_dirs if d in kept}
        | {
            f
            for f in new_files
            if f in present_dirs and (f not in old_dirs or any(k.startswith(f + "/") for k in kept))
        }
    )
    if blocked:
        raise DownloadError(
            f"Refusing to update the earlier extraction in {dest_dir}: the archives hold "
            f"{_shown_list(blocked)}, where the folder has a file the download did not "
            "write (or one changed since); nothing was changed. Move it away and download "
            "again."
        )
    # A record of both extractions first, so that an update cut short leaves every file
    # that may be the download's own recorded as such.
    pending = dict(record, previous_files=old.get("files", {}))
    _write_record(dest_dir, pending)
    for rel in sorted(ours - set(new_files)):
        os.unlink(dest_dir / rel)
    for rel in sorted(old_dirs - new_dirs, key=lambda d: d.count("/"), reverse=True):
        with contextlib.suppress(OSError):  # not empty: it holds files kept
            os.rmdir(dest_dir / rel)
    for rel in sorted(new_dirs, key=lambda d: d.count("/")):
        (dest_dir / rel).mkdir(exist_ok=True)
    for rel in new_files:
        if rel in present_dirs:  # one of its own folders, emptied above
            shutil.rmtree(dest_dir / rel)
        os.replace(staging / rel, dest_dir / rel)
    _write_record(dest_dir, record)
    if kept:
        log.warning(
            "kept %d file%s in %s that the download did not write (or changed since it did): %s",
            len(kept),
            "s" if len(kept) > 1 else "",
            dest_dir,
            _shown_list(kept),
        )


def _check_writable(dest_dir: Path) -> None:
    """Make and remove a staging folder next to ``dest_dir``, so that a folder that
    cannot be written (read-only, a file on the way, a name too long) is named before
    anything is downloaded or extracted."""
    try:
        with staging_dir(dest_dir):
            pass
    except (FileExistsError, NotADirectoryError) as exc:
        raise DownloadError(
            f"Cannot extract into {dest_dir}: {exc.filename} is not a folder."
        ) from None


def _refuse_cache_inside(cache_dir: Path, dest_dir: Path) -> None:
    """Refuse a download cache inside the extraction folder (its update would not know
    the archives as its own), before anything is downloaded."""
    cache, dest = os.path.realpath(cache_dir), os.path.realpath(dest_dir)
    if _within(cache, dest):
        raise ConfigError(
            f"the download cache {cache_dir} is inside the extraction folder {dest_dir}; "
            "give a cache folder outside it (nothing was downloaded)"
        )


def safe_extract(archive: Path, dest_dir: Path, *, logger: logging.Logger | None = None) -> Path:
    """Extract ``archive`` (tar with any compression, or zip) to ``dest_dir``; return it.

    The content is extracted into a temporary folder next to ``dest_dir`` and moved
    into place at the end, so a hostile, corrupt or truncated archive leaves nothing
    behind.  Members with absolute paths, ``..`` components or drive letters, symbolic
    and hard links, device files and members whose resolved destination lies outside
    are refused with a :class:`~rliac.errors.DownloadError` naming the archive and the
    member, before anything is written.  ``dest_dir`` must be absent, empty, or an
    earlier extraction (it holds :data:`MARKER`, the record of the files it wrote,
    written at the end); an earlier extraction is updated file by file from that
    record, files it did not write being kept (:func:`_install`).  Anything else is
    refused, naming it.
    """
    log = logger or _LOG
    archive, dest_dir = Path(archive), Path(dest_dir)
    old = _check_target(dest_dir)
    _check_writable(dest_dir)
    with staging_dir(dest_dir) as staging:
        _extract_into(archive, staging, dest_dir, log)
        record = _record(staging, [{"name": archive.name, "url": None, "sha256": None}], ".")
        _install(staging, dest_dir, old, record, log)
    log.info("extracted %s into %s", archive, dest_dir)
    return dest_dir


# --------------------------------------------------------------------------- dataset root


def _subdirs(folder: Path) -> list[Path]:
    """Visible sub-folders of ``folder``, sorted by name."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return []
    return sorted(
        Path(e.path)
        for e in entries
        if e.is_dir() and not e.name.startswith(".") and e.name not in _IGNORED_DIRS
    )


def _scene_folders(folder: Path) -> list[Path]:
    """Sub-folders ``<scene>`` of ``folder`` that hold at least one ``<scene>_<k>/``."""
    scenes = []
    for scene in _subdirs(folder):
        pattern = re.compile(re.escape(scene.name) + r"_\d+")
        if any(pattern.fullmatch(seq.name) for seq in _subdirs(scene)):
            scenes.append(scene)
    return scenes


def locate_dataset_root(extracted: Path) -> Path:
    """Return the folder under ``extracted`` that holds the scene folders.

    That is ``extracted`` itself or the folder nested in it (e.g.
    ``extracted/rgbd-scenes``, searched up to a few levels deep) that contains
    ``<scene>/<scene>_<k>/`` sub-folders.  Raises :class:`~rliac.errors.DataError`
    when there is none or when several folders qualify.
    """
    extracted = Path(extracted)
    if not extracted.is_dir():
        raise DataError(f"Dataset folder {extracted} does not exist or is not a folder.")
    level = [extracted]
    for _ in range(_MAX_ROOT_DEPTH + 1):
        found = [folder for folder in level if _scene_folders(folder)]
        if len(found) == 1:
            return found[0]
        if len(found) > 1:
            listing = ", ".join(str(f) for f in found)
            raise DataError(
                f"Several folders in {extracted} look like the UW RGB-D Scenes dataset "
                f"({listing}); set the configuration key `{ROOT_CONFIG_KEY}` to the right one."
            )
        level = [sub for folder in level for sub in _subdirs(folder)]
        if not level:
            break
    raise DataError(
        f"No UW RGB-D Scenes dataset found in {extracted}: expected scene folders laid out "
        "as <scene>/<scene>_<k>/ (e.g. desk/desk_1/) in it or in a folder inside it (e.g. "
        f"rgbd-scenes/). Set the configuration key `{ROOT_CONFIG_KEY}` to the folder that "
        "holds the scene folders."
    )


# --------------------------------------------------------------------------- whole dataset


def _fetch_failure_message(
    targets: Sequence[tuple[Archive, Path]], failures: Sequence[tuple[Archive, DownloadError]]
) -> str:
    """The error message when some archives could not be downloaded."""
    failed = {archive.url for archive, _ in failures}
    lines = [
        f"Could not download the dataset ({len(failures)} of {len(targets)} "
        f"archive{'s' if len(targets) > 1 else ''} failed):"
    ]
    lines += [f"  - {str(exc).strip()}" for _, exc in failures]
    pairs = [(a.url, path) for a, path in targets]
    hint = _offline_hint(pairs)
    if len(targets) > 1:
        for a, path in targets:
            if a.url not in failed:
                hint = hint.replace(f"    -> {path}", f"    -> {path} (already there)", 1)
    lines.append(hint)
    return "\n".join(lines)


def _check_dataset(
    root: Path, expected: Sequence[tuple[str, str]], staging: Path, dest_dir: Path
) -> None:
    """Check that the extracted dataset at ``root`` holds the ``(sequence, role)`` pairs.

    Every sequence must be there with frames 1..N, each with its depth image, and every
    room sequence with its ``.mat`` labels.  ``root`` lies in ``staging``; messages name
    the paths as they will be under ``dest_dir``.  Raises :class:`DataError`.
    """

    def shown(path: Path | str) -> str:
        return str(path).replace(str(staging), str(dest_dir), 1)

    try:
        index = index_dataset(root)
    except DataError as exc:
        raise DataError(str(exc).replace(str(staging), str(dest_dir))) from None
    problems = []
    for name, role in expected:
        scene = name.rpartition("_")[0]
        seq = index.get(name)
        if seq is None:
            problems.append(f"sequence {name} is missing ({shown(root / scene / name)}/)")
            continue
        indices = {frame.index for frame in seq.frames}
        missing = sorted(set(range(1, max(indices) + 1)) - indices)
        if missing:
            first = seq.directory / f"{name}_{missing[0]}.png"
            problems.append(
                f"{shown(first)} is missing ({len(missing)} of frames 1..{max(indices)} "
                f"of {name} are missing)"
            )
        if role == "room" and seq.labels_path is None:
            labels = root / scene / f"{name}.mat"
            problems.append(f"{shown(labels)} is missing (the labels of room sequence {name})")
    if problems:
        raise DataError(
            "The extracted dataset is incomplete: " + "; ".join(problems) + ". Nothing was "
            f"extracted to {dest_dir}. If the archive was cut short, delete it and download "
            "it again."
        )


def fetch_dataset(
    archives: Sequence[Archive],
    dest_dir: Path,
    cache_dir: Path,
    *,
    timeout_s: float = 60,
    expected: Sequence[tuple[str, str]] = (),
    logger: logging.Logger | None = None,
) -> Path:
    """Download, verify and extract the dataset; return the folder holding the scenes.

    Each archive is downloaded into ``cache_dir`` under the file name of its URL
    (an archive already there with the right checksum is reused, so a manually
    downloaded archive is picked up; without a checksum it must at least be a
    complete archive).  All archives are then extracted into one staging tree next
    to ``dest_dir``, checked (every ``(sequence, role)`` of ``expected`` present with
    frames 1..N and depth, rooms with labels), marked as an extraction
    (:data:`MARKER`) and moved to ``dest_dir`` only once complete.  ``dest_dir`` must
    be absent, empty or an earlier extraction, which is then replaced; any other
    folder is refused, naming it, before anything is downloaded.  Returns
    :func:`locate_dataset_root` of ``dest_dir``.

    Raises :class:`~rliac.errors.DownloadError` when downloads fail (listing every
    URL with the cache path where a manual download is picked up), an archive is
    unsafe, corrupt or cut short, or ``dest_dir`` is not ours to replace;
    :class:`~rliac.errors.DataError` when the archives do not hold the dataset
    layout or the expected sequences; and :class:`~rliac.errors.ConfigError` for an
    empty archive list or URLs that do not end with distinct file names.
    """
    log = logger or _LOG
    dest_dir, cache_dir = Path(dest_dir), Path(cache_dir)
    archives = list(archives)
    if not archives:
        raise ConfigError(
            "no dataset archives are configured (dataset.archives); list them, or set "
            f"`{ROOT_CONFIG_KEY}` to an extracted copy of the dataset"
        )
    targets: list[tuple[Archive, Path]] = []
    by_name: dict[str, str] = {}
    for archive in archives:
        if not isinstance(archive, Archive):
            raise TypeError(f"expected an Archive, got {archive!r}")
        name = archive.file_name
        if name in by_name:
            raise ConfigError(
                f"the dataset archives {by_name[name]} and {archive.url} would both be "
                f"cached as {cache_dir / name}; their URLs must end with distinct file names"
            )
        by_name[name] = archive.url
        targets.append((archive, cache_dir / name))
    _refuse_cache_inside(cache_dir, dest_dir)
    _check_target(dest_dir)
    _check_writable(dest_dir)

    failures: list[tuple[Archive, DownloadError]] = []
    digests: dict[str, str] = {}
    for archive, path in targets:
        try:
            _, digests[archive.url] = _download(
                archive.url, path, archive.sha256, timeout_s, log, archive=True
            )
        except _SaveError:
            raise  # the disk, not the server: no offline hint
        except DownloadError as exc:
            failures.append((archive, exc))
    if failures:
        raise DownloadError(_fetch_failure_message(targets, failures))

    old = _check_target(dest_dir)
    with staging_dir(dest_dir) as staging:
        for _, path in targets:
            _extract_into(path, staging, dest_dir, log)
        try:
            root = locate_dataset_root(staging)
        except DataError as exc:
            names = ", ".join(str(path) for _, path in targets)
            raise DataError(
                f"The dataset archives ({names}) do not contain the UW RGB-D Scenes layout "
                "<scene>/<scene>_<k>/ (e.g. desk/desk_1/); nothing was extracted to "
                f"{dest_dir}."
            ) from exc
        _check_dataset(root, expected, staging, dest_dir)
        relative = root.relative_to(staging)
        archives_done = [
            {"name": path.name, "url": a.url, "sha256": digests[a.url]} for a, path in targets
        ]
        record = _record(staging, archives_done, relative.as_posix())
        _install(staging, dest_dir, old, record, log)
    root = dest_dir / relative
    log.info("dataset ready in %s", root)
    return root
