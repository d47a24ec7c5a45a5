"""The online saliency classifier: a random forest retrained a few trees at a time.

Section II of the paper learns saliency with "a modified version of a Random Forest,
adapted to be re-trained online": every pixel labelled salient or not salient by the
depth segmentation gives one sample (its colour-feature vector, 39 values in the
paper's setup, and its label), and the forest maps a feature vector to a saliency
score in [0, 1].  :class:`OnlineRandomForest` follows the authors' implementation:

* every sample ever given to :meth:`OnlineRandomForest.partial_fit` is kept in a
  sample buffer (optionally capped with reservoir sampling, see ``buffer_size``); a
  frame learnt again adds its samples again (the buffer weighs it twice).  A ``"hist"``
  tree (with any ``max_features``) is grown on the distinct rows of its draw, each
  weighted by how often it was drawn, which gives the tree of the rows themselves
  (every split depends only on class counts) at the cost of the distinct rows: a robot
  that learns the same frames over and over grows its trees on a tenth of its buffer;
* the **first** update trains all ``n_estimators`` trees, each on its own random
  ``subsample`` fraction of the buffer drawn without replacement (as the authors'
  code does; not a bootstrap).  As in the authors' code, the first update waits
  for a buffer holding both classes (``one_class_start="wait"``): until then the
  samples are buffered, no tree is trained and the forest predicts "not salient"
  everywhere (``"train"`` trains the trees on one class at once instead: 30 constant
  trees that the next updates replace 4 at a time);
* every **later** update retrains ``trees_per_update`` randomly chosen trees (4 of 30
  in the paper's setup), each on a fresh random ``subsample`` fraction (80 %) of the
  whole buffer; the other trees are left untouched;
* the saliency of a sample is the fraction of trees voting "salient"
  (``predict_proba(X)[:, 1]``), as in the authors' code, not the mean of the leaves'
  class frequencies.  A tree votes for the majority class of its leaf (class 0 on a
  tie, scikit-learn's rule).

Three kinds of trees are available (``tree``); all use ``max_depth``,
``max_features`` candidate features per node and ``min_samples_split``.  The default
``max_features=None`` searches all features at every split, as the authors' forest
does: it is built from plain OpenCV decision trees, which ignore the "4 active
variables" of its forest parameters, so its trees differ only by their random
subsample (bagging).  ``max_features=4`` is the classical random-forest reading of
that setting.

``"hist"``    (default) a random forest tree grown on 256-level features: at every
              node, the best Gini split of each candidate feature over all 255
              thresholds of a 256-bin histogram (compiled with numba).  On the uint8
              colour features of the cache this is the same split search as
              ``"random"`` (every threshold between two observed values) with the
              same accuracy, only faster: about 5 ms per tree on 16 000 samples
              against about 50 ms for ``"random"`` and 10 ms for ``"extra"``.  It is
              the default because one learning step (one update plus the backward
              evaluation of 6 regions, :mod:`rliac.explore.progress`) then takes
              about 30 ms, inside the 50 ms budget of the simulation, which neither
              scikit-learn tree kind meets (``benchmarks/bench_learn_step.py``).
              Features that are not uint8 are binned per feature at the first update
              (``bin_edges_``: up to 255 edges, midpoints between distinct values or
              quantiles of the first batch).
``"random"``  :class:`sklearn.tree.DecisionTreeClassifier`: the best threshold of
              each candidate feature on the raw values, a classical random forest
              (what the authors' forest does).
``"extra"``   :class:`sklearn.tree.ExtraTreeClassifier`: one random threshold per
              candidate feature (extremely randomised trees), about 5 times faster
              than ``"random"`` to train but clearly less accurate with 4 candidate
              features (in the benchmark its held-out error is several times that of
              ``"hist"`` and ``"random"``).

Prediction walks all trees in compiled code, level by level over the samples (about
3 ms for 30 trees x 4000 samples); for scikit-learn trees it gives exactly the votes of
the trees' own ``predict``.  The per-tree votes on recently seen sample sets are
cached (``vote_cache``: keyed by the shape and about 2 kB of evenly spaced bytes, used
only if the whole content is the same, which a comparison with a stored copy checks
at memory speed), with their sum, so predicting again on the same frames after an
update, as the backward evaluation does for every region, only walks the
``trees_per_update`` retrained trees.

The class follows scikit-learn's estimator contract (parameters stored unchanged by
``__init__``, fitted attributes ending in ``_``, a ``random_state``, ``get_params`` /
``set_params``, classifier tags), so :func:`sklearn.base.clone`,
:func:`sklearn.base.is_classifier` and scikit-learn's model selection work with it.  It
does so without deriving from scikit-learn's base classes: importing scikit-learn costs a
process 1.5-2.4 s of CPU (``sklearn.base`` imports ``scipy.stats``), and every
exploration run of the workflow is a process of its own that needs none of it.
scikit-learn is imported only where it is used: the ``"random"`` and ``"extra"`` trees,
:class:`~sklearn.exceptions.NotFittedError` when it is raised, :meth:`score`, the tags.
All randomness (subsamples, the choice of retrained trees, the reservoir, every tree's
own seed) comes from one :class:`numpy.random.Generator` built from ``random_state`` at the
first update: the same data in the same order with the same integer ``random_state``
gives identical predictions.
"""

from __future__ import annotations

import inspect
import threading
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from rliac.errors import ConfigError
from rliac.explore._random import splitmix64 as _splitmix64

TREE_KINDS = ("hist", "random", "extra")
ONE_CLASS_STARTS = ("wait", "train")
"""Values of ``tree``."""


def _sklearn_tree(kind: str) -> type:
    """The scikit-learn tree class of ``tree=kind`` (``"random"`` or ``"extra"``)."""
    from sklearn.tree import DecisionTreeClassifier, ExtraTreeClassifier

    return {"random": DecisionTreeClassifier, "extra": ExtraTreeClassifier}[kind]


def __getattr__(name: str) -> Any:
    # ``NotFittedError`` is scikit-learn's, imported when asked for (PEP 562)
    if name == "NotFittedError":
        from sklearn.exceptions import NotFittedError

        return NotFittedError
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def is_not_fitted_error(exc: BaseException) -> bool:
    """Whether ``exc`` is scikit-learn's :class:`~sklearn.exceptions.NotFittedError`,
    without importing scikit-learn (if it is not imported, no such error exists)."""
    import sys

    module = sys.modules.get("sklearn.exceptions")
    return module is not None and isinstance(exc, module.NotFittedError)


CLASSES = np.array([0, 1])
"""Labels of the two classes: 0 = not salient, 1 = salient."""

_SEED_HIGH = 2**31 - 1
_CACHE_MAX_BYTES = 2**28
_KEY_BYTES = 2048
"""About this many bytes of a sample set, evenly spaced, key the vote cache (an entry is
used only if the whole content is the same)."""


# --------------------------------------------------------------------- kernels
@numba.njit(cache=True, nogil=True)
def _reciprocals(n):
    """``inv[k] = 1 / k`` for ``k = 1..n`` (``inv[0] = 0``): the Gini scan multiplies."""
    inv = np.zeros(n + 1)
    for k in range(1, n + 1):
        inv[k] = 1.0 / k
    return inv


