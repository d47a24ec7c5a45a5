"""Region errors, learning progress, forward / backward meta-learners, motivations."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from rliac.errors import ConfigError
from rliac.explore.learner import OnlineRandomForest
from rliac.explore.progress import (
    MOTIVATIONS,
    Motivation,
    ProgressTracker,
    RegionMonitor,
    as_mask_labels,
    f1_error,
    frame_uncertainty,
    get_motivation,
    learning_progress,
    register_motivation,
    smooth_errors,
)
from rliac.formats.cache import NOT_SALIENT, SALIENT, UNKNOWN

S, N, U = SALIENT, NOT_SALIENT, UNKNOWN


def lab(*values) -> np.ndarray:
    return np.array(values, dtype=np.uint8)


# ------------------------------------------------------------------ F1 error
def test_f1_error_all_correct_and_all_wrong():
    labels = lab(S, S, N, N)
    assert f1_error(np.array([1.0, 0.7, 0.0, 0.2]), labels) == 0.0
    assert f1_error(np.array([0.0, 0.1, 1.0, 0.9]), labels) == 1.0


def test_f1_error_value_and_threshold():
    # tp = 2, fp = 1, fn = 1 -> F1 = 4 / 6; 0.5 counts as salient.
    s = np.array([0.5, 0.9, 0.6, 0.4, 0.1])
    assert f1_error(s, lab(S, S, N, S, N)) == pytest.approx(1 - 4 / 6)


def test_f1_error_no_positive_anywhere_is_one():
    assert f1_error(np.zeros(5), lab(N, N, N, N, N)) == 1.0
    assert f1_error(np.zeros(2), lab(U, U)) == 1.0  # nothing labelled
    assert f1_error(np.zeros(0), lab()) == 1.0  # empty
    # Positives only in the prediction: F1 = 0, error 1.
    assert f1_error(np.array([0.9, 0.0]), lab(N, N)) == 1.0


def test_f1_error_ignores_unknown_pixels():
    labels = lab(S, N, U, U, U)
    assert f1_error(np.array([1.0, 0.0, 0.0, 1.0, 0.3]), labels) == 0.0
    assert f1_error(np.array([1.0, 0.0, 1.0, 0.0, 0.9]), labels) == 0.0


def test_f1_error_pools_frames_and_any_shape():
    s1, l1 = np.array([[0.9, 0.1]]), lab(S, S).reshape(1, 2)
    s2, l2 = np.array([0.8, 0.7, 0.0]), lab(N, S, U)
    pooled = f1_error([s1, s2], [l1, l2])
    assert pooled == f1_error(np.r_[s1.ravel(), s2], np.r_[l1.ravel(), l2])
    assert pooled == pytest.approx(1 - 4 / 6)  # tp 2, fn 1, fp 1


def test_f1_error_rejects_bad_input():
    with pytest.raises(ValueError, match="labels must be"):
        f1_error(np.zeros(2), lab(1, 0))
    with pytest.raises(ValueError):
        f1_error(np.zeros(3), lab(S, N))


def test_as_mask_labels():
    assert as_mask_labels([0, 1, 1]).tolist() == [N, S, S]
    assert as_mask_labels(np.array([True, False])).tolist() == [S, N]
    assert as_mask_labels(lab(S, U, N)).tolist() == [S, U, N]
    with pytest.raises(ValueError):
        as_mask_labels([0, 2])


# ----------------------------------------------------------------- progress
def test_learning_progress_of_lines():
    assert learning_progress([9, 8, 7, 6, 5], tau=10) == pytest.approx(1.0)
    assert learning_progress([0.4] * 12) == pytest.approx(0.0)
    assert learning_progress([1, 3, 5]) == pytest.approx(-2.0)
    assert learning_progress([0.3]) == 0.0 and learning_progress([]) == 0.0


def test_learning_progress_uses_the_last_tau_errors_only():
    errors = [100.0, -50.0] + [0.5] * 10
    assert learning_progress(errors, tau=10) == pytest.approx(0.0)
    assert learning_progress(errors, tau=12) != pytest.approx(0.0)
    rng = np.random.default_rng(0)
    e = rng.random(25)
    slope = np.polyfit(np.arange(7), e[-7:], 1)[0]
    assert learning_progress(e, tau=7) == pytest.approx(-slope)


def test_smooth_errors():
    assert smooth_errors([1, 2, 3, 4], 2).tolist() == [1.0, 1.5, 2.5, 3.5]
    assert smooth_errors([1, 2, 3], 1).tolist() == [1.0, 2.0, 3.0]
    assert smooth_errors([], 30).size == 0


# ------------------------------------------------------------- stub learners
class Constant:
    """Predicts the same saliency for every sample."""

    def __init__(self, value: float) -> None:
        self.value = value

    def predict_proba(self, X):
        s = np.full(len(X), float(self.value))
        return np.column_stack([1 - s, s])


class Threshold:
    """Saliency = feature 0 >= cut; ``partial_fit`` lowers the cut (it 'learns')."""

    def __init__(self, cut: float) -> None:
        self.cut = cut
        self.calls = 0

    def predict_proba(self, X):
        self.calls += 1
        s = (np.asarray(X)[:, 0] >= self.cut).astype(float)
        return np.column_stack([1 - s, s])

    def partial_fit(self, X, y):
        self.cut -= 1


class Unfitted:
    def predict_proba(self, X):
        raise NotFittedError("not fitted")


def frame(values, labels):
    X = np.array(values, dtype=float)[:, None]
    return X, np.asarray(labels)


# --------------------------------------------------------- R-MAX and modes
def test_rmax_until_rmax_samples_frames():
    t = ProgressTracker([0], mode="forward", rmax_lp=77.0)
    learner = Constant(0.0)
    for _ in range(2):
        t.before_update(0, *frame([1, 2], [1, 0]), learner)
        t.after_update(0, learner)
        assert t.lp(0) == 77.0
    t.before_update(0, *frame([1, 2], [1, 0]), learner)
    t.after_update(0, learner)
    assert t.lp(0) == pytest.approx(0.0)  # three equal errors of 1
    assert ProgressTracker([0]).rmax_lp == 1e3
    assert ProgressTracker([0], rmax_samples=0).lp(0) == 0.0


def test_forward_measures_before_the_update_and_only_the_learnt_region():
    t = ProgressTracker({"a": "L", "b": "L"}, mode="forward")
    learner = Threshold(cut=5)
    X, y = frame([2, 3, 9], [1, 1, 0])  # salient = the small values
    # Before any update the learner predicts only 9 salient: tp 0, fp 1, fn 2.
    err = t.before_update("a", X, y, learner)
    assert err == 1.0
    learner.partial_fit(X, y)
    assert t.after_update("a", learner) == {}
    assert t.errors("a") == [1.0] and t.errors("b") == []
    assert t.n_frames("a") == 1 and t.n_frames("b") == 0
    learner.cut = 2  # now 2, 3, 9 salient: tp 2, fp 1 -> F1 = 4 / 5
    t.before_update("a", X, y, learner)
    t.after_update("a", learner)
    assert t.errors("a") == [1.0, pytest.approx(0.2)]
    assert not t.monitors["a"].frames  # forward mode stores no history


def test_backward_remeasures_every_region_of_the_learner_after_the_update():
    t = ProgressTracker({0: "L", 1: "L", 2: "M"}, mode="backward", random_state=0)
    L, M = Threshold(cut=10), Threshold(cut=10)
    X0, y0 = frame([1, 8, 20], [1, 1, 0])
    assert t.before_update(0, X0, y0, L) is None
    assert L.calls == 0  # nothing measured before the update
    L.cut = 5  # "training": 8 and 20 salient now
    measured = t.after_update(0, L)
    # Measured with the updated learner: tp 1 (8), fn 1 (1), fp 1 (20) -> F1 = 1/2.
    assert measured == {0: pytest.approx(0.5)}  # region 1 has no frame: skipped
    assert t.errors(0) == [pytest.approx(0.5)] and t.errors(1) == [] and t.errors(2) == []
    X1, y1 = frame([3, 4, 6], [1, 0, 1])
    t.before_update(1, X1, y1, L)
    L.cut = 4
    measured = t.after_update(1, L)
    assert set(measured) == {0, 1}
    assert t.errors(0) == [pytest.approx(0.5), pytest.approx(0.5)]  # 8, 20 salient; 1 missed
    assert t.errors(1) == [pytest.approx(0.5)]  # tp 6, fp 4, fn 3
    assert t.errors(2) == []
    # Learning in region 2 touches only region 2 (learner M).
    t.before_update(2, *frame([1], [1]), M)
    M.cut = 0
    assert set(t.after_update(2, M)) == {2}
    assert len(t.errors(0)) == 2 and len(t.errors(1)) == 1 and t.errors(2) == [0.0]
    assert [t.n_frames(r) for r in (0, 1, 2)] == [1, 1, 1]
    assert t.regions_of("L") == [0, 1] and t.learner_of(2) == "M"


@pytest.mark.parametrize("mode", ["forward", "backward"])
def test_a_tracker_measures_only_what_it_is_asked(mode):
    X, y = frame([2, 3, 9], [1, 1, 0])
    trackers = {
        m: ProgressTracker([0, 0], mode=mode, random_state=0, measures=m)
        for m in [("error", "uncertainty"), ("error",), ("uncertainty",), ()]
    }
    learners = {m: Threshold(cut=5) for m in trackers}
    for _ in range(4):
        for m, t in trackers.items():
            t.before_update(0, X, y, learners[m])
            learners[m].partial_fit(X, y)
            t.after_update(0, learners[m])
    full = trackers[("error", "uncertainty")]
    assert len(full.errors(0)) == 4 and full.uncertainty(0) is not None
    # each measurement is the same whether or not the other is made
    assert trackers[("error",)].errors(0) == full.errors(0)
    assert trackers[("error",)].uncertainty(0) is None
    assert trackers[("uncertainty",)].uncertainty(0) == full.uncertainty(0)
    assert trackers[("uncertainty",)].errors(0) == []
    assert trackers[("uncertainty",)].lp(0) == full.rmax_lp  # no error, no progress
    # measuring nothing never asks the learner; frames are still counted (and stored)
    assert learners[()].calls == 0 and trackers[()].errors(0) == []
    assert trackers[()].n_frames(0) == full.n_frames(0) == 4
    assert len(trackers[()].monitors[0].frames) == len(full.monitors[0].frames)


def test_measures_must_be_known():
    with pytest.raises(ValueError, match="measures"):
        ProgressTracker([0], measures=("errors",))
    with pytest.raises(ValueError, match="measures"):
        ProgressTracker([0], measures="error")


def test_backward_error_pools_the_stored_frames():
    t = ProgressTracker([0], mode="backward")
    L = Constant(1.0)  # everything salient
    for values, labels in (([1, 2], [1, 0]), ([3, 4, 5], [1, 1, 0])):
        t.before_update(0, *frame(values, labels), L)
        t.after_update(0, L)
    # Pooled: tp 3, fp 2 -> F1 = 6 / 8.
    assert t.errors(0)[-1] == pytest.approx(0.25)


def test_history_cap_and_seeded_random_replacement():
    def run(seed):
        m = RegionMonitor("r", "L", history_size=10)
        rng = np.random.default_rng(seed)
        slots = [m.add_frame(np.full((2, 1), i), np.zeros(2), rng) for i in range(16)]
        return m, slots

    m, slots = run(42)
    assert len(m.frames) == 10
    assert slots[:10] == list(range(10))
    ref = np.random.default_rng(42)
    assert slots[10:] == [int(ref.integers(10)) for _ in range(6)]
    kept = [int(X[0, 0]) for X, _ in m.frames]
    expected = list(range(10))
    for i, slot in enumerate(slots[10:], start=10):
        expected[slot] = i
    assert kept == expected
    m2, slots2 = run(42)
    assert slots2 == slots
    X, labels, bounds = m.history()
    assert X.shape == (20, 1) and labels.shape == (20,) and bounds.tolist() == list(range(0, 21, 2))


def test_tracker_history_size_and_determinism():
    def run(seed):
        t = ProgressTracker([0], mode="backward", random_state=seed)
        L = Constant(0.0)
        for i in range(25):
            t.before_update(0, np.full((3, 1), i), [1, 0, 0], L)
            t.after_update(0, L)
        return [int(X[0, 0]) for X, _ in t.monitors[0].frames]

    assert len(run(1)) == 10 and run(1) == run(1)
    assert run(1) != run(2)
    assert ProgressTracker([0], history_size=3).monitors[0].history_size == 3


def test_call_order_is_enforced():
    t = ProgressTracker([0, 0])
    L = Constant(0.5)
    with pytest.raises(RuntimeError):
        t.after_update(0, L)
    t.before_update(0, *frame([1], [1]), L)
    with pytest.raises(RuntimeError):
        t.before_update(1, *frame([1], [1]), L)
    with pytest.raises(RuntimeError):
        t.after_update(1, L)
    t.after_update(0, L)
    with pytest.raises(KeyError):
        t.before_update(5, *frame([1], [1]), L)
    with pytest.raises(ValueError):
        t.before_update(0, np.zeros((2, 1)), [1], L)


def test_unknown_rows_and_unfitted_learner():
    t = ProgressTracker([0], mode="forward")
    X, y = frame([1, 2, 3], [S, U, N])
    assert t.before_update(0, X, y, Unfitted()) == 1.0  # predicts 0: the positive is missed
    t.after_update(0, Unfitted())
    assert t.uncertainty(0) == 0.0  # a constant map (all 0) is not uncertain
    t.before_update(0, X, y, Threshold(cut=0.5))  # unknown row predicted salient: ignored
    t.after_update(0, None)
    assert t.errors(0)[-1] == pytest.approx(1 - 2 / 3)  # tp 1, fp 1 (the N row)


# ------------------------------------------------------------- motivations
def test_novelty_is_one_over_frames():
    t = ProgressTracker([0, 1], mode="backward")
    L = Constant(0.0)
    assert t.motivation("novelty", 0) == 1.0  # t_i = 0
    for _ in range(4):
        t.before_update(0, *frame([1], [1]), L)
        t.after_update(0, L)
    assert t.motivation("novelty", 0) == pytest.approx(0.25)
    assert t.motivation_values("novelty").tolist() == [0.25, 1.0]


@pytest.mark.parametrize("value, expected", [(0.5, 0.0), (0.0, -0.5), (1.0, -0.5), (0.8, -0.3)])
def test_paper_uncertainty_of_constant_learners(value, expected):
    t = ProgressTracker([0], mode="backward", uncertainty="paper")
    assert t.motivation("uncertainty", 0) == 0.0  # before any measurement: the form's top
    L = Constant(value)
    for values in ([1, 2], [3, 4, 5]):
        t.before_update(0, *frame(values, [0] * len(values)), L)
        t.after_update(0, L)
    assert t.motivation("uncertainty", 0) == pytest.approx(expected)


def test_paper_uncertainty_averages_frames_not_pixels():
    s = np.array([0.5, 0.0, 0.0, 0.0])  # frame 1: one pixel at 0; frame 2: three at -0.5
    assert frame_uncertainty(s, np.array([0, 1, 4]), "paper") == pytest.approx(-0.25)
    assert frame_uncertainty(s, np.array([0, 0, 1, 4]), "paper") == pytest.approx(-0.25)


def test_authors_uncertainty_normalises_each_map():
    # map 1: 0.2, 0.4, 0.6 -> normalised 0, 0.5, 1 -> 1 - 2|e - 0.5| = 0, 1, 0: mean 1/3
    # map 2: constant 0.7 -> 0 (nothing uncertain); map 3: 0.1, 0.3 -> 0, 1 -> 0
    s = np.array([0.2, 0.4, 0.6, 0.7, 0.7, 0.1, 0.3])
    assert frame_uncertainty(s, np.array([0, 3])) == pytest.approx(1 / 3)
    assert frame_uncertainty(s, np.array([0, 3, 5])) == pytest.approx(1 / 6)
    assert frame_uncertainty(s, np.array([0, 3, 5, 7])) == pytest.approx(1 / 9)
    assert frame_uncertainty(s, np.array([0, 0, 3])) == pytest.approx(1 / 3)  # empty skipped
    # the scale of a map does not matter, its spread between its extremes does
    assert frame_uncertainty(s[:3] * 0.01, np.array([0, 3])) == pytest.approx(1 / 3)
    with pytest.raises(ValueError):
        frame_uncertainty(s, np.array([0, 7]), "other")


@pytest.mark.parametrize("value", [0.0, 0.5, 0.8])
def test_authors_uncertainty_of_constant_learners_is_zero(value):
    t = ProgressTracker([0, 1], mode="backward")
    assert t.motivation_values("uncertainty").tolist() == [1.0, 1.0]  # unmeasured: the top
    L = Constant(value)
    t.before_update(0, *frame([1, 2, 3], [0, 0, 0]), L)
    t.after_update(0, L)
    assert t.motivation_values("uncertainty").tolist() == [0.0, 1.0]


def test_undefined_f1_zero_or_repeat():
    X, y = frame([1, 2], [0, 0])  # no salient label
    for rule, expected in (("zero", [1.0, 1.0]), ("repeat", [1.0, 0.0, 0.0])):
        t = ProgressTracker([0], mode="forward", undefined_f1=rule)
        if rule == "repeat":
            Xs, ys = frame([2, 1], [1, 0])
            t.before_update(0, Xs, ys, Threshold(cut=1.5))  # the salient row found: F1 = 1
            t.after_update(0, None)
        t.before_update(0, X, y, Constant(0.0))  # F1 undefined
        t.after_update(0, None)
        t.before_update(0, X, y, Constant(0.0))
        t.after_update(0, None)
        if rule == "zero":
            assert t.errors(0) == expected
        else:
            assert t.errors(0) == [0.0, 0.0, 0.0]
    t = ProgressTracker([0], mode="forward", undefined_f1="repeat")
    t.before_update(0, X, y, Constant(0.0))  # no previous error: 1
    t.after_update(0, None)
    assert t.errors(0) == [1.0]
    with pytest.raises(ConfigError):
        ProgressTracker.from_config({"undefined_f1": "nan"}, [0])


def test_a_frame_grabbed_again_is_not_stored_twice():
    t = ProgressTracker([0], mode="backward", random_state=0)
    L = Constant(0.2)
    for fid in (7, 7, 8, 7):
        t.before_update(0, *frame([fid, fid + 1], [1, 0]), L, frame_id=fid)
        t.after_update(0, L)
    assert t.monitors[0].frame_ids == [7, 8]
    assert len(t.monitors[0].frames) == 2
    assert t.n_frames(0) == 4  # every learn counts as a frame learnt
    assert len(t.errors(0)) == 4


def test_error_and_progress_motivations():
    t = ProgressTracker([0], mode="forward", rmax_samples=3)
    assert t.motivation("error", 0) == 1.0
    assert t.motivation("progress", 0) == t.rmax_lp
    L = Threshold(cut=100)
    X, y = frame([10, 20, 30, 40], [1, 1, 1, 1])
    for cut in (35, 25, 15, 5):  # one, two, three, four of four found
        L.cut = cut
        t.before_update(0, X, y, L)
        t.after_update(0, L)
    errs = t.errors(0)
    assert errs == sorted(errs, reverse=True) and errs[-1] == 0.0
    assert t.motivation("error", 0) == 0.0
    assert t.motivation("progress", 0) == pytest.approx(learning_progress(errs))
    assert t.motivation("progress", 0) > 0


def test_authors_variant():
    t = ProgressTracker([0], mode="forward", variant="authors")
    assert t.tau == 15 and t.rmax_lp == 100.0
    assert t.motivation("progress", 0) == 100.0 * (1 + 0)
    L = Constant(1.0)
    rng = np.random.default_rng(3)
    for _ in range(40):
        n_pos = int(rng.integers(1, 5))
        t.before_update(0, *frame(range(5), [1] * n_pos + [0] * (5 - n_pos)), L)
        t.after_update(0, L)
    errs = t.errors(0)
    curve = smooth_errors(errs, 30)[-15:]
    assert t.lp(0) == pytest.approx(100 * learning_progress(curve, 15))
    assert t.motivation("progress", 0) == pytest.approx(abs(t.lp(0)) * 41)
    assert t.motivation("error", 0) == pytest.approx(np.mean(errs[-30:]))
    assert ProgressTracker([0], variant="authors", tau=5, rmax_lp=9).tau == 5


def test_register_a_new_motivation():
    @register_motivation("test-frames-squared")
    class FramesSquared(Motivation):
        def value(self, tracker, region):
            return float(tracker.n_frames(region) ** 2)

    try:
        assert MOTIVATIONS["test-frames-squared"] is FramesSquared
        assert FramesSquared.name == "test-frames-squared"
        t = ProgressTracker([0])
        for _ in range(3):
            t.before_update(0, *frame([1], [1]), Constant(0))
            t.after_update(0, Constant(0))
        assert t.motivation("test-frames-squared", 0) == 9.0
        assert t.motivation(FramesSquared(), 0) == 9.0
        with pytest.raises(ValueError, match="already registered"):

            @register_motivation("test-frames-squared")
            class Other(Motivation):
                pass
    finally:
        MOTIVATIONS.pop("test-frames-squared", None)
    assert set(MOTIVATIONS) >= {"progress", "error", "novelty", "uncertainty"}
    with pytest.raises(ConfigError, match="unknown intrinsic motivation"):
        get_motivation("boredom")


def _growing_errors(t, region, learner, n):
    """Learn ``n`` frames in ``region`` whose error grows (fewer salient cells found)."""
    X, y = frame([10, 20, 30, 40], [1, 1, 1, 1])
    for k in range(n):
        learner.cut = 5 + 10 * (k % 4)  # four, three, two, one of four found
        t.before_update(region, X, y, learner, frame_id=k)
        t.after_update(region, learner)


@pytest.mark.parametrize("mode", ["forward", "backward"])
def test_sign_of_a_negative_progress(mode):
    L = Threshold(cut=100)
    trackers = {
        sign: ProgressTracker([0], mode=mode, sign=sign)
        for sign in ("absolute", "signed", "clamped")
    }
    for t in trackers.values():
        _growing_errors(t, 0, L, 4)
    lp = trackers["signed"].lp(0)
    assert lp < 0  # the error grew
    assert all(t.lp(0) == lp for t in trackers.values())  # LP itself is always signed
    assert trackers["signed"].motivation("progress", 0) == lp
    assert trackers["absolute"].motivation("progress", 0) == -lp
    assert trackers["clamped"].motivation("progress", 0) == 0.0
    assert ProgressTracker([0]).sign == "absolute"
    # the R-MAX start is positive whatever the sign
    assert all(ProgressTracker([0], sign=s).progress(0) == 1e3 for s in trackers)


def test_rmax_counts_the_frames_learnt_in_the_region_in_backward_mode():
    # Regions a and b share a learner. b holds one frame; a is learnt many times. b's
    # error history grows with every update of the learner, but b stays in R-MAX until
    # three frames are learnt in b itself, as "less than three samples collected in
    # that region" says.
    t = ProgressTracker({"a": "L", "b": "L"}, mode="backward", random_state=0)
    L = Threshold(cut=25)
    X, y = frame([10, 20, 30, 40], [1, 1, 0, 0])
    t.before_update("b", X, y, L, frame_id=0)
    t.after_update("b", L)
    for k in range(6):
        t.before_update("a", X, y, L, frame_id=k)
        t.after_update("a", L)
    assert len(t.errors("b")) == 7  # re-measured after every update of L
    assert t.n_frames("b") == 1
    assert t.in_rmax("b") and t.lp("b") == t.rmax_lp
    assert not t.in_rmax("a") and t.lp("a") == pytest.approx(0.0)
    for k in (1, 2):
        assert t.in_rmax("b")
        t.before_update("b", X, y, L, frame_id=k)
        t.after_update("b", L)
    assert not t.in_rmax("b") and t.lp("b") == pytest.approx(0.0)
    # the authors' 2
    t2 = ProgressTracker([0], mode="forward", rmax_samples=2)
    for _ in range(2):
        assert t2.in_rmax(0)
        t2.before_update(0, X, y, L)
        t2.after_update(0, L)
    assert not t2.in_rmax(0)


# ------------------------------------------------------------------ config
def test_from_config():
    t = ProgressTracker.from_config(
        {"tau": 5, "history_size": 4, "rmax_samples": 2, "rmax_lp": 50, "variant": "paper"},
        [0, 0, 1],
        mode="forward",
        random_state=0,
    )
    assert (t.tau, t.history_size, t.rmax_samples, t.rmax_lp, t.mode) == (5, 4, 2, 50.0, "forward")
    assert t.regions == (0, 1, 2)
    assert ProgressTracker.from_config(None, [0]).mode == "backward"
    assert ProgressTracker.from_config({"mode": "forward"}, [0]).mode == "forward"
    assert ProgressTracker.from_config({"tau": None, "variant": "authors"}, [0]).tau == 15
    for d, key in (
        ({"window": 3}, "window"),
        ({"tau": 1}, "tau"),
        ({"tau": 2.5}, "tau"),
        ({"history_size": 0}, "history_size"),
        ({"rmax_samples": -1}, "rmax_samples"),
        ({"sign": "negative"}, "sign"),
        ({"rmax_lp": "big"}, "rmax_lp"),
        ({"variant": "mine"}, "variant"),
        ({"mode": "sideways"}, "mode"),
    ):
        with pytest.raises(ConfigError, match=rf"progress\.{key}"):
            ProgressTracker.from_config(d, [0])
    with pytest.raises(ValueError, match="tau"):
        ProgressTracker([0], tau=0)


# ------------------------------------------------------------ with the forest
def test_backward_tracking_of_the_online_forest():
    rng = np.random.default_rng(0)

    def batch(n=200):
        X = rng.integers(0, 256, size=(n, 4), dtype=np.uint8)
        y = (X[:, 0] > 170).astype(int)
        return X, y

    forest = OnlineRandomForest(n_estimators=10, trees_per_update=3, random_state=0)
    t = ProgressTracker([0, 0, 0], mode="backward", random_state=0)
    for i in range(12):
        X, y = batch()
        t.before_update(i % 3, X, y, forest)
        forest.partial_fit(X, y)
        measured = t.after_update(i % 3, forest)
        assert set(measured) == set(range(min(i + 1, 3)))
    assert [len(t.errors(r)) for r in range(3)] == [12, 11, 10]
    assert all(t.errors(r)[-1] < 0.2 for r in range(3))
    assert all(0 <= t.uncertainty(r) <= 1 for r in range(3))
