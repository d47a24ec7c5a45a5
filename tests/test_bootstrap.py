"""The set-up script: a second run installs nothing."""

from __future__ import annotations

import os
import subprocess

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
