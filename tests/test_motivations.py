"""Intrinsic motivations in their own module: one registry, plugins, import order."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from rliac.explore import motivations, progress
from rliac.explore.plugins import load_plugins
from rliac.explore.progress import ProgressTracker


def test_the_progress_module_names_the_same_objects():
    for name in motivations.__all__:
        assert getattr(progress, name) is getattr(motivations, name), name
        assert name in progress.__all__


@pytest.mark.parametrize("first", ["rliac.explore.motivations", "rliac.explore.progress"])
def test_either_module_imports_first(first):
    code = (
        f"import {first}\n"
        "from rliac.explore.motivations import MOTIVATIONS\n"
        "from rliac.explore.progress import ProgressTracker\n"
        "t = ProgressTracker([0, 0])\n"
        "print(sorted(MOTIVATIONS), t.motivation_values('uncertainty').tolist())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split("\n")[0] == "['error', 'novelty', 'progress', 'uncertainty'] [1.0, 1.0]"


def test_unmeasured_uncertainty_is_the_top_of_its_form():
    for form, top in (("authors", 1.0), ("paper", 0.0)):
        tracker = ProgressTracker([0, 1], uncertainty=form)
        assert tracker.motivation_values("uncertainty").tolist() == [top, top]


def test_a_plugin_file_adds_a_motivation(tmp_path, monkeypatch):
    (tmp_path / "rliac_test_plugin_frames.py").write_text(
        "from rliac.explore.motivations import Motivation, register_motivation\n\n\n"
        '@register_motivation("test-frames-plus-one")\n'
        "class FramesPlusOne(Motivation):\n"
        "    def value(self, tracker, region):\n"
        "        return tracker.n_frames(region) + 1.0\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("RLIAC_PLUGINS", "rliac_test_plugin_frames")
    try:
        assert "rliac_test_plugin_frames" in load_plugins()
        tracker = ProgressTracker([0, 0], mode="forward")
        x, y = np.zeros((4, 3)), np.array([0, 1, 0, 1])
        tracker.before_update(1, x, y, _Constant())
        assert tracker.motivation_values("test-frames-plus-one").tolist() == [1.0, 2.0]
        assert progress.get_motivation("test-frames-plus-one").name == "test-frames-plus-one"
    finally:
        motivations.MOTIVATIONS.pop("test-frames-plus-one", None)
        sys.modules.pop("rliac_test_plugin_frames", None)


class _Constant:
    """A learner that predicts saliency 0.5 everywhere."""

    def predict_proba(self, X):
        return np.full((len(X), 2), 0.5)