@numba.njit(cache=True, nogil=True)
def _build_hist_tree(Xb, y, w, idx, max_depth, max_features, min_samples_split, seed):
    """Grow one tree on binned features (uint8) with best Gini splits.

    ``idx`` (int64, the training rows) is reordered in place; row ``s`` counts ``w[s]``
    times (int), so that a tree grown on distinct rows weighted by their copies is the
    tree grown on the copies themselves: every count (samples, salient samples,
    histogram bins) is the same integer, and the rows' order within a node changes
    nothing.  Returns
    ``children`` (n_nodes, 2) int32 (a leaf points to itself), ``feature`` int32 (0 at
    leaves), ``threshold`` uint8 (go right if bin > threshold; 255 at leaves),
    ``salient`` uint8 (the leaf's vote, majority class, 0 on a tie) and the depth.
    ``max_depth < 0`` means unlimited.
    """
    state = np.uint64(seed)
    n = idx.shape[0]
    d = Xb.shape[1]
    total = 0
    for i in range(n):
        total += w[idx[i]]
    cap = max(2 * n - 1, 1)  # a split separates rows, so at most 2 n - 1 nodes
    if max_depth >= 0 and max_depth < 30:
        cap = min(cap, 2 ** (max_depth + 1) - 1)
    children = np.empty((cap, 2), np.int32)
    feature = np.zeros(cap, np.int32)
    threshold = np.full(cap, 255, np.uint8)
    salient = np.zeros(cap, np.uint8)
    st_node = np.empty(cap, np.int64)
    st_start = np.empty(cap, np.int64)
    st_end = np.empty(cap, np.int64)
    st_depth = np.empty(cap, np.int64)
    feats = np.arange(d)
    inv = _reciprocals(total)
    hn = np.zeros(256, np.int64)
    hp = np.zeros(256, np.int64)
    sp = 1
    st_node[0] = 0
    st_start[0] = 0
    st_end[0] = n
    st_depth[0] = 0
    n_nodes = 1
    tree_depth = 0
    while sp > 0:
        sp -= 1
        node = st_node[sp]
        start = st_start[sp]
        end = st_end[sp]
        depth = st_depth[sp]
        children[node, 0] = node
        children[node, 1] = node
        if depth > tree_depth:
            tree_depth = depth
        m = 0
        p = 0
        for i in range(start, end):
            s = idx[i]
            m += w[s]
            p += w[s] * y[s]
        salient[node] = 1 if 2 * p > m else 0
        if (max_depth >= 0 and depth >= max_depth) or m < min_samples_split or p == 0 or p == m:
            continue
        best = -1.0
        bf = -1
        bv = 0
        evaluated = 0
        for j in range(d):
            if evaluated >= max_features:
                break
            state, z = _splitmix64(state)
            r = j + np.int64(z % np.uint64(d - j))
            t = feats[j]
            feats[j] = feats[r]
            feats[r] = t
            f = feats[j]
            hn[:] = 0
            hp[:] = 0
            for i in range(start, end):
                s = idx[i]
                b = Xb[s, f]
                hn[b] += w[s]
                hp[b] += w[s] * y[s]
            lo = 0
            while hn[lo] == 0:
                lo += 1
            hi = 255
            while hn[hi] == 0:
                hi -= 1
            if lo == hi:
                continue  # constant here: does not count towards max_features
            evaluated += 1
            nl = 0
            pl = 0
            for v in range(lo, hi):
                c = hn[v]
                if c == 0:
                    continue
                nl += c
                pl += hp[v]
                nr = m - nl
                pr = p - pl
                ql = nl - pl
                qr = nr - pr
                score = (pl * pl + ql * ql) * inv[nl] + (pr * pr + qr * qr) * inv[nr]
                if score > best:
                    best = score
                    bf = f
                    bv = v
        if bf < 0:
            continue
        i = start
        k = end - 1
        while i <= k:
            if Xb[idx[i], bf] <= bv:
                i += 1
            else:
                t = idx[i]
                idx[i] = idx[k]
                idx[k] = t
                k -= 1
        left = n_nodes
        n_nodes += 2
        children[node, 0] = left
        children[node, 1] = left + 1
        feature[node] = bf
        threshold[node] = bv
        st_node[sp] = left + 1
        st_start[sp] = i
        st_end[sp] = end
        st_depth[sp] = depth + 1
        sp += 1
        st_node[sp] = left
        st_start[sp] = start
        st_end[sp] = i
        st_depth[sp] = depth + 1
        sp += 1
    return (
        children[:n_nodes].copy(),
        feature[:n_nodes].copy(),
        threshold[:n_nodes].copy(),
        salient[:n_nodes].copy(),
        tree_depth,
    )


_LOW32 = 0xFFFFFFFF
"""Mask of the sample count in a packed histogram bin (the salient count is above)."""

_SMALL_ROWS = 64
"""Nodes of at most this many distinct rows are scanned row by row, not by histogram."""

_SUB_ROWS = 200
"""Rows a histogram subtraction costs, about: a child's histogram is its parent's minus
its sibling's when the sibling has that many rows fewer than the child."""

# De Bruijn sequence and table: the index of the lowest set bit of a uint64 ``b`` is
# _DEBRUIJN_INDEX[(b * _DEBRUIJN) >> 58] when ``b`` has exactly one bit set.
_DEBRUIJN = np.uint64(0x03F79D71B4CB0A89)
_DEBRUIJN_INDEX = np.zeros(64, np.int64)
for _bit in range(64):
    _DEBRUIJN_INDEX[((1 << _bit) * 0x03F79D71B4CB0A89 % 2**64) >> 58] = _bit
del _bit


@numba.njit(cache=True, nogil=True)
def _fill_hist(Xb, y, w, idx, start, end, h):
    """Packed histograms of every feature over rows ``idx[start:end]``, row ``s``
    counted ``w[s]`` times.

    ``h`` (d, 256) int64 is overwritten: bin ``b`` of feature ``f`` holds
    ``n + (n_salient << 32)``, its number of samples and of salient samples (both
    below 2**31), so that one addition counts both and sums and differences of
    histograms stay exact bin by bin.
    """
    d = Xb.shape[1]
    h[:, :] = 0
    for i in range(start, end):
        s = idx[i]
        c = np.int64(w[s])
        c += (c * y[s]) << 32
        for f in range(d):
            h[f, Xb[s, f]] += c


@numba.njit(cache=True, nogil=True)
def _hist_add(Xb, y, rows, sign, h):
    """``h += sign x`` the packed histogram (see :func:`_fill_hist`) of rows ``rows``
    (int, a row listed twice counts twice) of ``Xb`` (n, d) uint8 with labels ``y``."""
    d = Xb.shape[1]
    one = np.int64(sign)
    salient = one << 32
    for i in range(rows.shape[0]):
        s = rows[i]
        c = one + salient if y[s] else one
        for f in range(d):
            h[f, Xb[s, f]] += c


@numba.njit(cache=True, nogil=True)
def _hist_add_weighted(Xb, y, rows, weights, sign, h):
    """``h += sign x`` the packed histogram of rows ``rows`` of ``Xb``, row ``s``
    counted ``weights[s]`` times."""
    d = Xb.shape[1]
    for i in range(rows.shape[0]):
        s = rows[i]
        c = np.int64(sign) * weights[s]
        c += (c * y[s]) << 32
        for f in range(d):
            h[f, Xb[s, f]] += c


@numba.njit(cache=True, nogil=True)
def _kept_rows(Xb, y, u, out, count, buffer_hist, root):
    """Weights of the distinct rows of a draw of all buffer samples but ``out``.

    ``u`` (int32) maps buffer samples to distinct rows, ``count`` (n,) int64 counts
    each row's samples in the buffer and ``buffer_hist`` is their packed histogram.
    Returns ``(w, rows, ready)``: ``w`` (n,) int64 the drawn copies of each row,
    ``rows`` (int64) those drawn, and whether ``root`` (d, 256) int64 now holds their
    packed histogram, the buffer's minus the left-out rows' (done when fewer rows are
    left out than drawn; else ``root`` is untouched).
    """
    n = count.shape[0]
    left_out = np.zeros(n, np.int64)
    for i in range(out.shape[0]):
        left_out[u[out[i]]] += 1
    w = count - left_out
    n_rows = 0
    n_out = 0
    for s in range(n):
        n_rows += w[s] > 0
        n_out += left_out[s] > 0
    rows = np.empty(n_rows, np.int64)
    out_rows = np.empty(n_out, np.int64)
    n_rows = 0
    n_out = 0
    for s in range(n):
        if w[s] > 0:
            rows[n_rows] = s
            n_rows += 1
        if left_out[s] > 0:
            out_rows[n_out] = s
            n_out += 1
    ready = n_out < n_rows
    if ready:
        root[:, :] = buffer_hist
        _hist_add_weighted(Xb, y, out_rows, left_out, -1, root)
    return w, rows, ready


@numba.njit(cache=True, nogil=True)
def _subtract_hist(a, b, out):
    """``out = a - b`` on (d, 256) int64 histograms (``out`` may be ``a``)."""
    for f in range(a.shape[0]):
        for v in range(256):
            out[f, v] = a[f, v] - b[f, v]


@numba.njit(cache=True, nogil=True)
def _scan_hist(row, m, p, inv, best, bv, best_nl, best_pl, occupied):
    """The best split of one feature from its packed histogram ``row`` (256,) int64.

    Every threshold ``v`` between the smallest and the largest occupied bin, in
    increasing order, scores ``(pl^2 + ql^2) / nl + (pr^2 + qr^2) / nr`` (``nl``,
    ``pl``, ``ql``: samples, salient and non-salient samples at or below ``v``;
    ``r``: above); one beating ``best`` strictly replaces it (an empty bin repeats
    the score before it, so only occupied bins are scored: their indices are first
    gathered into ``occupied`` (256,) int64 without a branch per bin).  Returns
    ``(best, bv, best_nl, best_pl, found)``.
    """
    found = False
    lo = 0
    while row[lo] == 0:
        lo += 1
    hi = 255
    while row[hi] == 0:
        hi -= 1
    n_occupied = 0
    for v in range(lo, hi):
        occupied[n_occupied] = v
        n_occupied += row[v] != 0
    acc = 0
    for t in range(n_occupied):
        v = occupied[t]
        acc += row[v]
        nl = acc & _LOW32
        pl = acc >> 32
        nr = m - nl
        pr = p - pl
        ql = nl - pl
        qr = nr - pr
        score = (pl * pl + ql * ql) * inv[nl] + (pr * pr + qr * qr) * inv[nr]
        if score > best:
            best = score
            bv = v
            best_nl = nl
            best_pl = pl
            found = True
    return best, bv, best_nl, best_pl, found


