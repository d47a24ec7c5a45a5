"""Run-analysis helpers, the summary table and the claims, on hand-made run tables and
fake sweeps (tests/fake_runs.py); expected values are computed by hand or independently
of the code under test."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from rliac.analysis.claims import (
    AUC_TIME,
    CLAIMS,
    ClaimParams,
    each_graph,
    evaluate_claims,
    mwu_p,
    ordering_claim,
)
from rliac.analysis.runs import (
    RunKey,
    area_under_curve,
    corridor_time_share,
    error_vs_frames,
    load_runs,
    parse_run_path,
    step_values,
    time_to_threshold,
)
from rliac.analysis.summary import summarize
from rliac.errors import ConfigError, DataError
from rliac.formats.result_tables import (
    CLAIMS_COLUMNS,
    SUMMARY_COLUMNS,
    read_claims,
    read_summary,
    write_claims,
    write_summary,
)
from rliac.formats.runs import write_run_table
from tests.fake_runs import ROOMS, write_fake_sweep

FIG7 = ["rnd", "iac", "rnd_learn", "rliac_forward", "rliac_backward"]
FIG7_CLAIMS = [
    "fig7-rnd-slowest",
    "fig7-iac-beats-rnd",
    "fig7-rndlearn-beats-iac",
    "fig7-rliac-fastest",
    "fig7-backward-beats-forward",
]
MOTIVATIONS = ["progress", "error", "novelty", "uncertainty"]
# more time learning = faster learning: in the paper's order, RND slowest, backward fastest
SPEEDS = dict(zip(FIG7, [0.1, 0.3, 1.0, 3.0, 10.0], strict=True))


def hand_table(time_s, error, frames, corridor) -> pd.DataFrame:
    """A run table with the given columns (one learner, ``room1_1``)."""
    n = len(time_s)
    return pd.DataFrame(
        {
            "step": np.arange(n),
            "time_s": np.asarray(time_s, float),
            "frames": np.asarray(frames, int),
            "action": ["start"] + ["learn"] * (n - 1),
            "region": np.zeros(n, int),
            "learner": np.zeros(n, int),
            "corridor": np.asarray(corridor, int),
            "error": np.asarray(error, float),
            "error_room1_1": np.asarray(error, float),
            "frames_room1_1": np.asarray(frames, int),
        }
    )


def step_auc(time_s, error, end) -> float:
    """Independent: the mean of the right-continuous step function over [0, end]."""
    total = 0.0
    for i in range(len(time_s)):
        t0 = min(time_s[i], end)
        t1 = min(time_s[i + 1], end) if i + 1 < len(time_s) else end
        total += error[i] * (t1 - t0)
    return total / end


def sample_std(v) -> float:
    m = sum(v) / len(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))


# --- run-analysis helpers -------------------------------------------------------------


def test_step_values_right_continuous_last_row_wins_nan_before_start():
    x = np.array([0.0, 1.0, 1.0, 3.0])
    y = np.array([5.0, 6.0, 7.0, 8.0])
    got = step_values(x, y, np.array([-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 10.0]))
    np.testing.assert_array_equal(got, [np.nan, 5, 5, 7, 7, 8, 8])


def test_area_under_curve_by_hand():
    x, y = np.array([0.0, 2.0, 5.0]), np.array([1.0, 0.5, 0.2])
    assert area_under_curve(x, y, 10.0) == pytest.approx((2 * 1 + 3 * 0.5 + 5 * 0.2) / 10)
    assert area_under_curve(x, y, 4.0) == pytest.approx((2 * 1 + 2 * 0.5) / 4)
    # a row sharing its x with the next one has no width
    x2, y2 = np.array([0.0, 2.0, 2.0, 5.0]), np.array([1.0, 9.0, 0.5, 0.2])
    assert area_under_curve(x2, y2, 10.0) == pytest.approx(0.45)
    with pytest.raises(ValueError):
        area_under_curve(x, y, 0.0)


def test_error_vs_frames_nan_beyond_last_frame():
    t = hand_table([0, 1, 2, 3], [1.0, 0.8, 0.7, 0.5], [0, 1, 1, 3], [0, 0, 0, 0])
    got = error_vs_frames(t, np.array([0, 1, 2, 3, 4]))
    np.testing.assert_array_equal(got, [1.0, 0.7, 0.7, 0.5, np.nan])
    got = error_vs_frames(t, np.array([1, 5]), "error_room1_1", "frames_room1_1")
    np.testing.assert_array_equal(got, [0.7, np.nan])


def test_corridor_time_share_and_time_to_threshold_by_hand():
    t = hand_table([0, 10, 30, 45], [1.0, 0.6, 0.4, 0.3], [0, 2, 5, 6], [0, 1, 0, 1])
    # actions 0-10 (corridor), 10-30 (room), 30-45 (corridor, cut at 40)
    assert corridor_time_share(t, 40.0) == pytest.approx((10 + 10) / 40)
    assert corridor_time_share(t, 100.0) == pytest.approx((10 + 15) / 45)
    assert time_to_threshold(t, 0.5) == 30.0
    assert time_to_threshold(t, 0.6) == 10.0
    assert math.isnan(time_to_threshold(t, 0.1))


def test_parse_run_path():
    key = parse_run_path("results/x/runs/short/rnd/progress/seed3.tsv")
    assert key == RunKey("short", "rnd", "progress", 3)
    assert key.combo == ("short", "rnd", "progress")
    for bad in ["runs/short/rnd/progress/run3.tsv", "short/rnd/seed1.tsv", "a/b/c/seedX.tsv"]:
        with pytest.raises(DataError, match="not a run table path"):
            parse_run_path(bad)


def test_load_runs_errors_name_the_file(tmp_path):
    t = hand_table([0, 1], [1.0, 0.5], [0, 1], [0, 0])
    a = tmp_path / "a" / "short" / "rnd" / "progress" / "seed0.tsv"
    b = tmp_path / "b" / "short" / "rnd" / "progress" / "seed0.tsv"
    for p in (a, b):
        p.parent.mkdir(parents=True)
        write_run_table(p, t)
    assert list(load_runs([a])) == [RunKey("short", "rnd", "progress", 0)]
    with pytest.raises(DataError, match="second run table"):
        load_runs([a, b])
    write_run_table(b, hand_table([1, 2], [1.0, 0.5], [0, 1], [0, 0]))
    with pytest.raises(DataError, match=str(b)):
        load_runs([b])


# --- summary --------------------------------------------------------------------------


def test_summary_values_by_hand():
    a = hand_table([0, 10, 30, 45], [1.0, 0.6, 0.4, 0.3], [0, 2, 5, 6], [0, 1, 0, 1])
    b = hand_table([0, 50], [1.0, 0.2], [0, 1], [0, 0])
    runs = {
        RunKey("short", "rnd", "progress", 1): a,
        RunKey("short", "rnd", "progress", 2): b,
        RunKey("long", "rnd", "progress", 0): a,
    }
    s = summarize(runs, 40.0, {"short": 0.5, "long": 0.1})
    assert list(s.columns) == SUMMARY_COLUMNS
    assert list(zip(s.graph, s.strategy, s.motivation, strict=True)) == [
        ("long", "rnd", "progress"),
        ("short", "rnd", "progress"),
    ]
    long, short = s.iloc[0], s.iloc[1]
    # run a over [0, 40]: 1 for 10 s, 0.6 for 20 s, 0.4 for 10 s; run b: 1 throughout
    auc_a, auc_b = (10 * 1 + 20 * 0.6 + 10 * 0.4) / 40, 1.0
    assert auc_a == pytest.approx(step_auc([0, 10, 30, 45], [1, 0.6, 0.4, 0.3], 40))
    assert short.seeds == 2
    assert short.auc_mean == pytest.approx((auc_a + auc_b) / 2)
    assert short.auc_std == pytest.approx(sample_std([auc_a, auc_b]))
    assert short.final_error_mean == pytest.approx((0.4 + 1.0) / 2)  # b learns at 50 s
    assert short.final_error_std == pytest.approx(sample_std([0.4, 1.0]))
    assert short.error_threshold == 0.5
    assert short.threshold_reached == 1  # b gets to 0.2 only after the horizon
    assert short.time_to_threshold_mean == 30.0
    assert math.isnan(short.time_to_threshold_std)  # a single seed reached it
    assert short.corridor_share_mean == pytest.approx((20 / 40 + 0.0) / 2)
    assert short.corridor_share_std == pytest.approx(sample_std([0.5, 0.0]))
    assert short.frames_mean == pytest.approx((5 + 0) / 2)
    assert short.frames_std == pytest.approx(sample_std([5, 0]))
    # one seed: every std is NaN; threshold 0.1 never reached: count 0, time NaN
    assert long.seeds == 1 and long.auc_mean == pytest.approx(auc_a)
    for col in ["auc_std", "final_error_std", "corridor_share_std", "frames_std"]:
        assert math.isnan(long[col])
    assert long.threshold_reached == 0
    assert math.isnan(long.time_to_threshold_mean) and math.isnan(long.time_to_threshold_std)


def test_summary_errors():
    a = hand_table([0, 10, 30], [1.0, 0.6, 0.4], [0, 2, 5], [0, 1, 0])
    runs = {RunKey("huge", "rnd", "progress", 0): a}
    with pytest.raises(ConfigError, match="huge"):
        summarize(runs, 20.0, {"short": 0.5})
    with pytest.raises(DataError, match="before the horizon"):
        summarize(runs, 40.0, {"huge": 0.5})


def test_summary_file_roundtrip_and_missing_column(tmp_path):
    paths = write_fake_sweep(tmp_path, {("short", "rnd", "progress"): {}}, seeds=3)
    s = summarize(load_runs(paths), 300.0, {"short": 0.7})
    out = tmp_path / "summary.tsv"
    write_summary(out, s)
    back = read_summary(out)
    assert list(back.columns) == SUMMARY_COLUMNS
    assert back.auc_mean.iloc[0] == pytest.approx(s.auc_mean.iloc[0], rel=1e-5)
    # 6 significant digits
    assert f"\t{s.auc_mean.iloc[0]:.6g}\t" in out.read_text()
    s.drop(columns=["frames_std"]).to_csv(out, sep="\t", index=False)
    with pytest.raises(DataError, match=f"{out}.*frames_std"):
        read_summary(out)
    with pytest.raises(ValueError, match="frames_std"):
        write_summary(out, s.drop(columns=["frames_std"]))


# --- claims ---------------------------------------------------------------------------


def fig7_sweep(root: Path, speeds: dict[str, float], seeds: int = 8, graphs=("short", "long")):
    combos = {(g, s, "progress"): {"speed": v} for g in graphs for s, v in speeds.items()}
    return load_runs(write_fake_sweep(root, combos, seeds=seeds))


@pytest.fixture(scope="module")
def fast_rliac(tmp_path_factory):
    return fig7_sweep(tmp_path_factory.mktemp("fast"), SPEEDS)


def by_id(table: pd.DataFrame) -> dict[tuple[str, str], pd.Series]:
    return {(r.id, r.graph): r for _, r in table.iterrows()}


def test_fig7_claims_hold_when_rliac_is_faster(fast_rliac):
    table = evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0))
    assert list(table.columns) == CLAIMS_COLUMNS
    rows = by_id(table)
    for claim in FIG7_CLAIMS:
        for graph in ("short", "long"):
            row = rows[(claim, graph)]
            assert row.verdict == "holds", (claim, graph, row.p_value)
            assert row.value > 0 and row.n == 8
    assert rows[("fig7-rliac-fastest", "long")].p_value < 0.01


def test_fig7_claims_fail_when_order_is_reversed(tmp_path):
    reversed_speeds = dict(zip(FIG7, list(SPEEDS.values())[::-1], strict=True))
    runs = fig7_sweep(tmp_path, reversed_speeds, graphs=("short",))
    rows = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0)))
    for claim in FIG7_CLAIMS:
        row = rows[(claim, "short")]
        assert row.verdict == "does not hold"
        assert row.value < 0 and row.p_value > 0.5
    # graphs are those of the sweep; claims about the long corridor only: not tested
    assert not any(g == "long" and c.startswith("fig7") for c, g in rows)
    assert rows[("fig9-error-fails-long", "long")].verdict == "not tested"


def test_claim_p_value_and_value_match_an_independent_computation(fast_rliac):
    rows = by_id(evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0)))
    auc = {}
    for s in ("rliac_forward", "rliac_backward", "rnd", "iac"):
        keys = sorted(k for k in fast_rliac if k.combo == ("long", s, "progress"))
        auc[s] = [
            step_auc(fast_rliac[k].time_s.to_list(), fast_rliac[k].error.to_list(), 300.0)
            for k in keys
        ]
    row = rows[("fig7-backward-beats-forward", "long")]
    expected = stats.mannwhitneyu(auc["rliac_backward"], auc["rliac_forward"], alternative="less")
    assert row.p_value == pytest.approx(expected.pvalue)
    assert row.value == pytest.approx(
        np.median(auc["rliac_forward"]) - np.median(auc["rliac_backward"])
    )
    # two-comparison claim: p is the larger, value the smaller of the two
    row = rows[("fig7-iac-beats-rnd", "long")]
    assert row.value == pytest.approx(np.median(auc["rnd"]) - np.median(auc["iac"]))


def test_mwu_p_known_case():
    x, y = np.arange(1.0, 6.0), np.arange(6.0, 11.0)
    assert mwu_p(x, y, "less") == pytest.approx(1 / math.comb(10, 5))
    assert mwu_p(y, x, "greater") == pytest.approx(1 / math.comb(10, 5))
    rng = np.random.default_rng(1)
    a, b = rng.normal(0, 1, 7), rng.normal(0.5, 1, 9)
    for alt in ("less", "greater"):
        assert mwu_p(a, b, alt) == stats.mannwhitneyu(a, b, alternative=alt, method="exact").pvalue
    # ties: the normal approximation
    t1, t2 = np.array([1.0, 1.0, 2.0, 3.0]), np.array([2.0, 4.0, 5.0, 5.0])
    expected = stats.mannwhitneyu(t1, t2, alternative="less", method="asymptotic").pvalue
    assert mwu_p(t1, t2, "less") == expected
    assert math.isnan(mwu_p(np.array([np.nan]), y, "less"))


def test_not_tested_when_a_strategy_is_missing(tmp_path):
    speeds = {s: v for s, v in SPEEDS.items() if s != "iac"}
    runs = fig7_sweep(tmp_path, speeds, seeds=3, graphs=("short",))
    rows = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0)))
    for claim in ["fig7-rnd-slowest", "fig7-iac-beats-rnd", "fig7-rliac-fastest"]:
        row = rows[(claim, "short")]
        assert row.verdict == "not tested"
        assert "short/iac/progress" in row.statistic
        assert math.isnan(row.value) and math.isnan(row.p_value) and row.n == 0
    assert rows[("fig7-backward-beats-forward", "short")].verdict in ("holds", "does not hold")
    assert "rliac_backward/novelty" in rows[("fig9-progress-best", "short")].statistic


def test_claims_deterministic_and_file_roundtrip(tmp_path):
    combos = {
        (g, s, "progress"): {"speed": v} for g in ("short", "long") for s, v in SPEEDS.items()
    }
    combos |= {
        (g, "rliac_backward", m): {"speed": 2.0, "corridor_share": 0.1 + 0.1 * i}
        for g in ("short", "long")
        for i, m in enumerate(MOTIVATIONS[1:])
    }
    runs = load_runs(write_fake_sweep(tmp_path / "sweep", combos, seeds=3, horizon_s=120.0))
    params = ClaimParams(horizon_s=120.0, bootstrap=500, seed=7)
    a, b = tmp_path / "a.tsv", tmp_path / "b.tsv"
    first = evaluate_claims(runs, params)
    write_claims(a, first)
    write_claims(b, evaluate_claims(runs, params))
    assert a.read_bytes() == b.read_bytes()
    # every claim is tested on this sweep, with one row per graph where it applies
    assert set(first.verdict) <= {"holds", "does not hold"}
    expected_rows = sum(2 if c.figure in ("fig7", "fig8") else 1 for c in CLAIMS)
    expected_rows += 1  # fig9-progress-best on each graph
    assert len(first) == expected_rows
    back = read_claims(a)
    assert list(back.columns) == CLAIMS_COLUMNS
    assert back.id.tolist() == first.id.tolist()
    np.testing.assert_allclose(back.p_value, first.p_value, rtol=1e-5)


def test_claims_file_missing_column_or_bad_verdict(tmp_path):
    row = {c: "x" for c in CLAIMS_COLUMNS} | {"value": 1.0, "p_value": 0.5, "n": 3}
    table = pd.DataFrame([row | {"verdict": "holds"}])
    path = tmp_path / "claims.tsv"
    table.drop(columns=["statistic"]).to_csv(path, sep="\t", index=False)
    with pytest.raises(DataError, match=f"{path}.*statistic"):
        read_claims(path)
    table.assign(verdict="maybe").to_csv(path, sep="\t", index=False)
    with pytest.raises(DataError, match=f"{path}.*maybe"):
        read_claims(path)
    with pytest.raises(ValueError, match="maybe"):
        write_claims(path, table.assign(verdict="maybe"))


def constant_runs(aucs: dict[tuple[str, str], list[float]], horizon_s: float = 100.0):
    """Runs of rliac_backward whose error is ``v`` over the whole horizon (AUC = v)."""
    runs = {}
    for (graph, motivation), values in aucs.items():
        for seed, v in enumerate(values):
            runs[RunKey(graph, "rliac_backward", motivation, seed)] = hand_table(
                [0, horizon_s], [v, v], [0, 1], [0, 0]
            )
    return runs


def gap_row(runs, **kwargs) -> pd.Series:
    params = ClaimParams(horizon_s=100.0, **kwargs)
    gap = [c for c in CLAIMS if c.id == "fig9-progress-gap-larger-long"]
    table = evaluate_claims(runs, params, gap)
    assert len(table) == 1 and table.graph.iloc[0] == "both"
    return table.iloc[0]


def test_bootstrap_gap_claim_on_constructed_data():
    rng = np.random.default_rng(3)

    def group(center):
        return list(center + rng.normal(0, 0.005, 6))

    # short: the others 0.02 above progress; long: 0.2 above
    larger = {("short", "progress"): group(0.5), ("long", "progress"): group(0.5)}
    larger |= {("short", m): group(0.52) for m in MOTIVATIONS[1:]}
    larger |= {("long", m): group(0.7 + 0.01 * i) for i, m in enumerate(MOTIVATIONS[1:])}
    row = gap_row(constant_runs(larger))
    assert row.verdict == "holds" and row.p_value < 0.05 and row.n == 6
    med = {k: np.median(v) for k, v in larger.items()}
    gap = {
        g: min(med[(g, m)] for m in MOTIVATIONS[1:]) - med[(g, "progress")]
        for g in ("short", "long")
    }
    assert row.value == pytest.approx(gap["long"] - gap["short"])
    # the same gap on both graphs: p near 1/2
    same = {
        (g, m): group(0.5 if m == "progress" else 0.52)
        for g in ("short", "long")
        for m in MOTIVATIONS
    }
    row = gap_row(constant_runs(same))
    assert row.verdict == "does not hold" and 0.2 < row.p_value < 0.8
    # the seed fixes the resamples
    assert (
        gap_row(constant_runs(same), seed=5).p_value == gap_row(constant_runs(same), seed=5).p_value
    )
    # a motivation missing on one graph: not tested, naming it
    del_one = {k: v for k, v in larger.items() if k != ("long", "novelty")}
    row = gap_row(constant_runs(del_one))
    assert row.verdict == "not tested" and "long/rliac_backward/novelty" in row.statistic


def test_fig6_rooms_differ(tmp_path):
    combo = ("short", "rnd_learn", "progress")
    runs = load_runs(write_fake_sweep(tmp_path, {combo: {"speed": 3.0}}, seeds=8))
    rows = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0)))
    row = rows[("fig6-rooms-differ", "short")]
    # independent: each seed's room error at n = the fewest frames any room got
    tables = [runs[k] for k in sorted(runs)]
    n = min(int(t[f"frames_{r}"].iloc[-1]) for t in tables for r in ROOMS)
    groups = [[t.loc[t[f"frames_{r}"] <= n, f"error_{r}"].iloc[-1] for t in tables] for r in ROOMS]
    h, p = stats.kruskal(*groups)
    assert row.value == pytest.approx(h) and row.p_value == pytest.approx(p)
    assert row.verdict == "holds" and row.n == 8
    assert f"n = {n} frames per room" in row.statistic
    # an explicit frame count nobody reached: no room left to compare
    row = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0, fig6_frames=10_000)))[
        ("fig6-rooms-differ", "short")
    ]
    assert row.verdict == "does not hold" and math.isnan(row.p_value)


def test_fig6_identical_rooms_do_not_differ():
    runs = {}
    for seed in range(4):
        t = hand_table([0, 1, 2, 3], [1.0, 0.8, 0.6, 0.5], [0, 1, 2, 3], [0, 0, 0, 0])
        t["error_room2_1"], t["frames_room2_1"] = t["error_room1_1"], t["frames_room1_1"]
        runs[RunKey("short", "rnd_learn", "progress", seed)] = t
    table = evaluate_claims(runs, ClaimParams(horizon_s=3.0))
    row = by_id(table)[("fig6-rooms-differ", "short")]
    assert row.verdict == "does not hold"


def test_fig8_compares_at_the_smallest_frame_count(fast_rliac):
    rows = by_id(evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0)))
    keys = [k for k in fast_rliac if k.graph == "short" and k.strategy in FIG7]
    f = min(int(fast_rliac[k].loc[fast_rliac[k].time_s <= 300.0, "frames"].iloc[-1]) for k in keys)
    row = rows[("fig8-iac-best-per-frame", "short")]
    assert f"F = {f} frames" in row.statistic
    # fake runs learn equally well per frame whatever the strategy: IAC is not the best,
    # and RL-IAC is not much better than random per frame
    assert row.verdict == "does not hold"
    assert rows[("fig8-rliac-close-to-rnd", "short")].verdict == "holds"


def test_user_claim_and_params_checks(fast_rliac):
    mine = ordering_claim(
        "mine-forward-beats-rnd",
        "fig7",
        "RL-IAC forward beats RND.",
        each_graph,
        lower=[("rliac_forward", "progress")],
        higher=[("rnd", "progress")],
        metric=AUC_TIME,
    )
    table = evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0), [mine])
    assert table.id.tolist() == [mine.id] * 2 and set(table.verdict) == {"holds"}
    with pytest.raises(ValueError, match="duplicate"):
        evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0), [mine, mine])
    with pytest.raises(ConfigError):
        ClaimParams(horizon_s=0.0)
    with pytest.raises(ConfigError):
        ClaimParams(horizon_s=10.0, fig6_frames=0)
    with pytest.raises(DataError, match="before the horizon"):
        evaluate_claims(fast_rliac, ClaimParams(horizon_s=1e6))
