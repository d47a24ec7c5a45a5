"""The evaluation frames of a region are the feature grid's nearest-centre sampling
(rliac.formats.grid.nearest_indices), exactly the frames the earlier floating-point
spreading chose, at every size the configuration allows."""

from __future__ import annotations

from fractions import Fraction

import numpy as np

import rliac.config as rc
from rliac.formats.grid import nearest_indices
from rliac.perception.regions import RegionParams, split_regions

SCHEMA = rc.load_schema()["properties"]
MAX_EVAL = SCHEMA["regions"]["properties"]["eval_frames"]["maximum"]
MAX_FRAMES = SCHEMA["synthetic"]["properties"]["frames_per_room"]["maximum"]


def _spread_before(n: np.ndarray, m: int) -> np.ndarray:
    """The earlier choice, ``floor((i + 0.5) * n / m)`` in floating point, for every
    ``n`` at once: ``(len(n), m)``."""
    i = np.arange(m)
    return np.floor((i[None, :] + 0.5) * n[:, None] / m).astype(np.int64)


def test_the_same_frames_at_every_allowed_size():
    """Every eval_frames the schema allows, every region size up to the longest
    sequence (a region holds at least eval_frames + 1 frames)."""
    for m in range(1, MAX_EVAL + 1):
        sizes = np.arange(m + 1, MAX_FRAMES + 1)
        before = _spread_before(sizes, m)
        assert np.all(np.diff(before, axis=1) > 0), m  # m distinct frames, in order
        now = np.stack([nearest_indices(int(n), m) for n in sizes])
        mismatch = np.flatnonzero((now != before).any(axis=1))
        assert mismatch.size == 0, f"eval_frames {m}: region of {sizes[mismatch[0]]} frames"


def test_split_regions_holds_out_the_sampled_frames():
    n = 37
    xy = np.column_stack([np.arange(n) * 0.01, np.zeros(n), np.zeros(n)])
    table = split_regions("s_1", np.arange(1, n + 1), xy, 1, RegionParams(eval_frames=7))
    held_out = table.frames.frame[table.frames.role == "eval"].to_numpy()
    assert held_out.tolist() == (nearest_indices(n, 7) + 1).tolist()
    # frame 1 + the frame containing the centre of each seventh, by hand
    assert held_out.tolist() == [1 + int(Fraction(2 * i + 1, 14) * n) for i in range(7)]