@numba.njit(cache=True, nogil=True)
def _scan_rows(Xb, f, rows, counts, n_rows, m, p, inv, best, bv, best_nl, best_pl, table, words):
    """:func:`_scan_hist` of feature ``f`` over the rows themselves: ``rows[:n_rows]``
    of ``Xb`` with packed counts ``counts[:n_rows]`` (int64, all > 0).

    The occupied values are marked in a 256-bit set and visited in increasing order,
    so a node of ``r`` rows costs ``O(r)``, not ``O(256)``; the scores, their order and
    the strict comparison are those of :func:`_scan_hist`, so the result is the same.
    ``table`` (256,) int64 must be zero; it is left zero; ``words`` (4,) uint64 is
    scratch.
    """
    found = False
    words[:] = 0
    for t in range(n_rows):
        b = Xb[rows[t], f]
        table[b] += counts[t]
        words[b >> 6] |= np.uint64(1) << np.uint64(b & 63)
    acc = 0
    for q in range(4):
        word = words[q]
        while word != 0:
            low = word & (~word + np.uint64(1))
            word ^= low
            v = 64 * q + _DEBRUIJN_INDEX[(low * _DEBRUIJN) >> np.uint64(58)]
            acc += table[v]
            table[v] = 0
            nl = acc & _LOW32
            if nl == m:
                continue  # the largest value: nothing above it
            pl = acc >> 32
            nr = m - nl
            pr = p - pl
            ql = nl - pl
            qr = nr - pr
            score = (pl * pl + ql * ql) * inv[nl] + (pr * pr + qr * qr) * inv[nr]
            if score > best:
                best = score
                bv = v
                best_nl = nl
                best_pl = pl
                found = True
    return best, bv, best_nl, best_pl, found


@numba.njit(cache=True, nogil=True)
def _grow_weighted(
    Xb, y, w, idx, max_depth, min_samples_split, seed, hist, root_ready, small_rows, inv
):
    """The kernel of :func:`_build_hist_tree_all`, on a caller's histogram space.

    ``hist`` (k, d, 256) int64, ``k >= 3``: slot 0 holds the histogram of the node
    being split when it had to be counted (the root's, already filled by the caller
    when ``root_ready``: ``_fill_hist(Xb, y, w, idx, 0, len(idx), hist[0])``), slot 1
    a sibling's on the way to a subtraction, slots 2.. those of pending nodes.  Nodes
    of at most ``small_rows`` rows are scanned row by row (:func:`_scan_rows`), the
    others from their histograms (:func:`_scan_hist`): the same splits either way.
    ``inv`` is a table of :func:`_reciprocals` (computed here if shorter than the
    total weight plus one).
    """
    state = np.uint64(seed)
    n = idx.shape[0]
    d = Xb.shape[1]
    total = 0
    salient_total = 0
    for i in range(n):
        total += w[idx[i]]
        salient_total += y[idx[i]] * w[idx[i]]
    cap = 2 * n - 1
    if max_depth >= 0 and max_depth < 30:
        cap = min(cap, 2 ** (max_depth + 1) - 1)
    children = np.empty((cap, 2), np.int32)
    feature = np.zeros(cap, np.int32)
    threshold = np.full(cap, 255, np.uint8)
    salient = np.zeros(cap, np.uint8)
    st_node = np.empty(cap, np.int64)
    st_start = np.empty(cap, np.int64)
    st_end = np.empty(cap, np.int64)
    st_depth = np.empty(cap, np.int64)
    st_slot = np.empty(cap, np.int64)
    st_m = np.empty(cap, np.int64)
    st_p = np.empty(cap, np.int64)
    right_rows = np.empty(n, np.int64)
    scratch = 0
    sibling = 1
    n_free = 0
    free = np.empty(hist.shape[0] - 2, np.int64)
    for k in range(hist.shape[0] - 1, 1, -1):
        free[n_free] = k
        n_free += 1
    feats = np.arange(d)
    if inv.shape[0] <= total:
        inv = _reciprocals(total)
    rows = np.empty(min(n, small_rows), np.int64)
    counts = np.empty(min(n, small_rows), np.int64)
    table = np.zeros(256, np.int64)
    occupied = np.empty(256, np.int64)
    words = np.empty(4, np.uint64)
    sp = 1
    st_node[0] = 0
    st_start[0] = 0
    st_end[0] = n
    st_depth[0] = 0
    st_slot[0] = scratch if root_ready else -1
    st_m[0] = total
    st_p[0] = salient_total
    n_nodes = 1
    tree_depth = 0
    while sp > 0:
        sp -= 1
        node = st_node[sp]
        start = st_start[sp]
        end = st_end[sp]
        depth = st_depth[sp]
        slot = st_slot[sp]
        owned = slot > sibling  # a pending node's slot, to give back
        children[node, 0] = node
        children[node, 1] = node
        if depth > tree_depth:
            tree_depth = depth
        m = st_m[sp]  # samples and salient samples of the node
        p = st_p[sp]
        salient[node] = 1 if 2 * p > m else 0
        if (max_depth >= 0 and depth >= max_depth) or m < min_samples_split or p == 0 or p == m:
            if owned:
                free[n_free] = slot
                n_free += 1
            continue
        direct = end - start <= small_rows
        n_rows = 0
        if direct:
            for i in range(start, end):
                s = idx[i]
                c = np.int64(w[s])
                if c > 0:
                    rows[n_rows] = s
                    counts[n_rows] = c + ((c * y[s]) << 32)
                    n_rows += 1
        elif slot < 0:
            slot = scratch
            _fill_hist(Xb, y, w, idx, start, end, hist[slot])
        best = -1.0
        bf = -1
        bv = 0
        best_pl = 0
        best_nl = 0
        for j in range(d):
            state, z = _splitmix64(state)
            r = j + np.int64(z % np.uint64(d - j))
            t = feats[j]
            feats[j] = feats[r]
            feats[r] = t
            f = feats[j]
            if direct:
                best, bv, best_nl, best_pl, found = _scan_rows(
                    Xb, f, rows, counts, n_rows, m, p, inv, best, bv, best_nl, best_pl, table, words
                )
            else:
                best, bv, best_nl, best_pl, found = _scan_hist(
                    hist[slot, f], m, p, inv, best, bv, best_nl, best_pl, occupied
                )
            if found:
                bf = f
        if bf < 0:
            if owned:
                free[n_free] = slot
                n_free += 1
            continue
        # rows going left first, without a branch per row (a stable partition)
        i = start
        n_right = 0
        for t in range(start, end):
            s = idx[t]
            go_right = Xb[s, bf] > bv
            idx[i] = s
            right_rows[n_right] = s
            i += 1 - go_right
            n_right += go_right
        for t in range(n_right):
            idx[i + t] = right_rows[t]
        left = n_nodes
        n_nodes += 2
        children[node, 0] = left
        children[node, 1] = left + 1
        feature[node] = bf
        threshold[node] = bv
        # Histograms of the children that will be split from one (the others are
        # scanned row by row, or leaves).
        slot_l = -1
        slot_r = -1
        if not direct:
            deep = max_depth < 0 or depth + 1 < max_depth
            r_l = i - start
            r_r = end - i
            m_r = m - best_nl
            p_r = p - best_pl
            need_l = deep and r_l > small_rows and best_nl >= min_samples_split
            need_l = need_l and 0 < best_pl < best_nl
            need_r = deep and r_r > small_rows and m_r >= min_samples_split and 0 < p_r < m_r
            if need_l and need_r and n_free >= (1 if owned else 2):
                # count the smaller child; the larger one's is its parent's minus it
                n_free -= 1
                s_small = free[n_free]
                if owned:
                    s_large = slot
                    owned = False
                else:
                    n_free -= 1
                    s_large = free[n_free]
                if r_l <= r_r:
                    _fill_hist(Xb, y, w, idx, start, i, hist[s_small])
                    slot_l, slot_r = s_small, s_large
                else:
                    _fill_hist(Xb, y, w, idx, i, end, hist[s_small])
                    slot_l, slot_r = s_large, s_small
                _subtract_hist(hist[slot], hist[s_small], hist[s_large])
            elif need_l != need_r and (owned or n_free >= 1):
                # one child: its parent's minus its sibling's, if the sibling is cheaper
                r_need = r_l if need_l else r_r
                r_other = r_r if need_l else r_l
                if r_other + _SUB_ROWS < r_need:
                    if owned:
                        s_need = slot
                        owned = False
                    else:
                        n_free -= 1
                        s_need = free[n_free]
                    if need_l:
                        _fill_hist(Xb, y, w, idx, i, end, hist[sibling])
                        slot_l = s_need
                    else:
                        _fill_hist(Xb, y, w, idx, start, i, hist[sibling])
                        slot_r = s_need
                    _subtract_hist(hist[slot], hist[sibling], hist[s_need])
        if owned:
            free[n_free] = slot
            n_free += 1
        st_node[sp] = left + 1
        st_start[sp] = i
        st_end[sp] = end
        st_depth[sp] = depth + 1
        st_slot[sp] = slot_r
        st_m[sp] = m - best_nl
        st_p[sp] = p - best_pl
        sp += 1
        st_node[sp] = left
        st_start[sp] = start
        st_end[sp] = i
        st_depth[sp] = depth + 1
        st_slot[sp] = slot_l
        st_m[sp] = best_nl
        st_p[sp] = best_pl
        sp += 1
    return (
        children[:n_nodes].copy(),
        feature[:n_nodes].copy(),
        threshold[:n_nodes].copy(),
        salient[:n_nodes].copy(),
        tree_depth,
    )


