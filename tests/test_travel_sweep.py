"""The travel-cost sweep (rliac.analysis.travel_sweep) on fake runs whose gap is known."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rliac.analysis.claims import ClaimParams
from rliac.analysis.runs import RunKey
from rliac.analysis.travel_sweep import CLAIM_ID, plot_travel_sweep, travel_sweep
from rliac.formats.result_tables import CLAIMS_COLUMNS

from .fake_runs import fake_run

STRATEGIES = ("rnd", "iac", "rnd_learn", "rliac_forward", "rliac_backward")


def _sweep(gains: dict[float, float], seeds: int = 8) -> dict[float, dict]:
    """Runs at every scale: RL-IAC learns ``gain`` times faster than the others."""
    out = {}
    for scale, gain in gains.items():
        runs = {}
        for i, strategy in enumerate(STRATEGIES):
            speed = gain if strategy.startswith("rliac") else 1.0
            for k in range(seeds):
                for graph in ("short", "long"):
                    runs[RunKey(graph, strategy, "progress", k)] = fake_run(
                        10_000 * i + 100 * k + int(10 * scale) + (graph == "long"),
                        speed=speed * 0.3,
                        move_s=4.0 * scale,
                    )
        out[scale] = runs
    return out


def _params(**results) -> ClaimParams:
    return ClaimParams(horizon_s=300.0, bootstrap=2000, **results)


def test_a_gain_that_grows_with_travel_holds_and_one_that_does_not_is_not(tmp_path):
    growing = _sweep({0.5: 1.0, 1.0: 1.5, 4.0: 4.0})
    table, claims = travel_sweep(growing, _params(), 300.0, range(8))
    assert list(claims.columns) == CLAIMS_COLUMNS
    assert set(claims["graph"]) == {"short", "long"} and set(claims["id"]) == {CLAIM_ID}
    assert (claims["verdict"] == "holds").all(), claims[["graph", "verdict", "effect"]]
    assert (claims["scope"] == "extension").all()
    rows = table[(table["graph"] == "short") & (table["rliac"] == "rliac_backward")]
    by_scale = rows[rows["other"] == "rnd"].set_index("travel_scale")["effect"]
    assert by_scale[4.0] > by_scale[1.0] > by_scale[0.5]
    assert (table["ci_low"] <= table["effect"]).all() and (
        table["effect"] <= table["ci_high"]
    ).all()
    assert set(table["n"]) == {8}
    # the same gain at every scale: the claim cannot hold
    flat = _sweep({0.5: 2.0, 4.0: 2.0})
    _, claims_flat = travel_sweep(flat, _params(), 300.0, range(8))
    assert not (claims_flat["verdict"] == "holds").any()
    # shrinking: contradicted
    shrinking = _sweep({0.5: 4.0, 4.0: 1.0})
    _, claims_down = travel_sweep(shrinking, _params(), 300.0, range(8))
    assert (claims_down["verdict"] == "contradicted").all()
    plot_travel_sweep(table, claims, [tmp_path / "sweep.png"])
    assert (tmp_path / "sweep.png").stat().st_size > 10_000


def test_the_sweep_is_deterministic_and_needs_two_scales():
    runs = _sweep({1.0: 2.0, 2.0: 3.0}, seeds=6)
    a = travel_sweep(runs, _params(), 300.0, range(6))
    b = travel_sweep(runs, _params(), 300.0, range(6))
    pd.testing.assert_frame_equal(a[0], b[0])
    pd.testing.assert_frame_equal(a[1], b[1])
    _, one = travel_sweep({1.0: runs[1.0]}, _params(), 300.0, range(6))
    assert (one["verdict"] == "not tested").all()
    assert np.isnan(one["effect"]).all()
