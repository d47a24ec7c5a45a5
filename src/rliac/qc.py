"""Warnings counted for quality control: ``results/<experiment>/qc/warnings.tsv``.

Some inputs are accepted, because the workflow can go on, but are almost certainly a
mistake. Each is logged as a warning where it is met and counted here, one row per kind
and source checked (a count of 0 included, so that the table says what was checked):

=====================================  =====  ===========================================
kind                                   stage  source: what is counted
=====================================  =====  ===========================================
``box_outside_image``                  data   a room's labels file: boxes reaching outside
                                              the image (the masks clip them)
``frame_numbering_gap``                data   a sequence folder: frame numbers missing
                                              between 1 and its last frame
``region_frames_of_another_learner``   graph  a navigation graph: regions whose frames come
                                              from another learner's sequence (another
                                              room's or the corridor's for a room region, a
                                              room's for a corridor region)
=====================================  =====  ===========================================

Columns of the table (:data:`COLUMNS`): ``stage``, ``kind``, ``source`` (the file or
folder, as the workflow sees it), ``count``, ``example`` (the first warning's message,
empty when the count is 0). Rows are in the order of :data:`KINDS`, then of the
sources as the manifest and the configuration list them, so that the same inputs give
the same bytes. The rule ``qc_warnings`` writes it, with an HTML page of the same rows
for the report.
"""

from __future__ import annotations

import json
import logging
from dataclasses import asdict, dataclass
from pathlib import Path

import pandas as pd

from rliac.errors import DataError
from rliac.formats.tsv import Cells, read_tsv, write_tsv

log = logging.getLogger(__name__)

#: kind -> (stage, what one count is)
KINDS: dict[str, tuple[str, str]] = {
    "box_outside_image": ("data", "a box of the labels file reaching outside the image"),
    "frame_numbering_gap": ("data", "a frame number missing between 1 and the last frame"),
    "region_frames_of_another_learner": (
        "graph",
        "a region whose frames come from another learner's sequence",
    ),
}
COLUMNS = ["stage", "kind", "source", "count", "example"]


@dataclass(frozen=True)
class QCWarning:
    """One row of the warnings table: ``count`` warnings of ``kind`` in ``source``."""

    stage: str
    kind: str
    source: str
    count: int
    example: str = ""


def _row(kind: str, source: str, messages: list[str], count: int | None = None) -> QCWarning:
    return QCWarning(
        KINDS[kind][0],
        kind,
        source,
        len(messages) if count is None else count,
        messages[0] if messages else "",
    )


def dataset_warnings(manifest) -> list[QCWarning]:
    """The data-stage warnings of every sequence of a manifest
    (:class:`rliac.formats.manifest.Manifest`): gaps in its frame numbering, and for a
    room with labels, boxes outside its image. Each non-zero count is also logged."""
    from rliac.data.prepare import boxes_outside_warning
    from rliac.formats.frames import index_dataset

    index = index_dataset(manifest.dataset_root)  # logs the gaps
    gaps, boxes = [], []
    for entry in manifest.sequences:
        if entry.sequence not in index:
            raise DataError(
                f"sequence '{entry.sequence}' of the manifest is not in the dataset at "
                f"{manifest.dataset_root}"
            )
        seq = index[entry.sequence]
        gap = seq.gap_warning()
        gaps.append(
            _row("frame_numbering_gap", str(seq.directory), [gap] if gap else [], len(seq.missing))
        )
        if entry.role == "room" and seq.labels_path is not None:
            found = boxes_outside_warning(seq, seq.boxes(), entry.width, entry.height)
            if found:
                log.warning("%s", found[1])
            boxes.append(
                _row(
                    "box_outside_image",
                    str(seq.labels_path),
                    [found[1]] if found else [],
                    found[0] if found else 0,
                )
            )
    return boxes + gaps


def graph_warnings(path: str | Path) -> QCWarning:
    """The graph-stage warnings of a navigation graph file: its regions whose frames
    come from another learner's sequence (:func:`rliac.formats.graph.frame_source_warnings`,
    which logs each)."""
    from rliac.formats.graph import frame_source_warnings, graph_from_dict

    path = Path(path)
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DataError(f"navigation graph not found: {path}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DataError(f"{path}: cannot read navigation graph: {exc}") from None
    graph = graph_from_dict(obj, source=str(path))
    prefix = f"{path}: "
    messages = [m.removeprefix(prefix) for m in frame_source_warnings(graph, source=str(path))]
    return _row("region_frames_of_another_learner", str(path), messages)


def warnings_table(warnings: list[QCWarning]) -> pd.DataFrame:
    """The rows in the table's order (module docstring)."""
    order = {k: i for i, k in enumerate(KINDS)}
    rows = sorted(
        enumerate(warnings), key=lambda iw: (order[iw[1].kind], iw[0])
    )  # stable within a kind
    return pd.DataFrame([asdict(w) for _, w in rows], columns=COLUMNS).astype({"count": int})


def _cells(column: str) -> Cells | None:
    if column == "count":
        return Cells("int", lo=0)
    if column == "kind":
        return Cells("text", choices=tuple(KINDS))
    return None


def read_warnings(path: str | Path) -> pd.DataFrame:
    """Read a warnings table; :class:`DataError` naming the file, line and column of a
    bad cell."""
    df = read_tsv(path, COLUMNS, "QC warnings table", cells=_cells)[COLUMNS]
    df["example"] = ["" if pd.isna(v) else str(v) for v in df["example"]]  # empty: NaN
    return df


def qc_warnings_job(
    manifest_path: str | Path,
    graph_paths: list[str | Path],
    out_tsv: str | Path,
    out_html: str | Path,
    *,
    logger: logging.Logger | None = None,
) -> pd.DataFrame:
    """The rule ``qc_warnings``: count the warnings of the dataset of a manifest and of
    the navigation graphs, and write the table (TSV) and its page for the report."""
    from rliac.analysis.report_tables import write_table_html
    from rliac.formats.manifest import read_manifest

    logger = logger or log
    manifest = read_manifest(manifest_path)
    found = dataset_warnings(manifest) + [graph_warnings(p) for p in graph_paths]
    table = warnings_table(found)
    write_tsv(table, out_tsv)
    total = int(table["count"].sum())
    per_kind = table.groupby("kind", sort=False)["count"].sum()
    summary = (
        "No warnings."
        if total == 0
        else f"{total} warning(s): "
        + ", ".join(f"{n} {k}" for k, n in per_kind.items() if n > 0)
        + "."
    )
    write_table_html(
        out_html,
        table,
        "Warnings",
        "Inputs accepted but almost certainly a mistake, one row per kind and file "
        "checked: " + "; ".join(f"{k}: {what}" for k, (_, what) in KINDS.items()) + ".",
        intro=[summary],
    )
    logger.info("%s: %s", out_tsv, summary)
    return table
