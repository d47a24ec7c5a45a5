"""The ablation: which configuration choices decide which claims.

The base experiment (named ``default``) and each scenario (:mod:`rliac.scenarios`) grade
the paper's claims (:func:`rliac.analysis.claims.evaluate_claims`, one ``claims.tsv``
each). :func:`ablation_table` puts them side by side, one row per scenario and claim row
(claim and graph); :func:`ablation_figure` draws it (claims as rows, scenarios as
columns, each cell coloured by its verdict with the effect written in it);
:func:`claim_sentences` says, for each claim row, under which scenarios its verdict
differs from the default's, from the numbers. Nothing here is written by hand.

A scenario whose overrides are only seed keys (:data:`SEED_KEYS`: the same
configuration on other runs, e.g. ``config/ablation.yaml``'s ``other_seeds``, the
default on seeds 10-19) is a *seed control* (:func:`is_seed_control`): the sentences
count the verdicts that change under the scenarios of a choice apart from it, and say,
for each claim row, whether the draw of seeds alone moves its verdict, so that a
reader can tell a choice's effect from the seeds' (a scenario set of seed controls
only, such as ``config/stability.yaml``'s, is counted as any scenarios).

``ablation.tsv`` (tab-separated, header line, ``\\n`` line ends, floats ``%.6g``, NaN an
empty cell), in the order of the default's claims, then of the scenarios (``default``
first):

``scenario``
    ``default`` (the base experiment) or a scenario's name.
``changes``
    the scenario's overrides, ``section.key=value`` separated by ``, `` (empty for
    ``default``).
``id``, ``figure``, ``graph``, ``scope``
    the claim row, as in ``claims.tsv``.
``verdict``
    the claim's verdict under the scenario (``holds``, ``inconclusive``,
    ``contradicted``, ``not tested``).
``default_verdict``
    its verdict in the base experiment.
``effect``, ``ci_low``, ``ci_high``, ``p_value``, ``p_contra``, ``p_adjusted``, ``n``
    as in ``claims.tsv``: the effect (positive in the claim's direction) and its
    bootstrap confidence interval, the two one-sided tests' p-values, the decisive one
    corrected for the rows of its scope in the scenario's own table, seeds per group.
"""

from __future__ import annotations

import html
import logging
import math
import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from rliac.analysis.claims import CONTRADICTED, HOLDS, INCONCLUSIVE, NOT_TESTED, PAPER
from rliac.atomic import write_text
from rliac.errors import DataError
from rliac.formats.result_tables import CLAIMS_COLUMNS, VERDICTS, read_claims
from rliac.formats.tsv import read_tsv, write_tsv
from rliac.plotting import save_figure
from rliac.scenarios import BASE

if TYPE_CHECKING:
    from matplotlib.figure import Figure

PathLike = str | os.PathLike[str]

log = logging.getLogger(__name__)

_CLAIM_VALUES = (
    "verdict",
    *CLAIMS_COLUMNS[CLAIMS_COLUMNS.index("effect") : CLAIMS_COLUMNS.index("n") + 1],
)
"""The columns of a claims row that the ablation table keeps (from ``effect`` to ``n``)."""
_STR_COLUMNS = (
    "scenario",
    "changes",
    "id",
    "figure",
    "graph",
    "scope",
    "verdict",
    "default_verdict",
)
ABLATION_COLUMNS = [*_STR_COLUMNS, *_CLAIM_VALUES[1:]]

VERDICT_COLORS: dict[str, str] = {
    HOLDS: "#7fc97f",
    INCONCLUSIVE: "#f3e5a0",
    CONTRADICTED: "#e8747c",
    NOT_TESTED: "#d9d9d9",
}
"""The colour of each verdict in the figure (and the HTML view)."""

SEED_KEYS = ("simulation.first_seed", "simulation_seed")
"""The overrides that change which runs a scenario grades and nothing else: a scenario
whose keys are only these (and ``simulation.seeds``) grades the default's configuration
on other seeds, a seed control (:func:`is_seed_control`)."""


