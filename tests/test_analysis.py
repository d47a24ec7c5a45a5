"""Run-analysis helpers, the summary table and the claims, on hand-made run tables and
fake sweeps (tests/fake_runs.py); expected values are computed by hand or independently
of the code under test."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from rliac.analysis.claims import (
    AUC_TIME,
    BETTER,
    CLAIMS,
    EQUIVALENT,
    MUCH_BETTER,
    ClaimParams,
    Estimate,
    Sweep,
    after_correction,
    bootstrap,
    check_claim_seeds,
    claim_seed_runs,
    claims_by_seed_block,
    combos_read,
    each_graph,
    evaluate_claims,
    expanded_level,
    expanded_p,
    graded,
    holm,
    ordering_claim,
    paired_values,
    verdict_counts,
    verdict_sentences,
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
from rliac.formats.graph import Learner, NavigationGraph, Region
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
    "fig7-iac-much-slower-than-rliac",
    "fig7-rndlearn-beats-iac",
    "fig7-rliac-fastest",
    "fig7-backward-beats-forward",
]
MOTIVATIONS = ["progress", "error", "novelty", "uncertainty"]
_BOTH = ("short", "long")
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
            "distinct_frames": np.asarray(frames, int),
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

H = 100.0  # horizon of the constructed runs


def fig7_sweep(root: Path, speeds: dict[str, float], seeds: int = 8, graphs=("short", "long")):
    combos = {(g, s, "progress"): {"speed": v} for g in graphs for s, v in speeds.items()}
    return load_runs(write_fake_sweep(root, combos, seeds=seeds))


@pytest.fixture(scope="module")
def fast_rliac(tmp_path_factory):
    return fig7_sweep(tmp_path_factory.mktemp("fast"), SPEEDS)


def by_id(table: pd.DataFrame) -> dict[tuple[str, str], pd.Series]:
    return {(r.id, r.graph): r for _, r in table.iterrows()}


def claim_of(claim_id: str):
    return next(c for c in CLAIMS if c.id == claim_id)


def constant_run(error: float, corridor_share: float = 0.0) -> pd.DataFrame:
    """A run of horizon H whose error is ``error`` throughout (its AUC and its AUC_F)
    and whose last ``corridor_share`` of the horizon is in the corridor."""
    return hand_table([0.0, H * (1 - corridor_share), H], [error] * 3, [0, 1, 2], [0, 0, 1])


def constructed(values: dict[tuple[str, str, str], list[float]], share: bool = False):
    """Runs with the given per-seed AUC (or, with ``share``, corridor share)."""
    runs = {}
    for combo, vs in values.items():
        for seed, v in enumerate(vs):
            runs[RunKey(*combo, seed)] = constant_run(0.5, v) if share else constant_run(v)
    return runs


def row_of(runs, claim_id: str, graph: str, **kwargs) -> pd.Series:
    table = evaluate_claims(runs, ClaimParams(horizon_s=H, **kwargs), [claim_of(claim_id)])
    return by_id(table)[(claim_id, graph)]


def around(center: float, n: int = 10, sd: float = 0.01, seed: int = 0) -> list[float]:
    return list(center + np.random.default_rng(seed).normal(0, sd, n))


def reduction_of(lower, higher) -> float:
    """Independent: 1 - mean(lower) / mean(higher)."""
    return 1 - (sum(lower) / len(lower)) / (sum(higher) / len(higher))


def assert_interval_agrees(row, alpha=0.05):
    """The interval and the p-values tell the same story."""
    assert row.ci_low <= row.ci_high
    if row.rule == "better":
        assert (row.ci_low > 0) == (row.p_value < alpha)


def test_a_true_difference_holds():
    iac, rnd = around(0.40, seed=1), around(0.50, seed=2)
    runs = constructed({("short", "iac", "progress"): iac, ("short", "rnd", "progress"): rnd})
    row = row_of(runs, "fig7-iac-beats-rnd", "short")
    assert (row.verdict, row.scope, row.rule, row.n) == ("holds", "paper", "better", 10)
    assert row.effect == pytest.approx(reduction_of(iac, rnd))
    assert 0 < row.ci_low < row.effect < row.ci_high
    assert row.p_value < 0.05 and row.p_contra > 0.5
    assert_interval_agrees(row)
    assert "90 % expanded percentile CI, 10000 resamples" in row.statistic


@pytest.mark.parametrize("n", [5, 10, 20, 400])
def test_the_expanded_p_value_of_a_normal_bootstrap_is_the_t_test(n: int):
    # A mean's percentile bootstrap spreads as the plug-in standard error s sqrt((n-1)/n)
    # / sqrt(n): for a t statistic t, its share of resamples below 0 is Phi(-t sqrt(n /
    # (n - 1))), and the expansion turns it into the t-test's one-sided p-value.
    for t in (0.3, 1.0, 1.8, 3.0):
        q = stats.norm.cdf(-t * math.sqrt(n / (n - 1)))
        assert expanded_p(q, n) == pytest.approx(stats.t.sf(t, n - 1), rel=1e-9)
        assert expanded_p(q, n) > q  # wider: more conservative
    assert expanded_p(0.5, n) == pytest.approx(0.5)
    assert (expanded_p(0.0, n), expanded_p(1.0, n)) == (0.0, 1.0)
    for alpha in (0.01, 0.05, 0.2):
        level = expanded_level(alpha, n)
        assert level < alpha and expanded_p(level, n) == pytest.approx(alpha, rel=1e-9)


def test_the_expanded_bootstrap_of_a_mean_matches_the_t_test_on_real_resamples():
    # 10 values, the test "mean > 0": the plain percentile bootstrap is liberal (smaller
    # p than the t-test's), the expanded one agrees with the t-test within resampling
    # noise, and its interval is wider, its bounds still the one-sided tests
    x = np.random.default_rng(5).normal(0.3, 1.0, 10)
    exact = stats.ttest_1samp(x, 0.0, alternative="greater").pvalue
    assert 0.02 < exact < 0.3  # the sample is a case where the difference shows

    def mean(v, axis=-1):
        return np.mean(v, axis=axis)

    est = {}
    for interval in ("percentile", "expanded"):
        params = ClaimParams(horizon_s=1.0, bootstrap=100_000, interval=interval)
        est[interval] = bootstrap([x], mean, params, np.random.default_rng(0))
    plain, wide = est["percentile"], est["expanded"]
    assert (plain.n, wide.n) == (None, 10)
    np.testing.assert_array_equal(plain.boot, wide.boot)  # the same resamples
    assert plain.p_at_most(0.0) < 0.85 * exact
    assert wide.p_at_most(0.0) == pytest.approx(exact, rel=0.1)
    (lo_p, hi_p), (lo_w, hi_w) = plain.interval(0.05), wide.interval(0.05)
    assert lo_w < lo_p < hi_p < hi_w
    for bound in (lo_w - 1e-9, lo_w + 1e-9):
        assert (bound < lo_w) == (wide.p_at_most(bound) < 0.05)


def test_the_interval_method_is_checked_and_named_in_the_statistic():
    with pytest.raises(ConfigError, match="results.interval: expected one of expanded, perc"):
        ClaimParams(horizon_s=H, interval="bca")
    iac, rnd = around(0.4915, seed=21), around(0.50, seed=11)
    runs = constructed({("short", "iac", "progress"): iac, ("short", "rnd", "progress"): rnd})
    claims = [claim_of("fig7-iac-beats-rnd")]
    rows = {}
    for interval in ("percentile", "expanded"):
        table = evaluate_claims(runs, ClaimParams(horizon_s=H, interval=interval), claims)
        rows[interval] = by_id(table)[("fig7-iac-beats-rnd", "short")]
    plain, wide = rows["percentile"], rows["expanded"]
    assert "90 % percentile CI" in plain.statistic
    assert "90 % expanded percentile CI" in wide.statistic
    assert plain.effect == wide.effect and plain.p_value < wide.p_value
    assert wide.ci_low < plain.ci_low and plain.ci_high < wide.ci_high


def test_no_difference_is_inconclusive():
    rnd = around(0.5, seed=3)
    iac = rnd[::-1]  # the same values: effect exactly 0
    runs = constructed({("short", "iac", "progress"): iac, ("short", "rnd", "progress"): rnd})
    row = row_of(runs, "fig7-iac-beats-rnd", "short")
    assert row.verdict == "inconclusive"
    assert row.effect == pytest.approx(0.0, abs=1e-12)
    assert row.ci_low < 0 < row.ci_high
    assert row.p_value >= 0.05 and row.p_contra >= 0.05
    assert_interval_agrees(row)


def test_a_reversed_effect_is_contradicted():
    iac, rnd = around(0.55, seed=4), around(0.50, seed=5)
    runs = constructed({("short", "iac", "progress"): iac, ("short", "rnd", "progress"): rnd})
    row = row_of(runs, "fig7-iac-beats-rnd", "short")
    assert row.verdict == "contradicted"
    assert row.effect == pytest.approx(reduction_of(iac, rnd)) and row.effect < 0
    assert row.ci_high < 0 and row.p_contra < 0.05 and row.p_value > 0.95


@pytest.mark.parametrize(
    ("ratio", "margin", "verdict"),
    [
        (0.98, 0.1, "holds"),  # RL-IAC 2 % better per frame: inside the margin
        (1.03, 0.1, "holds"),  # 3 % worse: inside too (the test is two-sided)
        (0.70, 0.1, "contradicted"),  # 30 % better: outside the margin
        (0.70, 0.5, "holds"),  # ... but inside a margin of 50 %
        (0.90, 0.1, "inconclusive"),  # on the margin: neither inside nor outside it
    ],
)
def test_equivalence_inside_and_outside_the_margin(ratio, margin, verdict):
    rnd = around(0.5, sd=0.02, seed=6)
    bwd = [ratio * v for v in rnd[::-1]]  # effect exactly 1 - ratio
    runs = constructed(
        {("short", "rnd", "progress"): rnd, ("short", "rliac_backward", "progress"): bwd}
    )
    row = row_of(runs, "fig8-rliac-close-to-rnd", "short", margin=margin)
    assert row.rule == "equivalent" and row.verdict == verdict, row
    assert row.effect == pytest.approx(reduction_of(bwd, rnd))
    inside = -margin < row.ci_low and row.ci_high < margin
    outside = row.ci_low > margin or row.ci_high < -margin
    assert inside == (verdict == "holds") and outside == (verdict == "contradicted")
    assert f"margin {margin:g}" in row.statistic


@pytest.mark.parametrize(
    ("ratio", "margin", "verdict"),
    [
        (0.6, 0.1, "holds"),  # RL-IAC 40 % below IAC: much better
        (0.95, 0.1, "inconclusive"),  # 5 % below: better, but not much better
        (0.95, 0.02, "holds"),  # ... unless the margin is 2 %
        (1.2, 0.1, "contradicted"),  # RL-IAC slower than IAC
    ],
)
def test_much_better_needs_more_than_the_margin(ratio, margin, verdict):
    iac = around(0.5, sd=0.01, seed=8)
    runs = constructed(
        {
            ("short", "iac", "progress"): iac,
            ("short", "rliac_forward", "progress"): [ratio * v for v in around(0.5, seed=9)],
            ("short", "rliac_backward", "progress"): [ratio * v for v in around(0.5, seed=10)],
        }
    )
    row = row_of(runs, "fig7-iac-much-slower-than-rliac", "short", margin=margin)
    assert row.rule == "much_better" and row.verdict == verdict, row
    if verdict == "holds":
        assert row.ci_low > margin
    if verdict == "inconclusive":
        assert 0 < row.ci_low <= margin  # significantly better, not significantly much


def fastest_runs(fwd_vs_rndlearn: float) -> dict:
    """fig7-rliac-fastest on constructed runs: RL-IAC far below RND and IAC; forward at
    ``fwd_vs_rndlearn`` x RND+learn's error."""
    values = {
        "rnd": around(0.8, seed=11),
        "iac": around(0.7, seed=12),
        "rnd_learn": around(0.5, seed=13),
        "rliac_backward": around(0.3, seed=14),
        "rliac_forward": [fwd_vs_rndlearn * v for v in around(0.5, seed=15)],
    }
    return constructed({("short", s, "progress"): v for s, v in values.items()})


