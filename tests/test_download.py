"""Tests of :mod:`rliac.data.download` against a loopback HTTP server (127.0.0.1 only)."""

from __future__ import annotations

import errno
import functools
import hashlib
import http.server
import io
import json
import logging
import os
import socket
import stat
import tarfile
import threading
import zipfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from gzip import open as gzip_open
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from rliac.data import download as download_module
from rliac.data.download import (
    MARKER,
    Archive,
    archive_file_name,
    download,
    fetch_dataset,
    locate_dataset_root,
    safe_extract,
    sha256sum,
)
from rliac.errors import ConfigError, DataError, DownloadError

pytestmark = pytest.mark.network

LOGGER = "rliac.data.download"


# --------------------------------------------------------------------------- server


class _Server(http.server.ThreadingHTTPServer):
    # Track the request threads so that server_close() joins them.
    daemon_threads = False


@dataclass
class Server:
    """A loopback HTTP server serving ``root``; ``requests`` lists the paths asked for."""

    base_url: str
    root: Path
    requests: list[str]

    def url(self, name: str) -> str:
        return f"{self.base_url}/{name}"

    def publish(self, name: str, data: bytes) -> str:
        (self.root / name).write_bytes(data)
        return self.url(name)


@pytest.fixture
def server(tmp_path: Path) -> Iterator[Server]:
    """Serve ``tmp_path/www`` on 127.0.0.1; ``/stall`` never answers, ``/short`` is cut;
    ``/cut/<name>`` sends the first half of ``<name>`` without a length and closes."""
    root = tmp_path / "www"
    root.mkdir()
    requests: list[str] = []
    release = threading.Event()

    class Handler(http.server.SimpleHTTPRequestHandler):
        def log_message(self, format: str, *args: object) -> None:  # noqa: A002
            pass

        def do_GET(self) -> None:  # noqa: N802
            requests.append(self.path)
            if self.path == "/stall":
                release.wait(5)
                return
            if self.path == "/short":
                self.send_response(200)
                self.send_header("Content-Length", "1000")
                self.end_headers()
                self.wfile.write(b"x" * 10)
                return
            if self.path.startswith("/cut/"):
                data = (root / self.path[len("/cut/") :]).read_bytes()
                self.send_response(200)
                self.end_headers()
                self.wfile.write(data[: len(data) // 2])
                return
            super().do_GET()

    httpd = _Server(("127.0.0.1", 0), functools.partial(Handler, directory=str(root)))
    thread = threading.Thread(
        target=httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
    )
    thread.start()
    try:
        yield Server(f"http://127.0.0.1:{httpd.server_address[1]}", root, requests)
    finally:
        release.set()
        httpd.shutdown()
        httpd.server_close()
        thread.join(5)
        assert not thread.is_alive()


@pytest.fixture
def closed_port() -> int:
    """A loopback port that was bound and closed again: connecting to it is refused."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


# --------------------------------------------------------------------------- archives


def _png(array: np.ndarray) -> bytes:
    return iio.imwrite("<bytes>", array, extension=".png")


def dataset_files(scene: str = "desk", prefix: str = "rgbd-scenes/", size=(24, 32)) -> dict:
    """Files of a tiny dataset in the UW RGB-D Scenes layout: name -> bytes."""
    rng = np.random.default_rng(abs(hash(scene)) % 1000)
    files: dict[str, bytes] = {}
    for i in (1, 2):
        rgb = rng.integers(0, 256, (*size, 3), dtype=np.uint8)
        depth = rng.integers(0, 10_000, size, dtype=np.uint16)
        files[f"{prefix}{scene}/{scene}_1/{scene}_1_{i}.png"] = _png(rgb)
        files[f"{prefix}{scene}/{scene}_1/{scene}_1_{i}_depth.png"] = _png(depth)
    files[f"{prefix}{scene}/{scene}_1.mat"] = b"MATLAB 5.0 MAT-file, labels placeholder"
    return files


def make_tar(files: dict[str, bytes], mode: str = "w:gz", extra=()) -> bytes:
    """A tar archive of ``files`` plus the raw ``(TarInfo, data)`` members in ``extra``."""
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode=mode) as tf:
        for name, data in files.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tf.addfile(info, io.BytesIO(data))
        for info, data in extra:
            tf.addfile(info, io.BytesIO(data) if data is not None else None)
    return buf.getvalue()


def make_zip(files: dict[str, bytes], extra=()) -> bytes:
    """A zip archive of ``files`` plus the raw ``(ZipInfo, data)`` members in ``extra``."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, data in files.items():
            zf.writestr(name, data)
        for info, data in extra:
            zf.writestr(info, data)
    return buf.getvalue()


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def assert_same_files(root: Path, files: dict[str, bytes]) -> None:
    for name, data in files.items():
        assert (root / name).read_bytes() == data, name


def listing(folder: Path) -> list[str]:
    return sorted(os.listdir(folder)) if folder.exists() else []


# --------------------------------------------------------------------------- success


def test_fetch_tar_gz_downloads_verifies_extracts_and_reuses_cache(
    server: Server, tmp_path: Path
) -> None:
    files = dataset_files()
    data = make_tar(files)
    url = server.publish("rgbd-scenes.tar.gz", data)
    dest, cache = tmp_path / "data" / "rgbd-scenes-v1", tmp_path / "cache"

    root = fetch_dataset([Archive(url, sha(data))], dest, cache)

    assert root == dest / "rgbd-scenes"
    assert (root / "desk" / "desk_1").is_dir()
    assert_same_files(dest, files)
    assert (cache / "rgbd-scenes.tar.gz").read_bytes() == data
    assert listing(cache) == ["rgbd-scenes.tar.gz"]
    assert listing(dest.parent) == ["rgbd-scenes-v1"]
    assert server.requests == ["/rgbd-scenes.tar.gz"]

    again = fetch_dataset([Archive(url, sha(data).upper())], dest, cache)
    assert again == root
    assert server.requests == ["/rgbd-scenes.tar.gz"]
    assert_same_files(dest, files)
    assert listing(dest.parent) == ["rgbd-scenes-v1"]


def test_fetch_zip(server: Server, tmp_path: Path) -> None:
    files = dataset_files()
    data = make_zip(files)
    url = server.publish("rgbd-scenes.zip", data)
    root = fetch_dataset([Archive(url, sha(data))], tmp_path / "ds", tmp_path / "cache")
    assert root == tmp_path / "ds" / "rgbd-scenes"
    assert_same_files(tmp_path / "ds", files)


def test_fetch_merges_several_archives_without_top_folder(server: Server, tmp_path: Path) -> None:
    desk, table = dataset_files("desk", prefix=""), dataset_files("table", prefix="")
    tar_data, zip_data = make_tar(desk, mode="w:bz2"), make_zip(table)
    archives = [
        Archive(server.publish("desk.tar.bz2", tar_data), sha(tar_data)),
        Archive(server.publish("table.zip", zip_data) + "?download=1", sha(zip_data)),
    ]
    root = fetch_dataset(archives, tmp_path / "ds", tmp_path / "cache")
    assert root == tmp_path / "ds"
    assert_same_files(root, desk | table)
    assert listing(tmp_path / "cache") == ["desk.tar.bz2", "table.zip"]


def test_sha256_none_works_and_logs_computed_hash(
    server: Server, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    data = make_tar(dataset_files())
    url = server.publish("rgbd-scenes.tar", data)
    with caplog.at_level(logging.INFO, logger=LOGGER):
        root = fetch_dataset([Archive(url, None)], tmp_path / "ds", tmp_path / "cache")
    assert (root / "desk").is_dir()
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert any(sha(data) in w for w in warnings)

    caplog.clear()
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        fetch_dataset([Archive(url, None)], tmp_path / "ds", tmp_path / "cache")
    assert sha(data) in caplog.text
    assert server.requests == ["/rgbd-scenes.tar"]


def test_download_skips_verified_file_and_replaces_corrupt_one(
    server: Server, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    data = b"archive content" * 100
    url = server.publish("a.tar", data)
    dest = tmp_path / "cache" / "a.tar"
    assert download(url, dest, sha(data)) == dest
    assert dest.read_bytes() == data
    with caplog.at_level(logging.INFO, logger=LOGGER):
        download(url, dest, sha(data))
    assert "already downloaded" in caplog.text
    assert server.requests == ["/a.tar"]

    dest.write_bytes(b"garbage")
    download(url, dest, sha(data))
    assert dest.read_bytes() == data
    assert len(server.requests) == 2
    assert listing(dest.parent) == ["a.tar"]


def test_sha256sum(tmp_path: Path) -> None:
    path = tmp_path / "f"
    path.write_bytes(b"hello" * 1000)
    assert sha256sum(path) == sha(b"hello" * 1000)


# --------------------------------------------------------------------------- failures


def test_checksum_mismatch(server: Server, tmp_path: Path) -> None:
    data = make_tar(dataset_files())
    url = server.publish("rgbd-scenes.tar.gz", data)
    dest, cache = tmp_path / "out" / "ds", tmp_path / "cache"
    wrong = "0" * 64
    with pytest.raises(DownloadError) as info:
        fetch_dataset([Archive(url, wrong)], dest, cache)
    message = str(info.value)
    assert url in message and wrong in message and sha(data) in message
    assert not dest.exists()
    assert listing(cache) == []

    with pytest.raises(DownloadError, match=wrong):
        download(url, cache / "x.tar.gz", wrong)
    assert listing(cache) == []


def test_server_down(closed_port: int, tmp_path: Path) -> None:
    url = f"http://127.0.0.1:{closed_port}/rgbd-scenes.tar"
    cache = tmp_path / "cache"
    with pytest.raises(DownloadError) as info:
        fetch_dataset([Archive(url, None)], tmp_path / "ds", cache)
    message = str(info.value)
    assert url in message
    assert "refused" in message
    assert str(cache / "rgbd-scenes.tar") in message
    assert "dataset.root" in message
    assert not (tmp_path / "ds").exists()
    assert listing(cache) == []

    dest = tmp_path / "manual" / "rgbd-scenes.tar"
    with pytest.raises(DownloadError) as info:
        download(url, dest, None, timeout_s=5)
    message = str(info.value)
    assert url in message and str(dest) in message and "dataset.root" in message


def test_fetch_failure_lists_every_archive(
    server: Server, closed_port: int, tmp_path: Path
) -> None:
    data = make_tar(dataset_files())
    good = server.publish("good.tar", data)
    bad = f"http://127.0.0.1:{closed_port}/bad.zip"
    missing = server.url("missing.tar")
    cache = tmp_path / "cache"
    archives = [Archive(good, sha(data)), Archive(bad, None), Archive(missing, None)]
    with pytest.raises(DownloadError) as info:
        fetch_dataset(archives, tmp_path / "ds", cache)
    message = str(info.value)
    assert "2 of 3" in message
    for url, name in [(good, "good.tar"), (bad, "bad.zip"), (missing, "missing.tar")]:
        assert url in message
        assert str(cache / name) in message
    assert "404" in message
    assert not (tmp_path / "ds").exists()
    assert listing(cache) == ["good.tar"]


def test_http_404(server: Server, tmp_path: Path) -> None:
    url = server.url("missing.tar.gz")
    dest = tmp_path / "cache" / "missing.tar.gz"
    with pytest.raises(DownloadError, match="HTTP 404") as info:
        download(url, dest, None)
    assert url in str(info.value)
    assert listing(dest.parent) == []


def test_timeout(server: Server, tmp_path: Path) -> None:
    with pytest.raises(DownloadError, match="timed out"):
        download(server.url("stall"), tmp_path / "stall.tar", None, timeout_s=0.2)
    assert listing(tmp_path) == ["www"]


def test_body_shorter_than_announced(server: Server, tmp_path: Path) -> None:
    with pytest.raises(DownloadError, match="10 of 1000 bytes"):
        download(server.url("short"), tmp_path / "c" / "short.tar", None)
    assert listing(tmp_path / "c") == []


def _tar_member(name: str, kind: bytes = tarfile.REGTYPE, link: str = "") -> tuple:
    info = tarfile.TarInfo(name)
    info.type = kind
    info.linkname = link
    data = b"evil" if kind == tarfile.REGTYPE else None
    info.size = len(data) if data is not None else 0
    return info, data


HOSTILE_TARS: dict[str, Callable[[Path], tuple]] = {
    "absolute path": lambda tmp: _tar_member(str(tmp / "abs_evil")),
    "dot-dot": lambda tmp: _tar_member("../evil"),
    "nested dot-dot": lambda tmp: _tar_member("rgbd-scenes/../../evil"),
    "symlink absolute": lambda tmp: _tar_member("rgbd-scenes/link", tarfile.SYMTYPE, "/etc/passwd"),
    "symlink outside": lambda tmp: _tar_member("rgbd-scenes/link", tarfile.SYMTYPE, "../../x"),
    "hardlink outside": lambda tmp: _tar_member("rgbd-scenes/hard", tarfile.LNKTYPE, "../../x"),
    "device": lambda tmp: _tar_member("rgbd-scenes/dev", tarfile.CHRTYPE),
}


@pytest.mark.parametrize("case", list(HOSTILE_TARS))
def test_hostile_tar_refused(case: str, tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("kept")
    before = listing(out)
    member = HOSTILE_TARS[case](tmp_path)
    archive = tmp_path / "hostile.tar.gz"
    archive.write_bytes(make_tar(dataset_files(), extra=[member]))

    with pytest.raises(DownloadError) as info:
        safe_extract(archive, out / "ds")
    message = str(info.value)
    assert str(archive) in message and member[0].name in message
    assert listing(out) == before
    assert listing(tmp_path) == ["hostile.tar.gz", "out"]


def test_hostile_tar_through_fetch(server: Server, tmp_path: Path) -> None:
    data = make_tar(dataset_files(), extra=[_tar_member("../evil")])
    url = server.publish("rgbd-scenes.tar.gz", data)
    out = tmp_path / "out"
    with pytest.raises(DownloadError, match="evil"):
        fetch_dataset([Archive(url, sha(data))], out / "ds", tmp_path / "cache")
    assert listing(out) == []
    assert not (tmp_path / "evil").exists()


def _zip_member(name: str, link: str | None = None) -> tuple:
    info = zipfile.ZipInfo(name)
    if link is None:
        return info, b"evil"
    info.create_system = 3
    info.external_attr = (stat.S_IFLNK | 0o777) << 16
    return info, link.encode()


HOSTILE_ZIPS: dict[str, tuple] = {
    "dot-dot": _zip_member("../evil"),
    "nested dot-dot": _zip_member("rgbd-scenes/../../evil"),
    "backslash dot-dot": _zip_member("..\\evil"),
    "absolute path": _zip_member("/tmp/evil"),
    "drive letter": _zip_member("C:/evil"),
    "symlink absolute": _zip_member("rgbd-scenes/link", "/etc/passwd"),
    "symlink outside": _zip_member("rgbd-scenes/link", "../../x"),
}


@pytest.mark.parametrize("case", list(HOSTILE_ZIPS))
def test_hostile_zip_refused(case: str, tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("kept")
    before = listing(out)
    member = HOSTILE_ZIPS[case]
    archive = tmp_path / "hostile.zip"
    archive.write_bytes(make_zip(dataset_files(), extra=[member]))

    with pytest.raises(DownloadError) as info:
        safe_extract(archive, out / "ds")
    message = str(info.value)
    assert str(archive) in message and repr(member[0].filename) in message
    assert listing(out) == before
    assert listing(tmp_path) == ["hostile.zip", "out"]


def test_zip_symlink_chain_leading_outside_refused(tmp_path: Path) -> None:
    # Each link looks harmless on its own; together they lead out of the tree.
    extra = [_zip_member("a/b", ".."), _zip_member("c", "a/b/../..")]
    archive = tmp_path / "chain.zip"
    archive.write_bytes(make_zip(dataset_files(), extra=extra))
    with pytest.raises(DownloadError, match="'a/b': it is a symbolic link"):
        safe_extract(archive, tmp_path / "out" / "ds")
    assert listing(tmp_path / "out") == []


LINKS_INSIDE = {
    "tar symlink": ("in.tar", [_tar_member("rgbd-scenes/latest", tarfile.SYMTYPE, "desk")]),
    "tar hardlink": (
        "in.tar",
        [_tar_member("rgbd-scenes/copy.mat", tarfile.LNKTYPE, "rgbd-scenes/desk/desk_1.mat")],
    ),
    "zip symlink": ("in.zip", [_zip_member("rgbd-scenes/latest", "desk/desk_1")]),
}


@pytest.mark.parametrize("case", list(LINKS_INSIDE))
def test_links_are_refused_even_inside(case: str, tmp_path: Path) -> None:
    # The dataset has no links, and a link is how an archive reaches outside: every
    # link is refused, before any member is written.
    name, extra = LINKS_INSIDE[case]
    files = dataset_files()
    data = make_zip(files, extra=extra) if name.endswith(".zip") else make_tar(files, "w", extra)
    archive = tmp_path / name
    archive.write_bytes(data)
    with pytest.raises(DownloadError) as info:
        safe_extract(archive, tmp_path / "out" / "ds")
    message = str(info.value)
    member = extra[0][0]
    assert repr(getattr(member, "name", None) or member.filename) in message
    assert "link" in message and "Nothing was extracted" in message
    assert listing(tmp_path / "out") == []


def test_hardlink_to_a_missing_member_is_refused_not_a_crash(tmp_path: Path) -> None:
    extra = [_tar_member("rgbd-scenes/h", tarfile.LNKTYPE, "rgbd-scenes/not-in-archive")]
    archive = tmp_path / "h.tar"
    archive.write_bytes(make_tar(dataset_files(), "w", extra))
    with pytest.raises(DownloadError, match="'rgbd-scenes/h': it is a hard link"):
        safe_extract(archive, tmp_path / "out" / "ds")
    assert listing(tmp_path / "out") == []


def _cve_2025_4517_tar(victim: Path) -> bytes:
    """The published pattern of CVE-2025-4517: a chain of symbolic links through
    folders with long names, whose resolved path runs past PATH_MAX (so that
    ``os.path.realpath`` stops resolving and the ``'data'`` filter of Python < 3.11.13
    sees a harmless path), then a link through it to ``victim``, a hard link to that,
    and a regular member written through the hard link."""
    buf = io.BytesIO()
    component = "d" * 247
    steps = "abcdefghijklmnop"
    with tarfile.open(fileobj=buf, mode="w") as tf:
        path = ""
        for step in steps:
            folder = tarfile.TarInfo(os.path.join(path, component))
            folder.type = tarfile.DIRTYPE
            tf.addfile(folder)
            link = tarfile.TarInfo(os.path.join(path, step))
            link.type = tarfile.SYMTYPE
            link.linkname = component
            tf.addfile(link)
            path = os.path.join(path, component)
        long_link = os.path.join(*steps, "l" * 254)
        top = tarfile.TarInfo(long_link)
        top.type = tarfile.SYMTYPE
        top.linkname = "../" * len(steps)
        tf.addfile(top)
        # `victim` is 4 levels above the extraction folder (tmp/a/b/c/<staging>)
        escape = tarfile.TarInfo("escape")
        escape.type = tarfile.SYMTYPE
        escape.linkname = f"{long_link}/../../../../{victim.name}"
        tf.addfile(escape)
        hard = tarfile.TarInfo("victim_link")
        hard.type = tarfile.LNKTYPE
        hard.linkname = "escape"
        tf.addfile(hard)
        data = b"overwritten by the archive\n"
        over = tarfile.TarInfo("victim_link")
        over.size = len(data)
        tf.addfile(over, io.BytesIO(data))
    return buf.getvalue()


def _cve_layout(tmp_path: Path) -> tuple[Path, Path, Path]:
    """(archive, victim file, the folder in which the extraction folder is made)."""
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "a" / "b" / "c"
    out.mkdir(parents=True)
    archive = tmp_path / "cve.tar"
    archive.write_bytes(_cve_2025_4517_tar(victim))
    return archive, victim, out


def test_cve_2025_4517_symlink_chain_writes_nothing_outside(tmp_path: Path) -> None:
    archive, victim, out = _cve_layout(tmp_path)
    before = {str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*")}
    with pytest.raises(DownloadError) as info:
        safe_extract(archive, out / "ds")
    message = str(info.value)
    assert str(archive) in message and "symbolic link" in message
    assert victim.read_text() == "precious"
    assert {str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*")} == before
    assert listing(out) == []


def test_cve_2025_4517_pattern_is_a_real_attack_on_the_bare_data_filter(
    tmp_path: Path,
) -> None:
    """The archive above is the real attack: Python's own ``'data'`` filter, alone,
    lets it overwrite the victim (on a Python without the fix)."""
    if not hasattr(tarfile, "data_filter"):
        pytest.skip("this Python's tarfile has no extraction filters (< 3.11.4)")
    archive, victim, out = _cve_layout(tmp_path)
    try:
        with tarfile.open(archive) as tf:
            tf.extractall(out / "bare", filter="data")
    except (tarfile.FilterError, OSError) as exc:
        pytest.skip(f"this Python's tarfile refuses the pattern itself ({exc})")
    assert victim.read_text() == "overwritten by the archive\n"


@pytest.fixture
def without_filters(monkeypatch: pytest.MonkeyPatch) -> None:
    """Extract as on a Python without tarfile's extraction filters (3.11.0-3.11.3)."""
    monkeypatch.setattr(download_module, "_HAS_DATA_FILTER", False)
    monkeypatch.setattr(download_module, "_REFUSED", download_module._UnsafeMemberError)


def _tar_with_modes(files: dict[str, bytes], modes: dict[str, int]) -> bytes:
    """A plain tar of ``files``, each member with its mode in ``modes`` (default
    0o644), an owner that does not exist here, and a folder of mode 0o777."""
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w") as tf:
        folder = tarfile.TarInfo("rgbd-scenes/desk")
        folder.type, folder.mode = tarfile.DIRTYPE, 0o777
        tf.addfile(folder)
        for name, data in files.items():
            info = tarfile.TarInfo(name)
            info.size, info.mode = len(data), modes.get(name, 0o644)
            info.uid = info.gid = 54321
            info.uname = info.gname = "nobody-from-the-archive"
            tf.addfile(info, io.BytesIO(data))
    return buf.getvalue()


#: file modes in an archive -> the modes the 'data' filter gives them
FILTERED_MODES = {
    0o4777: 0o755,  # setuid and world-writable: neither
    0o2775: 0o755,  # setgid and group-writable: neither
    0o644: 0o644,
    0o400: 0o600,  # the owner may write
    0o011: 0o600,  # executable by group and others only: by none
    0o1700: 0o700,  # sticky: no
}


def test_extraction_without_filters_changes_modes_and_owners_as_the_filter_does(
    tmp_path: Path, without_filters: None
) -> None:
    files = dataset_files()
    names = sorted(files)
    modes = dict(zip(names, FILTERED_MODES, strict=False))
    archive = tmp_path / "modes.tar"
    archive.write_bytes(_tar_with_modes(files, modes))
    root = safe_extract(archive, tmp_path / "out" / "ds")
    assert_same_files(root, files)
    for name, mode in modes.items():
        got = stat.S_IMODE((root / name).stat().st_mode)
        assert got == FILTERED_MODES[mode], (name, oct(mode), oct(got))
    folder = (root / "rgbd-scenes" / "desk").stat()
    assert stat.S_IMODE(folder.st_mode) & 0o022 == 0
    assert (folder.st_uid, folder.st_gid) == (os.getuid(), os.getgid())
    for name in names:
        st = (root / name).stat()
        assert (st.st_uid, st.st_gid) == (os.getuid(), os.getgid())


@pytest.mark.skipif(not hasattr(tarfile, "data_filter"), reason="no extraction filters")
def test_the_filter_gives_the_modes_of_the_extraction_without_it(tmp_path: Path) -> None:
    """The other half of the test above: what Python's 'data' filter itself makes of the
    same archive, so that the two extractions are known to agree."""
    files = dataset_files()
    modes = dict(zip(sorted(files), FILTERED_MODES, strict=False))
    archive = tmp_path / "modes.tar"
    archive.write_bytes(_tar_with_modes(files, modes))
    root = safe_extract(archive, tmp_path / "out" / "ds")
    for name, mode in modes.items():
        got = stat.S_IMODE((root / name).stat().st_mode)
        assert got == FILTERED_MODES[mode], (name, oct(mode), oct(got))


@pytest.mark.parametrize("case", [*HOSTILE_TARS, "tar symlink", "tar hardlink"])
def test_hostile_tar_refused_without_filters(
    case: str, tmp_path: Path, without_filters: None
) -> None:
    member = HOSTILE_TARS[case](tmp_path) if case in HOSTILE_TARS else LINKS_INSIDE[case][1][0]
    archive = tmp_path / "hostile.tar"
    archive.write_bytes(make_tar(dataset_files(), "w", extra=[member]))
    with pytest.raises(DownloadError, match="Nothing was extracted") as info:
        safe_extract(archive, tmp_path / "out" / "ds")
    assert str(archive) in str(info.value) and member[0].name in str(info.value)
    assert listing(tmp_path / "out") == []


def test_a_member_refused_while_writing_without_filters(
    tmp_path: Path, without_filters: None, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The check made again just before a member is written (here made to fail for the
    third member) refuses it, names it, and leaves no extraction behind."""
    files = dataset_files()
    archive = tmp_path / "a.tar"
    archive.write_bytes(make_tar(files, "w"))
    check = download_module._tar_member_problem
    calls: list[str] = []

    def third_fails(member: tarfile.TarInfo, target: str) -> str | None:
        calls.append(member.name)
        if len(calls) == len(files) + 3:  # every member once, then the third again
            return "changed while extracting"
        return check(member, target)

    monkeypatch.setattr(download_module, "_tar_member_problem", third_fails)
    with pytest.raises(DownloadError, match="changed while extracting") as info:
        safe_extract(archive, tmp_path / "out" / "ds")
    assert calls[len(files) + 2] in str(info.value)
    assert listing(tmp_path / "out") == []


@pytest.mark.parametrize("kind", ["tar.gz", "tar", "zip"])
def test_truncated_archive(kind: str, tmp_path: Path) -> None:
    files = dataset_files(size=(96, 128))
    if kind == "zip":
        data = make_zip(files)
    else:
        data = make_tar(files, mode="w:gz" if kind == "tar.gz" else "w")
    # Cut in the middle, inside a member's data (a plain tar has no index to check).
    data = data[: len(data) // 2 + 100]
    archive = tmp_path / f"cut.{kind}"
    archive.write_bytes(data)
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(DownloadError, match="Could not extract") as info:
        safe_extract(archive, out / "ds")
    assert str(archive) in str(info.value)
    assert listing(out) == []


def _member_ends(data: bytes) -> list[int]:
    """Byte offsets at which each member of the plain tar ``data`` ends (header+data)."""
    with tarfile.open(fileobj=io.BytesIO(data)) as tf:
        return [m.offset_data + -(-m.size // 512) * 512 for m in tf.getmembers()]


@pytest.mark.parametrize("where", ["between members", "garbage after a member"])
def test_tar_cut_exactly_between_members_is_refused(where: str, tmp_path: Path) -> None:
    data = make_tar(dataset_files(), mode="w")
    cut = _member_ends(data)[1]  # after the second member: frames are missing
    data = data[:cut] if where == "between members" else data[:cut] + b"\x17" * 2048
    archive = tmp_path / "cut.tar"
    archive.write_bytes(data)
    with pytest.raises(DownloadError, match="cut short or damaged after its member") as info:
        safe_extract(archive, tmp_path / "out" / "ds")
    assert str(archive) in str(info.value) and f"byte {cut}" in str(info.value)
    assert listing(tmp_path / "out") == []


def test_download_ended_early_without_length_is_not_cached(server: Server, tmp_path: Path) -> None:
    data = make_tar(dataset_files(size=(96, 128)), mode="w")
    server.publish("rgbd-scenes.tar", data)
    cache, dest = tmp_path / "cache", tmp_path / "out" / "ds"
    url = server.url("cut/rgbd-scenes.tar")
    with pytest.raises(DownloadError) as info:
        fetch_dataset([Archive(url, None)], dest, cache)
    message = str(info.value)
    assert url in message and "not a complete archive" in message
    assert listing(cache) == []
    assert not dest.exists()


def test_cached_incomplete_archive_without_checksum_is_downloaded_again(
    server: Server, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    files = dataset_files()
    data = make_tar(files, mode="w")
    url = server.publish("rgbd-scenes.tar", data)
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "rgbd-scenes.tar").write_bytes(data[: _member_ends(data)[2]])
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        root = fetch_dataset([Archive(url, None)], tmp_path / "ds", cache)
    assert "not a complete archive" in caplog.text
    assert (cache / "rgbd-scenes.tar").read_bytes() == data
    assert_same_files(tmp_path / "ds", files)
    assert root == tmp_path / "ds" / "rgbd-scenes"


def _without(files: dict[str, bytes], *suffixes: str) -> dict[str, bytes]:
    return {k: v for k, v in files.items() if not k.endswith(suffixes)}


@pytest.mark.parametrize(
    ("case", "expected", "edit", "words"),
    [
        (
            "frame gap",
            [("desk_1", "room")],
            ("desk_1_1.png", "desk_1_1_depth.png"),
            "desk_1_1.png is missing (1 of frames 1..2",
        ),
        ("no labels", [("desk_1", "room")], ("desk_1.mat",), "desk_1.mat is missing"),
        ("no sequence", [("table_1", "room")], (), "sequence table_1 is missing"),
        ("no depth", [("desk_1", "room")], ("desk_1_2_depth.png",), "has no depth image"),
    ],
)
def test_fetch_checks_the_expected_sequences(
    case: str, expected, edit: tuple[str, ...], words: str, server: Server, tmp_path: Path
) -> None:
    files = _without(dataset_files(), *edit) if edit else dataset_files()
    data = make_tar(files)
    url = server.publish("rgbd-scenes.tar.gz", data)
    dest = tmp_path / "out" / "ds"
    with pytest.raises(DataError) as info:
        fetch_dataset([Archive(url, sha(data))], dest, tmp_path / "cache", expected=expected)
    message = str(info.value)
    assert words in message
    assert str(dest) in message and ".tmp" not in message
    assert listing(tmp_path / "out") == []


def test_fetch_accepts_a_corridor_without_labels(server: Server, tmp_path: Path) -> None:
    files = _without(dataset_files("background"), ".mat") | dataset_files("desk")
    data = make_tar(files)
    url = server.publish("rgbd-scenes.tar.gz", data)
    dest = tmp_path / "ds"
    expected = [("desk_1", "room"), ("background_1", "corridor")]
    root = fetch_dataset([Archive(url, sha(data))], dest, tmp_path / "c", expected=expected)
    assert_same_files(dest, files)
    marker = json.loads((dest / MARKER).read_text())
    assert marker["dataset_root"] == "rgbd-scenes" and root == dest / "rgbd-scenes"
    assert marker["archives"] == [{"name": "rgbd-scenes.tar.gz", "sha256": sha(data), "url": url}]


def test_not_an_archive(tmp_path: Path) -> None:
    archive = tmp_path / "junk.tar.gz"
    archive.write_bytes(np.random.default_rng(0).bytes(5000))
    with pytest.raises(DownloadError, match="not a readable tar or zip"):
        safe_extract(archive, tmp_path / "out" / "ds")
    assert listing(tmp_path / "out") == []


def test_safe_extract_replaces_only_its_own_earlier_extraction(tmp_path: Path) -> None:
    archive = tmp_path / "a.zip"
    archive.write_bytes(make_zip(dataset_files()))
    dest = tmp_path / "out" / "ds"
    dest.mkdir(parents=True)
    (dest / "mine.txt").write_text("precious")
    with pytest.raises(DownloadError) as info:
        safe_extract(archive, dest)
    message = str(info.value)
    assert str(dest) in message and "mine.txt" in message and "not empty" in message
    assert listing(dest) == ["mine.txt"]
    assert listing(dest.parent) == ["ds"]

    empty = tmp_path / "out" / "empty"
    empty.mkdir()
    assert safe_extract(archive, empty) == empty
    assert listing(empty) == [MARKER, "rgbd-scenes"]
    (empty / "rgbd-scenes" / "mine.txt").write_text("added since")
    assert safe_extract(archive, empty) == empty
    assert listing(empty / "rgbd-scenes") == ["desk", "mine.txt"]
    assert listing(empty.parent) == ["ds", "empty"]


def test_fetch_refuses_a_folder_it_did_not_make_before_downloading(
    server: Server, tmp_path: Path
) -> None:
    data = make_tar(dataset_files())
    url = server.publish("rgbd-scenes.tar", data)
    dest = tmp_path / "home"
    dest.mkdir()
    (dest / "thesis.tex").write_text("precious")
    with pytest.raises(DownloadError, match="thesis.tex") as info:
        fetch_dataset([Archive(url, sha(data))], dest, tmp_path / "cache")
    assert str(dest) in str(info.value) and "dataset.root" in str(info.value)
    assert listing(dest) == ["thesis.tex"]
    assert server.requests == []
    assert listing(tmp_path / "cache") == []


def test_archive_without_dataset_layout(server: Server, tmp_path: Path) -> None:
    data = make_tar({"readme.txt": b"nothing here"})
    url = server.publish("other.tar.gz", data)
    with pytest.raises(DataError, match="desk/desk_1"):
        fetch_dataset([Archive(url, sha(data))], tmp_path / "out" / "ds", tmp_path / "cache")
    assert listing(tmp_path / "out") == []


# --------------------------------------------------------------------------- dataset root


def _make_tree(base: Path, names: list[str]) -> None:
    for name in names:
        (base / name).mkdir(parents=True)


def test_locate_dataset_root(tmp_path: Path) -> None:
    _make_tree(tmp_path / "flat", ["desk/desk_1", "table/table_2"])
    assert locate_dataset_root(tmp_path / "flat") == tmp_path / "flat"

    _make_tree(tmp_path / "nested", ["rgbd-scenes/desk/desk_1", "__MACOSX/x/x_1"])
    assert locate_dataset_root(tmp_path / "nested") == tmp_path / "nested" / "rgbd-scenes"

    _make_tree(tmp_path / "deep", ["a/rgbd-scenes/background/background_1"])
    assert locate_dataset_root(tmp_path / "deep") == tmp_path / "deep" / "a" / "rgbd-scenes"

    _make_tree(tmp_path / "none", ["desk/frames", "other"])
    with pytest.raises(DataError, match="dataset.root"):
        locate_dataset_root(tmp_path / "none")

    _make_tree(tmp_path / "two", ["x/desk/desk_1", "y/desk/desk_1"])
    with pytest.raises(DataError, match="Several"):
        locate_dataset_root(tmp_path / "two")

    with pytest.raises(DataError):
        locate_dataset_root(tmp_path / "missing")


# --------------------------------------------------------------------------- configuration


def test_archive_validation() -> None:
    digest = "AB" * 32
    assert Archive("http://h/x.tar", digest).sha256 == digest.lower()
    assert Archive("http://h/x.tar", f" sha256:{digest} ").sha256 == digest.lower()
    assert Archive("http://h/x.tar", None).sha256 is None
    with pytest.raises(ConfigError, match="64 hexadecimal"):
        Archive("http://h/x.tar", "abc")
    with pytest.raises(ConfigError):
        Archive("", None)
    assert archive_file_name("https://h/d/rgbd%20scenes.tar?x=1#f") == "rgbd scenes.tar"
    for bad in ["https://h/", "https://h", "https://h/a/..", "https://h/a%2F..%2Fb"]:
        with pytest.raises(ConfigError):
            archive_file_name(bad)


def test_fetch_configuration_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError):
        fetch_dataset([], tmp_path / "ds", tmp_path / "cache")
    same = [Archive(f"http://127.0.0.1:1/{d}/x.tar", None) for d in "ab"]
    with pytest.raises(ConfigError, match="distinct"):
        fetch_dataset(same, tmp_path / "ds", tmp_path / "cache")
    assert listing(tmp_path) == []


# --------------------------------------------------------------------------- an earlier extraction


def _file_url(path: Path, data: bytes) -> str:
    path.write_bytes(data)
    return path.as_uri()


def test_download_again_keeps_the_users_files_and_replaces_its_own(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    files = dataset_files()
    first = make_tar(files)
    dest = tmp_path / "ext"
    fetch_dataset([Archive(_file_url(tmp_path / "v1.tar.gz", first), None)], dest, tmp_path / "c1")
    (dest / "NOTES.txt").write_text("my notes")
    (dest / "rgbd-scenes" / "desk" / "my_annotations.json").write_text("{}")
    # The second version drops one frame's depth image and changes another frame.
    changed = "rgbd-scenes/desk/desk_1/desk_1_1.png"
    dropped = "rgbd-scenes/desk/desk_1.mat"
    second_files = {k: v for k, v in files.items() if k != dropped}
    second_files[changed] = _png(np.zeros((24, 32, 3), np.uint8))
    second = make_tar(second_files)
    with caplog.at_level(logging.WARNING, logger=LOGGER):
        fetch_dataset(
            [Archive(_file_url(tmp_path / "v2.tar.gz", second), None)], dest, tmp_path / "c2"
        )
    assert (dest / "NOTES.txt").read_text() == "my notes"
    assert (dest / "rgbd-scenes" / "desk" / "my_annotations.json").read_text() == "{}"
    assert_same_files(dest, second_files)
    assert not (dest / dropped).exists()
    kept = [r.getMessage() for r in caplog.records if "did not write" in r.getMessage()]
    assert len(kept) == 1 and str(dest) in kept[0]
    assert "NOTES.txt" in kept[0] and "rgbd-scenes/desk/my_annotations.json" in kept[0]
    record = json.loads((dest / MARKER).read_text())
    assert sorted(record["files"]) == sorted(second_files)
    assert "previous_files" not in record
    assert sorted(os.listdir(tmp_path)) == ["c1", "c2", "ext", "v1.tar.gz", "v2.tar.gz"]


@pytest.mark.parametrize("case", ["added", "changed"])
def test_download_again_never_overwrites_a_file_it_did_not_write(case: str, tmp_path: Path) -> None:
    files = dataset_files()
    first = make_tar(files)
    archive = tmp_path / "v1.tar.gz"
    dest = tmp_path / "ext"
    fetch_dataset([Archive(_file_url(archive, first), None)], dest, tmp_path / "cache")
    name = "rgbd-scenes/desk/desk_1.mat"
    if case == "added":  # the user's file where the next version has one
        name = "rgbd-scenes/desk/desk_1/desk_1_3.png"
        frame = "rgbd-scenes/desk/desk_1/desk_1_"
        second = files | {name: files[f"{frame}1.png"], f"{frame}3_depth.png": b"d"}
    else:  # one of its own files edited by the user since
        second = files
    (dest / name).write_text("the user's work")
    before = {p: p.read_bytes() for p in dest.rglob("*") if p.is_file()}
    url = _file_url(tmp_path / "v2.tar.gz", make_tar(second))
    with pytest.raises(DownloadError, match="did not write") as info:
        fetch_dataset([Archive(url, None)], dest, tmp_path / "cache2")
    assert name in str(info.value) and str(dest) in str(info.value)
    assert {p: p.read_bytes() for p in dest.rglob("*") if p.is_file()} == before
    assert sorted(os.listdir(tmp_path)) == ["cache", "cache2", "ext", "v1.tar.gz", "v2.tar.gz"]


def test_an_extraction_without_its_list_of_files_is_refused(tmp_path: Path) -> None:
    archive = tmp_path / "a.tar"
    archive.write_bytes(make_tar(dataset_files(), mode="w"))
    dest = tmp_path / "ext"
    safe_extract(archive, dest)
    record = json.loads((dest / MARKER).read_text())
    del record["files"]  # as an earlier version wrote it
    (dest / MARKER).write_text(json.dumps(record))
    (dest / "NOTES.txt").write_text("mine")
    with pytest.raises(DownloadError, match="does not list the files") as info:
        safe_extract(archive, dest)
    assert str(dest) in str(info.value)
    assert (dest / "NOTES.txt").read_text() == "mine"
    assert_same_files(dest, dataset_files())


def test_an_update_cut_short_is_completed_by_the_next_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    files = dataset_files()
    archive = tmp_path / "a.tar"
    archive.write_bytes(make_tar(files, mode="w"))
    dest = tmp_path / "ext"
    safe_extract(archive, dest)
    (dest / "NOTES.txt").write_text("mine")
    calls = []
    real_replace = os.replace

    def fails_on_the_third(src, dst):
        calls.append(dst)
        if len(calls) == 3:
            raise OSError(5, "Input/output error", str(dst))
        return real_replace(src, dst)

    monkeypatch.setattr(download_module.os, "replace", fails_on_the_third)
    with pytest.raises(OSError, match="Input/output"):
        safe_extract(archive, dest)
    monkeypatch.setattr(download_module.os, "replace", real_replace)
    safe_extract(archive, dest)
    assert_same_files(dest, files)
    assert (dest / "NOTES.txt").read_text() == "mine"
    assert "previous_files" not in json.loads((dest / MARKER).read_text())


@pytest.mark.parametrize("where", ["inside", "the same folder"])
def test_cache_inside_the_extraction_folder_is_refused_before_downloading(
    where: str, server: Server, tmp_path: Path
) -> None:
    data = make_tar(dataset_files())
    url = server.publish("rgbd-scenes.tar.gz", data)
    dest = tmp_path / "ext"
    cache = dest / "cache" if where == "inside" else dest
    with pytest.raises(ConfigError, match="inside the extraction folder") as info:
        fetch_dataset([Archive(url, sha(data))], dest, cache)
    assert str(cache) in str(info.value) and str(dest) in str(info.value)
    assert server.requests == []
    assert listing(tmp_path) == ["www"]


# --------------------------------------------------------------------------- checksums, disks


def _stored_tar_gz(files: dict[str, bytes]) -> bytes:
    """A .tar.gz whose deflate stream stores its data as is (compresslevel 0), so that a
    byte of a member's data can be found and flipped without breaking the stream."""
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz", compresslevel=0) as tf:
        for name, data in files.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tf.addfile(info, io.BytesIO(data))
    return buf.getvalue()


@pytest.mark.parametrize("damage", ["flipped data byte", "zeroed CRC", "wrong length"])
def test_a_gzip_archive_whose_checksum_fails_is_refused(damage: str, tmp_path: Path) -> None:
    files = dataset_files()
    data = bytearray(_stored_tar_gz(files))
    if damage == "flipped data byte":
        payload = files["rgbd-scenes/desk/desk_1/desk_1_2_depth.png"]
        at = bytes(data).index(payload) + len(payload) // 2
        data[at] ^= 0x01
        words = "CRC check failed"
    elif damage == "zeroed CRC":
        data[-8:-4] = b"\0\0\0\0"
        words = "CRC check failed"
    else:
        data[-4:] = (int.from_bytes(data[-4:], "little") + 512).to_bytes(4, "little")
        words = "Incorrect length"
    archive = tmp_path / "rgbd-scenes.tar.gz"
    archive.write_bytes(bytes(data))
    with gzip_open(archive) as f, pytest.raises(OSError, match=words):
        f.read()  # what gzip -t says
    out = tmp_path / "out"
    with pytest.raises(DownloadError, match=words) as info:
        safe_extract(archive, out / "ds")
    assert str(archive) in str(info.value) and "corrupt" in str(info.value)
    assert listing(out) == []


def test_a_cached_gzip_archive_with_a_bad_checksum_is_not_used(tmp_path: Path) -> None:
    files = dataset_files()
    data = bytearray(make_tar(files))
    good = bytes(data)
    data[-8:-4] = b"\0\0\0\0"
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "rgbd-scenes.tar.gz").write_bytes(bytes(data))
    url = _file_url(tmp_path / "rgbd-scenes.tar.gz", good)
    fetch_dataset([Archive(url, None)], tmp_path / "ds", cache)
    assert (cache / "rgbd-scenes.tar.gz").read_bytes() == good
    assert_same_files(tmp_path / "ds", files)


def test_a_full_disk_while_extracting_is_not_called_a_corrupt_archive(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    archive = tmp_path / "a.tar.gz"
    archive.write_bytes(make_tar(dataset_files()))

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(tarfile, "copyfileobj", full)
    out = tmp_path / "out"
    with pytest.raises(DownloadError) as info:
        safe_extract(archive, out / "ds")
    message = str(info.value)
    assert "No space left on device" in message and str(out / "ds") in message
    assert "corrupt" not in message and "download it again" not in message
    assert ".tmp" not in message
    assert listing(out) == []


def test_a_full_disk_while_downloading_is_named(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    url = _file_url(tmp_path / "a.tar.gz", make_tar(dataset_files()))
    real_open = open

    class Full:
        def __init__(self, f):
            self.f = f

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.f.close()

        def write(self, data):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def opened(path, mode="r", *args, **kwargs):
        f = real_open(path, mode, *args, **kwargs)
        return Full(f) if "w" in mode else f

    monkeypatch.setattr(download_module, "open", opened, raising=False)
    cache = tmp_path / "cache"
    with pytest.raises(DownloadError) as info:
        fetch_dataset([Archive(url, None)], tmp_path / "ds", cache)
    message = str(info.value)
    assert "No space left on device" in message and str(cache / "a.tar.gz") in message
    assert "offline" not in message and ".tmp" not in message
    assert listing(cache) == []
    assert not (tmp_path / "ds").exists()


@pytest.mark.parametrize("kind", ["tar", "zip"])
def test_a_member_under_a_file_member_is_refused_before_extraction(
    kind: str, tmp_path: Path
) -> None:
    files = dataset_files() | {"rgbd-scenes/desk": b"a file", "rgbd-scenes/desk/a.txt": b"x"}
    del files["rgbd-scenes/desk/desk_1.mat"]
    # the file first: every member after it under desk/ lies under a file
    ordered = {"rgbd-scenes/desk": b"a file"} | files
    archive = tmp_path / f"a.{kind}"
    archive.write_bytes(make_tar(ordered, mode="w") if kind == "tar" else make_zip(ordered))
    with pytest.raises(DownloadError, match="Refusing to extract") as info:
        safe_extract(archive, tmp_path / "out" / "ds")
    message = str(info.value)
    assert "which the archive holds as a file" in message and "'rgbd-scenes/desk'" in message
    assert ".tmp" not in message
    assert listing(tmp_path / "out") == []