def is_seed_control(changes: str) -> bool:
    """Whether a scenario of overrides ``changes`` (its ``changes`` cell, ``key=value``
    separated by ``, ``) is a seed control: it sets a key of :data:`SEED_KEYS`, and no
    key but those and ``simulation.seeds``."""
    keys = [part.split("=", 1)[0] for part in str(changes or "").split(", ") if "=" in part]
    return any(k in SEED_KEYS for k in keys) and all(
        k in SEED_KEYS or k == "simulation.seeds" for k in keys
    )


def _controls(table: pd.DataFrame) -> list[str]:
    """The seed controls among the scenarios of ``table``, in its order; none when every
    scenario is one (they are then counted as the scenarios), or the table does not say
    what the scenarios change."""
    if "changes" not in table.columns:
        return []
    changes = dict(zip(table["scenario"], table["changes"], strict=True))
    scenarios = [s for s in changes if s != BASE]
    controls = [s for s in scenarios if is_seed_control(changes[s])]
    return [] if len(controls) == len(scenarios) else controls


_PHRASE = {
    HOLDS: "holds",
    INCONCLUSIVE: "is inconclusive",
    CONTRADICTED: "is contradicted",
    NOT_TESTED: "is not tested",
}


def ablation_table(
    claims: Mapping[str, pd.DataFrame], changes: Mapping[str, str] | None = None
) -> pd.DataFrame:
    """The claims tables of the base experiment and the scenarios side by side.

    ``claims``: scenario name -> its claims table (:func:`rliac.formats.result_tables.
    read_claims`), the base experiment under ``default`` (first in the table whatever
    its place in the mapping), the scenarios in the mapping's order; ``changes``:
    scenario name -> its overrides in one line. Returns the rows of ``ablation.tsv``
    (module docstring). :class:`DataError` if ``default`` is missing or a claim row
    (claim id and graph) appears twice in one table."""
    if BASE not in claims:
        raise DataError(f"ablation: no claims table of the base experiment ('{BASE}')")
    changes = dict(changes or {})
    names = [BASE] + [n for n in claims if n != BASE]
    order: list[tuple[str, str]] = []
    meta: dict[tuple[str, str], dict] = {}
    indexed: dict[str, dict[tuple[str, str], dict]] = {}
    for name in names:
        table = claims[name]
        rows = {}
        for rec in table.to_dict("records"):
            key = (str(rec["id"]), str(rec["graph"]))
            if key in rows:
                raise DataError(f"ablation: claim {key[0]} ({key[1]}) appears twice in {name}")
            rows[key] = rec
            if key not in meta:
                order.append(key)
                meta[key] = {"figure": rec["figure"], "scope": rec["scope"]}
        indexed[name] = rows
    out = []
    for key in order:
        default = indexed[BASE].get(key)
        for name in names:
            rec = indexed[name].get(key)
            row = {
                "scenario": name,
                "changes": "" if name == BASE else changes.get(name, ""),
                "id": key[0],
                "figure": meta[key]["figure"],
                "graph": key[1],
                "scope": meta[key]["scope"],
                "default_verdict": default["verdict"] if default else NOT_TESTED,
            }
            if rec is None:
                row.update(dict.fromkeys(_CLAIM_VALUES, math.nan), verdict=NOT_TESTED, n=0)
            else:
                row.update({c: rec[c] for c in _CLAIM_VALUES})
            out.append(row)
    df = pd.DataFrame(out, columns=ABLATION_COLUMNS)
    df["n"] = df["n"].astype(int)
    return df


def write_ablation(path: PathLike, table: pd.DataFrame) -> None:
    """Write ``ablation.tsv`` atomically (the columns of the module docstring)."""
    missing = [c for c in ABLATION_COLUMNS if c not in table.columns]
    if missing:
        raise ValueError(f"ablation table lacks column(s) {', '.join(missing)}")
    bad = sorted(set(table["verdict"]) - set(VERDICTS))
    if bad:
        raise ValueError(f"ablation table: unknown verdict(s) {bad}")
    write_tsv(table[ABLATION_COLUMNS], path, float_format="%.6g")


