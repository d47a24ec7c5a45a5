"""The travel-cost sweep (beyond the paper): does RL-IAC gain more when moving costs more?

The paper explains the gap between RL-IAC and the other strategies in Fig. 7 by the
time the others waste "in displacement". The sweep runs the same experiment with every
travel time scaled (``simulation.travel_scale``: scenarios ``travel_x0_5``, ``travel_x2``,
``travel_x4`` of ``config/ablation.yaml``, beside the default at 1) and compares, at each
scale and on each graph, RL-IAC (backward and forward) with RND, IAC and RND+learn.

``travel_sweep.tsv`` (:data:`SWEEP_COLUMNS`), one row per graph, scale, RL-IAC arm and
other strategy: ``effect = 1 - mean(auc RL-IAC) / mean(auc other)`` over the seeds (the
time-averaged error of :mod:`rliac.analysis.summary`; > 0: RL-IAC learns faster), its
bootstrap interval (paired by seed, as the claims', :func:`rliac.analysis.claims.bootstrap`)
and the seeds ``n``.

``travel_sweep_claims.tsv`` (the columns of ``claims.tsv``): the claim
``travel-rliac-gain-grows``, scope ``extension``: *RL-IAC's advantage over RND grows
with travel cost*, tested per graph as the effect of RL-IAC backward over RND at the
largest scale minus that at the smallest, > 0 (rule ``better``), by a bootstrap over
the seeds, paired across the scales and strategies (the runs of one seed share its
random streams at every scale); Holm's correction over the graphs' rows.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from rliac.analysis.claims import (
    BETTER,
    ClaimParams,
    after_correction,
    bootstrap,
    claim_rng,
    corrected,
    graded,
    reduction,
    too_few,
)
from rliac.analysis.runs import RunKey, area_under_curve
from rliac.formats.result_tables import CLAIMS_COLUMNS

RLIAC_ARMS = ("rliac_backward", "rliac_forward")
OTHERS = ("rnd", "iac", "rnd_learn")
CLAIM_ID = "travel-rliac-gain-grows"
CLAIM_TEXT = (
    "RL-IAC's advantage over RND grows with travel cost (the paper's explanation of Fig. 7)"
)

SWEEP_COLUMNS = [
    "graph",
    "travel_scale",
    "rliac",
    "other",
    "n",
    "effect",
    "ci_low",
    "ci_high",
    "auc_rliac",
    "auc_other",
]


def _aucs(
    runs: Mapping[RunKey, pd.DataFrame],
    graph: str,
    strategy: str,
    seeds: Sequence[int],
    horizon_s: float,
) -> dict[int, float]:
    """The time-averaged error of each run of ``graph`` / ``strategy`` / progress whose
    seed is in ``seeds``."""
    out = {}
    for key, table in runs.items():
        if (key.graph, key.strategy, key.motivation) == (
            graph,
            strategy,
            "progress",
        ) and key.seed in seeds:
            out[key.seed] = area_under_curve(
                table["time_s"].to_numpy(float), table["error"].to_numpy(float), horizon_s
            )
    return out


def _paired(*by_seed: dict[int, float]) -> list[np.ndarray]:
    common = sorted(set(by_seed[0]).intersection(*by_seed[1:]))
    return [np.array([d[s] for s in common]) for d in by_seed]


def travel_sweep(
    runs_by_scale: Mapping[float, Mapping[RunKey, pd.DataFrame]],
    params: ClaimParams,
    horizon_s: float,
    seeds: Sequence[int],
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The sweep's table and its claim rows (module docstring).

    Parameters
    ----------
    runs_by_scale : mapping travel scale -> run tables
        The runs of each scale (the default's at its own scale).
    params : ClaimParams
        The claims' statistics (bootstrap, alpha, interval, correction).
    horizon_s : float
        The time budget the error is averaged over.
    seeds : sequence of int
        The seeds compared (those every scale has).
    """
    scales = sorted(runs_by_scale)
    seeds = set(seeds)
    graphs = sorted({k.graph for runs in runs_by_scale.values() for k in runs})
    rows = []
    auc = {
        (scale, g, s): _aucs(runs_by_scale[scale], g, s, seeds, horizon_s)
        for scale in scales
        for g in graphs
        for s in RLIAC_ARMS + OTHERS
    }
    for g in graphs:
        for scale in scales:
            for arm in RLIAC_ARMS:
                for other in OTHERS:
                    a, b = _paired(auc[(scale, g, arm)], auc[(scale, g, other)])
                    row = {"graph": g, "travel_scale": scale, "rliac": arm, "other": other}
                    row["n"] = len(a)
                    if len(a) < 2:
                        row.update(effect=math.nan, ci_low=math.nan, ci_high=math.nan)
                    else:
                        rng = claim_rng(params, f"travel-{arm}-{other}-{scale:g}", g)
                        est = bootstrap([a, b], reduction, params, rng, paired=True)
                        low, high = est.interval(params.alpha)
                        row.update(effect=est.effect, ci_low=low, ci_high=high)
                    row["auc_rliac"] = float(np.mean(a)) if len(a) else math.nan
                    row["auc_other"] = float(np.mean(b)) if len(b) else math.nan
                    rows.append(row)
    table = pd.DataFrame(rows, columns=SWEEP_COLUMNS)
    return table, _claim_rows(auc, scales, graphs, params)


