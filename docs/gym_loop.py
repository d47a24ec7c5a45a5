"""Drive the building RL-IAC explores with a plain Gymnasium loop (docs/gymnasium.md).

    python docs/gym_loop.py results/ci short 0

A hand-written agent: learn where the robot is while the region's motivation is the
highest of the building (ties included), otherwise take a random move.  No deep-learning dependency.
"""

from __future__ import annotations

import sys

import gymnasium
import numpy as np

import rliac.explore.gym_env  # noqa: F401  (registers rliac/Exploration-v0)
from rliac.formats.actions import ACTIONS, LEARN, N_MOVES


def main(results: str, graph: str = "short", seed: int = 0) -> dict:
    env = gymnasium.make("rliac/Exploration-v0", results=results, graph=graph)
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    total_reward, actions = 0.0, {name: 0 for name in ACTIONS}
    terminated = truncated = False
    while not (terminated or truncated):
        if obs["motivation"][obs["region"]] == obs["motivation"].max():
            action = LEARN
        else:
            action = int(rng.integers(N_MOVES))
        obs, reward, terminated, truncated, info = env.step(action)
        total_reward += reward
        actions[ACTIONS[action]] += 1
    env.close()
    out = {
        "time_s": float(obs["time_s"][0]),
        "actions": actions,
        "return": total_reward,
        "error": info["error"],
        "errors": info["errors"],
    }
    print(out)
    return out


if __name__ == "__main__":
    main(sys.argv[1], *(sys.argv[2:3] or ["short"]), *[int(s) for s in sys.argv[3:4]])