def read_ablation(path: PathLike) -> pd.DataFrame:
    """Read ``ablation.tsv``; :class:`DataError` naming the file if it is missing,
    malformed, lacks a column or holds an unknown verdict."""
    df = read_tsv(path, ABLATION_COLUMNS, "ablation table")
    for col in _STR_COLUMNS:
        df[col] = df[col].astype(object).where(df[col].notna(), "").astype(str)
    for col in ("verdict", "default_verdict"):
        bad = sorted(set(df[col]) - set(VERDICTS))
        if bad:
            raise DataError(f"{path}: unknown {col}(s) {bad} (expected one of {VERDICTS})")
    return df


# --- sentences --------------------------------------------------------------------------


def _label(claim_id: str, graph: str) -> str:
    return f"{claim_id} ({graph})"


def _num(x: float) -> str:
    """``x`` with 2 decimals, never ``-0.00``."""
    return f"{round(x, 2) + 0.0:.2f}"


def _effect(row: Mapping) -> str:
    e, lo, hi = (float(row[c]) for c in ("effect", "ci_low", "ci_high"))
    if not math.isfinite(e):
        return "no effect computed"
    if math.isfinite(lo) and math.isfinite(hi):
        return f"effect {_num(e)} [{_num(lo)}, {_num(hi)}]"
    return f"effect {_num(e)}"


def _join(items: Sequence[str], word: str = "and") -> str:
    items = list(items)
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + f" {word} " + items[-1]


def _claim_rows(table: pd.DataFrame) -> list[tuple[tuple[str, str], list[dict]]]:
    groups: dict[tuple[str, str], list[dict]] = {}
    for rec in table.to_dict("records"):
        groups.setdefault((rec["id"], rec["graph"]), []).append(rec)
    return list(groups.items())


def _under(rows: Sequence[Mapping]) -> str:
    """``A (effect ...) and B (effect ...)``: scenarios with their effects (a scenario
    without an effect, e.g. not tested, by its name alone)."""
    return _join(
        [
            f"{r['scenario']} ({_effect(r)})"
            if math.isfinite(float(r["effect"]))
            else r["scenario"]
            for r in rows
        ]
    )


def _changes(differ: Sequence[Mapping]) -> str:
    """``it is inconclusive under A (...) and B (...), and is contradicted under C
    (...)``: the scenarios whose verdict differs from the default's, by verdict."""
    parts = []
    for verdict in (HOLDS, INCONCLUSIVE, CONTRADICTED, NOT_TESTED):
        group = [r for r in differ if r["verdict"] == verdict]
        if group:
            parts.append(f"{_PHRASE[verdict]} under {_under(group)}")
    if len(parts) > 1:
        return "it " + ", ".join(parts[:-1]) + ", and " + parts[-1]
    return "it " + parts[0]


def _control_clause(base: Mapping, controls: Sequence[Mapping]) -> str:
    """What the seed controls' rows say of a claim row's default verdict: kept, or
    changed by the draw of seeds alone."""
    differ = [r for r in controls if r["verdict"] != base["verdict"]]
    if not differ:
        return f" It keeps this verdict on other seeds alone, under {_under(controls)}."
    return (
        f" On other seeds alone {_changes(differ)}: the draw of seeds moves this verdict, "
        "so a scenario may change it by chance."
    )