def _hist_slots(max_depth: int) -> int:
    """Histogram slots of :func:`_grow_weighted` (a deeper pending node counts its own)."""
    return 2 + (2 * max_depth + 4 if max_depth >= 0 else 64)


_WORKSPACE = threading.local()


def _hist_space(d: int, max_depth: int) -> np.ndarray:
    """This thread's histogram space for :func:`_grow_weighted`, reused from tree to
    tree: (slots, d, 256) int64 (its content is scratch)."""
    shape = (_hist_slots(max_depth), d, 256)
    space = getattr(_WORKSPACE, "hist", None)
    if space is None or space.shape != shape:
        space = _WORKSPACE.hist = np.empty(shape, np.int64)
    return space


def _reciprocal_table(n: int) -> np.ndarray:
    """This thread's :func:`_reciprocals` table, at least up to ``1 / n``, reused from
    tree to tree (grown by doubling; the same values whatever its length)."""
    table = getattr(_WORKSPACE, "inv", None)
    if table is None or table.shape[0] <= n:
        size = max(n, 2 * (0 if table is None else table.shape[0] - 1), 1024)
        table = _WORKSPACE.inv = _reciprocals(size)
    return table


def _build_hist_tree_all(Xb, y, w, idx, max_depth, min_samples_split, seed, small_rows=None):
    """:func:`_build_hist_tree` with every feature a candidate at every node, faster,
    on weighted rows.

    Row ``s`` of ``Xb`` stands for ``w[s]`` (int32, >= 0; a row of weight 0 counts for
    nothing) identical samples: the tree is the one ``_build_hist_tree(..., max_features=d,
    ...)`` grows on ``idx`` with each row repeated ``w[s]`` times (the same splits,
    the same random feature order for ties), since every choice depends only on the
    class counts of the histogram bins; a buffer full of repeated frames is grown on
    its distinct rows.  A node with many rows is scanned from histograms of all its
    features (packed: :func:`_fill_hist`), filled at once (one pass over its rows
    reads each row's features contiguously); of two children that will both be split,
    only the one with fewer rows has its histograms counted, the other one's being its
    parent's minus its sibling's.  A node of at most ``small_rows`` rows (default
    ``_SMALL_ROWS``) is scanned over its rows' values instead of 256 bins per
    feature.  Returns the arrays of :func:`_build_hist_tree`.
    """
    return _grow_weighted(
        Xb,
        y,
        w,
        idx,
        max_depth,
        min_samples_split,
        seed,
        _hist_space(Xb.shape[1], max_depth),
        False,
        _SMALL_ROWS if small_rows is None else small_rows,
        _reciprocal_table(int(w[idx].sum())),
    )


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _add_votes(X, left, feature, threshold, salient, depth, votes, node):
    """``votes += salient leaf of each row``, walking all rows one level at a time.

    The children of an inner node ``k`` are ``left[k]`` and ``left[k] + 1``; a leaf is
    its own left child and its threshold never sends a row right, so ``depth`` steps
    reach every row's leaf.  The rows' walks are independent and branch-free, which
    the CPU overlaps.
    """
    n = X.shape[0]
    for i in range(n):
        node[i] = 0
    for _ in range(depth):
        for i in range(n):
            k = node[i]
            node[i] = left[k] + (X[i, feature[k]] > threshold[k])
    for i in range(n):
        votes[i] += salient[node[i]]


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _replace_votes(X, left, feature, threshold, salient, depth, votes, total, node):
    """``total += new - votes``, then ``votes = new``: the salient leaf of each row
    (:func:`_add_votes`) as one tree's new votes in a running sum over trees."""
    n = X.shape[0]
    for i in range(n):
        node[i] = 0
    for _ in range(depth):
        for i in range(n):
            k = node[i]
            node[i] = left[k] + (X[i, feature[k]] > threshold[k])
    for i in range(n):
        v = np.int32(salient[node[i]])
        total[i] += v - votes[i]
        votes[i] = v


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _walk_packed(X, code, depth, node):
    """``node`` = the leaf of each row of ``X`` in a tree of packed nodes: ``code[k] =
    left + (feature << 32) + (threshold << 48)`` (int64, uint8 threshold; one load per
    step instead of three, see :func:`_add_votes` for the walk)."""
    n = X.shape[0]
    for i in range(n):
        node[i] = 0
    for _ in range(depth):
        for i in range(n):
            c = code[node[i]]
            node[i] = np.int32(c & 0xFFFFFFFF) + (X[i, (c >> 32) & 0xFFFF] > (c >> 48))


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _add_votes_packed(X, code, salient, depth, votes, node):
    """:func:`_add_votes` on a tree of packed nodes (:func:`_walk_packed`)."""
    _walk_packed(X, code, depth, node)
    for i in range(X.shape[0]):
        votes[i] += salient[node[i]]


@numba.njit(cache=True, nogil=True, boundscheck=False)
def _replace_votes_packed(X, code, salient, depth, votes, total, node):
    """:func:`_replace_votes` on a tree of packed nodes (:func:`_walk_packed`)."""
    _walk_packed(X, code, depth, node)
    for i in range(X.shape[0]):
        v = np.int32(salient[node[i]])
        total[i] += v - votes[i]
        votes[i] = v


def _tree_add_votes(X: np.ndarray, compact: tuple, votes: np.ndarray, node: np.ndarray) -> None:
    """``votes += `` the votes of one compact tree (packed or not) on ``X``."""
    if len(compact) == 3:
        _add_votes_packed(X, *compact, votes, node)
    else:
        _add_votes(X, *compact, votes, node)


def _entry_bytes(entry: tuple) -> int:
    """Bytes held by one entry of the vote cache: stamps, votes, their sum, the samples."""
    stamps, per_tree, total, content = entry
    return stamps.nbytes + per_tree.nbytes + total.nbytes + len(content)


# ----------------------------------------------------------------------- trees
@dataclass(frozen=True, eq=False)
class HistTree:
    """One tree of ``tree="hist"`` (fitted; compare trees by identity).

    Attributes
    ----------
    children : ndarray of shape (n_nodes, 2), int32
        Left and right child of each node; a leaf's children are itself.
    feature : ndarray of shape (n_nodes,), int32
        Feature tested at each node (0 at leaves).
    threshold : ndarray of shape (n_nodes,), uint8
        A sample goes right when its binned feature is greater (255 at leaves).
    salient : ndarray of shape (n_nodes,), uint8
        1 where the node's majority class is salient (the vote of a leaf).
    depth : int
        Depth of the deepest leaf (0 for a single leaf).
    """

    children: np.ndarray
    feature: np.ndarray
    threshold: np.ndarray
    salient: np.ndarray
    depth: int

    @property
    def node_count(self) -> int:
        return int(self.children.shape[0])

    @property
    def is_leaf(self) -> np.ndarray:
        """(n_nodes,) bool."""
        return self.children[:, 0] == np.arange(self.node_count)


def _compact_sklearn_tree(tree: Any) -> tuple:
    """Arrays of a fitted scikit-learn tree in the layout of :func:`_add_votes`.

    Nodes are renumbered breadth first so that siblings are adjacent; thresholds are
    rounded down to float32 (exact for float32 features) and leaves get +inf (a
    feature is never greater).
    """
    t = tree.tree_
    cl, cr = t.children_left, t.children_right
    n = t.node_count
    order = np.empty(n, dtype=np.int64)
    new_id = np.empty(n, dtype=np.int64)
    order[0], new_id[0], filled = 0, 0, 1
    for pos in range(n):
        old = order[pos]
        if cl[old] >= 0:
            order[filled], order[filled + 1] = cl[old], cr[old]
            new_id[cl[old]], new_id[cr[old]] = filled, filled + 1
            filled += 2
    leaf = cl[order] < 0
    ids = np.arange(n)
    left = np.where(leaf, ids, new_id[np.maximum(cl[order], 0)]).astype(np.int32)
    feature = np.where(leaf, 0, t.feature[order]).astype(np.int32)
    # For float32 x, x > t (t float64) iff x > t32, the largest float32 not above t.
    thr64 = t.threshold[order]
    thr32 = thr64.astype(np.float32)
    above = thr32.astype(np.float64) > thr64
    thr32[above] = np.nextafter(thr32[above], np.float32(-np.inf))
    threshold = np.where(leaf, np.float32(np.inf), thr32).astype(np.float32)
    value = t.value[order, 0, :]
    salient = (tree.classes_[np.argmax(value, axis=1)] == 1).astype(np.uint8)
    return left, feature, threshold, salient, int(t.max_depth)


def _compact_hist_tree(tree: HistTree) -> tuple:
    """A ``"hist"`` tree for :func:`_walk_packed`: ``(code, salient, depth)``; with more
    than 2**16 features, the arrays of :func:`_add_votes` instead."""
    left = np.ascontiguousarray(tree.children[:, 0])
    if tree.feature.size and int(tree.feature.max()) >= 2**16:
        return left, tree.feature, tree.threshold, tree.salient, tree.depth
    code = left.astype(np.int64)
    code |= tree.feature.astype(np.int64) << 32
    code |= tree.threshold.astype(np.int64) << 48
    return code, tree.salient, tree.depth