def _gain_growth(a0, b0, a1, b1, axis=-1):
    """RL-IAC's effect over RND at the largest scale minus at the smallest."""
    return reduction(a1, b1, axis=axis) - reduction(a0, b0, axis=axis)


def _claim_rows(auc, scales, graphs, params: ClaimParams) -> pd.DataFrame:
    outcomes, names = [], []
    for g in graphs:
        if len(scales) < 2:
            outcomes.append(None)
            names.append(g)
            continue
        lo, hi = scales[0], scales[-1]
        samples = _paired(
            auc[(lo, g, "rliac_backward")],
            auc[(lo, g, "rnd")],
            auc[(hi, g, "rliac_backward")],
            auc[(hi, g, "rnd")],
        )
        n = len(samples[0])
        note = f"effect over RND at travel x{hi:g} minus at x{lo:g}, RL-IAC backward, progress"
        if n < params.min_seeds:
            effect = float(_gain_growth(*samples)) if n else math.nan
            outcomes.append(too_few(n, effect, params, note))
        else:
            rng = claim_rng(params, CLAIM_ID, g)
            est = bootstrap(samples, _gain_growth, params, rng, paired=True)
            outcomes.append(graded(BETTER, [est], [g], n, params, note, paired=True))
        names.append(g)
    scopes = ["extension"] * len(outcomes)
    adjusted, family = corrected(outcomes, scopes, params)
    rows = []
    for g, out, p_adj in zip(graphs, outcomes, adjusted, strict=True):
        base = {
            "id": CLAIM_ID,
            "figure": "travel",
            "graph": g,
            "scope": "extension",
            "rule": BETTER,
            "claim": CLAIM_TEXT,
        }
        if out is None:
            rows.append(
                {**base, "verdict": "not tested", "n": 0, "statistic": "fewer than two scales"}
            )
            continue
        shown = after_correction(out, p_adj, family["extension"], "extension", params)
        rows.append(
            {
                **base,
                "verdict": shown.verdict,
                "effect": shown.effect,
                "ci_low": shown.ci_low,
                "ci_high": shown.ci_high,
                "p_value": shown.p_value,
                "p_contra": shown.p_contra,
                "p_adjusted": p_adj,
                "n": shown.n,
                "statistic": shown.note,
            }
        )
    return pd.DataFrame(rows).reindex(columns=CLAIMS_COLUMNS)


def plot_travel_sweep(table: pd.DataFrame, claims: pd.DataFrame, outputs: Sequence[str]) -> None:
    """The figure: RL-IAC's effect against each other strategy (with its interval)
    against the travel scale (log axis), one panel per graph; the claim's verdict in
    each panel's title. Written to every path of ``outputs`` (``.png``, ``.pdf``)."""
    import matplotlib.style
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from rliac.plotting import save_figure

    graphs = sorted(dict.fromkeys(table["graph"]), key=lambda g: (g != "short", g))
    colours = {"rnd": "tab:grey", "iac": "tab:orange", "rnd_learn": "tab:green"}
    styles = {"rliac_backward": "-", "rliac_forward": "--"}
    with matplotlib.style.context("default"):
        fig = Figure(figsize=(5.5 * max(len(graphs), 1), 4.4))
        FigureCanvasAgg(fig)
        axes = fig.subplots(1, max(len(graphs), 1), squeeze=False)[0]
        for ax, g in zip(axes, graphs, strict=False):
            t = table[table["graph"] == g]
            for (arm, other), rows in t.groupby(["rliac", "other"], sort=False):
                rows = rows.sort_values("travel_scale")
                x = rows["travel_scale"].to_numpy(float)
                label = f"{arm.replace('rliac_', 'RL-IAC ')} vs {other}"
                ax.plot(
                    x, rows["effect"], styles[arm], marker="o", color=colours[other], label=label
                )
                ax.fill_between(x, rows["ci_low"], rows["ci_high"], color=colours[other], alpha=0.1)
            ax.axhline(0.0, color="black", lw=0.8)
            ax.set_xscale("log", base=2)
            ticks = sorted(set(t["travel_scale"]))
            ax.set_xticks(ticks)
            ax.set_xticklabels([f"x{s:g}" for s in ticks])
            ax.set_xlabel("every travel time scaled by")
            ax.set_ylabel("RL-IAC's effect: 1 - auc(RL-IAC) / auc(other)")
            verdict = claims.loc[claims["graph"] == g, "verdict"]
            shown = verdict.iloc[0] if len(verdict) else "-"
            ax.set_title(f"{g} corridor; gain over RND grows with travel: {shown}", fontsize=9)
            ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
    save_figure(fig, outputs, dpi=150)


__all__ = ["CLAIM_ID", "OTHERS", "RLIAC_ARMS", "SWEEP_COLUMNS", "plot_travel_sweep", "travel_sweep"]
