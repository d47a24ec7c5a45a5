"""The online random forest: estimator contract, update rules, buffer, determinism."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from rliac.errors import ConfigError
from rliac.explore.learner import HistTree, OnlineRandomForest

D = 6


def make_batch(rng: np.random.Generator, n: int = 300, d: int = D):
    """Separable-ish problem on uint8 features: salient iff x0 + x1 > 255."""
    X = rng.integers(0, 256, size=(n, d), dtype=np.uint8)
    y = (X[:, 0].astype(int) + X[:, 1] > 255).astype(np.int64)
    return X, y


@pytest.fixture
def rng():
    return np.random.default_rng(123)


def small_forest(**kw) -> OnlineRandomForest:
    params = dict(n_estimators=8, trees_per_update=3, max_depth=6, random_state=0)
    params.update(kw)
    return OnlineRandomForest(**params)


# ----------------------------------------------------------------- contract
def test_defaults_follow_the_paper():
    f = OnlineRandomForest()
    assert f.n_estimators == 30 and f.max_depth == 10 and f.max_features is None
    assert f.one_class_start == "wait"
    assert f.min_samples_split == 10 and f.trees_per_update == 4 and f.subsample == 0.8
    assert f.buffer_size is None and f.tree == "hist"


def test_clone_and_get_params_round_trip(rng):
    f = small_forest(tree="extra", buffer_size=500, subsample=0.5)
    params = f.get_params()
    assert OnlineRandomForest(**params).get_params() == params
    c = clone(f)
    assert c.get_params() == params and c is not f
    f.partial_fit(*make_batch(rng))
    c2 = clone(f)
    assert not hasattr(c2, "estimators_")
    c2.set_params(n_estimators=5)
    assert c2.n_estimators == 5 and f.n_estimators == 8


def test_estimator_contract_without_sklearn_base_classes(rng):
    from sklearn.base import BaseEstimator, is_classifier
    from sklearn.model_selection import cross_val_score

    f = small_forest(tree="hist")
    assert not isinstance(f, BaseEstimator)  # importing the learner must not need sklearn.base
    assert is_classifier(f)
    assert repr(OnlineRandomForest()) == "OnlineRandomForest()"
    changed = "n_estimators=8, max_depth=6, trees_per_update=3, random_state=0"
    assert repr(f) == f"OnlineRandomForest({changed})"
    with pytest.raises(ValueError, match="Invalid parameter 'n_trees'"):
        f.set_params(n_trees=3)
    X, y = make_batch(rng, n=400)
    f.fit(X[:300], y[:300])
    expected = np.mean(f.predict(X[300:]) == y[300:])
    assert f.score(X[300:], y[300:]) == pytest.approx(expected)
    assert 0.5 < expected <= 1.0
    scores = cross_val_score(small_forest(), X, y, cv=3)
    assert scores.shape == (3,) and np.all(scores > 0.5)


def test_a_simulation_job_does_not_import_sklearn():
    # every exploration run is a process of its own: scikit-learn (and the scipy.stats it
    # pulls in) would cost each one 1.5-2.4 s of CPU for nothing
    import subprocess
    import sys

    code = (
        "import sys, rliac.explore.jobs, rliac.explore.progress, rliac.explore.learner\n"
        "print(sorted(m for m in sys.modules\n"
        "             if m == 'sklearn' or m.startswith(('sklearn.', 'scipy.stats'))))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_not_fitted_raises():
    f = small_forest()
    X = np.zeros((3, D), np.uint8)
    for method in (f.predict_proba, f.predict, f.saliency):
        with pytest.raises(NotFittedError):
            method(X)


# ------------------------------------------------------------- update rules
@pytest.mark.parametrize("tree", ["hist", "extra"])
def test_first_update_trains_all_trees(rng, tree):
    f = small_forest(tree=tree).partial_fit(*make_batch(rng))
    assert len(f.estimators_) == 8 and all(t is not None for t in f.estimators_)
    assert np.array_equal(f.last_updated_, np.arange(8))
    assert f.n_updates_ == 1
    assert len({id(t) for t in f.estimators_}) == 8
    assert list(f.classes_) == [0, 1] and f.n_features_in_ == D


@pytest.mark.parametrize("tree", ["hist", "random"])
def test_later_updates_retrain_exactly_trees_per_update(rng, tree):
    f = small_forest(tree=tree).partial_fit(*make_batch(rng))
    for _ in range(4):
        before = list(f.estimators_)
        f.partial_fit(*make_batch(rng, 50))
        changed = [
            k for k, (a, b) in enumerate(zip(before, f.estimators_, strict=True)) if a is not b
        ]
        assert len(changed) == 3
        assert changed == sorted(f.last_updated_.tolist())
    assert f.n_updates_ == 5


def test_each_tree_sees_the_subsample_fraction(rng):
    f = small_forest(tree="extra", subsample=0.5).partial_fit(*make_batch(rng, 300))
    assert all(t.tree_.n_node_samples[0] == 150 for t in f.estimators_)
    f.partial_fit(*make_batch(rng, 101))  # buffer 401 -> round(200.5) = 200
    for k in f.last_updated_:
        assert f.estimators_[k].tree_.n_node_samples[0] == round(0.5 * 401)
    g = small_forest(tree="extra", subsample=1.0).partial_fit(*make_batch(rng, 77))
    assert all(t.tree_.n_node_samples[0] == 77 for t in g.estimators_)


def test_subsamples_differ_between_trees(rng):
    f = small_forest(tree="random", subsample=0.5, max_depth=2).partial_fit(*make_batch(rng, 400))
    roots = {
        (t.tree_.feature[0], t.tree_.threshold[0], t.tree_.value[0, 0, 1]) for t in f.estimators_
    }
    assert len(roots) > 1


def test_buffer_keeps_every_sample_by_default(rng):
    f = small_forest()
    batches = [make_batch(rng, n) for n in (300, 200, 100)]
    for X, y in batches:
        f.partial_fit(X, y)
    assert f.n_buffer_ == 600 and f.n_samples_seen_ == 600
    assert np.array_equal(f.buffer_X_, np.concatenate([X for X, _ in batches]))
    assert np.array_equal(f.buffer_y_, np.concatenate([y for _, y in batches]))


def test_reservoir_caps_the_buffer_with_algorithm_r(rng):
    cap = 250
    f = small_forest(buffer_size=cap)
    X0, y0 = make_batch(rng, 200)
    f.partial_fit(X0, y0)
    assert f.n_buffer_ == 200
    seen_X = [X0]
    expected = X0.copy()
    for n in (120, 300, 50):
        X, y = make_batch(rng, n)
        # Replay algorithm R sequentially with the same draws.
        g = copy.deepcopy(f.random_state_)
        start = f.n_samples_seen_
        n_direct = max(0, min(n, cap - len(expected)))
        expected = np.concatenate([expected, X[:n_direct]])
        k = start + np.arange(n_direct, n)
        if k.size:
            j = g.integers(0, k + 1)
            for src, slot in zip(range(n_direct, n), j, strict=True):
                if slot < cap:
                    expected[slot] = X[src]
        f.partial_fit(X, y)
        seen_X.append(X)
        assert f.n_buffer_ == min(cap, f.n_samples_seen_)
        assert np.array_equal(f.buffer_X_, expected)
    assert f.n_buffer_ == cap and f.n_samples_seen_ == 670
    # The buffer holds samples of every batch (a uniform sample of all seen).
    rows = {r.tobytes(): b for b, Xb in enumerate(seen_X) for r in Xb}
    assert {rows[r.tobytes()] for r in f.buffer_X_} == {0, 1, 2, 3}
    # Labels travel with their samples.
    assert np.array_equal(
        f.buffer_y_, (f.buffer_X_[:, 0].astype(int) + f.buffer_X_[:, 1] > 255).astype(np.int8)
    )


@pytest.mark.parametrize("label", [0, 1])
def test_one_class_start_waits_for_both_classes(rng, label):
    X, y = make_batch(rng, 100)
    f = small_forest().partial_fit(X, np.full(100, label))
    assert f.waiting_ and not hasattr(f, "estimators_") and f.n_buffer_ == 100
    assert len(f.last_updated_) == 0
    p = f.predict_proba(make_batch(rng, 20)[0])
    assert p.shape == (20, 2) and np.all(p[:, 1] == 0.0)  # "not salient" until then
    f.partial_fit(X[:10], np.full(10, label))  # still one class: still waiting
    assert f.waiting_ and f.n_buffer_ == 110
    f.partial_fit(X, y)  # both classes now: every tree is trained on the whole buffer
    assert not f.waiting_ and len(f.estimators_) == f.n_estimators
    assert list(f.last_updated_) == list(range(f.n_estimators)) and f.n_updates_ == 1
    assert f.n_buffer_ == 210
    # the same as a forest that saw both classes at once, from the same samples
    g = small_forest().partial_fit(
        np.concatenate([X, X[:10], X]), np.concatenate([np.full(110, label), y])
    )
    Xt = make_batch(rng, 200)[0]
    assert np.array_equal(f.predict_proba(Xt), g.predict_proba(Xt))


@pytest.mark.parametrize("label", [0, 1])
def test_one_class_data_predicts_that_class(rng, label):
    X, _ = make_batch(rng, 100)
    f = small_forest(one_class_start="train").partial_fit(X, np.full(100, label))
    p = f.predict_proba(make_batch(rng, 20)[0])
    assert p.shape == (20, 2) and p.dtype == np.float64
    assert np.all(p[:, 1] == label) and np.all(p[:, 0] == 1 - label)
    assert list(f.classes_) == [0, 1]
    f.partial_fit(*make_batch(rng, 300))  # a later mixed update still works
    assert f.predict(X).shape == (100,)


@pytest.mark.parametrize("tree", ["hist", "extra", "random"])
def test_learns_a_separable_problem(rng, tree):
    f = OnlineRandomForest(tree=tree, random_state=1)
    for _ in range(5):
        f.partial_fit(*make_batch(rng, 400))
    X, y = make_batch(rng, 2000)
    assert (f.predict(X) == y).mean() > 0.9
    s = f.predict_proba(X)[:, 1]
    assert np.all(np.isin(s * 30, np.arange(31)))  # fractions of 30 votes
    assert np.array_equal(f.predict(X), (s >= 0.5).astype(int))


@pytest.mark.parametrize("tree", ["extra", "random"])
def test_votes_match_the_sklearn_trees(rng, tree):
    f = small_forest(tree=tree, max_depth=None).partial_fit(*make_batch(rng, 500))
    X = np.concatenate([make_batch(rng, 500)[0], f.buffer_X_[:100].astype(np.uint8)])
    expected = np.mean([t.predict(X.astype(np.float32)) for t in f.estimators_], axis=0)
    assert np.array_equal(f.saliency(X), expected)
    Xf = rng.normal(128, 60, size=(300, D)).astype(np.float32)
    expected = np.mean([t.predict(Xf) for t in f.estimators_], axis=0)
    assert np.array_equal(f.saliency(Xf), expected)


def test_hist_trees_respect_depth_and_layout(rng):
    f = small_forest(max_depth=4).partial_fit(*make_batch(rng, 500))
    for t in f.estimators_:
        assert isinstance(t, HistTree)
        assert 1 <= t.depth <= 4
        inner = ~t.is_leaf
        assert np.array_equal(t.children[inner, 1], t.children[inner, 0] + 1)
        assert np.all(t.threshold[t.is_leaf] == 255)


def test_hist_bins_float_features(rng):
    X, y = make_batch(rng, 600)
    Xf = X.astype(np.float32) / 255.0
    f = small_forest().partial_fit(Xf, y)
    assert f.bin_edges_ is not None and len(f.bin_edges_) == D
    Xt, yt = make_batch(rng, 1000)
    assert (f.predict(Xt.astype(np.float32) / 255.0) == yt).mean() > 0.85
    # Integer-valued floats on a forest fitted on uint8 are the same samples.
    g = small_forest().partial_fit(X, y)
    assert g.bin_edges_ is None
    assert np.array_equal(g.saliency(Xt), g.saliency(Xt.astype(np.float64)))
    with pytest.raises(ValueError, match="0..255"):
        g.predict(Xt.astype(np.float64) + 0.5)


# ------------------------------------------------------------ determinism
@pytest.mark.parametrize("tree", ["hist", "extra"])
def test_same_seed_same_predictions(tree):
    def run(seed):
        r = np.random.default_rng(7)
        f = small_forest(tree=tree, random_state=seed, buffer_size=700)
        for _ in range(4):
            f.partial_fit(*make_batch(r, 250))
        return f.predict_proba(make_batch(np.random.default_rng(8), 500)[0])

    assert np.array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


def test_fit_restarts_from_scratch(rng):
    X, y = make_batch(rng, 300)
    f = small_forest()
    f.partial_fit(*make_batch(rng, 300))
    f.fit(X, y)
    assert f.n_updates_ == 1 and f.n_buffer_ == 300
    assert np.array_equal(f.predict_proba(X), small_forest().fit(X, y).predict_proba(X))


def test_vote_cache_does_not_change_results(rng):
    X_eval = make_batch(rng, 400)[0]
    cached, plain = small_forest(), small_forest(vote_cache=0)
    for _ in range(5):
        batch = make_batch(rng, 200)
        cached.partial_fit(*batch)
        plain.partial_fit(*batch)
        assert np.array_equal(cached.predict_proba(X_eval), plain.predict_proba(X_eval))
        assert np.array_equal(cached.predict_proba(X_eval), plain.predict_proba(X_eval))
    X_eval[:10] = 255 - X_eval[:10]  # same array object, new content
    assert np.array_equal(cached.predict_proba(X_eval), plain.predict_proba(X_eval))
    assert len(cached._vote_cache_) <= cached.vote_cache


def test_pickle_round_trip(rng):
    f = small_forest().partial_fit(*make_batch(rng))
    X = make_batch(rng, 50)[0]
    g = pickle.loads(pickle.dumps(f))
    assert np.array_equal(g.predict_proba(X), f.predict_proba(X))


# ------------------------------------------------------------ bad input
def test_bad_shapes_and_labels_raise_value_error(rng):
    f = small_forest()
    X, y = make_batch(rng, 50)
    with pytest.raises(ValueError):
        f.partial_fit(X[:, 0], y)  # 1-D X
    with pytest.raises(ValueError):
        f.partial_fit(X, y[:, None])  # 2-D y
    with pytest.raises(ValueError):
        f.partial_fit(X, y[:-1])  # lengths differ
    with pytest.raises(ValueError):
        f.partial_fit(X[:0], y[:0])  # empty
    with pytest.raises(ValueError, match="0 or 1"):
        f.partial_fit(X, y * 2)
    with pytest.raises(ValueError, match="classes"):
        f.partial_fit(X, y, classes=[0, 1, 2])
    f.partial_fit(X, y, classes=[0, 1])
    with pytest.raises(ValueError):
        f.partial_fit(X[:, :-1], y)  # changed number of features
    with pytest.raises(ValueError, match="features"):
        f.predict(X[:, :-1])
    with pytest.raises(ValueError):
        f.predict(X[0])
    bad = X.astype(np.float64)
    bad[0, 0] = np.nan
    with pytest.raises(ValueError):
        f.predict(bad)
    assert f.predict_proba(X[:0]).shape == (0, 2)


def test_bad_parameters_raise_at_fit(rng):
    X, y = make_batch(rng, 50)
    for params in (
        {"n_estimators": 0},
        {"trees_per_update": 40},
        {"subsample": 0.0},
        {"tree": "forest"},
        {"buffer_size": 0},
        {"min_samples_split": 1},
    ):
        with pytest.raises(ValueError):
            OnlineRandomForest(**params).partial_fit(X, y)


# ----------------------------------------------------------------- config
def test_from_config():
    f = OnlineRandomForest.from_config({"n_estimators": 12, "tree": "extra"}, random_state=5)
    assert f.n_estimators == 12 and f.tree == "extra" and f.random_state == 5
    assert OnlineRandomForest.from_config(None).get_params() == OnlineRandomForest().get_params()
    with pytest.raises(ConfigError, match=r"learner\.n_trees"):
        OnlineRandomForest.from_config({"n_trees": 3})
    with pytest.raises(ConfigError, match=r"learner\.subsample"):
        OnlineRandomForest.from_config({"subsample": 1.5})
    with pytest.raises(ConfigError, match=r"learner\.tree"):
        OnlineRandomForest.from_config({"tree": "boosted"})
    with pytest.raises(ConfigError, match=r"learner\.max_depth"):
        OnlineRandomForest.from_config({"max_depth": True})
    with pytest.raises(ConfigError, match=r"learner\.trees_per_update"):
        OnlineRandomForest.from_config({"n_estimators": 3, "trees_per_update": 4})
    with pytest.raises(ConfigError, match="learner"):
        OnlineRandomForest.from_config([1, 2])


@pytest.mark.parametrize("max_depth", [10, 3, -1])
def test_all_features_kernel_grows_the_reference_tree(rng, max_depth):
    """The fast kernel used when every feature is a candidate (the default) grows the
    same trees as the general kernel with max_features = d, ties included."""
    from rliac.explore.learner import _build_hist_tree, _build_hist_tree_all

    X = rng.integers(0, 256, (3000, 12), dtype=np.uint8)
    X[:, 3] = X[:, 3] // 64  # coarse features: many ties between thresholds
    X[:, 7] = 5  # a constant feature
    y = ((X[:, 0].astype(int) + 40 * X[:, 3] + rng.integers(0, 60, 3000)) > 250).astype(np.int8)
    idx = np.sort(rng.choice(3000, 2400, replace=False)).astype(np.int64)
    for seed in range(8):
        ones = np.ones(len(X), np.int32)
        a = _build_hist_tree(X, y, ones, idx.copy(), max_depth, X.shape[1], 10, seed)
        b = _build_hist_tree_all(X, y, ones, idx.copy(), max_depth, 10, seed)
        assert a[4] == b[4] and len(a[0]) > 5
        for u, v in zip(a[:4], b[:4], strict=True):
            np.testing.assert_array_equal(u, v)


@pytest.mark.parametrize("max_depth", [10, -1])
def test_weighted_kernel_on_distinct_rows_grows_the_tree_of_the_repeated_rows(rng, max_depth):
    """A buffer that holds the same rows many times (a frame learnt again and again):
    the tree grown on its distinct rows, each weighted by how often it was drawn, is
    the tree the general kernel grows on the drawn rows themselves."""
    from rliac.explore.learner import _build_hist_tree, _build_hist_tree_all

    base = rng.integers(0, 256, (300, 9), dtype=np.uint8)
    base[:, 2] //= 32
    y_base = (base[:, 0].astype(int) + 30 * base[:, 2] + rng.integers(0, 80, 300)) > 260
    y_base = y_base.astype(np.int8)
    rows = rng.integers(0, 300, 4000)  # the buffer: rows drawn with repetitions
    X, y = base[rows], y_base[rows]
    for seed in range(6):
        idx = np.sort(rng.choice(len(X), 3200, replace=False)).astype(np.int64)
        w = np.bincount(rows[idx], minlength=300).astype(np.int32)
        assert w.max() > 5  # really repeated
        ones = np.ones(len(X), np.int32)
        a = _build_hist_tree(X, y, ones, idx.copy(), max_depth, X.shape[1], 10, seed)
        b = _build_hist_tree_all(base, y_base, w, np.flatnonzero(w), max_depth, 10, seed)
        assert a[4] == b[4] and len(a[0]) > 5
        for u, v in zip(a[:4], b[:4], strict=True):
            np.testing.assert_array_equal(u, v)


def test_forest_fed_a_frame_twice_keeps_the_distinct_rows_once(rng):
    """The forest's distinct-row table: a batch given twice adds no row, and every
    buffered row maps to its own features and label."""
    X, y = make_batch(rng, 400)
    f = OnlineRandomForest(n_estimators=6, trees_per_update=2, random_state=0)
    f.partial_fit(X, y)
    n1 = f._distinct_.n
    f.partial_fit(X, y)
    assert f._distinct_.n == n1 and f.n_buffer_ == 800
    u = f._buf_u_[: f.n_buffer_]
    np.testing.assert_array_equal(f._distinct_.X[u], f.buffer_X_)
    np.testing.assert_array_equal(f._distinct_.y[u], f.buffer_y_)


def _random_weighted_case(rng: np.random.Generator):
    """A random distinct-row table for the weighted kernel: value ranges from two
    levels to all 256 (ties between thresholds, constant features, rows that repeat
    the same features with either label), weights from 0 to 6."""
    n = int(rng.choice([1, 2, 5, 20, 70, 200, 600]))
    d = int(rng.integers(1, 8))
    levels = rng.choice([2, 4, 17, 256], size=d)
    X = np.stack([rng.integers(0, lv, n) * (255 // max(lv - 1, 1)) for lv in levels], axis=1)
    X = X.astype(np.uint8)
    if n > 4 and rng.random() < 0.5:
        X[rng.integers(0, n, n // 3)] = X[0]  # the same features on several rows
    if rng.random() < 0.3:
        X[:, int(rng.integers(d))] = int(rng.integers(256))  # a constant feature
    score = X[:, 0].astype(float) + rng.normal(0, 60, n)
    y = (score > np.quantile(score, rng.uniform(0.1, 0.9))).astype(np.int8)
    w = rng.integers(1, 7, n).astype(np.int32)
    if rng.random() < 0.3:
        w[rng.random(n) < 0.3] = 0  # rows of idx that count for nothing
        w[0] = max(w[0], 1)
    return X, y, w


def test_weighted_kernel_grows_the_reference_tree_on_random_inputs():
    """Every path of the weighted kernel (row-by-row scan of small nodes, histograms,
    subtractions, a root histogram given by the caller) grows the tree the general
    kernel grows on the rows repeated by their weights, on many random tables."""
    from rliac.explore.learner import (
        _build_hist_tree,
        _build_hist_tree_all,
        _fill_hist,
        _grow_weighted,
        _hist_space,
    )

    rng = np.random.default_rng(2024)
    n_nodes = []
    for case in range(160):
        X, y, w = _random_weighted_case(rng)
        n, d = X.shape
        idx = np.arange(n, dtype=np.int64)
        max_depth = int(rng.choice([1, 2, 4, 10, -1]))
        mss = int(rng.choice([2, 3, 10, 40]))
        seed = int(rng.integers(2**31 - 1))
        ones = np.ones(n, np.int32)
        ref = _build_hist_tree(X, y, ones, np.repeat(idx, w), max_depth, d, mss, seed)
        n_nodes.append(len(ref[0]))
        for small_rows in (0, 1, 8, 64, n):
            got = _build_hist_tree_all(X, y, w, idx.copy(), max_depth, mss, seed, small_rows)
            assert got[4] == ref[4], (case, small_rows)
            for u, v in zip(ref[:4], got[:4], strict=True):
                np.testing.assert_array_equal(u, v, err_msg=f"case {case}, {small_rows}")
        hist = _hist_space(d, max_depth)
        _fill_hist(X, y, w, idx, 0, n, hist[0])
        short = np.zeros(1)  # a reciprocal table too short: the kernel makes its own
        got = _grow_weighted(X, y, w, idx.copy(), max_depth, mss, seed, hist, True, 8, short)
        for u, v in zip(ref[:4], got[:4], strict=True):
            np.testing.assert_array_equal(u, v, err_msg=f"case {case}, root given")
        # a few random candidates per node: the weighted rows against their copies
        k = int(rng.integers(1, d + 1))
        sampled = _build_hist_tree(X, y, ones, np.repeat(idx, w), max_depth, k, mss, seed)
        got = _build_hist_tree(X, y, w, idx[::-1].copy(), max_depth, k, mss, seed)
        assert got[4] == sampled[4], case
        for u, v in zip(sampled[:4], got[:4], strict=True):
            np.testing.assert_array_equal(u, v, err_msg=f"case {case}, {k} candidates")
    assert max(n_nodes) > 60 and min(n_nodes) == 1  # deep trees and single leaves


def test_root_histogram_of_the_buffer_minus_the_left_out_rows():
    """The root histogram the forest gives the kernel (the buffer's minus the left-out
    rows') is the one counted from the drawn rows."""
    from rliac.explore.learner import _fill_hist, _hist_add, _hist_add_weighted

    rng = np.random.default_rng(5)
    X = rng.integers(0, 256, (500, 7), dtype=np.uint8)
    y = (rng.random(500) < 0.4).astype(np.int8)
    ids = rng.integers(0, 500, 3000).astype(np.int32)  # a buffer of repeated rows
    buffer = np.zeros((7, 256), np.int64)
    _hist_add(X, y, ids, 1, buffer)
    count = np.bincount(ids, minlength=500)
    left_out = np.bincount(ids[rng.choice(3000, 600, replace=False)], minlength=500)
    w = (count - left_out).astype(np.int32)
    root = buffer.copy()
    _hist_add_weighted(X, y, np.flatnonzero(left_out), left_out, -1, root)
    expected = np.empty_like(root)
    _fill_hist(X, y, w, np.flatnonzero(w), 0, int(np.count_nonzero(w)), expected)
    np.testing.assert_array_equal(root, expected)
    n_f0 = np.bincount(X[:, 0], weights=w, minlength=256)
    np.testing.assert_array_equal(expected[0] & 0xFFFFFFFF, n_f0)
    np.testing.assert_array_equal(
        expected[0] >> 32, np.bincount(X[:, 0], weights=w * y, minlength=256)
    )


@pytest.mark.parametrize("buffer_size", [None, 700])
def test_distinct_rows_count_the_buffer_and_its_histogram(rng, buffer_size):
    """The distinct-row table's counts and packed histogram follow the buffer through
    appends, repeated frames and reservoir replacements."""
    f = OnlineRandomForest(
        n_estimators=4, trees_per_update=2, buffer_size=buffer_size, random_state=0
    )
    frames = [make_batch(rng, 150) for _ in range(4)]
    for step in range(10):
        f.partial_fit(*frames[step % 3 if step < 6 else 3])
        dist = f._distinct_
        u = f._buf_u_[: f.n_buffer_]
        np.testing.assert_array_equal(dist.count, np.bincount(u, minlength=dist.n))
        Xb, yb = f.buffer_X_, f.buffer_y_
        for j in range(D):
            n_j = np.bincount(Xb[:, j], minlength=256)
            s_j = np.bincount(Xb[yb == 1, j], minlength=256)
            np.testing.assert_array_equal(dist.hist[j], n_j + (s_j << 32))
    assert f.n_samples_seen_ == 1500 and f.n_buffer_ == (buffer_size or 1500)


@pytest.mark.parametrize("max_features", [None, 3])
@pytest.mark.parametrize("subsample", [1.0, 0.8, 0.3])
def test_forest_trees_are_the_reference_trees_of_their_draws(rng, subsample, max_features):
    """Replaying the forest's draws: every tree is the one the general kernel grows on
    the buffer samples drawn for it, each sample once (repeated frames, trees grown on
    distinct rows with weights, root histograms from the buffer, small nodes scanned row
    by row: none of it changes a tree), with every feature or 3 random ones per node."""
    import copy as copy_module

    from rliac.explore.learner import _SEED_HIGH, _build_hist_tree

    f = OnlineRandomForest(
        n_estimators=6,
        trees_per_update=2,
        subsample=subsample,
        max_depth=8,
        max_features=max_features,
        random_state=3,
    )
    frames = [make_batch(rng, 120) for _ in range(3)]
    candidates = D if max_features is None else max_features
    for step in range(7):
        g = copy_module.deepcopy(getattr(f, "random_state_", None))
        f.partial_fit(*frames[step % 3])
        if g is None:
            g = np.random.default_rng(3)
            chosen = np.arange(6)
        else:
            chosen = np.sort(g.choice(6, 2, replace=False))
        np.testing.assert_array_equal(f.last_updated_, chosen)
        n = f.n_buffer_
        m = min(n, max(1, int(round(subsample * n))))
        for k in chosen:
            seed = int(g.integers(_SEED_HIGH))
            if m == n:
                idx = np.arange(n)
            elif 2 * m < n:
                idx = np.sort(g.choice(n, m, replace=False))
            else:
                keep = np.ones(n, dtype=bool)
                keep[g.choice(n, n - m, replace=False, shuffle=False)] = False
                idx = np.flatnonzero(keep)
            ones = np.ones(n, np.int32)
            ref = _build_hist_tree(
                f.buffer_X_, f.buffer_y_, ones, idx.astype(np.int64), 8, candidates, 10, seed
            )
            tree = f.estimators_[k]
            assert tree.depth == ref[4]
            for u, v in zip(
                ref[:4], (tree.children, tree.feature, tree.threshold, tree.salient), strict=True
            ):
                np.testing.assert_array_equal(u, v)


def test_vote_cache_compares_the_whole_content(rng):
    """Two sample sets that agree on every byte of the cache key but one: each gets its
    own votes, and the cache's byte count is that of its entries."""
    from rliac.explore.learner import _entry_bytes

    train = make_batch(rng, 2000)
    cached = small_forest(max_depth=None).partial_fit(*train)
    plain = small_forest(max_depth=None, vote_cache=0).partial_fit(*train)
    a = make_batch(rng, 2000)[0]
    b = a.copy()
    b.reshape(-1)[1] ^= 0xFF  # the key samples every few bytes from the first
    for X in (a, b, a, b):
        np.testing.assert_array_equal(cached.tree_votes(X), plain.tree_votes(X))
    assert len(cached._vote_cache_) == 1  # one key: each replaced the other
    batch = make_batch(rng, 300)
    cached.partial_fit(*batch)
    plain.partial_fit(*batch)
    for X in (b, a, a[:1000], a):
        np.testing.assert_array_equal(cached.tree_votes(X), plain.tree_votes(X))
    assert len(cached._vote_cache_) == 2
    assert cached._cache_bytes_ == sum(_entry_bytes(e) for e in cached._vote_cache_.values())


def test_hist_votes_are_those_of_a_walk_of_the_trees(rng):
    """The compiled vote (packed nodes, cached per-tree votes and their running sum)
    counts the trees whose leaf, reached by following ``children`` from the root, is
    salient."""
    f = small_forest(max_depth=None, n_estimators=7).partial_fit(*make_batch(rng, 800))
    X = np.concatenate([make_batch(rng, 300)[0], f.buffer_X_[:50]])
    for _ in range(3):
        expected = np.zeros(len(X), np.int64)
        for tree in f.estimators_:
            node = np.zeros(len(X), np.int64)
            for _ in range(tree.depth):
                right = X[np.arange(len(X)), tree.feature[node]] > tree.threshold[node]
                node = tree.children[node, right.astype(np.int64)]
            expected += tree.salient[node]
        assert max(t.depth for t in f.estimators_) > 6
        np.testing.assert_array_equal(f.tree_votes(X), expected)
        f.partial_fit(*make_batch(rng, 200))
