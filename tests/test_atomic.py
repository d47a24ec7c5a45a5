"""Atomic writes leave either the old output or the complete new one, never a part."""

from __future__ import annotations

import pytest

from rliac.atomic import atomic_dir, atomic_path, write_text


def test_atomic_path_renames_on_success(tmp_path):
    target = tmp_path / "sub" / "out.txt"
    with atomic_path(target) as tmp:
        assert tmp.parent == target.parent and tmp.suffix == ".txt"
        tmp.write_text("new")
        assert not target.exists()
    assert target.read_text() == "new"
    assert list(target.parent.iterdir()) == [target]


def test_atomic_path_keeps_old_content_on_error(tmp_path):
    target = tmp_path / "out.txt"
    write_text(target, "old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]


def test_atomic_dir_replaces_only_when_complete(tmp_path):
    target = tmp_path / "d"
    with atomic_dir(target) as tmp:
        (tmp / "a").write_text("1")
    assert (target / "a").read_text() == "1"
    with pytest.raises(ValueError), atomic_dir(target) as tmp:
        (tmp / "b").write_text("2")
        raise ValueError
    assert sorted(p.name for p in target.iterdir()) == ["a"]
    with atomic_dir(target) as tmp:
        (tmp / "c").write_text("3")
    assert sorted(p.name for p in target.iterdir()) == ["c"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]


def test_outputs_get_the_usual_permissions(tmp_path):
    import os
    import stat

    mask = os.umask(0o022)
    try:
        write_text(tmp_path / "f.txt", "x")
        with atomic_dir(tmp_path / "d") as tmp:
            (tmp / "a").write_text("1")
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "f.txt").stat().st_mode) == 0o644
    assert stat.S_IMODE((tmp_path / "d").stat().st_mode) == 0o755


def _hidden(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_atomic_dir_removes_what_a_killed_write_left(tmp_path):
    """A write killed with SIGKILL cannot clean up; the next write of the same folder
    removes its temporary folder, and leaves alone those of other outputs and of
    writers still running."""
    import os
    import signal
    import subprocess
    import sys
    import textwrap

    script = textwrap.dedent(
        f"""
        import os, signal
        from rliac.atomic import atomic_dir
        with atomic_dir({str(tmp_path / "d")!r}) as tmp:
            (tmp / "half").write_text("half")
            os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True)
    assert proc.returncode == -signal.SIGKILL
    left = _hidden(tmp_path)
    assert len(left) == 1 and left[0].startswith(".d.") and left[0].endswith(".tmp")
    assert (tmp_path / left[0] / "half").exists()
    assert not (tmp_path / "d").exists()

    # an older leftover (no writer recorded), another output's, and a live writer's
    (tmp_path / ".d.abcdefgh.tmp").mkdir()
    (tmp_path / ".dd.abcdefgh.tmp").mkdir()
    live = f".d.{left[0].split('.')[2].rsplit('-', 1)[0]}-{os.getpid()}.zyxwvuts.tmp"
    (tmp_path / live).mkdir()

    with atomic_dir(tmp_path / "d") as tmp:
        (tmp / "a").write_text("1")
    assert (tmp_path / "d" / "a").read_text() == "1"
    assert _hidden(tmp_path) == sorted([".dd.abcdefgh.tmp", live])


def test_atomic_dir_removes_old_leftovers_of_other_hosts_only(tmp_path):
    import os
    import time

    from rliac.atomic import FOREIGN_STALE_S, remove_leftovers

    old = tmp_path / ".d.elsewhere-123.abcdefgh.tmp"
    recent = tmp_path / ".d.elsewhere-124.abcdefgh.tmp"
    old.mkdir()
    recent.mkdir()
    past = time.time() - FOREIGN_STALE_S - 60
    os.utime(old, (past, past))
    assert remove_leftovers(tmp_path / "d") == [old]
    assert _hidden(tmp_path) == [recent.name]


def test_an_error_of_the_file_system_names_the_output_not_the_temporary_file(tmp_path):
    import errno

    target = tmp_path / "out.tsv"
    with pytest.raises(OSError) as info, atomic_path(target) as tmp:
        raise OSError(errno.ENOSPC, "No space left on device")  # as write() raises it
    assert info.value.filename == str(target)
    with pytest.raises(OSError) as info, atomic_path(target) as tmp:
        raise FileNotFoundError(errno.ENOENT, "No such file", str(tmp))
    assert info.value.filename == str(target)
    folder = tmp_path / "folder"
    with pytest.raises(OSError) as info, atomic_dir(folder) as tmp:
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp / "a.png"))
    assert info.value.filename == str(folder / "a.png")
    with pytest.raises(OSError) as info, atomic_path(target):
        raise FileNotFoundError(errno.ENOENT, "No such file", "/an/input")  # not the write's
    assert info.value.filename == "/an/input"
    assert list(tmp_path.iterdir()) == []