def test_several_pairs_hold_only_together():
    row = row_of(fastest_runs(0.7), "fig7-rliac-fastest", "short")
    assert row.verdict == "holds"
    # effect and interval of the weakest pair: forward vs RND+learn (p = 0 for all six:
    # the smallest effect decides)
    assert "weakest of 6 pairs: RL-IAC forward vs RND+learn" in row.statistic
    runs = fastest_runs(0.7)
    fwd = [float(runs[RunKey("short", "rliac_forward", "progress", k)].error[0]) for k in range(10)]
    rl = [float(runs[RunKey("short", "rnd_learn", "progress", k)].error[0]) for k in range(10)]
    assert row.effect == pytest.approx(reduction_of(fwd, rl))
    # one pair without a difference: the claim is not shown, whatever the others
    row = row_of(fastest_runs(1.0), "fig7-rliac-fastest", "short")
    assert row.verdict == "inconclusive"
    assert "weakest of 6 pairs: RL-IAC forward vs RND+learn" in row.statistic
    # one pair reversed: contradicted, that pair shown
    row = row_of(fastest_runs(1.3), "fig7-rliac-fastest", "short")
    assert row.verdict == "contradicted" and row.effect < 0 and row.ci_high < 0
    assert "reversed of 6 pairs: RL-IAC forward vs RND+learn" in row.statistic


def boot(values) -> Estimate:
    v = np.asarray(values, float)
    return Estimate(float(np.nanmean(v)), v)


def test_graded_rules_on_known_bootstrap_distributions():
    params = ClaimParams(horizon_s=1.0, alpha=0.05, margin=0.1)
    grid = np.linspace(-1, 1, 201)  # 201 resamples, 0 in the middle
    # all resamples positive: better holds, p = 0
    out = graded(BETTER, [boot(grid + 2)], ["a"], 10, params)
    assert (out.verdict, out.p_value, out.p_contra) == ("holds", 0.0, 1.0)
    # 10 of 201 resamples <= 0 (p = 0.0498 < 0.05): holds; 11 (0.0547): inconclusive
    out = graded(BETTER, [boot(grid - grid[9])], ["a"], 10, params)
    assert out.verdict == "holds" and out.p_value == pytest.approx(10 / 201)
    out = graded(BETTER, [boot(grid - grid[10])], ["a"], 10, params)
    assert out.verdict == "inconclusive" and out.p_value == pytest.approx(11 / 201)
    # undefined resamples count against the claim
    with_nan = np.where(np.arange(201) < 11, np.nan, grid + 2)
    assert graded(BETTER, [boot(with_nan)], ["a"], 10, params).verdict == "inconclusive"
    # Bonferroni: a pair reversed with p = 0.02 contradicts alone, not among 3 pairs
    reversed_ = boot(grid - grid[197])  # 4 of 201 resamples >= 0: p_contra = 0.0199
    assert graded(BETTER, [reversed_], ["r"], 10, params).verdict == "contradicted"
    out = graded(BETTER, [boot(grid + 2), reversed_, boot(grid + 2)], ["a", "r", "b"], 10, params)
    assert out.verdict == "inconclusive" and out.p_contra == pytest.approx(3 * 4 / 201)
    assert "weakest of 3 pairs: r" in out.note
    # much better: the bound is the margin
    assert graded(MUCH_BETTER, [boot(grid * 0.01 + 0.2)], ["a"], 10, params).verdict == "holds"
    assert (
        graded(MUCH_BETTER, [boot(grid * 0.01 + 0.05)], ["a"], 10, params).verdict == "inconclusive"
    )
    # equivalence: inside (-m, m), outside it, or neither
    assert graded(EQUIVALENT, [boot(grid * 0.05)], ["a"], 10, params).verdict == "holds"
    assert graded(EQUIVALENT, [boot(grid * 0.05 - 0.3)], ["a"], 10, params).verdict == (
        "contradicted"
    )
    assert graded(EQUIVALENT, [boot(grid * 0.5)], ["a"], 10, params).verdict == "inconclusive"


def step_down(p: list[float], alpha: float) -> set[int]:
    """Holm's procedure as he states it (independent of :func:`holm`): the hypotheses
    rejected at level ``alpha``, NaN ones not in the family."""
    family = sorted((v, i) for i, v in enumerate(p) if not math.isnan(v))
    rejected = set()
    for k, (v, i) in enumerate(family):
        if v >= alpha / (len(family) - k):
            break
        rejected.add(i)
    return rejected


def test_holm_adjusted_p_values_reject_as_the_step_down_procedure():
    # a worked example: sorted 0.005, 0.01, 0.03, 0.04 -> 4x, 3x, 2x, 1x, then the running max
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    out = holm([0.2, math.nan, 0.01])  # NaN: not in the family, m = 2
    assert math.isnan(out[1]) and out[[0, 2]] == pytest.approx([0.2, 0.02])
    assert holm([]).size == 0 and holm([0.9, 0.3]) == pytest.approx([0.9, 0.6])
    rng = np.random.default_rng(7)
    for _ in range(300):
        m = int(rng.integers(1, 16))
        p = list(np.round(rng.uniform(0, 0.2, m) ** 2, 3))  # ties and zeros
        p = [math.nan if rng.random() < 0.1 else v for v in p]
        adjusted = holm(p)
        for alpha in (0.01, 0.05, 0.1):
            assert {i for i, a in enumerate(adjusted) if a < alpha} == step_down(p, alpha)


