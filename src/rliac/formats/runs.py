"""Run tables: one row per action of one simulated exploration run.

``results/<experiment>/runs/<graph>/<strategy>/<motivation>/seed<k>.tsv``, tab-separated,
with a header line and the columns

``step``
    action number, 0 for the initial state (before any action).
``time_s``
    simulated time at the end of the action, seconds.
``frames``
    frames learnt so far: every ``learn`` counts, a frame learnt again (``learn``
    twice in place) included.  Fig. 8's axis.
``distinct_frames``
    distinct frames of the dataset learnt so far (a frame learnt again counts once);
    at most ``frames``.
``action``
    ``start``, ``learn``, or the move ``up`` / ``down`` / ``left`` / ``right`` / ``stay``
    (``<move>+learn`` when the move was followed by a learn, ``simulation.learn_grabs:
    authors``).
``region``
    the graph region the robot is in after the action.
``learner``
    the learner (room) of that region.
``corridor``
    1 if that region is in the corridor, else 0.
``error``
    the overall error after the action, as the authors computed it: for every
    evaluation region (the held-out frames of one region), F1 against the ground truth
    pooled over the region's pixels; regions whose ground truth holds no salient pixel
    (the corridor) are left out; ``1 -`` the mean F1 over the other regions.
``error_all_frames``
    the overall error read literally from the paper's text: the mean over every
    evaluation frame of the building, corridor included, of ``1 - F1`` (an undefined
    F1 counting as 0); the corridor's frames keep it above their share of the frames.
``error_<room>``
    ``error`` over the evaluation regions of one learner (one column per learner,
    named after it: ``error_room1``, ..., ``error_corridor``; 1 for a learner without
    an evaluation region holding a salient pixel, such as the corridor's).
``frames_<room>``
    frames learnt so far by that learner.

Floats are written with 6 significant digits, so equal runs give byte-identical files.

:func:`read_run_table` checks every cell: ``step``, ``frames``, ``distinct_frames``, ``region``,
``learner`` and ``frames_<room>`` are whole numbers >= 0, ``corridor`` is 0 or 1,
``time_s`` a finite number >= 0, every column whose name starts with ``error`` a
number in [0, 1] (``nan`` is an error, not a missing value), ``action`` one of the
actions above; the first bad cell is reported as ``<file>:<line>:<column>``.  It then
checks the table as a whole: the file ends with a newline (a last line cut short is
refused), no ``step`` is repeated, and the columns of :data:`NON_DECREASING` never
decrease.  Columns it does not know are read and left unchecked.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from rliac.errors import DataError
from rliac.formats.actions import LOGGED_ACTIONS
from rliac.formats.tsv import Cells, read_tsv, write_tsv

BASE_COLUMNS = [
    "step",
    "time_s",
    "frames",
    "distinct_frames",
    "action",
    "region",
    "learner",
    "corridor",
    "error",
]
FLOAT_FORMAT = "%.6g"

_COUNT = Cells("int", lo=0)

#: Columns that never decrease from one row to the next (simulated time, frames learnt).
NON_DECREASING = ("time_s", "frames", "distinct_frames")


def run_table_cells(column: str) -> Cells | None:
    """What the cells of a run table's ``column`` must hold (None: not checked)."""
    if column.startswith("error"):
        return Cells("float", lo=0.0, hi=1.0)
    if column == "time_s":
        return Cells("float", lo=0.0)
    if column == "corridor":
        return Cells("int", lo=0, hi=1)
    if column in ("step", "frames", "distinct_frames", "region", "learner") or column.startswith(
        "frames_"
    ):
        return _COUNT
    if column == "action":
        return Cells("text", choices=LOGGED_ACTIONS)
    return None


PathLike = str | os.PathLike[str]


def write_run_table(path: PathLike, table: pd.DataFrame) -> None:
    """Write a run table atomically (the columns of the module docstring)."""
    missing = [c for c in BASE_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(f"run table lacks column(s) {', '.join(missing)}")
    write_tsv(table, path, float_format=FLOAT_FORMAT)


def read_run_table(path: PathLike) -> pd.DataFrame:
    """Read a run table; :class:`DataError` naming the file if it is missing or malformed,
    and the line and column of a bad cell (:func:`run_table_cells`)."""
    _check_complete(Path(path))
    table = read_tsv(path, BASE_COLUMNS, "run table", cells=run_table_cells)
    _check_rows(table, Path(path))
    return table


def _check_complete(path: Path) -> None:
    """Refuse a file whose last line has no newline: a table cut short while written
    (a cut inside the last number leaves a valid but wrong cell)."""
    if not path.is_file():
        return  # read_tsv names it
    with open(path, "rb") as f:
        f.seek(0, os.SEEK_END)
        if f.tell() == 0:
            return
        f.seek(-1, os.SEEK_END)
        if f.read(1) != b"\n":
            raise DataError(
                f"{path}: the last line does not end with a newline: the run table was cut "
                "short (run the simulation again)"
            )


def _check_rows(table: pd.DataFrame, path: Path) -> None:
    """Refuse a repeated ``step`` and a decrease of a :data:`NON_DECREASING` column,
    naming the line (1 is the header) and the column."""
    columns = list(table.columns)
    repeated = np.flatnonzero(table["step"].duplicated().to_numpy())
    if repeated.size:
        i = int(repeated[0])
        value = table["step"].iloc[i]
        first = int(np.flatnonzero(table["step"].to_numpy() == value)[0])
        raise DataError(
            f"{path}:{i + 2}:{columns.index('step') + 1}: column 'step': {value} is "
            f"repeated (first on line {first + 2})"
        )
    for column in NON_DECREASING:
        values = table[column].to_numpy(dtype=float)
        down = np.flatnonzero(np.diff(values) < 0)
        if down.size:
            i = int(down[0]) + 1
            raise DataError(
                f"{path}:{i + 2}:{columns.index(column) + 1}: column '{column}': "
                f"{values[i]:g} is less than {values[i - 1]:g} on the line before; "
                f"{column} never decreases"
            )
