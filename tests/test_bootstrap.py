"""The set-up script: a second run installs nothing."""

from __future__ import annotations

import hashlib
import os
import subprocess
from pathlib import Path

import pytest

from .conftest import REPO

STAMP = REPO / ".venv" / ".rliac-lock.sha256"


@pytest.mark.skipif(not STAMP.exists(), reason="the suite does not run in bootstrap.sh's .venv")
def test_second_setup_is_a_no_op():
    before = STAMP.stat().st_mtime_ns
    proc = subprocess.run(
        ["bash", str(REPO / "bootstrap.sh"), "env"],
        capture_output=True,
        text=True,
        timeout=120,
        env=dict(os.environ),
    )
    assert proc.returncode == 0, proc.stderr
    assert "is up to date" in proc.stderr
    assert STAMP.stat().st_mtime_ns == before


@pytest.mark.skipif(not STAMP.exists(), reason="the suite does not run in bootstrap.sh's .venv")
def test_an_absolute_venv_path_runs_its_own_python(tmp_path):
    """RLIAC_VENV given as an absolute path: `bootstrap.sh test` runs the environment's
    Python (the command is run without the environment on PATH)."""
    out = tmp_path / "executable.txt"
    probe = tmp_path / "test_probe.py"
    probe.write_text(
        f"import pathlib, sys\npathlib.Path({str(out)!r}).write_text(sys.executable)\n\n\n"
        "def test_nothing():\n    pass\n"
    )
    env = {
        **os.environ,
        "RLIAC_VENV": str(REPO / ".venv"),
        "PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin",
    }
    env.pop("VIRTUAL_ENV", None)
    proc = subprocess.run(
        [
            "bash",
            str(REPO / "bootstrap.sh"),
            "test",
            "--co",
            "-q",
            "-p",
            "no:cacheprovider",
            str(probe),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert Path(out.read_text()).parent == REPO / ".venv" / "bin"


def _fake_python(path: Path, prefix: str, log: Path) -> Path:
    """A stand-in for a Python interpreter: ``-c`` prints ``prefix`` and a 3.11 version
    (or ``3.11`` for the version check), anything else is logged and fails."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(
        "#!/bin/sh\n"
        'if [ "$1" = -c ]; then\n'
        '  case "$2" in *%d.%d*) echo 3.11 ;; *) echo "' + prefix + ' 3.11.9 (fake)" ;; esac\n'
        "  exit 0\n"
        "fi\n"
        f'echo "$@" >> {log}\n'
        "exit 3\n"
    )
    path.chmod(0o755)
    return path


def _run_env(tmp_path: Path, python: Path) -> subprocess.CompletedProcess:
    """``bootstrap.sh env`` for the environment tmp_path/venv (up to date by its stamp,
    its python the stand-in made with /opt/made-with) with ``RLIAC_PYTHON=python``."""
    lock = (REPO / "environment.lock").read_bytes() + (REPO / "pyproject.toml").read_bytes()
    venv = tmp_path / "venv"
    _fake_python(venv / "bin" / "python", "/opt/made-with", tmp_path / "venv.log")
    (venv / ".rliac-lock.sha256").write_text(hashlib.sha256(lock).hexdigest() + "\n")
    env = {**os.environ, "RLIAC_VENV": str(venv), "RLIAC_PYTHON": str(python)}
    return subprocess.run(
        ["bash", str(REPO / "bootstrap.sh"), "env"],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )


def test_an_environment_made_by_another_python_than_rliac_python_is_made_again(tmp_path):
    log = tmp_path / "python.log"
    same = _run_env(tmp_path, _fake_python(tmp_path / "a" / "python3", "/opt/made-with", log))
    assert same.returncode == 0, same.stderr
    assert "is up to date" in same.stderr and not log.exists()
    other = _run_env(tmp_path, _fake_python(tmp_path / "b" / "python3", "/opt/another", log))
    assert other.returncode != 0  # the stand-in cannot make a venv
    assert "was made with another Python than RLIAC_PYTHON" in other.stderr
    assert log.read_text().split() == ["-m", "venv", "--clear", str(tmp_path / "venv")]
    not_python = tmp_path / "not-python"
    not_python.write_text("#!/bin/sh\nexit 1\n")
    not_python.chmod(0o755)
    bad = _run_env(tmp_path, not_python)
    assert bad.returncode == 1
    assert f"RLIAC_PYTHON={not_python} does not run as a Python interpreter" in bad.stderr


def test_lock_pins_every_package_with_hashes():
    lines = (REPO / "environment.lock").read_text().splitlines()
    pins = [ln for ln in lines if ln and not ln.startswith((" ", "#"))]
    assert len(pins) > 50
    assert all("==" in p for p in pins), [p for p in pins if "==" not in p]
    text = "\n".join(lines)
    for name in ("open3d-cpu==", "snakemake==", "libusb-package==", "numpy=="):
        assert name in text
    assert text.count("--hash=sha256:") >= len(pins)


def test_open3d_imports_with_or_without_system_libusb():
    from rliac._open3d import _preload_libusb, import_open3d

    o3d = import_open3d()
    assert o3d.__version__.startswith("0.20")
    assert _preload_libusb() is not None
