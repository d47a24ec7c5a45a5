"""The robot's actions: their names, their order and the names a run table logs.

In every region the robot may take one of the five displacement actions
:data:`MOVES` (``up``, ``down``, ``left``, ``right`` to a neighbouring region, ``stay``
to a new position in the same region) or ``learn`` (grab a frame and train on it).
Arrays over actions follow this order: the navigation graph's ``(S, 5)`` tables of
neighbours and travel times (:mod:`rliac.formats.graph`) index :data:`MOVES`, and the
planner's ``(S, 6)`` Q values (:mod:`rliac.explore.planner`) index :data:`ACTIONS`,
the moves and then ``learn``:

====  =========  ======================
 0    ``up``     move to the region above
 1    ``down``
 2    ``left``
 3    ``right``
 4    ``stay``   :data:`STAY`
 5    ``learn``  :data:`LEARN`
====  =========  ======================

The ``action`` column of a run table (:mod:`rliac.formats.runs`) holds one of
:data:`LOGGED_ACTIONS`: ``start`` (the first row), ``learn``, a move, or
``<move>+learn`` when a move was followed by a learn in the same step.
"""

from __future__ import annotations

__all__ = [
    "ACTIONS",
    "DIRECTIONS",
    "LEARN",
    "LOGGED_ACTIONS",
    "MOVES",
    "N_ACTIONS",
    "N_MOVES",
    "OPPOSITE",
    "STAY",
]

MOVES = ("up", "down", "left", "right", "stay")
"""The displacement actions, in array order."""
DIRECTIONS = MOVES[:4]
"""The moves that lead to another region."""
OPPOSITE = {"up": "down", "down": "up", "left": "right", "right": "left"}
"""The direction that leads back."""
N_MOVES = len(MOVES)
"""Number of moves (5): move indices are ``0 .. N_MOVES - 1``."""
STAY = MOVES.index("stay")
"""Index of ``stay`` (4)."""

ACTIONS = (*MOVES, "learn")
"""Every action, in array order: the moves, then ``learn``."""
N_ACTIONS = len(ACTIONS)
"""Number of actions (6)."""
LEARN = ACTIONS.index("learn")
"""Index of ``learn`` (5)."""

LOGGED_ACTIONS = ("start", "learn", *MOVES, *(f"{m}+learn" for m in MOVES))
"""Every value of a run table's ``action`` column."""
