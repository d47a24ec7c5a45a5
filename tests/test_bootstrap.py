"""The set-up script: a second run installs nothing."""

from __future__ import annotations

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
