"""Tests of the action-selection planner (paper Section III-E, Eqs. 5-7)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from rliac.errors import ConfigError
from rliac.explore._random import splitmix64
from rliac.explore.planner import (
    ACTIONS,
    LEARN,
    Planner,
    PlannerParams,
    _paper_kernel,
    exact_q,
    greedy_action,
    tied_actions,
    time_aware_q,
)

UP, DOWN, LEFT, RIGHT, STAY = range(5)
STEPS = {UP: (-1, 0), DOWN: (1, 0), LEFT: (0, -1), RIGHT: (0, 1)}


def random_graph(rng: np.random.Generator, n: int, p_extra: float = 0.5):
    """A connected navigation graph on ``n`` grid cells: ``(neighbours, travel_time_s)``.

    A random polyomino grown cell by cell (its growth edges form a spanning tree), plus
    each other pair of adjacent cells with probability ``p_extra``; moves are symmetric
    with the same travel time (4-16 s) both ways; moves that are not allowed and stay
    point to the region itself and cost 4-16 s.
    """
    cells = [(0, 0)]
    index = {(0, 0): 0}
    edges = set()
    while len(cells) < n:
        r, c = cells[rng.integers(len(cells))]
        dr, dc = STEPS[int(rng.integers(4))]
        cell = (r + dr, c + dc)
        if cell not in index:
            index[cell] = len(cells)
            cells.append(cell)
            edges.add(frozenset((index[(r, c)], index[cell])))
    for (r, c), i in index.items():
        for dr, dc in ((1, 0), (0, 1)):
            j = index.get((r + dr, c + dc))
            if j is not None and rng.random() < p_extra:
                edges.add(frozenset((i, j)))
    nb = np.tile(np.arange(n)[:, None], (1, 5))
    tt = rng.uniform(4.0, 16.0, size=(n, 5))
    times = {e: rng.uniform(4.0, 16.0) for e in sorted(edges, key=sorted)}
    for (r, c), i in index.items():
        for m, (dr, dc) in STEPS.items():
            j = index.get((r + dr, c + dc))
            if j is not None and frozenset((i, j)) in edges:
                nb[i, m] = j
                tt[i, m] = times[frozenset((i, j))]
    return nb, tt


def random_reward(rng: np.random.Generator, n: int) -> np.ndarray:
    """Learning progress: mostly small (some negative), some R-MAX-like (about 100)."""
    lp = rng.uniform(-0.2, 1.0, n)
    rmax = rng.random(n) < 0.15
    lp[rmax] = 100.0 + rng.random(rmax.sum())
    return lp


def chain(n: int):
    """Regions ``0..n-1`` in a row (left/right), every move and stay 8 s."""
    nb = np.tile(np.arange(n)[:, None], (1, 5))
    nb[1:, LEFT] = np.arange(n - 1)
    nb[:-1, RIGHT] = np.arange(1, n)
    tt = np.full((n, 5), 8.0)
    return nb, tt


def distinct_gap(q_row: np.ndarray) -> float:
    """Gap between the best and the second-best distinct value, relative to the row."""
    scale = max(np.abs(q_row).max(), 1e-300)
    top = q_row.max()
    below = q_row[q_row < top - 1e-12 * scale]
    return np.inf if below.size == 0 else (top - below.max()) / scale


# ---------------------------------------------------------------------------------------
# Paper mode against the exact fixed point


def test_paper_agrees_with_exact_on_random_graphs():
    rng = np.random.default_rng(20160601)
    agree = total = excluded = 0
    for _ in range(220):
        n = int(rng.integers(5, 41))
        nb, tt = random_graph(rng, n)
        lp = random_reward(rng, n)
        paper = Planner(nb, tt, PlannerParams(), seed=int(rng.integers(2**31)))
        q_exact = exact_q(nb, lp, 0.1)
        states = rng.choice(n, size=min(n, 8), replace=False)
        for s in states:
            if distinct_gap(q_exact[s]) < 1e-6:
                excluded += 1
                continue
            total += 1
            agree += paper.act(int(s), lp) in tied_actions(q_exact[s])
    assert total >= 1000
    assert agree / total >= 0.99, f"paper/exact agreement {agree}/{total} ({excluded} excluded)"


def test_paper_q_converges_to_exact_on_visited_pairs():
    rng = np.random.default_rng(3)
    nb, tt = random_graph(rng, 30)
    lp = random_reward(rng, 30)
    q_paper = Planner(nb, tt, seed=1).q_values(0, lp)
    q_exact = exact_q(nb, lp, 0.1)
    np.testing.assert_allclose(q_paper, q_exact, rtol=1e-9, atol=1e-12)


def _every_assignment(nb6, cost6, r6, start, gamma, episodes, horizon, cap, epsilon, greedy, seed):
    """The paper's episodes as the plain loop: every action makes its Eq. 6 assignment,
    one step at a time (the reference the compiled kernel must match to the bit)."""
    n = nb6.shape[0]
    q = np.zeros((n, 6))
    state = seed
    updates = 0
    for _ in range(episodes):
        s, t, k = start, 0.0, 0
        while t < horizon and k < cap:
            state, z = splitmix64(np.uint64(state))
            if greedy and float(int(z) >> 11) * 2.0**-53 >= epsilon:
                tied = tied_actions(q[s])  # a tie: one more draw picks among the tied
                if len(tied) > 1:
                    state, z = splitmix64(np.uint64(state))
                    a = int(tied[(int(z) >> 32) * len(tied) >> 32])
                else:
                    a = int(tied[0])
            else:
                if greedy:
                    state, z = splitmix64(np.uint64(state))
                a = int((int(z) >> 32) * 6 >> 32)
            s2 = nb6[s, a]
            m = max(max(max(q[s2, 0], q[s2, 1]), max(q[s2, 2], q[s2, 3])), max(q[s2, 4], q[s2, 5]))
            q[s, a] = r6[s, a] + gamma * m
            t += cost6[s, a]
            s = s2
            k += 1
        updates += k
    return q, updates


def _kernel_case(rng, n, *, zero_costs, zero_rewards, greedy, horizons, caps, episodes):
    """Arguments of :func:`_paper_kernel` for a random graph of ``n`` regions: some free
    moves and some zero rewards if asked, uniform or epsilon-greedy (0.5) behaviour, a
    horizon and a step cap drawn from the given choices."""
    nb, tt = random_graph(rng, n)
    if zero_costs:
        tt[rng.random(tt.shape) < 0.3] = 0.0
    lp = random_reward(rng, n)
    if zero_rewards:
        lp[rng.random(n) < 0.5] = 0.0
    nb6 = np.column_stack([nb, np.arange(n)]).astype(np.int64)
    cost6 = np.column_stack([tt, np.ones(n)])
    r6 = np.zeros((n, 6))
    r6[:, LEARN] = lp
    epsilon = 0.5 if greedy else 1.0
    horizon = float(rng.choice(horizons))
    cap = int(rng.choice(caps))
    gamma = float(rng.choice([0.1, 0.3, 0.9]))
    start = int(rng.integers(n))
    seed = int(rng.integers(2**62))
    return (nb6, cost6, r6, start, gamma, episodes, horizon, cap, epsilon, greedy, seed)


@pytest.mark.parametrize("case", range(24))
def test_the_compiled_episodes_make_every_assignment_to_the_bit(case):
    # The kernel skips assignments that would write the bits already there and walks two
    # steps at a time; the Q matrix and the count of updates must be those of the plain
    # loop: uniform and epsilon-greedy behaviour, negative and zero rewards, zero-cost
    # moves (the step cap binds), episodes that end after an odd or even number of steps.
    rng = np.random.default_rng(100 + case)
    n = int(rng.integers(2, 13))
    args = _kernel_case(
        rng,
        n,
        zero_costs=case % 4 == 1,
        zero_rewards=case % 6 == 2,
        greedy=case % 3 == 0,
        horizons=[0.5, 1.0, 7.0, 60.0, 400.0],
        caps=[1, 2, 3, 50, 10_000],
        episodes=int(rng.integers(1, 40)),
    )
    q_ref, updates_ref = _every_assignment(*args)
    q, updates = _paper_kernel(*args, False)
    assert updates == updates_ref
    np.testing.assert_array_equal(q.view(np.int64), q_ref.view(np.int64))
    # stopped once every pair an episode could visit is assigned and none is stale
    q_settled, simulated = _paper_kernel(*args, True)
    assert simulated <= updates_ref
    np.testing.assert_array_equal(q_settled.view(np.int64), q_ref.view(np.int64))


def test_settled_episodes_stop_early_with_the_same_q_to_the_bit():
    # At the paper's scale a decision's Q settles within a few episodes; the kernel then
    # stops (every pair an episode could reach is assigned, none stale).  The Q matrix
    # must be that of all the episodes, to the bit: graphs far larger than the horizon
    # can cross (some regions never reached), zero-cost moves with a step cap,
    # epsilon-greedy behaviour, zero and negative rewards.
    stopped = paper_like = 0
    for case in range(40):
        rng = np.random.default_rng(500 + case)
        args = _kernel_case(
            rng,
            int(rng.integers(2, 60)),
            zero_costs=case % 5 == 1,
            zero_rewards=case % 7 == 2,
            greedy=case % 4 == 0,
            horizons=[30.0, 200.0, 3600.0, 3600.0],
            caps=[5, 10_000, 10_000],
            episodes=300,
        )
        q_full, every = _paper_kernel(*args, False)
        q, simulated = _paper_kernel(*args, True)
        np.testing.assert_array_equal(q.view(np.int64), q_full.view(np.int64))
        assert simulated <= every
        horizon, cap, greedy = args[6], args[7], args[9]
        if not greedy and horizon == 3600.0 and cap == 10_000:  # the paper's settings
            paper_like += 1
            stopped += simulated < every
    assert paper_like >= 8
    assert stopped >= 0.75 * paper_like, f"{stopped} of {paper_like} decisions stopped early"


def test_exact_matches_shortest_path_closed_form():
    # With constant rewards the optimal plan is: walk a shortest path to a region j and
    # learn there forever, V(s) = max(0, max_j gamma^hops(s, j) * r_j / (1 - gamma)); the
    # time-aware extension is the same with gamma_per_s^(travel time).
    rng = np.random.default_rng(11)
    for _ in range(20):
        n = int(rng.integers(5, 41))
        nb, tt = random_graph(rng, n)
        lp = random_reward(rng, n)
        rows = np.repeat(np.arange(n), 4)
        cols = nb[:, :4].ravel()
        keep = rows != cols
        hops = shortest_path(
            csr_matrix((np.ones(keep.sum()), (rows[keep], cols[keep])), shape=(n, n))
        )
        secs = shortest_path(
            csr_matrix((tt[:, :4].ravel()[keep], (rows[keep], cols[keep])), shape=(n, n))
        )
        v = np.maximum(0.0, (0.1**hops * lp / 0.9).max(axis=1))
        q = exact_q(nb, lp, 0.1)
        atol = 1e-10 * np.abs(lp).max()
        np.testing.assert_allclose(q.max(axis=1), v, rtol=1e-10, atol=atol)
        np.testing.assert_allclose(q[:, LEARN], lp + 0.1 * v, rtol=1e-10, atol=atol)
        g = 0.9
        v_t = np.maximum(0.0, (g**secs * lp / (1 - g)).max(axis=1))
        q_t = time_aware_q(nb, tt, lp, g, 1.0)
        atol = 1e-9 * np.abs(lp).max()
        np.testing.assert_allclose(q_t.max(axis=1), v_t, rtol=1e-9, atol=atol)
        np.testing.assert_allclose(q_t[:, :5], g**tt * v_t[nb], rtol=1e-9, atol=atol)


# ---------------------------------------------------------------------------------------
# Hand-made cases


@pytest.mark.parametrize("mode", ["paper", "exact", "time_aware"])
def test_single_high_progress_region(mode):
    nb, tt = chain(5)
    lp = np.full(5, 0.01)
    lp[3] = 10.0
    planner = Planner(nb, tt, PlannerParams(mode=mode), seed=0)
    assert planner.act(2, lp) == RIGHT
    assert planner.act(4, lp) == LEFT
    assert planner.act(3, lp) == LEARN


@pytest.mark.parametrize("mode", ["paper", "exact", "time_aware"])
def test_all_rewards_zero_learns_with_the_first_rule(mode):
    # Every Q is 0: the fixed tie-break prefers learn (then the lowest index).
    nb, tt = chain(4)
    planner = Planner(nb, tt, PlannerParams(mode=mode, ties="first"), seed=0)
    q = planner.q_values(1, np.zeros(4))
    assert np.all(q == 0.0)
    assert all(planner.act(s, np.zeros(4)) == LEARN for s in range(4))


def test_tie_break_first():
    def first(q):
        return greedy_action(q, ties="first")

    assert first(np.zeros(6)) == LEARN
    assert first([1.0, 2.0, 2.0, 0.0, 2.0, 1.0]) == DOWN
    assert first([1.0, 2.0, 2.0, 0.0, 2.0, 2.0 - 1e-12]) == LEARN  # within 1e-9
    assert first([1.0, 2.0, 2.0, 0.0, 2.0, 2.0 - 1e-6]) == DOWN
    assert first([-3.0, -1.0, -2.0, -1.0, -1.0, -5.0]) == DOWN
    assert ACTIONS[LEARN] == "learn"


@pytest.mark.parametrize("mode", ["paper", "exact"])
def test_gamma_effect_by_hand(mode):
    # Regions 0 - 1 - 2 in a row; the robot is in 0 (LP 0.5), region 2 is two moves away.
    # gamma = 0.1:  V2 = r2 / 0.9,  V1 = 0.1 V2,  V0 = max(0.5 / 0.9, 0.1 V1)
    #   r2 = 10:  V2 = 11.11, V1 = 1.111, V0 = 0.5556
    #             Q(0, learn) = 0.5 + 0.1 V0 = 0.5556 > Q(0, right) = 0.1 V1 = 0.1111
    #   r2 = 100: V2 = 111.1, V1 = 11.11, V0 = 0.1 V1 = 1.111
    #             Q(0, right) = 1.111 > Q(0, learn) = 0.5 + 0.1 V0 = 0.6111
    nb, tt = chain(3)
    planner = Planner(nb, tt, PlannerParams(mode=mode), seed=0)
    lp = np.array([0.5, 0.0, 10.0])
    q = planner.q_values(0, lp)
    v0 = 0.5 / 0.9
    np.testing.assert_allclose(q[0, LEARN], 0.5 + 0.1 * v0, rtol=1e-9)
    np.testing.assert_allclose(q[0, RIGHT], 0.1 * 0.1 * 10.0 / 0.9, rtol=1e-9)
    np.testing.assert_allclose(q[0, [UP, DOWN, LEFT, STAY]], 0.1 * v0, rtol=1e-9)
    assert planner.act(0, lp) == LEARN
    lp[2] = 100.0
    q = planner.q_values(0, lp)
    v0 = 0.1 * 0.1 * 100.0 / 0.9
    np.testing.assert_allclose(q[0, RIGHT], v0, rtol=1e-9)
    np.testing.assert_allclose(q[0, LEARN], 0.5 + 0.1 * v0, rtol=1e-9)
    np.testing.assert_allclose(q[0, LEARN], 0.5 + 1 / 9, rtol=1e-9)
    assert planner.act(0, lp) == RIGHT


def star_graph():
    """Region 0 between a far region 1 (left, 16 s) and a near region 2 (right, 4 s)."""
    nb = np.tile(np.arange(3)[:, None], (1, 5))
    tt = np.full((3, 5), 4.0)
    nb[0, LEFT], nb[1, RIGHT] = 1, 0
    tt[0, LEFT] = tt[1, RIGHT] = 16.0
    nb[0, RIGHT], nb[2, LEFT] = 2, 0
    tt[0, RIGHT] = tt[2, LEFT] = 4.0
    return nb, tt


def test_travel_time_matters_only_to_time_aware():
    nb, tt = star_graph()
    lp = np.array([0.0, 1.0, 1.0])
    # time_aware (the extension): the near region wins.
    ta = Planner(nb, tt, PlannerParams(mode="time_aware"))
    q = ta.q_values(0, lp)
    assert q[0, RIGHT] > q[0, LEFT] * 1.5
    assert ta.act(0, lp) == RIGHT
    # exact: gamma per action, travel time plays no role -> an exact tie, broken towards
    # the lowest index (left, the far region) by the first rule, at random by default.
    ex = Planner(nb, tt, PlannerParams(mode="exact", ties="first"))
    q = ex.q_values(0, lp)
    assert q[0, LEFT] == q[0, RIGHT]
    assert ex.act(0, lp) == LEFT
    rand = Planner(nb, tt, PlannerParams(mode="exact"), seed=1)
    assert {rand.act(0, lp) for _ in range(50)} == {LEFT, RIGHT}
    # paper, horizon 3600 s: the same tie, up to the convergence of the episodes.
    pa = Planner(nb, tt, PlannerParams(ties="first"), seed=0)
    q = pa.q_values(0, lp)
    np.testing.assert_allclose(q[0, LEFT], q[0, RIGHT], rtol=1e-9)
    assert pa.act(0, lp) == LEFT
    # paper, horizon 10 s: the far region is never reached within the horizon, so no
    # learn is ever simulated there and only the near region has value.  Travel time
    # enters the paper's method through the horizon alone.
    short = Planner(nb, tt, PlannerParams(horizon_s=10.0), seed=0)
    q = short.q_values(0, lp)
    assert q[1].max() == 0.0 and q[0, LEFT] == 0.0
    assert q[0, RIGHT] > 0.0
    assert short.act(0, lp) == RIGHT


# ---------------------------------------------------------------------------------------
# Determinism, behaviour policies, step cap


def test_paper_mode_is_deterministic():
    rng = np.random.default_rng(5)
    nb, tt = random_graph(rng, 25)
    lp = random_reward(rng, 25)
    a = Planner(nb, tt, seed=42)
    b = Planner(nb, tt, seed=42)
    c = Planner(nb, tt, rng=np.random.default_rng(42))
    for s in (0, 7, 3):
        qa, qb, qc = a.q_values(s, lp), b.q_values(s, lp), c.q_values(s, lp)
        assert np.array_equal(qa, qb) and np.array_equal(qa, qc)
    assert a.act(4, lp) == b.act(4, lp)


def test_different_seeds_differ_only_on_near_ties():
    # With the paper's budget (1000 episodes x 3600 s, some 4 10^5 updates) the episodes
    # drive every reachable pair to the floating-point fixed point, so different seeds
    # give (in practice) the same Q; a decision may differ only where the exact Q values
    # nearly tie.  With a tiny budget the seed visibly changes Q.
    rng = np.random.default_rng(6)
    for _ in range(30):
        n = int(rng.integers(5, 41))
        nb, tt = random_graph(rng, n)
        lp = random_reward(rng, n)
        p1, p2 = Planner(nb, tt, seed=1), Planner(nb, tt, seed=2)
        q_exact = exact_q(nb, lp, 0.1)
        for s in rng.choice(n, size=min(n, 4), replace=False):
            q1, q2 = p1.q_values(int(s), lp), p2.q_values(int(s), lp)
            np.testing.assert_allclose(q1, q2, rtol=1e-9, atol=1e-12)
            if greedy_action(q1[s], ties="first") != greedy_action(q2[s], ties="first"):
                assert distinct_gap(q_exact[s]) < 1e-6
    nb, tt = random_graph(rng, 30)
    lp = random_reward(rng, 30)
    tiny = PlannerParams(episodes=2, horizon_s=60.0)
    q1 = Planner(nb, tt, tiny, seed=1).q_values(0, lp)
    q2 = Planner(nb, tt, tiny, seed=2).q_values(0, lp)
    assert not np.array_equal(q1, q2)


def test_epsilon_greedy_behaviour():
    rng = np.random.default_rng(8)
    nb, tt = random_graph(rng, 20)
    lp = random_reward(rng, 20)
    params = PlannerParams(behaviour="epsilon_greedy", epsilon_behaviour=0.5)
    planner = Planner(nb, tt, params, seed=3, settle=False)
    q_exact = exact_q(nb, lp, 0.1)
    for s in range(20):
        if distinct_gap(q_exact[s]) > 1e-6:
            assert planner.act(s, lp) in tied_actions(q_exact[s])
    assert planner.last_updates > 1000 * 100


def test_step_cap_stops_zero_cost_loops():
    # Greedy behaviour (epsilon 0), negative reward, free moves: after the first learn the
    # greedy move 'up' (not allowed -> stay, 0 s) loops forever without the cap.
    nb, tt = chain(2)
    tt[:] = 0.0
    params = PlannerParams(
        behaviour="epsilon_greedy", epsilon_behaviour=0.0, episodes=3, horizon_s=100.0
    )
    planner = Planner(nb, tt, params, seed=0, settle=False)
    planner.q_values(0, np.array([-1.0, -1.0]))
    assert planner.last_updates == 3 * 100  # default cap: horizon / learn time
    capped = Planner(nb, tt, dataclasses.replace(params, max_steps_per_episode=7), settle=False)
    capped.q_values(0, np.array([-1.0, -1.0]))
    assert capped.last_updates == 3 * 7


def test_episode_length_follows_the_horizon():
    nb, tt = chain(3)  # every move 8 s, learn 1 s: uniform actions average 41/6 s
    planner = Planner(nb, tt, PlannerParams(episodes=200), seed=0, settle=False)
    planner.q_values(1, np.ones(3))
    per_episode = planner.last_updates / 200
    assert abs(per_episode - 3600 / (41 / 6)) < 10


# ---------------------------------------------------------------------------------------
# Bad inputs and configuration


def test_bad_graphs():
    nb, tt = chain(4)
    bad = nb.copy()
    bad[0, UP] = 4
    with pytest.raises(ValueError, match=r"neighbours\[0, 0\] = 4 is not a region index"):
        Planner(bad, tt)
    bad[0, UP] = -1
    with pytest.raises(ValueError, match="not a region index"):
        Planner(bad, tt)
    with pytest.raises(ValueError, match=r"neighbours must have shape \(S, 5\)"):
        Planner(nb[:, :4], tt[:, :4])
    with pytest.raises(ValueError, match="neighbours must have shape"):
        Planner(nb.ravel(), tt)
    with pytest.raises(ValueError, match="integer region indices"):
        Planner(nb + 0.5, tt)
    bad = nb.copy()
    bad[2, STAY] = 1
    with pytest.raises(ValueError, match="stay"):
        Planner(bad, tt)
    with pytest.raises(ValueError, match=r"travel_time_s must have shape \(4, 5\)"):
        Planner(nb, tt[:3])
    neg = tt.copy()
    neg[1, RIGHT] = -2.0
    with pytest.raises(ValueError, match=r"travel_time_s\[1, 3\] = -2.0"):
        Planner(nb, neg)
    neg[1, RIGHT] = np.nan
    with pytest.raises(ValueError, match="finite"):
        Planner(nb, neg)


@pytest.mark.parametrize("mode", ["paper", "exact", "time_aware"])
def test_bad_rewards_and_states(mode):
    nb, tt = chain(4)
    planner = Planner(nb, tt, PlannerParams(mode=mode), seed=0)
    lp = np.ones(4)
    lp[2] = np.nan
    with pytest.raises(ValueError, match=r"reward\[2\] = nan"):
        planner.act(0, lp)
    with pytest.raises(ValueError, match=r"reward\[1\] = inf"):
        planner.q_values(0, [0.0, np.inf, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"reward must have shape \(4,\)"):
        planner.act(0, np.ones(5))
    with pytest.raises(ValueError, match="state 4 is not a region index"):
        planner.act(4, np.ones(4))
    with pytest.raises(ValueError, match="state must be an integer"):
        planner.act(1.0, np.ones(4))
    with pytest.raises(ValueError, match="seed or rng"):
        Planner(nb, tt, seed=1, rng=np.random.default_rng(1))


def test_params_from_config():
    assert PlannerParams.from_config({}) == PlannerParams()
    assert PlannerParams.from_config(None) == PlannerParams()
    p = PlannerParams()
    assert (p.mode, p.episodes, p.horizon_s, p.gamma, p.learn_time_s) == (
        "paper",
        1000,
        3600.0,
        0.1,
        1.0,
    )
    p = PlannerParams.from_config({"mode": "exact", "gamma_per_s": 0.8}, learn_time_s=2.5)
    assert (p.mode, p.gamma_per_s, p.learn_time_s) == ("exact", 0.8, 2.5)
    # the time-aware planner is a strategy's, not a value of the section
    with pytest.raises(ConfigError, match="'planner.mode': 'time_aware' is refused"):
        PlannerParams.from_config({"mode": "time_aware"})
    with pytest.raises(ConfigError, match="planner.horizon"):
        PlannerParams.from_config({"horizon": 100})
    with pytest.raises(ConfigError, match="planner.mode"):
        PlannerParams.from_config({"mode": "greedy"})
    with pytest.raises(ConfigError, match="planner.gamma"):
        PlannerParams.from_config({"gamma": 1.0})
    with pytest.raises(ConfigError, match="planner.episodes"):
        PlannerParams.from_config({"episodes": 0})
    with pytest.raises(ConfigError, match="planner.episodes"):
        PlannerParams.from_config({"episodes": 10.5})
    # the learn time is the world's (simulation.learn_time_s), not a key of this section
    with pytest.raises(
        ConfigError,
        match="'planner.learn_time_s' is no longer a key: .* is simulation.learn_time_s",
    ):
        PlannerParams.from_config({"learn_time_s": 1.0})
    with pytest.raises(ConfigError, match="simulation.learn_time_s: must be > 0"):
        PlannerParams.from_config({}, learn_time_s=0)
    with pytest.raises(ConfigError, match="simulation.learn_time_s: expected a number"):
        PlannerParams(learn_time_s="1")
    with pytest.raises(ConfigError, match="planner.epsilon_behaviour"):
        PlannerParams.from_config({"epsilon_behaviour": 0.5})  # behaviour is uniform
    with pytest.raises(ConfigError, match="planner.behaviour"):
        PlannerParams.from_config({"behaviour": "softmax"})
    with pytest.raises(ConfigError, match="planner.max_steps_per_episode"):
        PlannerParams.from_config({"max_steps_per_episode": 0})
    with pytest.raises(ConfigError, match="planner.gamma_per_s"):
        PlannerParams.from_config({"gamma_per_s": 1.0})
    with pytest.raises(ConfigError, match="'planner': expected a mapping"):
        PlannerParams.from_config([("mode", "paper")])


def _chi_square_uniform(counts):
    """p-value of counts against the uniform distribution (Pearson's chi-square)."""
    from scipy.stats import chisquare

    return chisquare(counts).pvalue


def test_random_ties_spread_evenly_over_the_tied_actions():
    # All six Q values equal: 6 000 decisions spread evenly (chi-square), no action wins
    rng = np.random.default_rng(33)
    counts = np.bincount([greedy_action(np.zeros(6), rng) for _ in range(6000)], minlength=6)
    assert _chi_square_uniform(counts) > 1e-3, counts
    assert counts.max() < 1.2 * 1000
    # three tied (within 1e-9 of the row's magnitude), three below: only the tied ones
    row = np.array([0.5, 0.5 - 1e-12, 0.2, 0.5, -1.0, 0.1])
    picks = np.array([greedy_action(row, rng) for _ in range(6000)])
    assert set(np.unique(picks)) == {0, 1, 3}
    assert _chi_square_uniform(np.bincount(picks, minlength=4)[[0, 1, 3]]) > 1e-3
    # one best: no draw, the same generator state
    before = rng.bit_generator.state
    assert greedy_action([0.0, 1.0, 0.0, 0.0, 0.0, 0.0], rng) == DOWN
    assert rng.bit_generator.state == before


@pytest.mark.parametrize("mode", ["paper", "exact", "time_aware"])
def test_planner_breaks_ties_at_random(mode):
    # Every reward <= 0 and the robot's own learn worth less than a move: every move
    # ties at 0 (disallowed moves are stays). The first rule always takes 'up'; random
    # ties spread the 6 000 decisions evenly over the five moves.
    nb, tt = chain(3)
    reward = np.array([-0.2, -0.1, -0.3])
    first = Planner(nb, tt, PlannerParams(mode=mode, ties="first"), seed=0)
    assert all(first.act(1, reward) == UP for _ in range(50))
    planner = Planner(nb, tt, PlannerParams(mode=mode), seed=5)
    counts = np.bincount([planner.act(1, reward) for _ in range(6000)], minlength=6)
    assert counts[LEARN] == 0
    assert _chi_square_uniform(counts[:LEARN]) > 1e-3, counts


def test_ties_key_checked():
    with pytest.raises(ConfigError, match="planner.ties"):
        PlannerParams(ties="last")
    with pytest.raises(ValueError, match="needs a generator"):
        greedy_action(np.zeros(6))
