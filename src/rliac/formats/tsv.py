"""Tab-separated tables with a header line: the shared reader and writer.

The region tables, the run tables and the QC tables are TSV files; this module reads
and writes them the same way: atomically, ``\\n`` line ends, and every reading error
as a :class:`~rliac.errors.DataError` naming the file.
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from rliac.atomic import atomic_path
from rliac.errors import DataError

PathLike = str | os.PathLike[str]


def write_tsv(df: pd.DataFrame, path: PathLike, *, float_format: str = "%.9g") -> None:
    """Write ``df`` atomically as TSV (no index column)."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, sep="\t", index=False, float_format=float_format, lineterminator="\n")


def read_tsv(path: PathLike, columns: list[str], what: str) -> pd.DataFrame:
    """Read a TSV file that must have ``columns``; ``what`` names the table in errors."""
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
    return df
