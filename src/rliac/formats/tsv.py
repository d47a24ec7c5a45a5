"""Tab-separated tables with a header line: the shared reader and writer.

The region tables, the run tables and the QC tables are TSV files; this module reads
and writes them the same way: atomically, ``\\n`` line ends, and every reading error
as a :class:`~rliac.errors.DataError` naming the file.  A reader may also say what the
cells of each column must hold (:class:`Cells`); a cell that does not is reported as
``<file>:<line>:<column>: ...`` (both 1-based, the header is line 1).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from rliac.atomic import atomic_path
from rliac.errors import DataError

PathLike = str | os.PathLike[str]


@dataclass(frozen=True)
class Cells:
    """What every cell of a column must hold.

    ``kind`` is ``"int"`` (a whole number), ``"float"`` (a finite number: no empty
    cell, ``nan`` or ``inf``) or ``"text"`` (one of ``choices``); numbers must lie in
    ``[lo, hi]`` (either bound may be ``None``).
    """

    kind: str
    lo: float | None = None
    hi: float | None = None
    choices: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in ("int", "float", "text"):
            raise ValueError(f"Cells.kind must be int, float or text, got {self.kind!r}")


def write_tsv(df: pd.DataFrame, path: PathLike, *, float_format: str = "%.9g") -> None:
    """Write ``df`` atomically as TSV (no index column)."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, sep="\t", index=False, float_format=float_format, lineterminator="\n")


def read_tsv(
    path: PathLike,
    columns: list[str],
    what: str,
    *,
    cells: Callable[[str], Cells | None] | None = None,
) -> pd.DataFrame:
    """Read a TSV file that must have ``columns``; ``what`` names the table in errors.

    With ``cells``, every column for which ``cells(name)`` gives a :class:`Cells` is
    checked; the first bad cell in file order raises a :class:`DataError` naming the
    file, line and column, the column's name and the cell's text.
    """
    path = Path(path)
    try:
        df = pd.read_csv(path, sep="\t")
    except FileNotFoundError:
        raise DataError(f"{what} not found: {path}") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: not a {what}: {exc}") from None
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise DataError(f"{path}: missing column(s) {', '.join(missing)}")
    if cells is not None:
        _check_cells(df, path, what, cells)
    return df


def _bad_rows(values: pd.Series, spec: Cells) -> tuple[np.ndarray, list[str]]:
    """Row positions of the cells of one column that break ``spec``, and why each."""
    if spec.kind == "text":
        ok = values.astype(object).isin(spec.choices).to_numpy()
        bad = np.flatnonzero(~ok)
        return bad, [f"not one of {', '.join(spec.choices)}"] * len(bad)
    numbers = pd.to_numeric(values, errors="coerce").to_numpy(dtype=float, na_value=np.nan)
    reasons: dict[int, str] = {}
    for i in np.flatnonzero(~np.isfinite(numbers)):
        reasons[int(i)] = _not_finite(values.iloc[i])
    finite = np.isfinite(numbers)
    if spec.kind == "int":
        for i in np.flatnonzero(finite & (numbers != np.round(numbers))):
            reasons[int(i)] = "not a whole number"
    if spec.lo is not None:
        for i in np.flatnonzero(finite & (numbers < spec.lo)):
            reasons.setdefault(int(i), f"below {spec.lo:g}")
    if spec.hi is not None:
        for i in np.flatnonzero(finite & (numbers > spec.hi)):
            reasons.setdefault(int(i), f"above {spec.hi:g}")
    if spec.lo is not None and spec.hi is not None:
        for i, why in reasons.items():
            if why.startswith(("below", "above")):
                reasons[i] = f"outside [{spec.lo:g}, {spec.hi:g}]"
    bad = np.array(sorted(reasons), dtype=np.int64)
    return bad, [reasons[int(i)] for i in bad]


def _not_finite(raw: object) -> str:
    """Why a cell that did not give a finite number is wrong."""
    if not isinstance(raw, str):
        if pd.isna(raw):
            return "empty or nan, not a number"
        return "not a finite number"
    try:
        number = float(raw)
    except ValueError:
        return "not a number"
    return "empty or nan, not a number" if math.isnan(number) else "not a finite number"


def _data_lines(path: Path) -> list[tuple[int, list[str]]]:
    """(line number, cells) of the data lines of ``path``, as pandas reads them (blank
    lines skipped)."""
    text = path.read_text(encoding="utf-8")
    out = []
    for number, line in enumerate(text.split("\n")[1:], start=2):
        line = line.rstrip("\r")
        if line.strip():
            out.append((number, line.split("\t")))
    return out


def _check_cells(
    df: pd.DataFrame, path: Path, what: str, cells: Callable[[str], Cells | None]
) -> None:
    """Raise :class:`DataError` for the first cell of ``df`` that breaks its :class:`Cells`."""
    first: tuple[int, int, str] | None = None  # (row, column position, reason)
    for j, name in enumerate(df.columns):
        spec = cells(str(name))
        if spec is None:
            continue
        bad, reasons = _bad_rows(df[name], spec)
        if len(bad) and (first is None or (int(bad[0]), j) < first[:2]):
            first = (int(bad[0]), j, reasons[0])
    if first is None:
        return
    row, j, reason = first
    lines = _data_lines(path)
    number, raw = lines[row] if row < len(lines) else (row + 2, [])
    header = [str(c) for c in df.columns]
    if raw[: len(header)] == header:
        raise DataError(f"{path}:{number}: a repeated header line in the {what}")
    cell = raw[j] if j < len(raw) else ""
    raise DataError(
        f"{path}:{number}:{j + 1}: column {header[j]!r}: {cell!r} is {reason} (in the {what})"
    )