def marginal_runs() -> dict:
    """Short-corridor runs where IAC beats RND by 1.7 % with a seed-to-seed spread of 2 %
    (significant alone, not among several claims), RND+learn beats IAC by 20 % (strong),
    and RL-IAC backward and forward do not differ; on the long corridor, only IAC and RND
    (the same values)."""
    rnd, iac = around(0.50, seed=11), around(0.4915, seed=21)
    return constructed(
        {
            ("short", "rnd", "progress"): rnd,
            ("short", "iac", "progress"): iac,
            ("long", "rnd", "progress"): rnd,
            ("long", "iac", "progress"): iac,
            ("short", "rnd_learn", "progress"): around(0.39, seed=13),
            ("short", "rliac_forward", "progress"): around(0.40, seed=14),
            ("short", "rliac_backward", "progress"): around(0.40, seed=15),
        }
    )


def test_the_correction_for_many_claims_on_constructed_runs():
    ids = ["fig7-iac-beats-rnd", "fig7-rndlearn-beats-iac", "fig7-backward-beats-forward"]
    claims = [claim_of(i) for i in ids]
    runs = marginal_runs()  # independent groups: each resampled on its own
    params = ClaimParams(horizon_s=H, multiple_testing="none", pairing="none")
    alone = by_id(evaluate_claims(runs, params, claims))
    corrected = by_id(evaluate_claims(runs, ClaimParams(horizon_s=H, pairing="none"), claims))
    marginal, strong, null = ((i, "short") for i in ids)
    # the constructed data are what they say: Holm compares the marginal row, second
    # smallest, with alpha / 2
    assert 0.05 / 2 < alone[marginal].p_value < 0.05 and alone[marginal].verdict == "holds"
    assert alone[strong].p_value == 0 and alone[null].verdict == "inconclusive"
    # none: p_adjusted is the decisive p-value, and the verdicts are the rows' own
    for key, row in alone.items():
        if row.verdict != "not tested":
            assert row.p_adjusted == pytest.approx(min(row.p_value, row.p_contra)), key
    # holm over the 3 paper rows of the short corridor (their extension rows are not tested)
    decisive = [min(alone[k].p_value, alone[k].p_contra) for k in (marginal, strong, null)]
    expected = holm(decisive)
    for key, value in zip((marginal, strong, null), expected, strict=True):
        row = corrected[key]
        assert row.p_adjusted == pytest.approx(value), key
        # everything but the verdict (and the marginal row's statistic) is the row's own
        for column in ("effect", "ci_low", "ci_high", "p_value", "p_contra", "n"):
            assert row[column] == alone[key][column], (key, column)
    row = corrected[marginal]
    assert row.p_adjusted >= 0.05 and row.verdict == "inconclusive"
    assert row.ci_low > 0  # its own interval still excludes 0: only the family says no
    assert (
        f"holds alone (p = {alone[marginal].p_value:.3g}), inconclusive after Holm's "
        f"correction over the 3 paper rows (p_adjusted = {row.p_adjusted:.3g})"
    ) in row.statistic
    assert corrected[strong].verdict == "holds" and corrected[null].verdict == "inconclusive"
    # the extension rows are a family of their own: the same marginal data on the long
    # corridor are the only extension row with a p-value, so it keeps its verdict
    ext = {r.id: r for r in corrected.values() if r.scope == "extension"}
    assert ext["fig7-iac-beats-rnd"].verdict == "holds"
    assert ext["fig7-iac-beats-rnd"].p_adjusted == alone[(ids[0], "long")].p_value > 0.025
    assert {ext[i].verdict for i in ids[1:]} == {"not tested"}
    # alone, the marginal row holds: the same claim evaluated by itself is a family of 1
    single = evaluate_claims(runs, ClaimParams(horizon_s=H, pairing="none"), claims[:1])
    assert by_id(single)[marginal].verdict == "holds"
    with pytest.raises(ConfigError, match="results.multiple_testing: expected one of holm, none"):
        ClaimParams(horizon_s=H, multiple_testing="bonferoni")


def test_a_contradicted_claim_of_several_pairs_shows_its_weakest_pair_once_corrected():
    params = ClaimParams(horizon_s=1.0)
    grid = np.linspace(-1, 1, 201)
    reversed_ = boot(grid - grid[199])  # 2 of 201 resamples >= 0: p_contra = 3 x 2 / 201
    weak = boot(grid + 0.5)  # p = 0.25 alone
    out = graded(BETTER, [boot(grid + 2), weak, reversed_], ["a", "w", "r"], 10, params)
    assert out.verdict == "contradicted" and "reversed of 3 pairs: r" in out.note
    assert out.effect == reversed_.effect and out.p_contra == pytest.approx(6 / 201)
    # significant after the correction: unchanged
    assert after_correction(out, 0.04, 5, "paper", params) is out
    # not significant after it: inconclusive, shown as an inconclusive row is, by its
    # weakest pair (the largest p_value: here the reversed pair, p = 0.99)
    late = after_correction(out, 0.2, 5, "paper", params)
    assert late.verdict == "inconclusive" and late.effect == reversed_.effect
    assert (late.ci_low, late.ci_high) == reversed_.interval(params.alpha)
    assert "weakest of 3 pairs: r" in late.note and "reversed" not in late.note
    assert (
        "contradicted alone (p = 0.0299), inconclusive after Holm's correction over the 5 "
        "paper rows (p_adjusted = 0.2)"
    ) in late.note
    assert (late.p_value, late.p_contra) == (out.p_value, out.p_contra)
    assert late.note.replace("; contradicted alone", "").startswith(
        graded(BETTER, [boot(grid + 2), weak, boot(grid)], ["a", "w", "r"], 10, params).note
    )
    # a holding row is shown by the same pair after the correction; an inconclusive one
    # never changes
    held = graded(BETTER, [boot(grid + 2), boot(grid + 1.5)], ["a", "b"], 10, params)
    assert held.verdict == "holds" and held.weakest is None
    fell = after_correction(held, 0.09, 2, "extension", params)
    assert fell.verdict == "inconclusive" and fell.effect == held.effect
    assert "over the 2 extension rows" in fell.note
    null = graded(BETTER, [boot(grid)], ["a"], 10, params)
    assert null.weakest is None and after_correction(null, 1.0, 5, "paper", params) is null


def test_interval_bounds_are_the_one_sided_tests():
    rng = np.random.default_rng(0)
    b = np.round(rng.normal(0, 1, 997), 1)  # many ties
    b[:13] = np.nan
    est = Estimate(0.0, b)
    for alpha in (0.01, 0.05, 0.1, 0.25):
        low, high = est.interval(alpha)
        for t in np.concatenate([np.unique(b[~np.isnan(b)]), [-9.0, 9.0]]):
            assert (low > t) == (est.p_at_most(t) < alpha), (alpha, t)
            assert (high < t) == (est.p_at_least(t) < alpha), (alpha, t)


def shared_by_seed(effect: float, n: int = 12) -> tuple[list[float], list[float]]:
    """Two groups whose seeds share most of their spread (sd 0.05 across seeds, 0.002
    within a seed), the first ``effect`` (relative) below the second."""
    rng = np.random.default_rng(31)
    common = 0.5 + rng.normal(0, 0.05, n)
    higher = common + rng.normal(0, 0.002, n)
    lower = (1 - effect) * common + rng.normal(0, 0.002, n)
    return list(lower), list(higher)


def test_a_paired_bootstrap_resolves_a_difference_the_seeds_share():
    """A 2 % effect under a 10 % spread that both groups share seed by seed: paired
    (the default), the seeds' own spread cancels and the claim holds; each group
    resampled on its own, it is lost in that spread. Same effect either way; the paired
    interval is that of an independent paired resampling."""
    iac, rnd = shared_by_seed(0.02)
    runs = constructed({("short", "iac", "progress"): iac, ("short", "rnd", "progress"): rnd})
    paired = row_of(runs, "fig7-iac-beats-rnd", "short")
    alone = row_of(runs, "fig7-iac-beats-rnd", "short", pairing="none")
    assert ClaimParams(horizon_s=H).pairing == "seed"
    assert (paired.verdict, alone.verdict) == ("holds", "inconclusive")
    assert paired.effect == alone.effect == pytest.approx(reduction_of(iac, rnd))
    assert paired.ci_high - paired.ci_low < (alone.ci_high - alone.ci_low) / 5
    assert "resamples, paired by seed" in paired.statistic
    assert "paired" not in alone.statistic
    # independent: resample seed indices, the same ones for both groups
    rng = np.random.default_rng(5)
    lo, hi = np.array(iac), np.array(rnd)
    idx = rng.integers(0, lo.size, (20000, lo.size))
    boot = 1 - lo[idx].mean(axis=1) / hi[idx].mean(axis=1)
    want = np.quantile(boot, [0.05, 0.95])
    assert paired.ci_low == pytest.approx(want[0], abs=0.002)
    assert paired.ci_high == pytest.approx(want[1], abs=0.002)
    with pytest.raises(ConfigError, match="results.pairing: expected one of seed, none"):
        ClaimParams(horizon_s=H, pairing="seeds")


