"""Run tables: one row per action of one simulated exploration run.

``results/<experiment>/runs/<graph>/<strategy>/<motivation>/seed<k>.tsv``, tab-separated,
with a header line and the columns

``step``
    action number, 0 for the initial state (before any action).
``time_s``
    simulated time at the end of the action, seconds.
``frames``
    frames learnt so far.
``action``
    ``start``, ``learn``, or the move ``up`` / ``down`` / ``left`` / ``right`` / ``stay``.
``region``
    the graph region the robot is in after the action.
``learner``
    the learner (room) of that region.
``corridor``
    1 if that region is in the corridor, else 0.
``error``
    the overall error after the action: mean over the whole evaluation set of
    ``1 - F1`` against the ground truth.
``error_<room>``
    the same over the evaluation frames of one learner's regions (one column per
    learner, named after it: ``error_room1``, ..., ``error_corridor``).
``frames_<room>``
    frames learnt so far by that learner.

Floats are written with 6 significant digits, so equal runs give byte-identical files.
"""

from __future__ import annotations

import os

import pandas as pd

from rliac.formats.tsv import read_tsv, write_tsv

BASE_COLUMNS = ["step", "time_s", "frames", "action", "region", "learner", "corridor", "error"]
FLOAT_FORMAT = "%.6g"

PathLike = str | os.PathLike[str]


def write_run_table(path: PathLike, table: pd.DataFrame) -> None:
    """Write a run table atomically (the columns of the module docstring)."""
    missing = [c for c in BASE_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(f"run table lacks column(s) {', '.join(missing)}")
    write_tsv(table, path, float_format=FLOAT_FORMAT)


def read_run_table(path: PathLike) -> pd.DataFrame:
    """Read a run table; :class:`DataError` naming the file if it is missing or malformed."""
    return read_tsv(path, BASE_COLUMNS, "run table")