# ----------------------------------------------------------------- parameters
def _is_int(value: Any) -> bool:
    return isinstance(value, int | np.integer) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)


def _check_param(name: str, value: Any) -> None:
    """Raise ValueError if ``value`` is not valid for parameter ``name``."""
    if name in ("n_estimators", "trees_per_update"):
        if not _is_int(value) or value < 1:
            raise ValueError(f"expected an integer >= 1, got {value!r}")
    elif name == "max_depth":
        if value is not None and (not _is_int(value) or value < 1):
            raise ValueError(f"expected an integer >= 1 or null, got {value!r}")
    elif name == "max_features":
        ok = (
            value is None
            or value in ("sqrt", "log2")
            or (_is_int(value) and value >= 1)
            or (isinstance(value, float | np.floating) and 0.0 < value <= 1.0)
        )
        if not ok:
            raise ValueError(
                "expected an integer >= 1, a fraction in (0, 1], 'sqrt', 'log2' or null, "
                f"got {value!r}"
            )
    elif name == "min_samples_split":
        if not _is_int(value) or value < 2:
            raise ValueError(f"expected an integer >= 2, got {value!r}")
    elif name == "subsample":
        if not _is_number(value) or not 0.0 < float(value) <= 1.0:
            raise ValueError(f"expected a fraction in (0, 1], got {value!r}")
    elif name == "vote_cache":
        if not _is_int(value) or value < 0:
            raise ValueError(f"expected an integer >= 0, got {value!r}")
    elif name == "buffer_size":
        if value is not None and (not _is_int(value) or value < 1):
            raise ValueError(f"expected an integer >= 1 or null, got {value!r}")
    elif name == "one_class_start":
        if value not in ONE_CLASS_STARTS:
            raise ValueError(
                f"expected one of {', '.join(map(repr, ONE_CLASS_STARTS))}, got {value!r}"
            )
    elif name == "tree":
        if value not in TREE_KINDS:
            raise ValueError(f"expected one of {', '.join(map(repr, TREE_KINDS))}, got {value!r}")
    elif name == "random_state":
        ok = (
            value is None
            or _is_int(value)
            or isinstance(
                value, np.random.Generator | np.random.SeedSequence | np.random.RandomState
            )
        )
        if not ok:
            raise ValueError(f"expected None, an integer or a numpy generator, got {value!r}")


def _make_rng(random_state: Any) -> np.random.Generator:
    if isinstance(random_state, np.random.RandomState):
        return np.random.default_rng(int(random_state.randint(0, _SEED_HIGH)))
    return np.random.default_rng(random_state)


def _n_candidates(max_features: Any, d: int) -> int:
    """Number of candidate features per node, scikit-learn's rule."""
    if max_features is None:
        return d
    if max_features == "sqrt":
        return max(1, int(np.sqrt(d)))
    if max_features == "log2":
        return max(1, int(np.log2(d)))
    if _is_int(max_features):
        return min(int(max_features), d)
    return max(1, int(float(max_features) * d))


def _bin_edges(X: np.ndarray) -> list[np.ndarray]:
    """Per-feature edges (at most 255, increasing) for binning non-uint8 features."""
    edges = []
    for col in X.T.astype(np.float64):
        u = np.unique(col)
        if u.size <= 256:
            e = (u[:-1] + u[1:]) / 2.0
        else:
            e = np.unique(np.quantile(col, np.linspace(0.0, 1.0, 257)[1:-1]))
        edges.append(e)
    return edges


class _DistinctRows:
    """The distinct (features, label) rows of a buffer, each with a stable id.

    The buffer of a learner that sees the same frame again holds the same rows again;
    a tree grown on ``(distinct rows, how often each was drawn)`` is the tree grown on
    the drawn rows themselves (:func:`_build_hist_tree_all`), at the cost of the
    distinct rows only.  Ids are given in order of first appearance (within one batch:
    in the order of the rows' bytes).  The table also counts the buffer's copies of
    each row (``count``, kept by :meth:`add` and :meth:`remove`) and their packed
    histogram (``hist``, see :func:`_fill_hist`): a tree drawn from most of the buffer
    gets its root's histograms as the buffer's minus those of the rows left out.
    """

    def __init__(self, d: int) -> None:
        self._ids: dict[bytes, int] = {}
        self.X = np.empty((1024, d), np.uint8)
        self.y = np.empty(1024, np.int8)
        self.n = 0
        self._count = np.zeros(1024, np.int64)
        self.hist = np.zeros((d, 256), np.int64)

    @property
    def count(self) -> np.ndarray:
        """(n,) int64: copies of each distinct row in the buffer."""
        return self._count[: self.n]

    def add(self, ids: np.ndarray) -> None:
        """Count one more buffered copy of each row of ``ids`` (int32; repeats count)."""
        self._count[: self.n] += np.bincount(ids, minlength=self.n)
        _hist_add(self.X, self.y, ids, 1, self.hist)

    def remove(self, ids: np.ndarray) -> None:
        """Count one buffered copy less of each row of ``ids``."""
        self._count[: self.n] -= np.bincount(ids, minlength=self.n)
        _hist_add(self.X, self.y, ids, -1, self.hist)

    def ids(self, X: np.ndarray, y: np.ndarray) -> np.ndarray:
        """(n,) int32 ids of rows ``X`` (n, d) uint8 with labels ``y`` (n,) int8."""
        packed = np.empty((X.shape[0], X.shape[1] + 1), np.uint8)
        packed[:, :-1] = X
        packed[:, -1] = y
        rows = packed.view(np.dtype((np.void, packed.shape[1]))).ravel()
        distinct, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
        keys = distinct.tolist()
        table = self._ids
        ids = np.fromiter((table.get(key, -1) for key in keys), np.int32, len(keys))
        new = np.flatnonzero(ids < 0)
        if new.size:  # new rows get the next ids, in the order of their bytes
            start, stop = self.n, self.n + new.size
            ids[new] = np.arange(start, stop, dtype=np.int32)
            table.update(zip([keys[j] for j in new.tolist()], range(start, stop), strict=True))
            while stop > len(self.y):
                self.X = np.concatenate([self.X, np.empty_like(self.X)])
                self.y = np.concatenate([self.y, np.empty_like(self.y)])
                self._count = np.concatenate([self._count, np.zeros_like(self._count)])
            self.X[start:stop] = X[first[new]]
            self.y[start:stop] = y[first[new]]
            self.n = stop
        return ids[inverse.ravel()]


class _EstimatorContract:
    """scikit-learn's estimator contract for a classifier, kept without importing
    scikit-learn: ``get_params`` / ``set_params`` over the constructor's parameters, a
    ``repr`` listing those changed from their defaults, classifier tags and
    :meth:`score` (scikit-learn is imported by the last two only)."""

    _estimator_type = "classifier"

    @classmethod
    def _parameters(cls) -> dict[str, Any]:
        """The constructor's parameters and their defaults, in signature order (read
        once per class: every update checks them)."""
        known = cls.__dict__.get("_parameters_of_init")
        if known is None or known[0] is not cls.__init__:
            params = {
                p.name: p.default
                for p in inspect.signature(cls.__init__).parameters.values()
                if p.name != "self" and p.kind is not p.VAR_KEYWORD
            }
            known = (cls.__init__, params)
            cls._parameters_of_init = known
        return dict(known[1])

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """The constructor's parameters and their current values (``deep`` is accepted
        for scikit-learn's interface: no parameter is an estimator)."""
        return {name: getattr(self, name) for name in self._parameters()}

    def set_params(self, **params: Any):
        """Set constructor parameters; raises ValueError on an unknown name."""
        valid = list(self._parameters())
        for name, value in params.items():
            if name not in valid:
                raise ValueError(
                    f"Invalid parameter {name!r} for estimator {type(self).__name__}. "
                    f"Valid parameters are: {valid!r}."
                )
            setattr(self, name, value)
        return self

    def __repr__(self) -> str:
        changed = []
        for name, default in self._parameters().items():
            value = getattr(self, name)
            same = value is default or (
                type(value) is type(default)
                and not isinstance(value, np.ndarray)
                and value == default
            )
            if not same:
                changed.append(f"{name}={value!r}")
        return f"{type(self).__name__}({', '.join(changed)})"

    def __sklearn_tags__(self):
        from sklearn.base import BaseEstimator, ClassifierMixin

        class _Classifier(ClassifierMixin, BaseEstimator):
            pass

        tags = _Classifier().__sklearn_tags__()  # the installed version's classifier tags
        tags.classifier_tags.multi_class = False
        return tags

    def score(self, X: np.ndarray, y: np.ndarray, sample_weight: Any = None) -> float:
        """Mean accuracy of :meth:`predict` on ``X`` against ``y``
        (:func:`sklearn.metrics.accuracy_score`)."""
        from sklearn.metrics import accuracy_score

        return float(accuracy_score(y, self.predict(X), sample_weight=sample_weight))