def test_pairs_are_the_seeds_both_groups_have():
    """Pairing matches runs by seed number: a group's seeds that the other lacks, and
    seeds whose value is undefined in either group, are left out of the pairs."""
    iac, rnd = shared_by_seed(0.02)
    runs = constructed({("short", "iac", "progress"): iac, ("short", "rnd", "progress"): rnd})
    runs[RunKey("short", "rnd", "progress", 40)] = constant_run(5.0)  # no IAC seed 40
    del runs[RunKey("short", "iac", "progress", 3)]  # no IAC seed 3
    row = row_of(runs, "fig7-iac-beats-rnd", "short")
    kept = [k for k in range(12) if k != 3]
    assert row.n == 11
    assert row.effect == pytest.approx(reduction_of([iac[k] for k in kept], [rnd[k] for k in kept]))
    alone = row_of(runs, "fig7-iac-beats-rnd", "short", pairing="none")
    assert alone.effect == pytest.approx(reduction_of([iac[k] for k in kept], [*rnd, 5.0]))
    sweep = Sweep(runs, H)
    a, b = ("short", "iac", "progress"), ("short", "rnd", "progress")
    values = {a: sweep.auc_time(a).copy(), b: sweep.auc_time(b)}
    values[a][0] = np.nan  # seed 0 undefined in one group: out of every pair
    lo, hi = paired_values(sweep, values, [a, b])
    assert lo.tolist() == pytest.approx([iac[k] for k in kept[1:]])
    assert hi.tolist() == pytest.approx([rnd[k] for k in kept[1:]])


def test_claims_by_seed_block_grade_each_block_as_a_table_of_its_seeds():
    """Seeds 0-19: IAC clearly below RND (holds); seeds 20-39: the same values (no
    difference, inconclusive); every block is what the claims table of its seeds says,
    and ``all`` what the table of every seed says."""
    better = around(0.40, n=20, seed=1), around(0.50, n=20, seed=2)
    same = around(0.5, n=20, seed=3)
    runs = constructed(
        {
            ("short", "iac", "progress"): better[0] + same,
            ("short", "rnd", "progress"): better[1] + same[::-1],
        }
    )
    claims = [claim_of("fig7-iac-beats-rnd"), claim_of("fig7-rnd-slowest")]
    params = ClaimParams(horizon_s=H)
    table = claims_by_seed_block(runs, params, 20, claims, ids=["fig7-iac-beats-rnd"])
    assert list(table.columns) == ["block", *CLAIMS_COLUMNS]
    assert list(table.block) == ["0-19", "20-39", "all"]
    assert set(table.id) == {"fig7-iac-beats-rnd"}
    assert list(table.verdict) == ["holds", "inconclusive", "holds"]
    assert list(table.n) == [20, 20, 40]
    for label, seeds in (("0-19", range(20)), ("20-39", range(20, 40)), ("all", range(40))):
        alone = evaluate_claims({k: v for k, v in runs.items() if k.seed in seeds}, params, claims)
        expected = alone[alone.id == "fig7-iac-beats-rnd"].reset_index(drop=True)
        got = table[table.block == label].drop(columns="block").reset_index(drop=True)
        pd.testing.assert_frame_equal(got, expected)
    # a block of 15 seeds: the last one holds the 10 runs that are left
    assert list(claims_by_seed_block(runs, params, 15, claims).block.unique()) == [
        "0-14",
        "15-29",
        "30-44",
        "all",
    ]
    assert claims_by_seed_block(runs, params, 15, claims).query("block == '30-44'").n.max() == 10
    with pytest.raises(ValueError, match="unknown claim id.*fig7-nope"):
        claims_by_seed_block(runs, params, 20, claims, ids=["fig7-nope"])
    with pytest.raises(ValueError, match="block of seeds must be an integer >= 1"):
        claims_by_seed_block(runs, params, 0, claims)


def _twin_of_iac_beats_rnd():
    """The statement of fig7-iac-beats-rnd under another id: a row on the same runs."""
    return ordering_claim(
        "ext-iac-below-rnd",
        "fig7",
        "IAC below RND (a twin of fig7-iac-beats-rnd).",
        each_graph,
        lower=[("iac", "progress")],
        higher=[("rnd", "progress")],
        metric=AUC_TIME,
        rule=BETTER,
    )


def _iac_below_rnd_from_seed_10() -> dict:
    """Runs of IAC and RND on both graphs, 40 seeds: seeds 0-9 show no difference,
    seeds 10-39 IAC's error clearly below RND's."""
    same = around(0.5, n=10, seed=3)
    lower, higher = around(0.40, n=30, seed=1), around(0.50, n=30, seed=2)
    values = {}
    for g in ("short", "long"):
        values[(g, "iac", "progress")] = same + lower
        values[(g, "rnd", "progress")] = same[::-1] + higher
    return constructed(values)


def test_a_row_with_seeds_of_its_own_is_graded_on_them():
    """results.claim_seeds: seeds 0-9 show no difference, seeds 10-39 a clear one. With
    10 seeds per row and 40 for fig7-iac-beats-rnd on the short corridor, that row is
    the claims table of all 40 seeds and holds; its twin and the long-corridor row are
    the table of the first 10 and are inconclusive."""
    runs = _iac_below_rnd_from_seed_10()
    claims = [claim_of("fig7-iac-beats-rnd"), _twin_of_iac_beats_rnd()]
    alone = dict(horizon_s=H, multiple_testing="none")  # rows compared one by one
    params = ClaimParams(**alone, seeds=10, claim_seeds={"fig7-iac-beats-rnd": {"short": 40}})
    assert params.claim_seeds == (("fig7-iac-beats-rnd", "short", 40),)
    table = by_id(evaluate_claims(runs, params, claims))
    every = by_id(evaluate_claims(runs, ClaimParams(**alone), claims))
    ten = {k: v for k, v in runs.items() if k.seed < 10}
    first = by_id(evaluate_claims(ten, ClaimParams(**alone), claims))
    own = table[("fig7-iac-beats-rnd", "short")]
    assert (own.verdict, own.n) == ("holds", 40)
    assert "graded on seeds 0-39 (results.claim_seeds)" in own.statistic
    for col in ("effect", "ci_low", "ci_high", "p_value", "p_contra", "verdict"):
        assert own[col] == every[("fig7-iac-beats-rnd", "short")][col], col
    for key in (("fig7-iac-beats-rnd", "long"), ("ext-iac-below-rnd", "short")):
        assert table[key].n == 10 and table[key].verdict == "inconclusive", key
        assert "results.claim_seeds" not in table[key].statistic
        pd.testing.assert_series_equal(table[key], first[key])
    # a bare number: every graph of the claim; every_run(): every run for every row
    both = ClaimParams(**alone, seeds=10, claim_seeds={"fig7-iac-beats-rnd": 40})
    assert both.row_seeds("fig7-iac-beats-rnd", "long") == 40
    assert both.row_seeds("ext-iac-below-rnd", "long") == 10
    assert both.every_run().row_seeds("ext-iac-below-rnd", "long") is None
    table = by_id(evaluate_claims(runs, both, claims))
    assert [table[("fig7-iac-beats-rnd", g)].n for g in ("short", "long")] == [40, 40]
    blocks = claims_by_seed_block(runs, params, 20, claims)
    assert set(blocks[blocks.block == "all"].n) == {40}  # blocks grade every run


def test_rows_are_graded_on_the_seeds_from_first_seed():
    """simulation.first_seed: seeds 0-9 show no difference, seeds 10-39 a clear one.
    From seed 10, every row is the table of seeds 10-19 alone and holds; a row with
    seeds of its own counts them from there too, and its further runs start after the
    sweep's last seed."""
    runs = _iac_below_rnd_from_seed_10()
    claims = [claim_of("fig7-iac-beats-rnd")]
    alone = dict(horizon_s=H, multiple_testing="none")
    params = ClaimParams(**alone, seeds=10, first_seed=10)
    assert list(params.seed_range(10)) == list(range(10, 20))
    table = by_id(evaluate_claims(runs, params, claims))
    chosen = {k: v for k, v in runs.items() if 10 <= k.seed < 20}
    expected = by_id(evaluate_claims(chosen, ClaimParams(**alone), claims))
    first = by_id(evaluate_claims(runs, ClaimParams(**alone, seeds=10), claims))
    for g in ("short", "long"):
        key = ("fig7-iac-beats-rnd", g)
        pd.testing.assert_series_equal(table[key], expected[key])
        assert table[key].verdict == "holds" and table[key].n == 10, key
        assert first[key].verdict == "inconclusive", key  # seeds 0-9
    own = ClaimParams(
        **alone, seeds=10, first_seed=10, claim_seeds={"fig7-iac-beats-rnd": {"short": 30}}
    )
    row = by_id(evaluate_claims(runs, own, claims))[("fig7-iac-beats-rnd", "short")]
    assert row.n == 30 and "graded on seeds 10-39 (results.claim_seeds)" in row.statistic
    assert claim_seed_runs(["short"], own) == [
        RunKey("short", s, "progress", k) for s in ("iac", "rnd") for k in range(20, 40)
    ]
    assert own.every_run().first_seed == 0
    for bad in (-1, 2.5):
        with pytest.raises(ConfigError, match=r"simulation.first_seed: must be a whole"):
            ClaimParams(horizon_s=H, seeds=10, first_seed=bad)


