"""Decision time of the action-selection planner on a 30-region building, against a baseline.

The graph is a building of 3 x 10 regions like the authors' one: a row of five two-region
rooms, a corridor row, and another row of five rooms; moves inside a room take 4 s,
along the corridor 8 s, through a door 12 s, and stay 4 s.  Every decision has new
learning-progress values (uniform in [0, 1), a few R-MAX-like regions at 100) and starts
from the next region in turn.  Timed, one decision = :meth:`Planner.act` (checks, Q
matrix, greedy action):

``baseline``     the paper's mode written as a plain Python loop (lists, ``random``), the
                 same episodes, horizon and Eq. 6 updates; it runs ``--baseline-episodes``
                 episodes (default 20) and its time is scaled to 1000 episodes;
``paper``        ``mode="paper"``: 1000 episodes x 3600 s, compiled with numba (goal 5 ms),
                 stopped once Q has settled on every reachable pair (the default);
``paper_full``   the same, every episode simulated in full (``settle=False``): the same
                 Q to the bit, the cost of the walk alone after Q settles;
``exact``        ``mode="exact"``: value iteration on the same equations (goal 0.2 ms);
``time_aware``   ``mode="time_aware"``: the semi-MDP extension, value iteration.

numba is warmed up (and its cache filled) before timing.  The variants run in
interleaved passes; each prints the median and best pass, from wall-clock and CPU time,
and its speed as a multiple of the baseline's; for ``paper``, ``paper_full`` and
``baseline`` the actions simulated per decision and the time per action are printed
too.  The load average is printed because the machine may be shared.  Run as
``python benchmarks/bench_planner.py [--decisions N] [--passes P] [--baseline-episodes E]``.
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import time

import numpy as np

from rliac.explore.planner import LEARN, Planner, PlannerParams, greedy_action

GOALS_MS = {"paper": 5.0, "exact": 0.2}


def building() -> tuple[np.ndarray, np.ndarray]:
    """``(neighbours, travel_time_s)`` of the 3 x 10 building (rooms, corridor, rooms)."""
    rows, cols = 3, 10
    n = rows * cols
    nb = np.tile(np.arange(n)[:, None], (1, 5))
    tt = np.full((n, 5), 4.0)

    def link(a: int, move_ab: int, b: int, move_ba: int, t: float) -> None:
        nb[a, move_ab], nb[b, move_ba] = b, a
        tt[a, move_ab] = tt[b, move_ba] = t

    for r in range(rows):
        for c in range(cols - 1):
            a, b = r * cols + c, r * cols + c + 1
            if r == 1:
                link(a, 3, b, 2, 8.0)  # corridor
            elif c % 2 == 0:
                link(a, 3, b, 2, 4.0)  # inside a two-region room
    for c in range(0, cols, 2):
        link(c, 1, cols + c, 0, 12.0)  # upper room door
        link(2 * cols + c + 1, 0, cols + c + 1, 1, 12.0)  # lower room door
    return nb, tt


def rewards(rng: np.random.Generator, n: int, count: int) -> list[np.ndarray]:
    out = []
    for _ in range(count):
        lp = rng.random(n)
        lp[rng.choice(n, 3, replace=False)] = 100.0 + rng.random(3)
        out.append(lp)
    return out


def baseline_q(nb, tt, reward, start, params: PlannerParams, episodes: int, seed: int):
    """The paper's mode as a plain Python loop; returns ``(Q, updates)``."""
    n = len(nb)
    nb6 = [list(row) + [s] for s, row in enumerate(nb)]
    cost6 = [list(row) + [params.learn_time_s] for row in tt]
    q = [[0.0] * 6 for _ in range(n)]
    rnd = random.Random(seed)
    gamma, horizon = params.gamma, params.horizon_s
    cap = int(np.ceil(horizon / min(min(c for c in row if c > 0) for row in cost6)))
    updates = 0
    for _ in range(episodes):
        s, t, k = start, 0.0, 0
        while t < horizon and k < cap:
            a = rnd.randrange(6)
            s2 = nb6[s][a]
            q[s][a] = (reward[s] if a == LEARN else 0.0) + gamma * max(q[s2])
            t += cost6[s][a]
            s = s2
            k += 1
        updates += k
    return q, updates


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--decisions", type=int, default=30, help="paper decisions per pass")
    ap.add_argument("--passes", type=int, default=5)
    ap.add_argument("--baseline-episodes", type=int, default=20)
    args = ap.parse_args()

    nb, tt = building()
    n = len(nb)
    rng = np.random.default_rng(0)
    lps = rewards(rng, n, 64)
    base_params = PlannerParams()
    scale = base_params.episodes / args.baseline_episodes
    planners = {
        "paper": Planner(nb, tt, base_params, seed=0),
        "paper_full": Planner(nb, tt, base_params, seed=0, settle=False),
        "exact": Planner(nb, tt, PlannerParams(mode="exact")),
        "time_aware": Planner(nb, tt, PlannerParams(mode="time_aware")),
    }
    counts = {
        "paper": args.decisions,
        "paper_full": args.decisions,
        "exact": 50 * args.decisions,
        "time_aware": 50 * args.decisions,
        "baseline": max(1, args.decisions // 10),
    }
    nb_l, tt_l = nb.tolist(), tt.tolist()
    updates: dict[str, list[int]] = {"paper": [], "paper_full": [], "baseline": []}

    def run(name: str, count: int) -> None:
        for i in range(count):
            s, lp = i % n, lps[i % len(lps)]
            if name == "baseline":
                q, u = baseline_q(
                    nb_l, tt_l, lp.tolist(), s, base_params, args.baseline_episodes, seed=i
                )
                greedy_action(np.array(q[s]), ties="first")
                updates["baseline"].append(u)
            else:
                planners[name].act(s, lp)
                if name in updates:
                    updates[name].append(planners[name].last_updates)

    t0 = time.perf_counter()
    for name in planners:  # warm-up: numba compilation or cache load
        run(name, 3)
    print(f"warm-up (numba compile / cache load): {time.perf_counter() - t0:.2f} s")

    times: dict[str, list[tuple[float, float]]] = {name: [] for name in counts}
    for _ in range(args.passes):
        for name, count in counts.items():
            w0, c0 = time.perf_counter(), time.process_time()
            run(name, count)
            w, c = time.perf_counter() - w0, time.process_time() - c0
            factor = scale if name == "baseline" else 1.0
            times[name].append((w / count * factor, c / count * factor))

    print(
        f"S = {n} regions, {base_params.episodes} episodes x {base_params.horizon_s:.0f} s, "
        f"gamma {base_params.gamma}; baseline {args.baseline_episodes} episodes, "
        f"scaled x{scale:g}; load average {os.getloadavg()[0]:.2f} on "
        f"{os.cpu_count()} cores"
    )
    base_cpu = statistics.median(c for _, c in times["baseline"])
    print(
        f"{'variant':<11} {'wall med':>10} {'wall best':>10} {'cpu med':>10} "
        f"{'cpu best':>10} {'x baseline':>11}  goal"
    )
    for name in ("baseline", "paper", "paper_full", "exact", "time_aware"):
        wall = [w for w, _ in times[name]]
        cpu = [c for _, c in times[name]]
        med = statistics.median(cpu)
        goal = GOALS_MS.get(name)
        verdict = "" if goal is None else f"{goal:g} ms: {'met' if med * 1e3 <= goal else 'MISSED'}"
        print(
            f"{name:<11} {statistics.median(wall) * 1e3:8.3f}ms {min(wall) * 1e3:8.3f}ms "
            f"{med * 1e3:8.3f}ms {min(cpu) * 1e3:8.3f}ms {base_cpu / med:10.0f}x  {verdict}"
        )
    for name in ("baseline", "paper", "paper_full"):
        per_decision = statistics.mean(updates[name])
        if name == "baseline":
            per_decision *= scale
        cpu = statistics.median(c for _, c in times[name])
        print(
            f"{name}: {per_decision:,.0f} simulated actions per decision "
            f"(of 1000 episodes), {cpu / per_decision * 1e9:.1f} ns per action (cpu)"
        )


if __name__ == "__main__":
    main()