def claim_sentence(rows: Sequence[Mapping], controls: Sequence[str] = ()) -> str:
    """One sentence on one claim row (its rows of the ablation table, ``default``
    first): its default verdict and effect, and the scenarios under which the verdict
    differs, with their effects. Three cases: no scenario changes the verdict (the
    range of their effects), some do (how many keep it, then those that change it),
    every one does (a single scenario by name). The seed controls among the scenarios
    (``controls``, by name: :func:`_controls`) are left out of those and get a
    sentence of their own: whether the draw of seeds alone changes the verdict."""
    base = next((r for r in rows if r["scenario"] == BASE), None)
    if base is None:
        raise DataError("ablation: a claim row without the default's")
    checks = [r for r in rows if r["scenario"] in set(controls)]
    sentence = _choice_sentence(base, [r for r in rows if r["scenario"] not in set(controls)])
    return sentence + (_control_clause(base, checks) if checks else "")


def _choice_sentence(base: Mapping, rows: Sequence[Mapping]) -> str:
    """:func:`claim_sentence` without the seed controls."""
    label = _label(base["id"], base["graph"])
    others = [r for r in rows if r["scenario"] != BASE]
    head = f"{label} {_PHRASE[base['verdict']]} by default ({_effect(base)})"
    if not others:
        return head + "."
    differ = [r for r in others if r["verdict"] != base["verdict"]]
    k = len(others)
    if not differ:
        if k == 1:
            return f"{head} and under {_under(others)} too."
        effects = [float(r["effect"]) for r in others if math.isfinite(float(r["effect"]))]
        spread = (
            f" (effects from {_num(min(effects))} to {_num(max(effects))})"
            if len(effects) > 1
            else ""
        )
        every = "both scenarios" if k == 2 else f"all {k} scenarios"
        return f"{head} and under {every}{spread}."
    if len(differ) < k:
        return f"{head} and under {k - len(differ)} of the {k} scenarios, but {_changes(differ)}."
    if k == 1:
        return f"{head}, but {_changes(differ)}."
    every = "both scenarios change" if k == 2 else f"all {k} scenarios change"
    return f"{head}, but {every} its verdict: {_changes(differ)}."


def claim_sentences(table: pd.DataFrame) -> list[str]:
    """:func:`claim_sentence` for every claim row of an ablation table, in its order."""
    controls = _controls(table)
    return [claim_sentence(rows, controls) for _, rows in _claim_rows(table)]


def _ranked(rows: pd.DataFrame, scenarios: Sequence[str]) -> str:
    """``a (3 rows), b (1 row)``: the scenarios of ``rows`` by their number of rows."""
    counts = rows.groupby("scenario", sort=False).size()
    ranked = sorted(counts.items(), key=lambda kv: (-kv[1], scenarios.index(kv[0])))
    return _join([f"{name} ({n} row{'s' if n > 1 else ''})" for name, n in ranked])


def summary_sentences(table: pd.DataFrame) -> list[str]:
    """Sentences on the ``paper`` rows: how many keep their default verdict under every
    scenario, which scenarios change how many, and (if any) which leave rows the
    default tests ``not tested`` (a scenario that lacks runs, e.g. a stand-in the sweep
    does not run with every motivation): those rows are not counted as changed. The
    seed controls (:func:`_controls`) are not counted among the scenarios; a last
    sentence says which paper verdicts the draw of seeds alone changes."""
    controls = _controls(table)
    out = _choice_summary(table[~table["scenario"].isin(controls)])
    if controls:
        out.append(_control_summary(table, controls))
    return out


def _control_summary(table: pd.DataFrame, controls: Sequence[str]) -> str:
    """The paper rows whose verdict a seed control changes, as a sentence."""
    paper = table[table["scope"] == PAPER]
    keys = list(dict.fromkeys(zip(paper["id"], paper["graph"], strict=True)))
    mine = paper[paper["scenario"].isin(controls)]
    moved = mine[(mine["verdict"] != mine["default_verdict"]) & (mine["verdict"] != NOT_TESTED)]
    labels = [_label(i, g) for i, g in dict.fromkeys(zip(moved["id"], moved["graph"], strict=True))]
    under = f"On other seeds alone ({_join(list(controls))})"
    if not labels:
        return f"{under}, none of the {len(keys)} paper verdicts changes."
    verb = "changes" if len(labels) == 1 else "change"
    return (
        f"{under}, {len(labels)} of the {len(keys)} paper verdicts {verb}: {_join(labels)}; "
        "a scenario that changes one of these may do so by the draw of seeds, not by its "
        "choice."
    )