def test_claim_seeds_are_checked_naming_the_key():
    for bad, match in (
        ({"fig7-iac-beats-rnd": {"short": 1}}, r"results.claim_seeds.fig7-iac-beats-rnd.short"),
        ({"fig7-iac-beats-rnd": 2.5}, r"results.claim_seeds.fig7-iac-beats-rnd: must be a whole"),
        ({"fig7-iac-beats-rnd": {}}, r"results.claim_seeds.fig7-iac-beats-rnd: names no graph"),
        ([("x", 3)], r"results.claim_seeds: expected a mapping"),
    ):
        with pytest.raises(ConfigError, match=match):
            ClaimParams(horizon_s=H, claim_seeds=bad)
    with pytest.raises(ConfigError, match=r"results.claim_seeds.fig7-nope: unknown claim"):
        check_claim_seeds(ClaimParams(horizon_s=H, claim_seeds={"fig7-nope": 30}), ["short"])
    typo = ClaimParams(horizon_s=H, claim_seeds={"fig7-iac-beats-rnd": {"shrt": 30}})
    with pytest.raises(ConfigError, match=r"fig7-iac-beats-rnd.shrt: the claim has no row"):
        check_claim_seeds(typo, ["short", "long"])
    gap = ClaimParams(horizon_s=H, claim_seeds={"fig9-progress-gap-larger-long": {"both": 30}})
    check_claim_seeds(gap, ["short", "long"])  # that claim's row is on 'both'


def test_claim_seed_runs_are_the_further_seeds_of_the_compared_groups():
    params = ClaimParams(
        horizon_s=H, seeds=20, claim_seeds={"fig7-backward-beats-forward": {"short": 23}}
    )
    assert claim_seed_runs(["short", "long"], params) == [
        RunKey("short", s, "progress", k)
        for s in ("rliac_forward", "rliac_backward")
        for k in (20, 21, 22)
    ]
    # fewer seeds of its own than the sweep's: nothing to add; no seeds: every run
    fewer = ClaimParams(horizon_s=H, seeds=20, claim_seeds={"fig7-backward-beats-forward": 8})
    assert claim_seed_runs(["short", "long"], fewer) == []
    assert claim_seed_runs(["short"], params.every_run()) == []
    # through a stand-in: the stand-in's runs
    stand = ClaimParams(
        horizon_s=H,
        seeds=20,
        claim_seeds={"fig7-backward-beats-forward": {"short": 21}},
        stand_in={"rliac_backward": "rliac_time_aware"},
    )
    assert {k.strategy for k in claim_seed_runs(["short"], stand)} == {
        "rliac_forward",
        "rliac_time_aware",
    }


def test_too_few_seeds_are_inconclusive():
    runs = constructed(
        {
            ("short", "iac", "progress"): [0.1, 0.11, 0.12],
            ("short", "rnd", "progress"): [0.9, 0.91, 0.92],
        }
    )
    row = row_of(runs, "fig7-iac-beats-rnd", "short")
    assert row.verdict == "inconclusive" and row.n == 3
    assert "n = 3 < results.min_seeds = 5" in row.statistic
    assert math.isnan(row.ci_low) and row.effect == pytest.approx(1 - 0.11 / 0.91)
    assert row_of(runs, "fig7-iac-beats-rnd", "short", min_seeds=3).verdict == "holds"


def test_fig7_claims_hold_when_rliac_is_faster(fast_rliac):
    table = evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0))
    assert list(table.columns) == CLAIMS_COLUMNS
    rows = by_id(table)
    for claim in FIG7_CLAIMS:
        for graph in ("short", "long"):
            row = rows[(claim, graph)]
            assert row.verdict == "holds", (claim, graph, row.p_value)
            assert row.effect > 0 and row.ci_low > 0 and row.n == 8
            assert row.scope == ("paper" if graph == "short" else "extension")


def test_fig7_claims_are_contradicted_when_order_is_reversed(tmp_path):
    reversed_speeds = dict(zip(FIG7, list(SPEEDS.values())[::-1], strict=True))
    runs = fig7_sweep(tmp_path, reversed_speeds, graphs=("short",))
    rows = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0)))
    for claim in FIG7_CLAIMS:
        row = rows[(claim, "short")]
        assert row.verdict == "contradicted", claim
        assert row.effect < 0 and row.ci_high < 0 and row.p_value > 0.5
    # extension graphs are those of the sweep; the paper's rows are always there
    assert not any(g == "long" and c.startswith("fig7") for c, g in rows)
    row = rows[("fig9-error-fails-long", "long")]
    assert (row.verdict, row.scope) == ("not tested", "paper")
    assert rows[("fig9-progress-best", "long")].verdict == "not tested"


def test_scope_of_each_row(fast_rliac, tmp_path):
    table = evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0))
    scope = {(r.id, r.graph): r.scope for r in table.itertuples()}
    for (claim, graph), s in scope.items():
        if claim.startswith(("fig6", "fig7", "fig8")):
            assert s == ("paper" if graph == "short" else "extension"), (claim, graph)
        else:
            assert s == "paper", (claim, graph)
    assert scope[("fig9-progress-best", "long")] == "paper"
    assert scope[("fig9-progress-gap-larger-long", "both")] == "paper"
    # a sweep of the long corridor only: the paper's Fig. 7 rows are not tested
    only_long = fig7_sweep(tmp_path, SPEEDS, seeds=5, graphs=("long",))
    rows = by_id(evaluate_claims(only_long, ClaimParams(horizon_s=300.0)))
    assert rows[("fig7-rliac-fastest", "short")].verdict == "not tested"
    assert rows[("fig7-rliac-fastest", "short")].scope == "paper"
    assert rows[("fig7-rliac-fastest", "long")].scope == "extension"


def test_effect_matches_an_independent_computation(fast_rliac):
    rows = by_id(evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0)))
    auc = {}
    for s in ("rliac_forward", "rliac_backward", "rnd", "iac"):
        keys = sorted(k for k in fast_rliac if k.combo == ("long", s, "progress"))
        auc[s] = [
            step_auc(fast_rliac[k].time_s.to_list(), fast_rliac[k].error.to_list(), 300.0)
            for k in keys
        ]
    row = rows[("fig7-backward-beats-forward", "long")]
    assert row.effect == pytest.approx(reduction_of(auc["rliac_backward"], auc["rliac_forward"]))
    row = rows[("fig7-iac-beats-rnd", "long")]
    assert row.effect == pytest.approx(reduction_of(auc["iac"], auc["rnd"]))
    # two pairs (forward and backward vs IAC): the weaker one, forward, is shown
    row = rows[("fig7-iac-much-slower-than-rliac", "long")]
    assert row.effect == pytest.approx(reduction_of(auc["rliac_forward"], auc["iac"]))


def test_not_tested_when_a_strategy_is_missing(tmp_path):
    speeds = {s: v for s, v in SPEEDS.items() if s != "iac"}
    runs = fig7_sweep(tmp_path, speeds, seeds=5, graphs=("short",))
    rows = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0)))
    for claim in ["fig7-rnd-slowest", "fig7-iac-beats-rnd", "fig7-rliac-fastest"]:
        row = rows[(claim, "short")]
        assert row.verdict == "not tested"
        assert "short/iac/progress" in row.statistic
        assert math.isnan(row.effect) and math.isnan(row.p_value) and row.n == 0
    assert rows[("fig7-backward-beats-forward", "short")].verdict == "holds"
    assert "rliac_backward/novelty" in rows[("fig9-progress-best", "short")].statistic


def motivation_combos(shares=(0.1, 0.2, 0.3)) -> dict:
    combos = {
        (g, s, "progress"): {"speed": v} for g in ("short", "long") for s, v in SPEEDS.items()
    }
    combos |= {
        (g, "rliac_backward", m): {"speed": 2.0, "corridor_share": share}
        for g in ("short", "long")
        for m, share in zip(MOTIVATIONS[1:], shares, strict=True)
    }
    return combos