class OnlineRandomForest(_EstimatorContract):
    """Binary random forest updated online by retraining a few trees per update.

    Parameters
    ----------
    n_estimators : int, default 30
        Number of trees.
    max_depth : int or None, default 10
        Maximum depth of every tree (None: unlimited).
    max_features : int, float, "sqrt", "log2" or None, default None
        Candidate features drawn at each node (scikit-learn's meaning); an integer
        larger than the number of features is clipped to it; None: all of them (the
        authors' trees).
    min_samples_split : int, default 10
        A node with fewer samples is a leaf.
    trees_per_update : int, default 4
        Trees retrained by every update after the first (at most ``n_estimators``).
    subsample : float, default 0.8
        Fraction of the buffer, drawn without replacement (at least one sample), that
        each (re)trained tree sees.
    buffer_size : int or None, default None
        None keeps every sample.  An integer caps the buffer: once it holds
        ``buffer_size`` samples, the ``k``-th sample seen (0-based) replaces a uniformly
        chosen stored one with probability ``buffer_size / (k + 1)`` (reservoir
        sampling, "algorithm R"), so the buffer stays a uniform sample of everything
        seen.  The draws use the estimator's generator.
    one_class_start : {"wait", "train"}, default "wait"
        ``"wait"``: the first update is postponed until the buffer holds both classes
        (meanwhile the forest predicts 0); ``"train"``: the first call trains all trees
        whatever the labels.
    tree : {"hist", "random", "extra"}, default "hist"
        Kind of tree, see the module documentation: ``"hist"`` best splits on
        256-level features (the default, for speed), ``"random"``
        :class:`~sklearn.tree.DecisionTreeClassifier`, ``"extra"``
        :class:`~sklearn.tree.ExtraTreeClassifier`.
    vote_cache : int, default 64
        Number of sample sets whose per-tree votes are remembered by
        :meth:`tree_votes` (0 disables; at most 256 MiB in all, oldest dropped first).
        Only speed depends on it.
    random_state : int, numpy Generator, SeedSequence, RandomState or None
        Seed of the estimator's :class:`numpy.random.Generator`, built at the first
        update; every tree receives an integer seed drawn from it.

    Attributes
    ----------
    estimators_ : list
        The ``n_estimators`` fitted trees (:class:`HistTree` or scikit-learn trees); a
        retrained tree is a new object.
    classes_ : ndarray of shape (2,)
        Always ``[0, 1]`` (0 = not salient, 1 = salient), even if only one class has
        been seen: a tree trained on a single class predicts that class.
    waiting_ : bool
        True while the first update waits for both classes (``one_class_start="wait"``):
        no tree exists and every saliency is 0.
    one_class_start_decided_ : bool
        Whether ``one_class_start`` has decided anything.  While the buffer holds no
        salient sample both values predict 0 everywhere (``"wait"`` has no tree,
        ``"train"`` trees of class 0), so they part only when the first salient sample
        enters the buffer after an update (``"train"`` has trained trees, ``"wait"``
        none) or in a first update without class 0 (``"wait"`` waits, ``"train"`` trees
        predict 1).  Set whatever the value: while False, a forest with the other value
        would have predicted exactly the same, update after update.
    n_features_in_ : int
        Number of features of the samples.
    n_samples_seen_ : int
        Samples given to :meth:`partial_fit` since the first update.
    n_buffer_ : int
        Samples currently in the buffer (``buffer_X_``, ``buffer_y_``).
    n_updates_ : int
        Number of updates so far: the forest changes exactly when it changes.
    last_updated_ : ndarray of int
        Indices into ``estimators_`` of the trees (re)trained by the last update.
    bin_edges_ : list of ndarray or None
        ``tree="hist"`` only: None when the features of the first update were uint8
        (bins are the values), else the per-feature bin edges.
    random_state_ : numpy.random.Generator
        The generator in use.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> X = rng.integers(0, 256, size=(400, 39), dtype=np.uint8)
    >>> y = (X[:, 0] > 128).astype(int)
    >>> forest = OnlineRandomForest(random_state=0).partial_fit(X, y)
    >>> forest.predict_proba(X[:3]).shape
    (3, 2)
    """

    def __init__(
        self,
        n_estimators: int = 30,
        max_depth: int | None = 10,
        max_features: int | float | str | None = None,
        min_samples_split: int = 10,
        trees_per_update: int = 4,
        subsample: float = 0.8,
        buffer_size: int | None = None,
        one_class_start: str = "wait",
        tree: str = "hist",
        vote_cache: int = 64,
        random_state: Any = None,
    ) -> None:
        self.n_estimators = n_estimators
        self.max_depth = max_depth
        self.max_features = max_features
        self.min_samples_split = min_samples_split
        self.trees_per_update = trees_per_update
        self.subsample = subsample
        self.buffer_size = buffer_size
        self.one_class_start = one_class_start
        self.tree = tree
        self.vote_cache = vote_cache
        self.random_state = random_state

    # ------------------------------------------------------------------ config
    @classmethod
    def from_config(
        cls, d: Mapping[str, Any] | None, random_state: Any = None
    ) -> OnlineRandomForest:
        """Build a forest from the ``learner`` section of a configuration.

        Parameters
        ----------
        d : mapping or None
            Keys among the constructor's parameters except ``random_state``; missing
            keys take the defaults.
        random_state : int, Generator or None
            The forest's ``random_state``.

        Raises
        ------
        ConfigError
            On an unknown key or an invalid value, naming ``learner.<key>``.
        """
        from rliac.config import section_values

        values = section_values("learner", d)  # the schema's defaults filled in
        for key, value in values.items():
            try:
                _check_param(key, value)
            except ValueError as exc:
                raise ConfigError(f"config: invalid value for 'learner.{key}': {exc}") from None
        forest = cls(**values, random_state=random_state)
        try:
            forest._validate_parameters()
        except ValueError as exc:
            raise ConfigError(
                f"config: invalid value for 'learner.trees_per_update': {exc}"
            ) from None
        return forest

    def _validate_parameters(self) -> None:
        for name, value in self.get_params(deep=False).items():
            try:
                _check_param(name, value)
            except ValueError as exc:
                raise ValueError(f"{name}: {exc}") from None
        if self.trees_per_update > self.n_estimators:
            raise ValueError(
                f"trees_per_update ({self.trees_per_update}) exceeds n_estimators "
                f"({self.n_estimators})"
            )

    # ---------------------------------------------------------------- training
    def fit(self, X: np.ndarray, y: np.ndarray) -> OnlineRandomForest:
        """Forget everything, then train all trees on ``(X, y)`` (a first update).

        Parameters and return value are those of :meth:`partial_fit`.
        """
        for attr in [a for a in vars(self) if a.endswith("_") and not a.startswith("__")]:
            delattr(self, attr)
        return self.partial_fit(X, y)

    def partial_fit(
        self, X: np.ndarray, y: np.ndarray, classes: np.ndarray | None = None
    ) -> OnlineRandomForest:
        """Add samples to the buffer and update the forest.

        The first call trains all ``n_estimators`` trees; every later call retrains
        ``trees_per_update`` trees chosen at random (without repetition), each on a
        random ``subsample`` fraction of the whole buffer, new samples included.

        Parameters
        ----------
        X : array of shape (n, d), uint8 or float
            Feature vectors, ``n >= 1``; ``d`` must stay the same from call to call.
        y : array of shape (n,)
            Labels in {0, 1} (1 = salient); booleans are accepted.
        classes : array-like or None
            Accepted for scikit-learn's incremental-learning convention; if given it
            must be ``[0, 1]``.

        Returns
        -------
        self

        Raises
        ------
        ValueError
            On an invalid parameter, ``X`` not 2-D or empty, ``y`` not 1-D or of
            another length, labels outside {0, 1}, non-finite features or a changed
            ``d``.
        """
        self._validate_parameters()
        if classes is not None and not np.array_equal(np.unique(np.asarray(classes)), CLASSES):
            raise ValueError(f"classes must be [0, 1], got {classes!r}")
        first = not hasattr(self, "_buf_X_")
        X_arr = np.asarray(X)
        y_arr = np.asarray(y)
        if X_arr.ndim != 2:
            raise ValueError(f"X must be 2-D of shape (n, d), got shape {X_arr.shape}")
        if y_arr.ndim != 1:
            raise ValueError(f"y must be 1-D of shape (n,), got shape {y_arr.shape}")
        if y_arr.dtype == bool:
            y_arr = y_arr.astype(np.int8)
        fast = (  # already valid: skip scikit-learn's checks, the cost of a small update
            not first
            and self.tree == "hist"
            and X_arr.dtype == np.uint8
            and X_arr.shape[1] == self.n_features_in_
            and X_arr.shape[0] == y_arr.shape[0] > 0
            and y_arr.dtype.kind in "iu"
        )
        if not fast:
            X_arr, y_arr = self._check_fit_data(X_arr, y_arr, first)
        bad = (y_arr != 0) & (y_arr != 1)
        if bad.any():
            raise ValueError(f"labels must be 0 or 1, got {y_arr[bad][0]!r}")
        y8 = y_arr.astype(np.int8)

        if first:
            self.random_state_ = _make_rng(self.random_state)
            self.classes_ = CLASSES.copy()
            if self.tree == "hist":
                self.bin_edges_ = None if X_arr.dtype == np.uint8 else _bin_edges(X_arr)
            self._kind_ = self.tree
            self.n_samples_seen_ = 0
            self.n_buffer_ = 0
            self.n_updates_ = 0
            self._stamps_ = np.zeros(self.n_estimators, dtype=np.int64)
            self._vote_cache_: OrderedDict = OrderedDict()
            self._cache_bytes_ = 0
            buf_dtype = np.uint8 if self.tree == "hist" else np.float32
            self._buf_X_ = np.empty((0, X_arr.shape[1]), dtype=buf_dtype)
            self._buf_y_ = np.empty(0, dtype=np.int8)
            self._buf_u_ = np.empty(0, dtype=np.int32)
            self._distinct_ = _DistinctRows(X_arr.shape[1]) if self.tree == "hist" else None
            self.one_class_start_decided_ = False
            self._salient_seen_ = False
        elif self.tree != self._kind_:
            raise ValueError(
                f"tree was changed from {self._kind_!r} to {self.tree!r} after fitting; "
                "call fit() to start again"
            )
        self._append(self._prepare(X_arr), y8)
        if not self._salient_seen_ and np.any(y8 == 1) and np.any(self.buffer_y_ == 1):
            self._salient_seen_ = True  # the first salient sample in the buffer
            if not first or not np.any(self.buffer_y_ == 0):
                self.one_class_start_decided_ = True

        rng = self.random_state_
        untrained = not hasattr(self, "estimators_")
        if untrained and self.one_class_start == "wait":
            buf = self.buffer_y_
            self.waiting_ = not (np.any(buf == 0) and np.any(buf == 1))
            if self.waiting_:
                self.last_updated_ = np.zeros(0, dtype=np.int64)
                return self
        self.waiting_ = False
        if untrained:
            self.estimators_ = [None] * self.n_estimators
            self._compact_ = [None] * self.n_estimators
            chosen = np.arange(self.n_estimators)
        else:
            chosen = np.sort(rng.choice(self.n_estimators, self.trees_per_update, replace=False))
        for k in chosen:
            self._train_tree(int(k))
        self.last_updated_ = chosen
        self.n_updates_ += 1
        self._stamps_[chosen] = self.n_updates_
        return self

    def _check_fit_data(
        self, X: np.ndarray, y: np.ndarray, first: bool
    ) -> tuple[np.ndarray, np.ndarray]:
        """Training data ``X`` (n, d) and ``y`` (n,) checked: numeric (float32 for
        scikit-learn's trees), at least one sample, equal lengths, finite features and,
        after the first update, ``n_features_in_`` columns; sets ``n_features_in_`` on
        the first update."""
        if X.dtype.kind == "c" or y.dtype.kind == "c":
            raise ValueError("X and y must be real, got complex values")
        if X.dtype.kind not in "biuf" or self.tree != "hist":
            try:
                X = X.astype(np.float64 if self.tree == "hist" else np.float32)
            except (TypeError, ValueError):
                raise ValueError(f"X must be numeric, got dtype {X.dtype}") from None
        if y.dtype.kind not in "biuf":
            try:
                y = y.astype(np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"y must hold the labels 0 and 1, got dtype {y.dtype}") from None
        if X.shape[0] == 0:
            raise ValueError(f"X has 0 samples (shape {X.shape}); at least 1 is required")
        if X.shape[0] != y.shape[0]:
            raise ValueError(
                f"X and y have inconsistent numbers of samples: {X.shape[0]} and {y.shape[0]}"
            )
        if X.dtype.kind == "f" and not np.isfinite(X).all():
            raise ValueError("X contains NaN or infinity")
        if first:
            self.n_features_in_ = X.shape[1]
        elif X.shape[1] != self.n_features_in_:
            raise ValueError(
                f"X has {X.shape[1]} features, but {type(self).__name__} is expecting "
                f"{self.n_features_in_} features as input"
            )
        return X, y

    def _prepare(self, X: np.ndarray) -> np.ndarray:
        """Validated ``X`` in the trees' input form: bins (uint8) or float32, C order."""
        if self._kind_ != "hist":
            return np.ascontiguousarray(X, dtype=np.float32)
        if self.bin_edges_ is None:
            if X.dtype != np.uint8:
                if not np.all((X >= 0) & (X <= 255) & (X == np.floor(X))):
                    raise ValueError(
                        "the forest was fitted on uint8 features: X must hold integers in 0..255"
                    )
            return np.ascontiguousarray(X, dtype=np.uint8)
        Xb = np.empty(X.shape, dtype=np.uint8)
        for j, edges in enumerate(self.bin_edges_):
            Xb[:, j] = np.searchsorted(edges, X[:, j], side="left")
        return Xb

    def _append(self, X: np.ndarray, y: np.ndarray) -> None:
        """Add samples to the buffer (reservoir sampling once ``buffer_size`` is reached)."""
        n_new = X.shape[0]
        seen = self.n_samples_seen_
        cap = self.buffer_size
        n_buf = self.n_buffer_
        n_direct = n_new if cap is None else max(0, min(n_new, cap - n_buf))
        distinct = self._distinct_
        u = distinct.ids(X, y) if distinct is not None else None
        if n_direct:
            self._reserve(n_buf + n_direct)
            self._buf_X_[n_buf : n_buf + n_direct] = X[:n_direct]
            self._buf_y_[n_buf : n_buf + n_direct] = y[:n_direct]
            if u is not None:
                self._buf_u_[n_buf : n_buf + n_direct] = u[:n_direct]
                distinct.add(u[:n_direct])
            n_buf += n_direct
        if n_direct < n_new:
            # Algorithm R: the sample of global index k replaces slot j ~ U{0..k} if j < cap.
            k = seen + np.arange(n_direct, n_new)
            j = self.random_state_.integers(0, k + 1)
            keep = j < cap
            src = np.flatnonzero(keep) + n_direct
            dst = j[keep]
            if dst.size:
                # When two samples hit the same slot the later one wins, as in sequence.
                last = dst.size - 1 - np.unique(dst[::-1], return_index=True)[1]
                self._buf_X_[dst[last]] = X[src[last]]
                self._buf_y_[dst[last]] = y[src[last]]
                if u is not None:
                    distinct.remove(self._buf_u_[dst[last]])
                    self._buf_u_[dst[last]] = u[src[last]]
                    distinct.add(u[src[last]])
        self.n_buffer_ = n_buf
        self.n_samples_seen_ = seen + n_new

    def _reserve(self, n: int) -> None:
        capacity = self._buf_X_.shape[0]
        if n <= capacity:
            return
        new_cap = max(n, 2 * capacity, 1024)
        if self.buffer_size is not None:
            new_cap = min(new_cap, self.buffer_size)
        X = np.empty((new_cap, self._buf_X_.shape[1]), dtype=self._buf_X_.dtype)
        y = np.empty(new_cap, dtype=np.int8)
        u = np.empty(new_cap, dtype=np.int32)
        X[: self.n_buffer_] = self._buf_X_[: self.n_buffer_]
        y[: self.n_buffer_] = self._buf_y_[: self.n_buffer_]
        u[: self.n_buffer_] = self._buf_u_[: self.n_buffer_]
        self._buf_X_, self._buf_y_, self._buf_u_ = X, y, u

    @property
    def buffer_X_(self) -> np.ndarray:
        """(n_buffer_, d) view of the buffered samples: uint8 bins for ``"hist"``, else float32."""
        if not hasattr(self, "_buf_X_"):
            raise AttributeError("buffer_X_: the forest has not been fitted")
        return self._buf_X_[: self.n_buffer_]

    @property
    def buffer_y_(self) -> np.ndarray:
        """(n_buffer_,) int8 view of the buffered labels."""
        if not hasattr(self, "_buf_y_"):
            raise AttributeError("buffer_y_: the forest has not been fitted")
        return self._buf_y_[: self.n_buffer_]

    def _train_tree(self, k: int) -> None:
        rng = self.random_state_
        n = self.n_buffer_
        m = min(n, max(1, int(round(self.subsample * n))))
        seed = int(rng.integers(_SEED_HIGH))
        out = None  # the left-out samples, when they are drawn instead of the kept ones
        if m == n:
            idx = np.arange(n)
        elif 2 * m < n:
            idx = np.sort(rng.choice(n, m, replace=False))
        else:  # cheaper: draw the n - m left-out samples
            out = rng.choice(n, n - m, replace=False, shuffle=False)
            idx = None
        d = self.n_features_in_
        if self._kind_ == "hist":
            if _n_candidates(self.max_features, d) >= d:
                tree = self._grow_distinct(idx, out, seed)
            else:
                tree = self._grow_distinct_sampled(idx, out, seed)
            compact = _compact_hist_tree(tree)
            self.estimators_[k] = tree
            self._compact_[k] = compact
            return
        if idx is None:
            keep = np.ones(n, dtype=bool)
            keep[out] = False
            idx = np.flatnonzero(keep)
        max_features = self.max_features
        if _is_int(max_features):
            max_features = min(int(max_features), d)
        tree = _sklearn_tree(self._kind_)(
            max_depth=self.max_depth,
            max_features=max_features,
            min_samples_split=self.min_samples_split,
            random_state=seed,
        )
        tree.fit(self._buf_X_[idx], self._buf_y_[idx], check_input=False)
        self.estimators_[k] = tree
        self._compact_[k] = _compact_sklearn_tree(tree)

    def _drawn_weights(self, idx: np.ndarray | None, out: np.ndarray | None) -> np.ndarray:
        """(n_distinct,) int64: the copies of each distinct row among buffer samples
        ``idx``, or among all buffer samples but ``out``."""
        distinct = self._distinct_
        if idx is not None:
            return np.bincount(self._buf_u_[idx], minlength=distinct.n)
        w = distinct.count.copy()
        if out is not None:
            w -= np.bincount(self._buf_u_[out], minlength=distinct.n)
        return w

    def _grow_distinct_sampled(
        self, idx: np.ndarray | None, out: np.ndarray | None, seed: int
    ) -> HistTree:
        """A ``"hist"`` tree of ``max_features`` random candidates per node
        (:func:`_build_hist_tree`) on buffer samples ``idx`` (or all but ``out``), grown
        on their distinct rows, each weighted by how often it was drawn: the tree grown
        on the drawn samples themselves, at the cost of the distinct rows."""
        distinct = self._distinct_
        w = self._drawn_weights(idx, out)
        arrays = _build_hist_tree(
            distinct.X,
            distinct.y,
            w,
            np.flatnonzero(w),
            -1 if self.max_depth is None else int(self.max_depth),
            _n_candidates(self.max_features, self.n_features_in_),
            int(self.min_samples_split),
            seed,
        )
        return HistTree(*arrays[:4], depth=int(arrays[4]))

    def _grow_distinct(self, idx: np.ndarray | None, out: np.ndarray | None, seed: int) -> HistTree:
        """A ``"hist"`` tree of all candidate features on buffer samples ``idx`` (or all
        but ``out``), grown on their distinct rows, each weighted by how often it was
        drawn.  The root's histograms are the buffer's minus those of the rows left out
        when those are fewer than the rows drawn (the same counts, fewer to add)."""
        distinct = self._distinct_
        max_depth = -1 if self.max_depth is None else int(self.max_depth)
        hist = _hist_space(self.n_features_in_, max_depth)
        if idx is not None and len(idx) < self.n_buffer_:
            w = np.bincount(self._buf_u_[idx], minlength=distinct.n)
            rows = np.flatnonzero(w)
            ready = False
        else:
            empty = np.zeros(0, np.int64)
            w, rows, ready = _kept_rows(
                distinct.X,
                distinct.y,
                self._buf_u_,
                empty if out is None else out,
                distinct.count,
                distinct.hist,
                hist[0],
            )
        arrays = _grow_weighted(
            distinct.X,
            distinct.y,
            w.astype(np.int32, copy=False),
            rows,
            max_depth,
            int(self.min_samples_split),
            seed,
            hist,
            ready,
            _SMALL_ROWS,
            _reciprocal_table(self.n_buffer_),  # the total weight is at most this
        )
        return HistTree(*arrays[:4], depth=int(arrays[4]))

    # -------------------------------------------------------------- prediction
    def _check_predict_X(self, X: Any) -> np.ndarray:
        """``X`` as a 2-D numeric array with ``n_features_in_`` finite columns."""
        X_arr = np.asarray(X)
        if X_arr.ndim != 2:
            raise ValueError(f"X must be 2-D of shape (n, d), got shape {X_arr.shape}")
        if X_arr.shape[1] != self.n_features_in_:
            raise ValueError(
                f"X has {X_arr.shape[1]} features, but {type(self).__name__} is expecting "
                f"{self.n_features_in_} features as input"
            )
        if X_arr.dtype.kind not in "biuf":
            try:
                X_arr = X_arr.astype(np.float64)
            except (TypeError, ValueError):
                raise ValueError(f"X must be numeric, got dtype {X_arr.dtype}") from None
        if X_arr.dtype.kind == "f" and not np.isfinite(X_arr).all():
            raise ValueError("X contains NaN or infinity")
        return X_arr

    def tree_votes(self, X: np.ndarray) -> np.ndarray:
        """Number of trees voting salient for each sample.

        With ``vote_cache > 0`` the per-tree votes on ``X`` are remembered (with a copy
        of its content, compared in full), and a later call on the same samples only
        evaluates the trees retrained since: re-evaluating the stored frames of the regions after an
        update costs ``trees_per_update`` trees instead of ``n_estimators``.  Results
        are identical with and without the cache.

        Parameters
        ----------
        X : array of shape (n, d), uint8 or float

        Returns
        -------
        ndarray of shape (n,), int32

        Raises
        ------
        sklearn.exceptions.NotFittedError
            Before the first call to :meth:`partial_fit`.
        ValueError
            If ``X`` is not 2-D, has another number of features or non-finite values.
        """
        if getattr(self, "waiting_", False):
            return np.zeros(self._check_predict_X(X).shape[0], dtype=np.int32)
        if not hasattr(self, "estimators_"):
            from sklearn.exceptions import NotFittedError

            raise NotFittedError(
                f"This {type(self).__name__} instance is not fitted yet. Call 'partial_fit' "
                "or 'fit' with appropriate arguments before using this estimator."
            )
        Xp = self._prepare(self._check_predict_X(X))
        n = Xp.shape[0]
        n_trees = len(self._compact_)
        if n == 0:
            return np.zeros(0, dtype=np.int32)
        node = np.empty(n, dtype=np.int32)
        if not self.vote_cache or n_trees * n > _CACHE_MAX_BYTES // 4:
            votes = np.zeros(n, dtype=np.int32)
            for k in range(n_trees):
                _tree_add_votes(Xp, self._compact_[k], votes, node)
            return votes
        cache = self._vote_cache_
        flat = Xp.reshape(-1)
        key = (Xp.shape, Xp.dtype.str, flat[:: max(1, flat.size // _KEY_BYTES)].tobytes())
        content = Xp.tobytes()
        entry = cache.pop(key, None)
        if entry is not None and entry[3] != content:
            self._cache_bytes_ -= _entry_bytes(entry)
            entry = None  # another sample set of the same key: replaced
        added = entry is None
        if added:
            per_tree = np.zeros((n_trees, n), dtype=np.int32)
            total = np.zeros(n, dtype=np.int32)
            stale = np.arange(n_trees)
        else:
            stamps, per_tree, total, _ = entry
            stale = np.flatnonzero(stamps != self._stamps_)
        for k in stale.tolist():
            compact = self._compact_[k]
            if len(compact) == 3:  # packed nodes (see _compact_hist_tree)
                _replace_votes_packed(Xp, *compact, per_tree[k], total, node)
            else:
                _replace_votes(Xp, *compact, per_tree[k], total, node)
        entry = (self._stamps_.copy(), per_tree, total, content)
        cache[key] = entry
        self._cache_bytes_ += _entry_bytes(entry) if added else 0
        while len(cache) > self.vote_cache or self._cache_bytes_ > _CACHE_MAX_BYTES:
            _, old = cache.popitem(last=False)
            self._cache_bytes_ -= _entry_bytes(old)
        return total.copy()

    def saliency(self, X: np.ndarray) -> np.ndarray:
        """Fraction of trees voting salient.

        Parameters
        ----------
        X : array of shape (n, d), uint8 or float

        Returns
        -------
        ndarray of shape (n,), float64
            Values in {0, 1/n_estimators, ..., 1}.

        Raises
        ------
        sklearn.exceptions.NotFittedError
            Before the first call to :meth:`partial_fit`.
        """
        votes = self.tree_votes(X)
        return votes / float(len(getattr(self, "estimators_", ())) or self.n_estimators)

    def predict_proba(self, X: np.ndarray) -> np.ndarray:
        """Class probabilities: column 1 is the saliency (fraction of salient votes).

        Parameters
        ----------
        X : array of shape (n, d), uint8 or float

        Returns
        -------
        ndarray of shape (n, 2), float64
            ``[1 - s, s]`` with ``s`` = :meth:`saliency`.

        Raises
        ------
        sklearn.exceptions.NotFittedError
            Before the first call to :meth:`partial_fit`.
        """
        s = self.saliency(X)
        return np.column_stack([1.0 - s, s])

    def predict(self, X: np.ndarray) -> np.ndarray:
        """Labels: 1 (salient) where the saliency is at least 0.5, else 0.

        Parameters
        ----------
        X : array of shape (n, d), uint8 or float

        Returns
        -------
        ndarray of shape (n,), int64
        """
        return (self.saliency(X) >= 0.5).astype(np.int64)


__all__ = [
    "CLASSES",
    "TREE_KINDS",
    "HistTree",
    "NotFittedError",  # noqa: F822 (module __getattr__: imported from scikit-learn when asked)
    "OnlineRandomForest",
    "is_not_fitted_error",
]