def _choice_summary(table: pd.DataFrame) -> list[str]:
    """:func:`summary_sentences` without the seed controls' sentence."""
    paper = table[table["scope"] == PAPER]
    scenarios = [s for s in dict.fromkeys(table["scenario"]) if s != BASE]
    keys = list(dict.fromkeys(zip(paper["id"], paper["graph"], strict=True)))
    if not scenarios:
        return [f"No scenario ran: the {len(keys)} paper rows have the default's verdicts only."]
    differs = (paper["scenario"] != BASE) & (paper["verdict"] != paper["default_verdict"])
    untested = differs & (paper["verdict"] == NOT_TESTED)
    changed = paper[differs & ~untested]
    stable = len(keys) - len(set(zip(changed["id"], changed["graph"], strict=True)))
    if len(scenarios) == 1:
        under = scenarios[0] + (", where it tests them" if untested.any() else "")
    elif untested.any():
        under = f"every scenario that tests them ({len(scenarios)} scenarios)"
    else:
        under = f"all {len(scenarios)} scenarios"
    first = (
        f"Of the {len(keys)} claims as the paper states them (scope paper), {stable} keep "
        f"their default verdict under {under}."
    )
    out = [first]
    if len(changed):
        second = f"Scenarios that change a paper verdict: {_ranked(changed, scenarios)}."
        quiet = [s for s in scenarios if s not in set(changed["scenario"])]
        if quiet:
            second += f" No paper verdict changes under {_join(quiet)}."
        out.append(second)
    if untested.any():
        out.append(
            "Paper rows the default tests but a scenario does not (its claims.tsv says "
            f"why): {_ranked(paper[untested], scenarios)}."
        )
    return out


def sentences_rst(table: pd.DataFrame) -> str:
    """The summary (bold) and one bullet per claim row, as reStructuredText."""
    lines = [" ".join(f"**{s}**" for s in summary_sentences(table)), ""]
    lines += [f"- {_rst_escape(s)}" for s in claim_sentences(table)]
    return "\n".join(lines) + "\n"


def _rst_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace("*", "\\*").replace("`", "\\`").replace("_", "\\_")


# --- figure -----------------------------------------------------------------------------