def test_claims_deterministic_and_file_roundtrip(tmp_path):
    runs = load_runs(write_fake_sweep(tmp_path / "sweep", motivation_combos(), seeds=5))
    params = ClaimParams(
        horizon_s=300.0, bootstrap=500, seed=7, corridor_region_share={"short": 0.1, "long": 0.5}
    )
    a, b = tmp_path / "a.tsv", tmp_path / "b.tsv"
    first = evaluate_claims(runs, params)
    write_claims(a, first)
    write_claims(b, evaluate_claims(runs, params))
    assert a.read_bytes() == b.read_bytes()
    # every claim is tested on this sweep, with one row per graph where it applies
    assert set(first.verdict) <= {"holds", "inconclusive", "contradicted"}
    expected_rows = sum(2 if c.figure in ("fig7", "fig8") else 1 for c in CLAIMS)
    expected_rows += 1  # fig9-progress-best on each graph
    assert len(first) == expected_rows
    # a row does not depend on the other claims: the same alone
    for claim in CLAIMS[1:3]:
        alone = evaluate_claims(runs, params, [claim])
        together = first[first.id == claim.id].reset_index(drop=True)
        pd.testing.assert_frame_equal(alone, together)
    # another seed: other resamples, the same effects (a row of several pairs shows the
    # effect of the pair its resamples find weakest, which another draw may change)
    other = evaluate_claims(runs, dataclasses.replace(params, seed=8))
    one_pair = ~first.statistic.str.contains(" pairs: ").to_numpy()
    assert one_pair.sum() >= 10
    np.testing.assert_array_equal(other.effect[one_pair], first.effect[one_pair])
    assert not np.array_equal(other.ci_low.to_numpy(), first.ci_low.to_numpy(), equal_nan=True)
    back = read_claims(a)
    assert list(back.columns) == CLAIMS_COLUMNS
    assert back.id.tolist() == first.id.tolist()
    assert back.scope.tolist() == first.scope.tolist()
    np.testing.assert_allclose(back.ci_low, first.ci_low, rtol=1e-5)


def test_the_claims_read_exactly_the_runs_combos_read_lists(tmp_path):
    """Graded on only the runs combos_read lists, the table is the same as on the whole
    sweep (the time-aware planner's runs among the others); without any one of them,
    a row that read it is no longer the same."""
    combos = motivation_combos()
    combos |= {(g, "rliac_time_aware", "progress"): {"speed": 0.05} for g in ("short", "long")}
    runs = load_runs(write_fake_sweep(tmp_path / "sweep", combos, seeds=5))
    params = ClaimParams(
        horizon_s=300.0, bootstrap=200, corridor_region_share={"short": 0.1, "long": 0.5}
    )
    read = combos_read(["long", "short"], params)
    assert len(read) == len(set(read))
    assert set(read) == set(combos) - {
        (g, "rliac_time_aware", "progress") for g in ("short", "long")
    }
    full = evaluate_claims(runs, params)
    pd.testing.assert_frame_equal(
        evaluate_claims({k: t for k, t in runs.items() if k.combo in read}, params), full
    )
    for combo in read:
        less = evaluate_claims({k: t for k, t in runs.items() if k.combo != combo}, params)
        assert not less.equals(full), combo
    # a stand-in: its runs are read in place of the named strategy's
    stand = dataclasses.replace(params, stand_in={"rliac_backward": "rliac_time_aware"})
    read = combos_read(["short", "long"], stand)
    assert ("short", "rliac_time_aware", "progress") in read
    assert ("short", "rliac_time_aware", "novelty") in read  # which the sweep lacks
    assert not any(s == "rliac_backward" for _, s, _ in read)
    # the paper's rows of a graph the sweep lacks read nothing there
    assert {g for g, _, _ in combos_read(["long"], params)} == {"long"}


def test_claims_file_missing_column_or_bad_verdict(tmp_path):
    row = {c: "x" for c in CLAIMS_COLUMNS} | {"effect": 1.0, "p_value": 0.5, "n": 3}
    table = pd.DataFrame([row | {"verdict": "holds", "scope": "paper"}])
    path = tmp_path / "claims.tsv"
    table.drop(columns=["statistic"]).to_csv(path, sep="\t", index=False)
    with pytest.raises(DataError, match=f"{path}.*statistic"):
        read_claims(path)
    table.assign(verdict="does not hold").to_csv(path, sep="\t", index=False)
    with pytest.raises(DataError, match=f"{path}.*does not hold"):
        read_claims(path)
    table.assign(scope="both").to_csv(path, sep="\t", index=False)
    with pytest.raises(DataError, match=f"{path}.*scope"):
        read_claims(path)
    with pytest.raises(ValueError, match="maybe"):
        write_claims(path, table.assign(verdict="maybe"))


def gap_row(values, **kwargs) -> pd.Series:
    runs = constructed({(g, "rliac_backward", m): v for (g, m), v in values.items()})
    return row_of(runs, "fig9-progress-gap-larger-long", "both", **kwargs)


def gap_values(long_others: float, short_others: float = 0.52) -> dict:
    values = {(g, "progress"): around(0.5, sd=0.005, seed=i) for i, g in enumerate(_BOTH)}
    values |= {
        ("short", m): around(short_others, sd=0.005, seed=10 + i)
        for i, m in enumerate(MOTIVATIONS[1:])
    }
    values |= {
        ("long", m): around(long_others + 0.01 * i, sd=0.005, seed=20 + i)
        for i, m in enumerate(MOTIVATIONS[1:])
    }
    return values


def test_bootstrap_gap_claim_on_constructed_data():
    # short: the others 4 % above progress; long: 29 % above (gap 0.29 vs 0.04)
    values = gap_values(0.7)
    row = gap_row(values)
    assert (row.verdict, row.scope, row.rule, row.n) == ("holds", "paper", "much_better", 10)
    mean = {k: np.mean(v) for k, v in values.items()}
    gap = {g: 1 - mean[(g, "progress")] / min(mean[(g, m)] for m in MOTIVATIONS[1:]) for g in _BOTH}
    assert row.effect == pytest.approx(gap["long"] - gap["short"])
    assert row.ci_low > 0.1
    # the same gap on both graphs: inconclusive
    row = gap_row(gap_values(0.52))
    assert row.verdict == "inconclusive" and row.ci_low < 0 < row.ci_high
    # a smaller gap on the long corridor: contradicted
    assert gap_row(gap_values(0.505)).verdict == "contradicted"
    # a motivation missing on one graph: not tested, naming it
    missing = {k: v for k, v in values.items() if k != ("long", "novelty")}
    row = gap_row(missing)
    assert row.verdict == "not tested" and "long/rliac_backward/novelty" in row.statistic


@pytest.mark.parametrize(
    ("novelty", "verdict"), [(0.5, "holds"), (0.25, "contradicted"), (0.45, "inconclusive")]
)
def test_novelty_claim_compares_with_the_corridor_share_of_regions(novelty, verdict):
    runs = constructed(
        {("long", "rliac_backward", "novelty"): around(novelty, sd=0.01, seed=3)}, share=True
    )
    shares = {"long": 0.5}
    row = row_of(runs, "fig9-novelty-corridor", "long", corridor_region_share=shares)
    assert row.verdict == verdict and row.scope == "paper" and row.rule == "equivalent"
    want = np.mean(around(novelty, sd=0.01, seed=3)) / 0.5 - 1
    assert row.effect == pytest.approx(want)
    assert "corridor's share of the regions of graph long: 0.5" in row.statistic
    # without the graph: not tested, saying why
    row = row_of(runs, "fig9-novelty-corridor", "long")
    assert row.verdict == "not tested" and "navigation graph" in row.statistic


def test_uncertainty_avoids_the_corridor_on_corridor_shares():
    values = {
        ("long", "rliac_backward", "uncertainty"): around(0.1, seed=1),
        ("long", "rliac_backward", "novelty"): around(0.5, seed=2),
        ("long", "rliac_backward", "error"): around(0.6, seed=3),
    }
    row = row_of(constructed(values, share=True), "fig9-uncertainty-avoids-corridor", "long")
    assert row.verdict == "holds"
    u, n = (values[("long", "rliac_backward", m)] for m in ("uncertainty", "novelty"))
    assert row.effect == pytest.approx(reduction_of(u, n))  # the weaker pair: vs novelty


