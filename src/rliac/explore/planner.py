"""Action selection on the navigation graph: the Q-learning planner of RL-IAC.

The problem (paper Section III-E)
---------------------------------
The states are the ``S`` regions of the navigation graph.  In every region the robot
can take one of six actions: the five moves ``up, down, left, right, stay`` (indices
0-4), which take it to the adjacent region in that direction (a move the graph does
not allow points to the region itself, i.e. it becomes ``stay``), and ``learn``
(index 5), which grabs a frame and updates the learner without moving.  The graph is
given as two ``(S, 5)`` arrays: ``neighbours[s, m]``, the region reached from ``s`` by
move ``m`` (``neighbours[s, 4] == s``), and ``travel_time_s[s, m]``, the time in
seconds the move takes (the centroid distance over the speed).  ``learn`` takes
``learn_time_s`` (1 s in the paper).  The reward (Eq. 5) is the learning progress of
the region for ``learn`` and 0 for every move::

    r(s, learn) = reward[s],    r(s, m) = 0.

Modes
-----
``"paper"`` (the paper's method)
    Before every decision, ``episodes`` (1000) simulated episodes start in the robot's
    current region.  In each, the behaviour policy picks an action, the Q matrix is
    updated by Eq. 6 as the paper writes it -- a full replacement, no learning rate::

        Q(s_k, a_k) = r(s_k, a_k) + gamma * max_a' Q(s_{k+1}, a')

    and the simulated clock advances by the cost of the action (``learn_time_s`` or
    the move's travel time).  An episode takes actions while its clock is below
    ``horizon_s`` (3600 s), so its last action may end after the horizon.  Q starts
    at 0 and the rewards are constant during planning.  The robot then takes the
    greedy action on ``Q[current region]`` (Eq. 7).  The episode loop is compiled with
    numba.  Because the transitions are deterministic and the update is a full
    replacement, this is asynchronous value iteration on the pairs the episodes visit;
    it converges to the ``"exact"`` fixed point wherever the episodes go often enough.
    Pairs never visited keep ``Q = 0``.  Travel time enters only through the horizon:
    it limits which regions an episode reaches and how often it updates them, and
    ``gamma`` is applied per action, whatever the action's duration.
``"exact"``
    The fixed point of the same equations, by value iteration on all regions::

        Q(s, learn) = reward[s] + gamma * V(s),   Q(s, m) = gamma * V(neighbours[s, m]),
        V(s) = max_a Q(s, a),

    iterated from ``V = 0`` (a numba loop over the ``6 S`` pairs per sweep) until no
    ``V`` changes by more than ``1e-12`` of the largest ``|V|``; ``gamma < 1`` makes
    it a contraction, so with ``gamma = 0.1`` about 13 sweeps suffice.  No horizon, no
    episodes, no random numbers.  With ``gamma = 0.1`` and a few hundred actions per
    episode the horizon of the paper's mode is immaterial (``0.1**300``), so ``"exact"``
    is the limit the paper's simulation approximates.  Since the rewards are constant,
    the optimal plan is to walk a shortest path (in moves) to some region ``j`` and
    learn there for ever: ``V(s) = max(0, max_j gamma**hops(s, j) * reward[j] / (1 -
    gamma))``.  With ``gamma = 0.1`` a region ``k`` moves away is worth going to only if
    its progress is more than ``10**k`` times that of the current region.
``"time_aware"`` (an EXTENSION, not the paper's method)
    A semi-Markov version in which the discount depends on the duration ``dt`` of the
    action: ``gamma_per_s ** dt`` per action (``gamma_per_s`` per simulated second,
    default 0.9)::

        Q(s, learn) = reward[s] + gamma_per_s ** learn_time_s * V(s),
        Q(s, m) = gamma_per_s ** travel_time_s[s, m] * V(neighbours[s, m]),

    solved exactly by value iteration like ``"exact"``.  Travel time is then a real
    cost: of two regions with the same progress, the nearer in time is preferred.
    ``gamma`` and the horizon are not used.  With ``gamma_per_s = 0.9`` one second of
    learning is discounted like one step of the paper's mode with ``gamma = 0.9``, and
    a 10 s move by ``0.9**10 = 0.35``.

Behaviour policy (``"paper"`` mode)
-----------------------------------
``behaviour="uniform"`` (the default): every simulated action is drawn uniformly among
the six actions, whatever Q is; the paper does not name its behaviour policy, and a
uniform one explores every reachable pair, which is all the fixed-point argument needs.
``behaviour="epsilon_greedy"``: with probability ``epsilon_behaviour`` a uniform random
action, otherwise the greedy action on the current Q (same tie-break as below); the
authors' code uses 0.5.  ``"uniform"`` is ``"epsilon_greedy"`` with epsilon 1, and it
requires ``epsilon_behaviour == 1.0`` so that a configured epsilon is never ignored.

``max_steps_per_episode`` caps the actions of an episode.  ``None`` (the default) sets
the cap to ``ceil(horizon_s / c)``, with ``c`` the smallest non-zero action cost: the
most actions an episode can take when every action costs at least ``c``.  It never
binds when all costs are positive; it only stops episodes that loop on zero-cost
moves (for instance ``stay`` with a travel time of 0).

Random numbers
--------------
The planner owns a numpy ``Generator`` (``seed=`` or ``rng=``).  Every ``"paper"``
decision draws one 64-bit integer from it, which seeds a splitmix64 generator inside
the compiled episode loop (numba's global random state is left alone).  The sequence
of decisions is therefore deterministic for a given seed.

Cost
----
A ``"paper"`` decision's episodes simulate about ``episodes * horizon_s / (mean action
cost)`` actions, i.e. 4-8 10^5 with 4-16 s moves and uniform actions.  Q settles after a
few episodes (a few thousand assignments that change anything, ``gamma = 0.1``); after
that an action only walks the graph (draw the action, look up the next region, advance
the clock) and checks that the pair it updates is not stale.  And once every pair an
episode could reach within the horizon has been assigned and none is stale, no
assignment can change Q any more: the episodes stop there (``settle``, the default).
The Q matrix is the one all the episodes give, to the bit (tested against the loop that
makes every assignment of every episode), and the random numbers the rest would have
drawn are used by nothing else, since every decision seeds its own stream; so the runs
are the same, byte for byte.  A decision then simulates a few thousand actions instead
of a few hundred thousand (``benchmarks/bench_planner.py``).  When some reachable pair
is never visited (a region at the edge of the horizon, or an episode cap of a few
actions), every episode runs in full, at about 2.7 ns per action on one core.  The walk
is a chain of dependent loads; with the uniform behaviour it does not depend on Q and is
unrolled two steps at a time.  The exact modes take tens of microseconds.

Greedy action and ties (Eq. 7)
------------------------------
:func:`greedy_action` takes the largest ``Q[state, a]``.  Values within ``1e-9``
times the largest ``|Q[state, a]|`` of the best count as tied.  ``ties`` says how a tie
is broken:

``"random"`` (the default)
    uniformly at random among the tied actions, from the planner's own seeded
    generator (one draw per tied decision, none otherwise).  The authors' code adds
    uniform noise of at most ``10 * FLT_EPSILON`` to the Q row before its argmax, which
    breaks exact ties at random the same way.  The paper does not say.
``"first"``
    ``learn`` first, then the lowest index (``up`` before ``down`` ... before
    ``stay``): a fixed rule.  When every region's reward is <= 0 (signed learning
    progress, ``progress.sign: signed``), every move ties at 0 and this rule takes
    ``up`` for ever (a disallowed ``up`` is a stay), so the robot never learns again.

The same rule breaks the ties of the greedy behaviour policy inside the simulated
episodes (``behaviour="epsilon_greedy"``), there with the episode's splitmix64 stream.
The 10 % random-region choice of the paper's robot is the caller's business.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from rliac.errors import ConfigError
from rliac.explore._random import GOLDEN
from rliac.explore._random import splitmix64 as _splitmix64
from rliac.formats.actions import ACTIONS, LEARN, N_MOVES, STAY

__all__ = [
    "ACTIONS",
    "LEARN",
    "N_MOVES",
    "Planner",
    "PlannerParams",
    "exact_q",
    "greedy_action",
    "paper_q",
    "tied_actions",
    "time_aware_q",
]

MODES = ("paper", "exact", "time_aware")
_KEY_OF = {"learn_time_s": "simulation.learn_time_s"}  # fields that are not planner keys
BEHAVIOURS = ("uniform", "epsilon_greedy")
TIES = ("random", "first")
"""Values of ``planner.ties``: how the greedy action breaks a tie (module docstring)."""

TIE_RTOL = 1e-9  # Q values within TIE_RTOL * max|Q[state]| of the best are tied
VI_RTOL = 1e-12  # value iteration stops when max|dV| <= VI_RTOL * max|V|
VI_MAX_ITER = 1_000_000


@dataclass(frozen=True)
class PlannerParams:
    """Parameters of the action-selection planner (configuration section ``planner``).

    Attributes
    ----------
    mode : {"paper", "exact", "time_aware"}
        ``"paper"``: simulated episodes and Eq. 6 (the paper's method); ``"exact"``: the
        fixed point of the same equations by value iteration; ``"time_aware"``: the
        semi-MDP extension discounted per second (not the paper's method).
    episodes : int
        Simulated episodes per decision (``"paper"``; the paper: 1000).
    horizon_s : float
        Simulated time of an episode in seconds (``"paper"``; the paper: 3600).
    gamma : float
        Discount per action, in ``[0, 1)`` (``"paper"`` and ``"exact"``; the paper: 0.1).
    learn_time_s : float
        Duration of the learn action in seconds, > 0 (the paper: 1): not a key of the
        ``planner`` section but the world's ``simulation.learn_time_s``, which the
        strategy passes (:meth:`from_config`), so that the episodes and the world agree.
    behaviour : {"uniform", "epsilon_greedy"}
        Behaviour policy inside the simulated episodes (see the module docstring).
    epsilon_behaviour : float
        Probability of a random action under ``"epsilon_greedy"``, in ``[0, 1]``; must
        be 1 with ``"uniform"``.
    max_steps_per_episode : int or None
        Cap on the actions of one simulated episode; ``None``: ``ceil(horizon_s / c)``
        with ``c`` the smallest non-zero action cost (see the module docstring).
    gamma_per_s : float
        Discount per simulated second of the ``"time_aware"`` extension, in ``(0, 1)``.
    ties : {"random", "first"}
        How the greedy action breaks a tie (see the module docstring): uniformly at
        random from the planner's generator (the default, as the authors' code does),
        or ``learn`` then the lowest index.
    """

    mode: str = "paper"
    episodes: int = 1000
    horizon_s: float = 3600.0
    gamma: float = 0.1
    learn_time_s: float = 1.0
    behaviour: str = "uniform"
    epsilon_behaviour: float = 1.0
    max_steps_per_episode: int | None = None
    gamma_per_s: float = 0.9
    ties: str = "random"

    def __post_init__(self) -> None:
        def num(key: str, integer: bool = False) -> float:
            v = getattr(self, key)
            name = _KEY_OF.get(key, f"planner.{key}")
            ok = (int, np.integer) if integer else (int, float, np.integer, np.floating)
            if isinstance(v, bool) or not isinstance(v, ok):
                kind = "an integer" if integer else "a number"
                raise ConfigError(f"{name}: expected {kind}, got {v!r}")
            if not math.isfinite(v):
                raise ConfigError(f"{name}: must be finite, got {v!r}")
            return v

        if self.mode not in MODES:
            raise ConfigError(
                f"planner.mode: expected one of {', '.join(MODES)}, got {self.mode!r}"
            )
        if self.ties not in TIES:
            raise ConfigError(f"planner.ties: expected one of {', '.join(TIES)}, got {self.ties!r}")
        if self.behaviour not in BEHAVIOURS:
            raise ConfigError(
                f"planner.behaviour: expected one of {', '.join(BEHAVIOURS)}, "
                f"got {self.behaviour!r}"
            )
        if num("episodes", integer=True) < 1:
            raise ConfigError(f"planner.episodes: must be >= 1, got {self.episodes}")
        if num("horizon_s") <= 0:
            raise ConfigError(f"planner.horizon_s: must be > 0, got {self.horizon_s}")
        if not 0.0 <= num("gamma") < 1.0:
            raise ConfigError(f"planner.gamma: must be in [0, 1), got {self.gamma}")
        if num("learn_time_s") <= 0:
            raise ConfigError(f"simulation.learn_time_s: must be > 0, got {self.learn_time_s}")
        if not 0.0 <= num("epsilon_behaviour") <= 1.0:
            raise ConfigError(
                f"planner.epsilon_behaviour: must be in [0, 1], got {self.epsilon_behaviour}"
            )
        if self.behaviour == "uniform" and self.epsilon_behaviour != 1.0:
            raise ConfigError(
                "planner.epsilon_behaviour: only used with behaviour 'epsilon_greedy' "
                f"('uniform' is epsilon 1), got {self.epsilon_behaviour}"
            )
        if self.max_steps_per_episode is not None:
            if num("max_steps_per_episode", integer=True) < 1:
                raise ConfigError(
                    "planner.max_steps_per_episode: must be >= 1 or null, "
                    f"got {self.max_steps_per_episode}"
                )
        if not 0.0 < num("gamma_per_s") < 1.0:
            raise ConfigError(f"planner.gamma_per_s: must be in (0, 1), got {self.gamma_per_s}")

    @classmethod
    def from_config(
        cls, d: Mapping[str, Any] | None, *, learn_time_s: float = 1.0
    ) -> PlannerParams:
        """Parameters from the ``planner`` configuration section (same key names) and
        the learn action's duration, ``simulation.learn_time_s``.

        Missing keys take their defaults (the schema's, :func:`rliac.config.section_values`);
        ``None`` gives all the defaults. ``mode`` is ``"paper"`` or ``"exact"``: the
        ``"time_aware"`` mode is the strategy ``rliac_time_aware``'s, which sets it on the
        result (a configuration may not).

        Raises
        ------
        ConfigError
            If a key is unknown or a value is invalid, naming ``planner.<key>``.
        """
        from rliac.config import section_values

        return cls(**section_values("planner", d), learn_time_s=learn_time_s)


# ---------------------------------------------------------------------------------------
# Greedy action (Eq. 7)


def tied_actions(q_row: np.ndarray) -> np.ndarray:
    """The actions tied for the largest value of one row of Q (Eq. 7).

    Parameters
    ----------
    q_row : (6,) array_like
        ``Q[state, :]``.

    Returns
    -------
    (k,) int64 array, k >= 1
        The indices whose value is within ``1e-9`` times the row's largest magnitude of
        the best, in increasing order.
    """
    q = np.asarray(q_row, dtype=np.float64)
    best = q.max()
    return np.flatnonzero(q >= best - TIE_RTOL * np.abs(q).max())


def greedy_action(
    q_row: np.ndarray, rng: np.random.Generator | None = None, ties: str = "random"
) -> int:
    """Greedy action on one row of Q (Eq. 7), ties broken by the rule ``ties``.

    Parameters
    ----------
    q_row : (6,) array_like
        ``Q[state, :]``.
    rng : numpy.random.Generator or None
        The source of a random tie-break (``ties="random"``); it draws one integer when
        two or more actions are tied, nothing otherwise.  Required for ``"random"``.
    ties : {"random", "first"}
        ``"random"``: uniformly among the tied actions (:func:`tied_actions`);
        ``"first"``: ``learn`` if it is tied, else the lowest tied index.

    Returns
    -------
    int
        Action index in ``0..5``.
    """
    tied = tied_actions(q_row)
    if len(tied) == 1:
        return int(tied[0])
    if ties == "first":
        return LEARN if LEARN in tied else int(tied[0])
    if ties != "random":
        raise ValueError(f"ties must be one of {', '.join(TIES)}, got {ties!r}")
    if rng is None:
        raise ValueError("greedy_action: ties='random' needs a generator (rng)")
    return int(tied[rng.integers(len(tied))])


# ---------------------------------------------------------------------------------------
# Paper mode: simulated episodes, compiled

_S32 = np.uint64(32)
_S11 = np.uint64(11)
_SIX = np.uint64(6)
_TWO_M53 = 1.0 / 9007199254740992.0


@numba.njit(cache=True)
def _greedy_nb(Q, s, state, random_ties):
    """Greedy action on ``Q[s]`` and the splitmix64 state after it: ties uniformly
    at random from ``state`` (one draw, only when tied) or ``learn`` then the lowest
    index, as :func:`greedy_action`."""
    best = Q[s, 0]
    mag = abs(Q[s, 0])
    for a in range(1, 6):
        v = Q[s, a]
        if v > best:
            best = v
        if abs(v) > mag:
            mag = abs(v)
    thr = best - TIE_RTOL * mag
    n_tied = 0
    for a in range(6):
        if Q[s, a] >= thr:
            n_tied += 1
    if n_tied > 1 and random_ties:
        state, z = _splitmix64(state)
        k = np.int64(((z >> _S32) * np.uint64(n_tied)) >> _S32)
        for a in range(6):
            if Q[s, a] >= thr:
                if k == 0:
                    return a, state
                k -= 1
    if Q[s, LEARN] >= thr:
        return LEARN, state
    for a in range(5):
        if Q[s, a] >= thr:
            return a, state
    return LEARN, state  # not reached


@numba.njit(cache=True, inline="always")
def _row_max(Q, b):
    """``max_a Q[b + a]`` over the six pairs of the row starting at flat index ``b``."""
    return max(max(max(Q[b], Q[b + 1]), max(Q[b + 2], Q[b + 3])), max(Q[b + 4], Q[b + 5]))


@numba.njit(cache=True, inline="always")
def _same(a, b):
    # the same float64 value and sign (a NaN is never the same: that only costs a recomputation)
    return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)


@numba.njit(cache=True)
def _predecessors(nb6):
    """The pairs leading to each region, as CSR: ``pred[ptr[s]:ptr[s + 1]]`` are the flat
    pair indices ``s' * 6 + a`` with ``nb6[s', a] == s``."""
    n = nb6.shape[0]
    ptr = np.zeros(n + 1, np.int64)
    for s in range(n):
        for a in range(6):
            ptr[nb6[s, a] + 1] += 1
    for s in range(n):
        ptr[s + 1] += ptr[s]
    fill = ptr[:-1].copy()
    pred = np.empty(6 * n, np.int64)
    for s in range(n):
        for a in range(6):
            t = nb6[s, a]
            pred[fill[t]] = s * 6 + a
            fill[t] += 1
    return ptr, pred


@numba.njit(cache=True, inline="always")
def _assign(p, Q, V, r, nxt, stale, ptr, pred, gamma, reach, n_stale):
    """Eq. 6 on the stale flat pair ``p = s * 6 + a``: ``Q[p] = r[p] + gamma * V[s2]``,
    then ``V[s]`` follows, and a change of ``V[s]`` makes every pair leading to ``s``
    stale.  Returns ``n_stale`` kept up to date: the stale pairs with ``reach`` 1."""
    stale[p] = False
    n_stale -= reach[p]
    q = r[p] + gamma * V[nxt[p] // 6]
    if not _same(q, Q[p]):
        Q[p] = q
        s = p // 6
        v = _row_max(Q, s * 6)
        if not _same(v, V[s]):
            V[s] = v
            for i in range(ptr[s], ptr[s + 1]):
                j = pred[i]
                if not stale[j]:
                    stale[j] = True
                    n_stale += reach[j]
    return n_stale


@numba.njit(cache=True)
def _reachable_pairs(nb6, cost6, start, horizon, cap):
    """1 for every flat pair an episode from ``start`` could visit, 0 for the others.

    A pair ``(s, a)`` is taken only while the clock is below ``horizon`` and fewer than
    ``cap`` actions were taken, so only if the fastest way to ``s`` (Dijkstra on the
    costs) takes less than ``horizon`` and the shortest one (in actions) fewer than
    ``cap``.  The two need not be one path, so the set may hold pairs no episode can
    reach, never the other way round; and the fastest time is compared with a margin of
    ``1e-9`` of the horizon against the rounding of the episodes' running sum.
    """
    n = nb6.shape[0]
    inf = np.inf
    dist = np.full(n, inf)
    done = np.zeros(n, np.bool_)
    dist[start] = 0.0
    for _ in range(n):
        u = -1
        best = inf
        for s in range(n):
            if not done[s] and dist[s] < best:
                best = dist[s]
                u = s
        if u < 0:
            break
        done[u] = True
        for a in range(6):
            v = nb6[u, a]
            d = dist[u] + cost6[u, a]
            if d < dist[v]:
                dist[v] = d
    hops = np.full(n, -1, np.int64)
    hops[start] = 0
    queue = np.empty(n, np.int64)
    queue[0] = start
    head, tail = 0, 1
    while head < tail:
        u = queue[head]
        head += 1
        for a in range(6):
            v = nb6[u, a]
            if hops[v] < 0:
                hops[v] = hops[u] + 1
                queue[tail] = v
                tail += 1
    slack = 1e-9 * abs(horizon)
    reach = np.zeros(6 * n, np.int64)
    for s in range(n):
        if dist[s] < horizon + slack and 0 <= hops[s] < cap:
            for a in range(6):
                reach[s * 6 + a] = 1
    return reach


@numba.njit(cache=True, inline="always")
def _uniform_action(z):
    # the high 32 bits of a draw, times 6, shifted: a uniform action in 0..5
    return np.int64(((z >> _S32) * _SIX) >> _S32)


@numba.njit(cache=True)
def _paper_kernel(
    nb6,
    cost6,
    r6,
    start,
    gamma,
    episodes,
    horizon,
    cap,
    epsilon,
    greedy,
    seed,
    settle=True,
    random_ties=True,
):
    """Q matrix and number of simulated actions of ``episodes`` episodes from ``start``.

    ``nb6``, ``cost6`` and ``r6`` are ``(S, 6)``: next region, cost in seconds and
    reward of the five moves and learn.  The random numbers come from splitmix64
    seeded with ``seed``: the high 32 bits of an output, multiplied by 6 and shifted,
    give a uniform action; the high 53 bits give a uniform float in ``[0, 1)``.

    Every simulated action is the Eq. 6 assignment ``Q[s, a] = r6[s, a] + gamma *
    V[s2]``, ``V[s2] = max_a' Q[s2, a']``.  An assignment that would write the value
    already there is skipped: ``stale[s, a]`` is False once ``Q[s, a]`` was assigned
    from the current ``V[s2]`` and turns True again only when ``V[s2]`` changes.  Once
    Q has settled on the pairs visited so far, an action is the walk alone (draw, next
    region, clock) until a pair is visited for the first time.

    With ``settle`` (the default), the episodes stop as soon as every pair an episode
    could visit (:func:`_reachable_pairs`) has been assigned and none is stale: from
    then on every assignment would write the bits already there, so the rest of the
    episodes cannot change Q, and the random numbers they would draw are used by
    nothing else (each decision seeds its own stream).  The Q matrix is the one that
    making every assignment of every episode gives, to the bit (tested against that
    loop); the count returned is that of the actions simulated, all of them without
    ``settle``.  With the uniform behaviour the walk does not depend on Q; it is
    unrolled by two steps with a table of two-step successors so that the chain of
    dependent loads is half as long.
    """
    n = nb6.shape[0]
    Q = np.zeros(6 * n)
    V = np.zeros(n)  # V[s] = _row_max(Q, 6 s), kept in step with Q
    stale = np.ones(6 * n, np.bool_)
    ptr, pred = _predecessors(nb6)
    if settle:
        reach = _reachable_pairs(nb6, cost6, start, horizon, cap)
    else:  # never all assigned: unreachable pairs stay stale
        reach = np.ones(6 * n, np.int64)
    n_stale = np.int64(0)
    for p in range(6 * n):
        n_stale += reach[p]
    # with settle off, an unreachable pair keeps n_stale above 0; with it on, a pair
    # that cannot be visited counts for nothing
    if not settle:
        n_stale += 1
    nxt = np.empty(6 * n, np.int64)  # 6 * the region a pair leads to: its row in Q
    cost = np.empty(6 * n)
    r = np.empty(6 * n)
    for s in range(n):
        for a in range(6):
            nxt[s * 6 + a] = nb6[s, a] * 6
            cost[s * 6 + a] = cost6[s, a]
            r[s * 6 + a] = r6[s, a]
    state = np.uint64(seed)
    updates = 0
    if n_stale == 0:  # no pair can be visited
        return Q.reshape((n, 6)), updates
    if greedy:
        Q2 = Q.reshape((n, 6))  # a view of Q
        for _ in range(episodes):
            b = start * 6
            t = 0.0
            k = 0
            while t < horizon and k < cap:
                state, z = _splitmix64(state)
                u = np.float64(z >> _S11) * _TWO_M53
                if u < epsilon:
                    state, z = _splitmix64(state)
                    p = b + _uniform_action(z)
                else:
                    a, state = _greedy_nb(Q2, b // 6, state, random_ties)
                    p = b + a
                if stale[p]:
                    n_stale = _assign(p, Q, V, r, nxt, stale, ptr, pred, gamma, reach, n_stale)
                    if n_stale == 0:
                        k += 1
                        break
                t += cost[p]
                b = nxt[p]
                k += 1
            updates += k
            if n_stale == 0:
                break
        return Q.reshape((n, 6)), updates
    two = np.empty(8 * 6 * n, np.int64)  # two[8 p + a]: the row after pair p, then action a
    for p in range(6 * n):
        for a in range(6):
            two[8 * p + a] = nxt[nxt[p] + a]
    for _ in range(episodes):
        b = start * 6
        t = 0.0
        k = 0
        if not (t < horizon and k < cap):
            continue
        while True:
            # two draws ahead; the second is given back if the episode ends in between
            state, z = _splitmix64(state)
            p1 = b + _uniform_action(z)
            state, z = _splitmix64(state)
            a2 = _uniform_action(z)
            p2 = nxt[p1] + a2
            b = two[8 * p1 + a2]
            if stale[p1]:
                n_stale = _assign(p1, Q, V, r, nxt, stale, ptr, pred, gamma, reach, n_stale)
            t += cost[p1]
            k += 1
            if n_stale == 0:
                break
            if not (t < horizon and k < cap):
                state = state - GOLDEN
                break
            if stale[p2]:
                n_stale = _assign(p2, Q, V, r, nxt, stale, ptr, pred, gamma, reach, n_stale)
            t += cost[p2]
            k += 1
            if n_stale == 0 or not (t < horizon and k < cap):
                break
        updates += k
        if n_stale == 0:
            break
    return Q.reshape((n, 6)), updates


def _default_cap(cost6: np.ndarray, horizon_s: float) -> int:
    positive = cost6[cost6 > 0]
    c = float(positive.min())  # learn_time_s > 0, so never empty
    return max(1, math.ceil(horizon_s / c))


def paper_q(
    nb6: np.ndarray,
    cost6: np.ndarray,
    reward: np.ndarray,
    state: int,
    params: PlannerParams,
    seed: int,
    *,
    settle: bool = True,
) -> tuple[np.ndarray, int]:
    """Q matrix of the paper's method from simulated episodes started in ``state``.

    Parameters
    ----------
    nb6, cost6 : (S, 6) arrays
        Next region (int64) and cost in seconds (float64) of the five moves and learn
        (learn: the region itself, ``learn_time_s``).
    reward : (S,) float64 array
        Reward of ``learn`` in every region.
    state : int
        Start region of every episode.
    params : PlannerParams
        ``episodes``, ``horizon_s``, ``gamma``, behaviour and step cap.
    seed : int
        Seed in ``[0, 2**63)`` of the episodes' random numbers.
    settle : bool
        Stop once Q has settled on every pair the episodes could visit (the same Q to
        the bit; :func:`_paper_kernel`), or simulate every episode in full.

    Returns
    -------
    Q : (S, 6) float64 array
    updates : int
        Number of simulated actions (Eq. 6 updates, made or skipped as settled).
    """
    cap = params.max_steps_per_episode
    if cap is None:
        cap = _default_cap(cost6, params.horizon_s)
    greedy = params.behaviour == "epsilon_greedy"
    eps = float(params.epsilon_behaviour) if greedy else 1.0
    r6 = np.zeros(nb6.shape)
    r6[:, LEARN] = reward
    q, updates = _paper_kernel(
        nb6,
        cost6,
        r6,
        np.int64(state),
        float(params.gamma),
        np.int64(params.episodes),
        float(params.horizon_s),
        np.int64(cap),
        eps,
        greedy,
        np.int64(seed),
        bool(settle),
        params.ties == "random",
    )
    return q, int(updates)


# ---------------------------------------------------------------------------------------
# Exact modes: value iteration, compiled


@numba.njit(cache=True)
def _vi_kernel(nb6, disc6, r6, rtol, max_iter):
    """Value iteration ``V(s) = max_a r6[s, a] + disc6[s, a] * V(nb6[s, a])`` from 0.

    Returns ``(Q, iterations)``; ``iterations`` is -1 if ``max_iter`` was reached.
    """
    n = nb6.shape[0]
    v = np.zeros(n)
    v_new = np.empty(n)
    iterations = -1
    for it in range(max_iter):
        diff = 0.0
        mag = 0.0
        for s in range(n):
            best = r6[s, 0] + disc6[s, 0] * v[nb6[s, 0]]
            for a in range(1, 6):
                best = max(best, r6[s, a] + disc6[s, a] * v[nb6[s, a]])
            v_new[s] = best
            diff = max(diff, abs(best - v[s]))
            mag = max(mag, abs(best))
        v, v_new = v_new, v
        if diff <= rtol * mag:
            iterations = it + 1
            break
    Q = np.empty((n, 6))
    for s in range(n):
        for a in range(6):
            Q[s, a] = r6[s, a] + disc6[s, a] * v[nb6[s, a]]
    return Q, iterations


def _solve(nb6: np.ndarray, disc6: np.ndarray, reward: np.ndarray) -> np.ndarray:
    r6 = np.zeros(nb6.shape)
    r6[:, LEARN] = reward
    q, iterations = _vi_kernel(nb6, disc6, r6, VI_RTOL, VI_MAX_ITER)
    if iterations < 0:
        raise RuntimeError(f"value iteration did not converge in {VI_MAX_ITER} iterations")
    return q


def _six(neighbours: np.ndarray, per_move: np.ndarray, learn_value: float) -> tuple:
    """``(S, 6)`` next regions and ``(S, 6)`` values: the moves, then learn."""
    n = neighbours.shape[0]
    nb6 = np.ascontiguousarray(np.column_stack([neighbours, np.arange(n)]), dtype=np.int64)
    val6 = np.empty((n, 6))
    val6[:, :N_MOVES] = per_move
    val6[:, LEARN] = learn_value
    return nb6, val6


def exact_q(neighbours: np.ndarray, reward: np.ndarray, gamma: float) -> np.ndarray:
    """Fixed point of Eq. 6 for every region, by value iteration.

    Parameters
    ----------
    neighbours : (S, 5) int array
        Next region of every move.
    reward : (S,) float array
        Reward of ``learn`` in every region.
    gamma : float
        Discount per action, in ``[0, 1)``.

    Returns
    -------
    (S, 6) float64 array
        ``Q[s, m] = gamma * V(neighbours[s, m])``, ``Q[s, learn] = reward[s] + gamma V(s)``.
    """
    nb6, disc6 = _six(np.asarray(neighbours), np.float64(gamma), float(gamma))
    return _solve(nb6, disc6, np.asarray(reward, dtype=np.float64))


def time_aware_q(
    neighbours: np.ndarray,
    travel_time_s: np.ndarray,
    reward: np.ndarray,
    gamma_per_s: float,
    learn_time_s: float,
) -> np.ndarray:
    """Q matrix of the time-aware (semi-MDP) extension, by value iteration.

    Not the paper's method: every action is discounted by ``gamma_per_s ** dt`` with
    ``dt`` its duration in seconds.

    Parameters
    ----------
    neighbours : (S, 5) int array
    travel_time_s : (S, 5) float array
        Duration of every move in seconds.
    reward : (S,) float array
    gamma_per_s : float
        Discount per second, in ``(0, 1)``.
    learn_time_s : float
        Duration of ``learn`` in seconds.

    Returns
    -------
    (S, 6) float64 array
        ``Q[s, m] = gamma_per_s ** travel_time_s[s, m] * V(neighbours[s, m])``,
        ``Q[s, learn] = reward[s] + gamma_per_s ** learn_time_s * V(s)``.
    """
    disc = gamma_per_s ** np.asarray(travel_time_s, dtype=np.float64)
    nb6, disc6 = _six(np.asarray(neighbours), disc, gamma_per_s**learn_time_s)
    return _solve(nb6, disc6, np.asarray(reward, dtype=np.float64))


# ---------------------------------------------------------------------------------------
# Planner


def _check_graph(neighbours: Any, travel_time_s: Any) -> tuple[np.ndarray, np.ndarray]:
    nb = np.asarray(neighbours)
    if nb.ndim != 2 or nb.shape[1] != N_MOVES or nb.shape[0] < 1:
        raise ValueError(
            f"neighbours must have shape (S, {N_MOVES}) with S >= 1 "
            f"(moves {', '.join(ACTIONS[:N_MOVES])}), got shape {nb.shape}"
        )
    n = nb.shape[0]
    if nb.dtype.kind not in "iu":
        if nb.dtype.kind != "f" or not np.all(np.isfinite(nb)) or np.any(nb != np.round(nb)):
            raise ValueError(f"neighbours must hold integer region indices, got dtype {nb.dtype}")
    nb = nb.astype(np.int64)
    bad = (nb < 0) | (nb >= n)
    if bad.any():
        s, m = np.argwhere(bad)[0]
        raise ValueError(
            f"neighbours[{s}, {m}] = {nb[s, m]} is not a region index (0..{n - 1}); "
            "a move that is not allowed must point to the region itself"
        )
    not_self = np.flatnonzero(nb[:, STAY] != np.arange(n))
    if not_self.size:
        s = int(not_self[0])
        raise ValueError(f"neighbours[{s}, {STAY}] (stay) must be {s}, got {nb[s, STAY]}")
    tt = np.asarray(travel_time_s)
    if tt.shape != nb.shape:
        raise ValueError(f"travel_time_s must have shape {nb.shape}, got shape {tt.shape}")
    if tt.dtype.kind not in "iuf":
        raise ValueError(f"travel_time_s must be numeric, got dtype {tt.dtype}")
    tt = tt.astype(np.float64)
    bad = ~np.isfinite(tt) | (tt < 0)
    if bad.any():
        s, m = np.argwhere(bad)[0]
        raise ValueError(
            f"travel_time_s[{s}, {m}] = {tt[s, m]}: travel times must be finite and >= 0"
        )
    return nb, tt


class Planner:
    """Chooses the robot's next action from the learning progress of the regions.

    Parameters
    ----------
    neighbours : (S, 5) int array_like
        ``neighbours[s, m]``: region reached from ``s`` by move ``m`` (up, down, left,
        right, stay); a move that is not allowed points to ``s``; ``neighbours[s, 4]``
        must be ``s``.
    travel_time_s : (S, 5) float array_like
        Duration of every move in seconds (finite, >= 0).
    params : PlannerParams, optional
        Defaults to the paper's settings.
    seed : int or None
        Seed of the planner's numpy Generator (``"paper"`` mode).  Give ``seed`` or
        ``rng``, not both; with neither, the Generator draws fresh OS entropy.
    rng : numpy.random.Generator or None
        Generator to use instead of a seed (it is used, not copied).
    settle : bool
        ``"paper"`` mode: stop a decision's episodes once Q has settled on every pair
        they could visit (the default; the same Q to the bit, see :func:`_paper_kernel`),
        or simulate every episode in full (``False``: slower, for tests and benchmarks).

    Raises
    ------
    ValueError
        If the graph arrays have the wrong shape, a neighbour is not a region index,
        ``stay`` does not point to the region itself, or a travel time is negative or
        not finite.
    """

    def __init__(
        self,
        neighbours: Any,
        travel_time_s: Any,
        params: PlannerParams | None = None,
        *,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        settle: bool = True,
    ) -> None:
        if seed is not None and rng is not None:
            raise ValueError("give seed or rng, not both")
        self.settle = bool(settle)
        self.params = PlannerParams() if params is None else params
        if not isinstance(self.params, PlannerParams):
            raise TypeError(f"params must be a PlannerParams, got {type(self.params).__name__}")
        self.neighbours, self.travel_time_s = _check_graph(neighbours, travel_time_s)
        self.n_states = self.neighbours.shape[0]
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        p = self.params
        self._nb6, self._cost6 = _six(self.neighbours, self.travel_time_s, p.learn_time_s)
        if p.mode == "exact":
            self._disc6 = _six(self.neighbours, np.float64(p.gamma), p.gamma)[1]
        elif p.mode == "time_aware":
            g = float(p.gamma_per_s)
            self._disc6 = _six(self.neighbours, g**self.travel_time_s, g**p.learn_time_s)[1]
        self.last_updates = 0  # simulated actions of the last "paper" decision

    def _check(self, state: Any, reward: Any) -> tuple[int, np.ndarray]:
        if isinstance(state, bool) or not isinstance(state, int | np.integer):
            raise ValueError(f"state must be an integer region index, got {state!r}")
        if not 0 <= state < self.n_states:
            raise ValueError(f"state {state} is not a region index (0..{self.n_states - 1})")
        r = np.asarray(reward)
        if r.shape != (self.n_states,):
            raise ValueError(
                f"reward must have shape ({self.n_states},) (one value per region), "
                f"got shape {r.shape}"
            )
        if r.dtype.kind not in "iuf":
            raise ValueError(f"reward must be numeric, got dtype {r.dtype}")
        r = np.ascontiguousarray(r, dtype=np.float64)
        if not np.isfinite(r).all():
            j = int(np.flatnonzero(~np.isfinite(r))[0])
            raise ValueError(f"reward[{j}] = {r[j]}: rewards must be finite")
        return int(state), r

    def q_values(self, state: int, reward: Any) -> np.ndarray:
        """The Q matrix for the current rewards, planning from ``state``.

        Parameters
        ----------
        state : int
            Region the robot is in (the start of the ``"paper"`` episodes; the exact
            modes solve for all regions and do not depend on it).
        reward : (S,) array_like
            Learning progress (or another intrinsic motivation) of every region.

        Returns
        -------
        (S, 6) float64 array
            ``Q[s, a]`` for the actions of :data:`ACTIONS`.  In ``"paper"`` mode, pairs
            no episode visited are 0.

        Raises
        ------
        ValueError
            If ``state`` is not a region index or ``reward`` has the wrong shape or a
            value that is not finite.
        """
        state, r = self._check(state, reward)
        p = self.params
        if p.mode == "paper":
            seed = int(self.rng.integers(0, 2**63 - 1, dtype=np.int64))
            q, updates = paper_q(self._nb6, self._cost6, r, state, p, seed, settle=self.settle)
            self.last_updates = int(updates)
            return q
        return _solve(self._nb6, self._disc6, r)

    def act(self, state: int, reward: Any) -> int:
        """Greedy action on ``Q[state]`` (Eq. 7), ties broken by ``params.ties`` with the
        planner's generator (:func:`greedy_action`).

        Returns
        -------
        int
            Index into :data:`ACTIONS` (``LEARN`` = 5).
        """
        q = self.q_values(state, reward)
        return greedy_action(q[int(state)], self.rng, self.params.ties)