def ablation_figure(table: pd.DataFrame) -> Figure:
    """The ablation at a glance: claim rows (``paper`` rows first) as rows, scenarios
    (``default`` first) as columns, each cell coloured by its verdict with the effect
    written in it; a cell whose verdict differs from the default's has a black frame
    (an unfilled rectangle over the cell); a seed control's column is named in italics
    (and a line parts the seed controls from the choices when they come first)."""
    import matplotlib.style
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch, Rectangle

    scenarios = list(dict.fromkeys(table["scenario"]))
    keyed = _claim_rows(table)
    keyed = [k for k in keyed if k[1][0]["scope"] == PAPER] + [
        k for k in keyed if k[1][0]["scope"] != PAPER
    ]
    n_rows, n_cols = len(keyed), len(scenarios)
    with matplotlib.style.context("default"):
        width = 3.6 + 0.78 * n_cols
        height = 1.6 + 0.3 * n_rows
        fig = Figure(figsize=(width, height), dpi=150, layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.subplots()
        for i, (_, rows) in enumerate(keyed):
            by = {r["scenario"]: r for r in rows}
            for j, name in enumerate(scenarios):
                r = by.get(name)
                verdict = r["verdict"] if r else NOT_TESTED
                changed = r is not None and name != BASE and verdict != r["default_verdict"]
                cell = Rectangle((j, i), 1, 1, facecolor=VERDICT_COLORS[verdict])
                cell.set(edgecolor="white", linewidth=1.0)
                ax.add_patch(cell)
                if changed:  # drawn over every cell, so that no neighbour covers it
                    frame = Rectangle((j + 0.04, i + 0.06), 0.92, 0.88, fill=False, zorder=3)
                    frame.set(edgecolor="black", linewidth=1.6)
                    ax.add_patch(frame)
                effect = float(r["effect"]) if r else math.nan
                text = f"{round(effect, 2) + 0.0:+.2f}" if math.isfinite(effect) else "–"
                ax.text(j + 0.5, i + 0.5, text, ha="center", va="center", fontsize=7.5)
        n_paper = sum(1 for k in keyed if k[1][0]["scope"] == PAPER)
        if 0 < n_paper < n_rows:
            ax.axhline(n_paper, color="black", linewidth=1.2)
        ax.set_xlim(0, n_cols)
        ax.set_ylim(n_rows, 0)
        ax.set_xticks(np.arange(n_cols) + 0.5)
        ax.set_xticklabels(scenarios, rotation=45, ha="left", fontsize=8)
        controls = _controls(table)
        if controls and scenarios[1 : 1 + len(controls)] == controls:
            ax.axvline(1 + len(controls), color="black", linewidth=1.2)  # then the choices
        ax.xaxis.tick_top()
        ax.set_yticks(np.arange(n_rows) + 0.5)
        ax.set_yticklabels(
            [
                _label(key[0], key[1]) + ("" if rows[0]["scope"] == PAPER else " [ext.]")
                for key, rows in keyed
            ],
            fontsize=8,
        )
        ax.tick_params(length=0)
        for name, tick in zip(scenarios, ax.xaxis.get_major_ticks(), strict=True):
            if name in controls:
                tick.label1.set_fontstyle("italic")
                tick.label2.set_fontstyle("italic")
        for side in ax.spines.values():
            side.set_visible(False)
        present = [v for v in VERDICT_COLORS if v in set(table["verdict"])]
        handles = [Patch(facecolor=VERDICT_COLORS[v], label=v) for v in present]
        handles.append(
            Patch(facecolor="white", edgecolor="black", label="verdict differs from default")
        )
        if controls:
            handles.append(
                Patch(facecolor="white", edgecolor="white", label="in italics: a seed control")
            )
        fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=8)
        fig.suptitle(
            "Which choices decide which claims (effect in each cell; paper rows above the line)",
            fontsize=10,
        )
    return fig


def plot_ablation(table: pd.DataFrame, outputs: Sequence[PathLike]) -> None:
    """:func:`ablation_figure` written to every output (``.png``, ``.pdf``, ``.svg``)."""
    fig = ablation_figure(table)
    save_figure(fig, outputs, dpi=150)


# --- HTML view --------------------------------------------------------------------------

_STYLE = """
body { font-family: sans-serif; font-size: 14px; margin: 1em; color: #222; }
table { border-collapse: collapse; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.45em; }
th { background: #f0f0f0; }
td.cell { text-align: right; font-variant-numeric: tabular-nums; }
td.changed { outline: 2px solid #000; outline-offset: -2px; font-weight: bold; }
p, li { max-width: 60em; }
"""