def test_fig6_rooms_differ(tmp_path):
    combo = ("short", "rnd_learn", "progress")
    runs = load_runs(write_fake_sweep(tmp_path, {combo: {"speed": 3.0}}, seeds=8))
    rows = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0)))
    row = rows[("fig6-rooms-differ", "short")]
    # independent: each seed's room error at n = the fewest frames any room got
    tables = [runs[k] for k in sorted(runs)]
    n = min(int(t[f"frames_{r}"].iloc[-1]) for t in tables for r in ROOMS)
    groups = [[t.loc[t[f"frames_{r}"] <= n, f"error_{r}"].iloc[-1] for t in tables] for r in ROOMS]
    # by default blocked by seed: every seed's rooms come from one run
    assert len(ROOMS) > 2
    assert row.p_value == pytest.approx(stats.friedmanchisquare(*groups).pvalue)
    means = [np.mean(g) for g in groups]
    assert row.effect == pytest.approx(1 - min(means) / max(means))
    assert row.ci_low <= row.effect <= row.ci_high
    assert (row.verdict, row.rule, row.scope, row.n) == ("holds", "differ", "paper", 8)
    assert math.isnan(row.p_contra)
    assert f"n = {n} frames per room" in row.statistic
    assert "Friedman's test, blocked by seed (8 seeds with every room)" in row.statistic
    assert "paired by seed" in row.statistic
    # the rooms as independent groups
    kw = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0, fig6_test="kruskal")))[
        ("fig6-rooms-differ", "short")
    ]
    assert kw.p_value == pytest.approx(stats.kruskal(*groups).pvalue)
    assert kw.effect == row.effect and "Kruskal-Wallis test" in kw.statistic
    assert "paired by seed" not in kw.statistic
    with pytest.raises(ConfigError, match="results.fig6.test: expected one of friedman, kr"):
        ClaimParams(horizon_s=1.0, fig6_test="anova")
    # an explicit frame count nobody reached: no room left to compare
    row = by_id(evaluate_claims(runs, ClaimParams(horizon_s=300.0, fig6_frames=10_000)))[
        ("fig6-rooms-differ", "short")
    ]
    assert row.verdict == "inconclusive" and math.isnan(row.p_value)


def test_fig6_identical_rooms_are_inconclusive():
    runs = {}
    for seed in range(5):
        t = hand_table([0, 1, 2, 3], [1.0, 0.8, 0.6, 0.5], [0, 1, 2, 3], [0, 0, 0, 0])
        t["error_room2_1"], t["frames_room2_1"] = t["error_room1_1"], t["frames_room1_1"]
        runs[RunKey("short", "rnd_learn", "progress", seed)] = t
    table = evaluate_claims(runs, ClaimParams(horizon_s=3.0))
    row = by_id(table)[("fig6-rooms-differ", "short")]
    assert row.verdict == "inconclusive" and row.effect == 0


def test_fig6_blocked_by_seed_finds_rooms_that_differ_in_every_seed():
    # Seeds differ a lot (0.2-0.8), room 2 is 0.02 above room 1 in every seed: blocked
    # by seed the difference shows (Wilcoxon's signed-rank test for two rooms: 8 of 8
    # seeds the same way), as independent groups it is lost in the spread between seeds.
    runs = {}
    levels = np.linspace(0.2, 0.8, 8)
    for seed, level in enumerate(levels):
        t = hand_table([0, 1, 2, 3], [1.0, 0.9, level, level], [0, 1, 2, 3], [0, 0, 0, 0])
        t["error_room2_1"] = t["error_room1_1"] + [0.0, 0.0, 0.02, 0.02]
        t["frames_room2_1"] = t["frames_room1_1"]
        runs[RunKey("short", "rnd_learn", "progress", seed)] = t
    rows = {}
    for test in ("friedman", "kruskal"):
        table = evaluate_claims(runs, ClaimParams(horizon_s=3.0, fig6_test=test))
        rows[test] = by_id(table)[("fig6-rooms-differ", "short")]
    blocked, apart = rows["friedman"], rows["kruskal"]
    room1, room2 = levels, levels + 0.02
    assert blocked.p_value == pytest.approx(stats.wilcoxon(room1, room2).pvalue)
    assert blocked.verdict == "holds" and "Wilcoxon's signed-rank test" in blocked.statistic
    assert apart.p_value == pytest.approx(stats.kruskal(room1, room2).pvalue)
    assert apart.verdict == "inconclusive" and apart.p_value > 0.5
    assert blocked.effect == apart.effect == pytest.approx(1 - room1.mean() / room2.mean())
    # the paired bootstrap sees the same consistent difference: its interval is narrower
    assert blocked.ci_high - blocked.ci_low < (apart.ci_high - apart.ci_low) / 2


def test_fig8_compares_at_the_smallest_frame_count(fast_rliac):
    rows = by_id(evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0)))
    keys = [k for k in fast_rliac if k.graph == "short" and k.strategy in FIG7]
    f = min(int(fast_rliac[k].loc[fast_rliac[k].time_s <= 300.0, "frames"].iloc[-1]) for k in keys)
    row = rows[("fig8-iac-best-per-frame", "short")]
    assert f"F = {f} frames" in row.statistic
    # fake runs learn equally well per frame whatever the strategy: IAC is not shown to
    # be the best, and RL-IAC's error per frame is close to random's
    assert row.verdict == "inconclusive"
    assert rows[("fig8-rliac-close-to-rnd", "short")].verdict == "holds"


def test_verdict_counts_and_sentences(fast_rliac):
    table = evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0))
    counts = verdict_counts(table)
    for scope in ("paper", "extension"):
        sub = table[table.scope == scope]
        assert sum(counts[scope].values()) == len(sub)
        for verdict, k in counts[scope].items():
            assert k == (sub.verdict == verdict).sum()
    paper, ext = verdict_sentences(table)
    c = counts["paper"]
    assert f"(scope paper, {sum(c.values())} rows): {c['holds']} hold, " in paper
    assert f"{c['inconclusive']} inconclusive, {c['contradicted']} contradicted" in paper
    assert f"{c['not tested']} not tested" in paper  # the motivations are not in this sweep
    assert "scope extension" in ext
    assert verdict_sentences(table, "none")[:2] == [paper, ext]
    assert "without a correction" in verdict_sentences(table, "none")[2]


def fake_graph(corridor) -> NavigationGraph:
    """Regions in a row, left to right, each flagged ``corridor[i]`` (True, False or None);
    room regions share one learner, corridor regions another."""
    regions = []
    for i, c in enumerate(corridor):
        neighbours = {"up": None, "down": None, "left": i - 1 if i else None}
        neighbours["right"] = i + 1 if i + 1 < len(corridor) else None
        times = {m: (4.0 if neighbours.get(m) is not None else None) for m in neighbours}
        regions.append(
            Region(i, int(bool(c)), c, (float(i), 0.0), neighbours, times | {"stay": 2.0}, None)
        )
    learners = [Learner(0, "room1_1", False), Learner(1, "corridor", True)]
    return NavigationGraph(regions, learners, variant="long", speed_m_s=0.25, learn_time_s=1.0)


def test_claims_job_writes_the_table_its_view_and_the_counts(tmp_path):
    from rliac.analysis.jobs import claims_job
    from rliac.formats.graph import write_graph

    paths = write_fake_sweep(tmp_path / "sweep", motivation_combos((0.5, 0.5, 0.1)), seeds=5)
    graphs = []
    for name in ("short", "long"):
        graphs.append(tmp_path / f"{name}.json")
        write_graph(graphs[-1], fake_graph([False, True, True, False]))  # half corridor
    results = {
        "alpha": 0.05,
        "bootstrap": 200,
        "equivalence_margin": 0.2,
        "fig6": {
            "graph": "short",
            "strategy": "rnd_learn",
            "motivation": "progress",
            "frames": None,
        },
    }
    out = {k: tmp_path / f"claims.{k}" for k in ("tsv", "html", "rst")}
    claims_job(
        paths,
        {"time_budget_s": 300.0},
        results,
        0,
        out["tsv"],
        out["html"],
        out["rst"],
        graph_paths=graphs,
    )
    table = read_claims(out["tsv"])
    row = by_id(table)[("fig9-novelty-corridor", "long")]
    assert row.verdict != "not tested"
    assert "share of the regions of graph long: 0.5" in row.statistic
    assert "margin 0.2" in row.statistic and "200 resamples" in row.statistic
    sentences = verdict_sentences(table, "holm")
    assert len(sentences) == 3 and "Holm's step-down method" in sentences[2]
    assert out["rst"].read_text() == f"**{sentences[0]}** {sentences[1]} {sentences[2]}\n"
    page = out["html"].read_text()
    assert page.index(sentences[0]) < page.index("<table>")  # the counts come first
    assert page.count("<tr>") == len(table) + 1
    # a graph whose regions do not say whether they are corridor: named
    write_graph(tmp_path / "bad.json", fake_graph([None, True, True, False]))
    with pytest.raises(DataError, match="bad.json: regions .0. do not say whether"):
        claims_job(
            paths,
            {"time_budget_s": 300.0},
            results,
            0,
            tmp_path / "x.tsv",
            tmp_path / "x.html",
            graph_paths=[tmp_path / "bad.json"],
        )
    assert not (tmp_path / "x.tsv").exists()


