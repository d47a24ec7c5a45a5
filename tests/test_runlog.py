"""Run logs (MCAP): what the writer puts on each channel reads back, byte-stable."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from mcap.reader import make_reader

from rliac.errors import DataError
from rliac.formats.runlog import (
    REGION_CHANNEL,
    REGION_SCHEMA,
    STATE_CHANNEL,
    STATE_SCHEMA,
    read_run_log,
    write_run_log,
)

CENTROIDS = [(0.5, 1.0), None, (2.0, -1.25)]


def _run(n: int = 12, seed: int = 0):
    rng = np.random.default_rng(seed)
    table = pd.DataFrame(
        {
            "step": np.arange(n),
            "time_s": np.round(np.cumsum(rng.uniform(0.5, 4.0, n)), 6),
            "frames": np.arange(n) // 3,
            "action": rng.choice(["learn", "stay", "up", "down"], n),
            "region": rng.integers(0, len(CENTROIDS), n),
            "learner": rng.integers(0, 2, n),
            "corridor": rng.integers(0, 2, n),
            "error": np.round(rng.uniform(0, 1, n), 6),
        }
    )
    records = [
        {
            "time_s": float(t),
            "region": int(r),
            "lp": np.round(rng.normal(size=3), 6).tolist(),
            "motivation": np.round(rng.normal(size=3), 6).tolist(),
        }
        for t, r in zip(table.time_s[::2], table.region[::2], strict=True)
    ]
    return table, records


def test_run_log_round_trip(tmp_path):
    table, records = _run()
    path = tmp_path / "runs" / "seed0.mcap"
    path.parent.mkdir()
    write_run_log(path, table, records, CENTROIDS)
    assert [p.name for p in path.parent.iterdir()] == ["seed0.mcap"]  # no temporary left
    log = read_run_log(path)
    assert len(log.states) == len(table) and log.regions == records
    for state, row in zip(log.states, table.itertuples(index=False), strict=True):
        x, y = CENTROIDS[row.region] or (0.0, 0.0)
        assert state == {
            "step": row.step,
            "time_s": row.time_s,
            "frames": row.frames,
            "action": row.action,
            "region": row.region,
            "learner": row.learner,
            "corridor": row.corridor,
            "x": x,
            "y": y,
            "error": row.error,
        }
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        schemas = {s.name: json.loads(s.data) for s in summary.schemas.values()}
        assert schemas == {"rliac.RobotState": STATE_SCHEMA, "rliac.RegionValues": REGION_SCHEMA}
        assert {c.topic for c in summary.channels.values()} == {STATE_CHANNEL, REGION_CHANNEL}
        times = [m.log_time for _, c, m in reader.iter_messages() if c.topic == STATE_CHANNEL]
    assert times == [round(t * 1e9) for t in table.time_s]


def test_run_log_bytes_depend_only_on_the_run(tmp_path):
    table, records = _run()
    write_run_log(tmp_path / "a.mcap", table, records, CENTROIDS)
    write_run_log(tmp_path / "b.mcap", table, records, CENTROIDS)
    assert (tmp_path / "a.mcap").read_bytes() == (tmp_path / "b.mcap").read_bytes()
    other, _ = _run(seed=1)
    write_run_log(tmp_path / "c.mcap", other, records, CENTROIDS)
    assert (tmp_path / "c.mcap").read_bytes() != (tmp_path / "a.mcap").read_bytes()


def test_unreadable_run_logs_name_the_file(tmp_path):
    with pytest.raises(DataError, match="missing.mcap: run log does not exist"):
        read_run_log(tmp_path / "missing.mcap")
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap file at all")
    with pytest.raises(DataError, match="bad.mcap: not a readable run log"):
        read_run_log(bad)
    table, records = _run()
    cut = tmp_path / "cut.mcap"
    write_run_log(cut, table, records, CENTROIDS)
    cut.write_bytes(cut.read_bytes()[:-40])
    with pytest.raises(DataError, match="cut.mcap"):
        read_run_log(cut)
