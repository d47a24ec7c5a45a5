"""Small, plausible run tables for the analysis and figure tests, written in the real
run-table format (:mod:`rliac.formats.runs`) at the real sweep paths.

A fake run alternates moves and learns; each learn lowers its room's error along an
exponential learning curve whose rate is the room's, so strategies can be made to
learn faster or slower (``speed``) and rooms to differ (``ROOM_RATES``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rliac.formats.runs import write_run_table

ROOMS = ["room1_1", "room2_1", "room3_1"]
ROOM_RATES = {"room1_1": 0.15, "room2_1": 0.05, "room3_1": 0.02}  # per frame learnt
FLOOR = {"room1_1": 0.2, "room2_1": 0.35, "room3_1": 0.5}


def fake_run(
    seed: int,
    *,
    horizon_s: float = 300.0,
    speed: float = 1.0,
    move_s: float = 4.0,
    corridor_share: float = 0.2,
) -> pd.DataFrame:
    """One run: ``speed`` scales how much time goes to learning rather than moving; the
    robot is in the corridor (learner ``corridor``, error always 1) on about
    ``corridor_share`` of its actions."""
    rng = np.random.default_rng(seed)
    learners = ROOMS + ["corridor"]
    err = dict.fromkeys(learners, 1.0)
    frames = dict.fromkeys(learners, 0)
    rows = []
    t, step = 0.0, 0

    def row(action, region, learner):
        overall = float(np.mean([err[n] for n in ROOMS]))  # the corridor left out
        all_frames = float(np.mean([err[n] for n in learners]))
        rows.append(
            {
                "step": step,
                "time_s": round(t, 1),
                "frames": sum(frames.values()),
                "distinct_frames": sum(frames.values()),
                "action": action,
                "region": region,
                "learner": learners.index(learner),
                "corridor": int(learner == "corridor"),
                "error": round(overall, 6),
                "error_all_frames": round(all_frames, 6),
                **{f"error_{n}": round(err[n], 6) for n in learners},
                **{f"frames_{n}": frames[n] for n in learners},
            }
        )

    row("start", 0, ROOMS[0])
    while t < horizon_s:
        step += 1
        learner = "corridor" if rng.random() < corridor_share else ROOMS[rng.integers(3)]
        region = learners.index(learner) * 2 + int(rng.integers(2))
        if rng.random() < speed / (1.0 + speed):
            t += 1.0
            frames[learner] += 1
            if learner != "corridor":
                n, r = frames[learner], ROOM_RATES[learner]
                noise = rng.normal(0, 0.02)
                err[learner] = float(
                    np.clip(FLOOR[learner] + (1 - FLOOR[learner]) * np.exp(-r * n) + noise, 0, 1)
                )
            row("learn", region, learner)
        else:
            t += move_s
            row("right", region, learner)
    return pd.DataFrame(rows)


def write_fake_sweep(
    root: Path,
    combos: dict[tuple[str, str, str], dict],
    seeds: int = 5,
    horizon_s: float = 300.0,
) -> list[Path]:
    """Write ``root/runs/<graph>/<strategy>/<motivation>/seed<k>.tsv`` for every combo
    (keyword arguments of :func:`fake_run` as values) and seed; returns the paths."""
    paths = []
    for i, ((graph, strategy, motivation), kwargs) in enumerate(sorted(combos.items())):
        for k in range(seeds):
            path = root / "runs" / graph / strategy / motivation / f"seed{k}.tsv"
            path.parent.mkdir(parents=True, exist_ok=True)
            write_run_table(path, fake_run(1000 * i + k, horizon_s=horizon_s, **kwargs))
            paths.append(path)
    return paths
