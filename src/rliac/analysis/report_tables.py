"""Tables as small self-contained HTML pages, for the Snakemake report (which shows
images, PDFs and HTML inline, but not TSV files). The TSV file stays the table of
record; the page shows the same rows, numbers with 4 significant digits."""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from rliac.atomic import write_text

_STYLE = """
body { font-family: sans-serif; font-size: 14px; margin: 1em; color: #222; }
caption { caption-side: top; text-align: left; padding: 0 0 0.6em 0; max-width: 60em; }
table { border-collapse: collapse; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; vertical-align: top; }
th { background: #f0f0f0; position: sticky; top: 0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.holds { background: #d8f0d8; font-weight: bold; }
td.inconclusive { background: #f7efd2; }
td.contradicted { background: #f6d6d6; font-weight: bold; }
td.not-tested { background: #eeeeee; color: #666; }
p.intro { max-width: 60em; margin: 0 0 0.6em 0; }
"""


def _cell(value) -> tuple[str, str]:
    """(text, css class) of one cell."""
    if isinstance(value, bool):
        return str(value), ""
    if isinstance(value, int | float) and not isinstance(value, bool):
        if isinstance(value, float) and math.isnan(value):
            return "–", "num"
        if isinstance(value, float):
            return f"{value:.4g}", "num"
        return str(value), "num"
    return html.escape(str(value)), ""


def table_html(
    df: pd.DataFrame,
    title: str,
    caption: str,
    highlight: str | None = None,
    intro: Sequence[str] = (),
) -> str:
    """An HTML page showing ``df``; cells of the column ``highlight`` are coloured by
    their value (``holds``, ``inconclusive``, ``contradicted``, ``not tested``);
    ``intro``: paragraphs shown above the table (plain text, the first in bold)."""
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in df.columns)
    rows = []
    for rec in df.itertuples(index=False):
        cells = []
        for col, value in zip(df.columns, rec, strict=True):
            value = value.item() if hasattr(value, "item") else value
            text, cls = _cell(value)
            if col == highlight:
                cls = str(value).replace(" ", "-")
            cells.append(f'<td class="{cls}">{text}</td>' if cls else f"<td>{text}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    texts = [html.escape(t) for t in intro]
    if texts:
        texts[0] = f"<b>{texts[0]}</b>"
    paragraphs = "".join(f'<p class="intro">{t}</p>\n' for t in texts)
    return (
        "<!DOCTYPE html>\n<html><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>\n"
        f"{paragraphs}"
        f"<table><caption><b>{html.escape(title)}.</b> {html.escape(caption)}</caption>\n"
        f"<thead><tr>{head}</tr></thead>\n<tbody>\n" + "\n".join(rows) + "\n</tbody></table>\n"
        "</body></html>\n"
    )


def write_table_html(
    path: str | Path,
    df: pd.DataFrame,
    title: str,
    caption: str,
    highlight: str | None = None,
    intro: Sequence[str] = (),
) -> None:
    """Write :func:`table_html` atomically."""
    write_text(path, table_html(df, title, caption, highlight, intro))