def test_user_claim_and_params_checks(fast_rliac):
    mine = ordering_claim(
        "mine-forward-beats-rnd",
        "fig7",
        "RL-IAC forward beats RND.",
        each_graph,
        lower=[("rliac_forward", "progress")],
        higher=[("rnd", "progress")],
        metric=AUC_TIME,
        paper=(),
    )
    table = evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0), [mine])
    assert table.id.tolist() == [mine.id] * 2 and set(table.verdict) == {"holds"}
    assert set(table.scope) == {"extension"}
    with pytest.raises(ValueError, match="duplicate"):
        evaluate_claims(fast_rliac, ClaimParams(horizon_s=300.0), [mine, mine])
    with pytest.raises(ValueError, match="rule"):
        ordering_claim("x", "fig7", "x", each_graph, [], [], AUC_TIME, rule="maybe")
    for bad in (
        {"horizon_s": 0.0},
        {"horizon_s": 10.0, "fig6_frames": 0},
        {"horizon_s": 10.0, "margin": 0.0},
        {"horizon_s": 10.0, "alpha": 0.5},
        {"horizon_s": 10.0, "min_seeds": 1},
        {"horizon_s": 10.0, "corridor_region_share": {"long": 1.5}},
    ):
        with pytest.raises(ConfigError):
            ClaimParams(**bad)
    with pytest.raises(DataError, match="before the horizon"):
        evaluate_claims(fast_rliac, ClaimParams(horizon_s=1e6))


def test_overall_error_option_reads_the_named_column(tmp_path):
    from rliac.analysis.jobs import summary_job
    from rliac.analysis.runs import area_under_curve
    from rliac.formats.result_tables import read_summary
    from rliac.formats.runs import read_run_table

    paths = write_fake_sweep(tmp_path / "runs", {("short", "rnd", "progress"): {}}, seeds=2)
    sim = {"time_budget_s": 300.0}
    out = {}
    for column in ("error", "error_all_frames"):
        results = {"error_threshold": {"short": 0.5}, "overall_error": column}
        summary_job(paths, sim, results, tmp_path / f"{column}.tsv", tmp_path / f"{column}.html")
        out[column] = read_summary(tmp_path / f"{column}.tsv")
    tables = [read_run_table(p) for p in paths]
    for column, summary in out.items():
        want = np.mean(
            [area_under_curve(t.time_s.to_numpy(), t[column].to_numpy(), 300.0) for t in tables]
        )
        assert summary.auc_mean.iloc[0] == pytest.approx(want, abs=1e-6)
    # the corridor (error 1) weighs on the all-frames error only
    assert out["error_all_frames"].auc_mean.iloc[0] > out["error"].auc_mean.iloc[0]
    with pytest.raises(ConfigError, match="results.overall_error"):
        summary_job(
            paths,
            sim,
            {"error_threshold": {"short": 0.5}, "overall_error": "x"},
            tmp_path / "x.tsv",
            tmp_path / "x.html",
        )


# --- stand-ins (results.stand_in) -------------------------------------------------------

STAND_IN = {"rliac_backward": "rliac_time_aware"}


@pytest.fixture(scope="module")
def slow_time_aware(tmp_path_factory):
    """The Fig. 7 strategies in the paper's order, RL-IAC backward with every motivation,
    and a time-aware planner (progress only) slower than RND."""
    combos = motivation_combos()
    combos |= {(g, "rliac_time_aware", "progress"): {"speed": 0.05} for g in _BOTH}
    return load_runs(write_fake_sweep(tmp_path_factory.mktemp("ta"), combos, seeds=6))


def test_a_stand_in_reads_its_runs_for_the_named_strategy(slow_time_aware):
    runs = slow_time_aware
    params = ClaimParams(horizon_s=300.0, bootstrap=2000)
    default = by_id(evaluate_claims(runs, params))
    table = evaluate_claims(runs, dataclasses.replace(params, stand_in=STAND_IN))
    rows = by_id(table)
    note = "stand-in (results.stand_in): rliac_backward read from the runs of rliac_time_aware"
    # RL-IAC backward is fastest; the time-aware runs in its place are slower than RND
    for claim in ("fig7-rliac-fastest", "fig7-backward-beats-forward"):
        assert default[(claim, "short")].verdict == "holds", claim
        row = rows[(claim, "short")]
        assert row.verdict == "contradicted", claim
        assert note in row.statistic and note not in default[(claim, "short")].statistic
    auc = {}
    for s in ("rliac_forward", "rliac_backward", "rliac_time_aware"):
        keys = sorted(k for k in runs if k.combo == ("long", s, "progress"))
        auc[s] = [step_auc(runs[k].time_s.to_list(), runs[k].error.to_list(), 300.0) for k in keys]
    row = rows[("fig7-backward-beats-forward", "long")]
    assert row.effect == pytest.approx(reduction_of(auc["rliac_time_aware"], auc["rliac_forward"]))
    assert default[("fig7-backward-beats-forward", "long")].effect == pytest.approx(
        reduction_of(auc["rliac_backward"], auc["rliac_forward"])
    )
    # a claim without RL-IAC backward reads the same runs, and says nothing of a stand-in
    for claim in ("fig7-iac-beats-rnd", "fig7-rndlearn-beats-iac"):
        assert note not in rows[(claim, "short")].statistic
        assert rows[(claim, "short")].effect == default[(claim, "short")].effect
        assert rows[(claim, "short")].ci_low == default[(claim, "short")].ci_low
    # Fig. 9: the time-aware planner runs with progress only: not tested, saying why
    for key in [("fig9-progress-best", "short"), ("fig9-error-fails-long", "long")]:
        assert default[key].verdict != "not tested", key
        row = rows[key]
        assert row.verdict == "not tested" and row.n == 0 and math.isnan(row.effect), key
        assert (
            f"no runs for {key[1]}/rliac_time_aware/error (the stand-in for rliac_backward)"
            in row.statistic
        ), key
        assert note in row.statistic
    gap = rows[("fig9-progress-gap-larger-long", "both")]
    assert gap.verdict == "not tested" and "short/rliac_time_aware/novelty" in gap.statistic
    # the table of a stand-in is as deterministic as any
    again = evaluate_claims(runs, dataclasses.replace(params, stand_in=STAND_IN))
    pd.testing.assert_frame_equal(table, again)


def test_a_stand_in_never_compares_runs_with_themselves(slow_time_aware):
    mine = ordering_claim(
        "mine-time-aware-beats-backward",
        "fig7",
        "The time-aware planner beats RL-IAC backward.",
        each_graph,
        lower=[("rliac_time_aware", "progress")],
        higher=[("rliac_backward", "progress")],
        metric=AUC_TIME,
        paper=(),
    )
    plain = evaluate_claims(slow_time_aware, ClaimParams(horizon_s=300.0), [mine])
    assert set(plain.verdict) == {"contradicted"}  # the time-aware runs are the slower
    same = evaluate_claims(slow_time_aware, ClaimParams(horizon_s=300.0, stand_in=STAND_IN), [mine])
    assert set(same.verdict) == {"not tested"}
    assert "a comparison of runs with themselves" in same.statistic.iloc[0]
    # the stand-in of another strategy leaves this claim alone
    other = evaluate_claims(
        slow_time_aware, ClaimParams(horizon_s=300.0, stand_in={"rnd": "iac"}), [mine]
    )
    pd.testing.assert_frame_equal(other, plain)


def test_stand_in_params_are_checked():
    """(The configuration's checks, naming results.stand_in.<key>: tests/test_config.py.)"""
    with pytest.raises(ConfigError, match="results.stand_in.rnd: a strategy cannot stand in"):
        ClaimParams(horizon_s=10.0, stand_in={"rnd": "rnd"})
    with pytest.raises(ConfigError, match="results.stand_in"):
        ClaimParams(horizon_s=10.0, stand_in={"rnd": 3})
    assert ClaimParams(horizon_s=10.0, stand_in={"b": "x", "a": "y"}).stand_in == (
        ("a", "y"),
        ("b", "x"),
    )


def test_the_claims_job_reads_the_stand_in_of_the_results_section(tmp_path):
    from rliac.analysis.jobs import claims_job

    combos = {("short", s, "progress"): {"speed": v} for s, v in SPEEDS.items()}
    combos[("short", "rliac_time_aware", "progress")] = {"speed": 0.05}
    paths = write_fake_sweep(tmp_path / "sweep", combos, seeds=5)
    fig6 = {"graph": "short", "strategy": "rnd_learn", "motivation": "progress", "frames": None}
    results = {"alpha": 0.05, "bootstrap": 500, "fig6": fig6, "stand_in": STAND_IN}
    out = {k: tmp_path / f"claims.{k}" for k in ("tsv", "html")}
    claims_job(paths, {"time_budget_s": 300.0}, results, 0, out["tsv"], out["html"])
    row = by_id(read_claims(out["tsv"]))[("fig7-backward-beats-forward", "short")]
    assert row.verdict == "contradicted"
    assert "rliac_backward read from the runs of rliac_time_aware" in row.statistic
    assert "arms of rliac_backward are read from the runs of rliac_time_aware" in (
        out["html"].read_text()
    )