def ablation_html(table: pd.DataFrame, descriptions: Mapping[str, str] | None = None) -> str:
    """The ablation as an HTML page: the sentences, then claims as rows and scenarios
    as columns (verdict colour, effect and interval in each cell), then what each
    scenario changes."""
    descriptions = dict(descriptions or {})
    scenarios = list(dict.fromkeys(table["scenario"]))
    head = "".join(f"<th>{html.escape(s)}</th>" for s in scenarios)
    body = []
    for key, rows in _claim_rows(table):
        by = {r["scenario"]: r for r in rows}
        cells = [f"<td>{html.escape(_label(*key))}</td><td>{html.escape(rows[0]['scope'])}</td>"]
        for name in scenarios:
            r = by[name]
            e, lo, hi = (float(r[c]) for c in ("effect", "ci_low", "ci_high"))
            text = "–" if not math.isfinite(e) else f"{e:+.3f}"
            if math.isfinite(lo) and math.isfinite(hi):
                text += f" [{lo:+.3f}, {hi:+.3f}]"
            cls = (
                "cell changed" if name != BASE and r["verdict"] != r["default_verdict"] else "cell"
            )
            colour = VERDICT_COLORS[r["verdict"]]
            title = html.escape(r["verdict"], quote=True)
            cells.append(
                f'<td class="{cls}" style="background:{colour}" title="{title}">{text}</td>'
            )
        body.append("<tr>" + "".join(cells) + "</tr>")
    changes = dict(zip(table["scenario"], table["changes"], strict=True))
    legend = "".join(
        f"<li><b>{html.escape(s)}</b>: {html.escape(changes.get(s) or 'the base experiment')}"
        + (f" ({html.escape(descriptions[s])})" if descriptions.get(s) else "")
        + "</li>"
        for s in scenarios
    )
    colours = ", ".join(
        f'<span style="background:{c}">&nbsp;{html.escape(v)}&nbsp;</span>'
        for v, c in VERDICT_COLORS.items()
    )
    summary = "".join(f"<p><b>{html.escape(s)}</b></p>" for s in summary_sentences(table))
    sentences = "".join(f"<li>{html.escape(s)}</li>" for s in claim_sentences(table))
    return (
        "<!DOCTYPE html>\n<html><head><meta charset='utf-8'>"
        f"<title>Which choices decide which claims</title><style>{_STYLE}</style></head>"
        f"<body>\n{summary}<ul>{sentences}</ul>\n"
        f"<p>Verdicts: {colours}; a framed cell differs from the default. Each cell: the "
        "effect (positive in the claim's direction) and its bootstrap confidence "
        "interval.</p>\n"
        f"<table><thead><tr><th>claim</th><th>scope</th>{head}</tr></thead>\n<tbody>\n"
        + "\n".join(body)
        + f"\n</tbody></table>\n<p>Scenarios:</p><ul>{legend}</ul>\n</body></html>\n"
    )


# --- the job ----------------------------------------------------------------------------


def ablation_job(
    claims_paths: Mapping[str, PathLike],
    changes: Mapping[str, str],
    out_tsv: PathLike,
    out_html: PathLike,
    out_sentences: PathLike,
    figures: Sequence[PathLike],
    *,
    descriptions: Mapping[str, str] | None = None,
    logger: logging.Logger | None = None,
) -> pd.DataFrame:
    """``ablation.tsv``, its HTML view, the sentences (reStructuredText, for the
    report's caption) and the figure, from the claims tables of the base experiment
    (``default``) and of every scenario (``claims_paths``: name -> claims.tsv, in
    order). Returns the table."""
    logger = logger or log
    claims = {name: read_claims(path) for name, path in claims_paths.items()}
    table = ablation_table(claims, changes)
    write_ablation(out_tsv, table)
    write_text(out_html, ablation_html(table, descriptions))
    write_text(out_sentences, sentences_rst(table))
    plot_ablation(table, figures)
    for sentence in summary_sentences(table) + claim_sentences(table):
        logger.info("%s", sentence)
    logger.info(
        "ablation: %d scenarios x %d claim rows -> %s",
        len(claims),
        len(_claim_rows(table)),
        out_tsv,
    )
    return table


__all__ = [
    "ABLATION_COLUMNS",
    "BASE",
    "VERDICT_COLORS",
    "ablation_figure",
    "ablation_html",
    "ablation_job",
    "ablation_table",
    "SEED_KEYS",
    "claim_sentence",
    "is_seed_control",
    "claim_sentences",
    "plot_ablation",
    "read_ablation",
    "sentences_rst",
    "summary_sentences",
    "write_ablation",
]
