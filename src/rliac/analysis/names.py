"""How strategies, motivations and graphs are named in figures and tables: as the paper
names them. A strategy or motivation added by a plugin is shown by its own id, or by the
label given in :data:`STRATEGY_LABELS` / :data:`MOTIVATION_LABELS`."""

from __future__ import annotations

# the paper's names (Section IV-B); the time-aware planner is ours, and says so
STRATEGY_LABELS: dict[str, str] = {
    "rnd": "RND",
    "iac": "IAC",
    "rnd_learn": "RND+learn",
    "rliac_forward": "RL-IAC forward",
    "rliac_backward": "RL-IAC backward",
    "rliac_time_aware": "RL-IAC time-aware (ours)",
}

# strategies that are not the paper's: drawn dashed, marked "(ours)"
EXTENSIONS: frozenset[str] = frozenset({"rliac_time_aware"})

MOTIVATION_LABELS: dict[str, str] = {
    "progress": "progress",
    "error": "error",
    "novelty": "novelty",
    "uncertainty": "uncertainty",
}

GRAPH_LABELS: dict[str, str] = {"short": "short corridor", "long": "long corridor"}


def strategy_label(strategy: str) -> str:
    return STRATEGY_LABELS.get(strategy, strategy)


def motivation_label(motivation: str) -> str:
    return MOTIVATION_LABELS.get(motivation, motivation)


def graph_label(graph: str) -> str:
    return GRAPH_LABELS.get(graph, graph)


def is_extension(strategy: str) -> bool:
    return strategy in EXTENSIONS
