"""How often the claims' rules give a wrong verdict, by seeds per group (Monte Carlo).

The claims (:mod:`rliac.analysis.claims`) grade effects by bootstrap over seeds; a plain
percentile bootstrap is somewhat liberal with few values, which the expanded percentile
bootstrap (the default) corrects. This script measures either (``--interval``) on normal
samples (mean 0.5, standard deviation 0.05, the scale of a time-averaged error), with
the rules and parameters of the claims table (``alpha``, the margin, ``bootstrap``
resamples), for several numbers of seeds per group:

``better, no difference``
    both groups from the same distribution: how often ``better`` holds, and how often it
    is contradicted (each should be ``alpha``);
``better, 10 % effect``
    the first group's mean 10 % lower: how often ``better`` holds (the power);
``equivalent, effect on the margin``
    the first group's mean lower by exactly the margin: how often ``equivalent`` holds
    (should be at most ``alpha``).

Then, for a whole table (``--family``: one ``better`` row per effect, 0 = no true
difference; by default 7 null rows, 2 of 10 % and 6 of 20 %, the shape of the default
experiment's 15 paper rows), each experiment made twice with independent seeds, with
each correction of ``results.multiple_testing`` (``none``, ``holm``):

``any null row significant``
    how often some null row holds or is contradicted (the family-wise error rate);
``rows that change``
    the mean number of rows whose verdict differs between the two repetitions;
``tables kept``
    how often the two repetitions give the same verdict on every row.

The two groups of a row may share their seeds (``--correlation``: the correlation of
their values seed by seed, as the runs of one seed share its random streams) and be
graded paired by seed or each on its own (``--pairing``, ``results.pairing``), with the
expanded or the plain percentile bootstrap (``--interval``, ``results.interval``).

Every draw comes from one numpy Generator (``--seed``), so a run is reproducible. Run as
``python benchmarks/claims_calibration.py [--replications R] [--seeds 5 10 20]
[--correlation 0.4 --pairing seed]``.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from rliac.analysis.claims import (
    BETTER,
    BY_SEED,
    CONTRADICTED,
    CORRECTIONS,
    EQUIVALENT,
    HOLDS,
    INCONCLUSIVE,
    INTERVALS,
    PAIRINGS,
    ClaimParams,
    after_correction,
    bootstrap,
    corrected,
    graded,
    reduction,
)


def verdict(rule: str, x: np.ndarray, y: np.ndarray, params: ClaimParams, rng) -> str:
    paired = params.pairing == BY_SEED
    est = bootstrap([x, y], reduction, params, rng, paired=paired)
    return graded(rule, [est], ["x vs y"], x.size, params, paired=paired).verdict


def follow(rng, first, mean: float, sd: float, rho: float) -> np.ndarray:
    """A sample of N(``mean``, ``sd``) correlated ``rho`` seed by seed with
    ``first = (values, their mean, their sd)``, a sample of a normal distribution of
    that mean and sd; ``rho = 0``: independent of it."""
    values, loc, scale = first
    z = rng.standard_normal(values.size)
    if rho:
        z = rho * (values - loc) / scale + np.sqrt(1 - rho * rho) * z
    return mean + sd * z


def claim_params(args) -> ClaimParams:
    """The claims' parameters of the command line (any horizon: the samples are given)."""
    return ClaimParams(
        horizon_s=1.0,
        alpha=args.alpha,
        margin=args.margin,
        min_seeds=2,
        bootstrap=args.bootstrap,
        pairing=args.pairing,
        interval=args.interval,
    )


def table_verdicts(
    effects, n: int, mean: float, sd: float, params: ClaimParams, rng, rho: float = 0.0
):
    """One experiment: a ``better`` row per effect (the first group's mean lower by that
    share; the groups correlated ``rho`` seed by seed), graded alone and then corrected
    as one family, for each correction."""
    outcomes = []
    paired = params.pairing == BY_SEED
    for effect in effects:
        loc, scale = (1 - effect) * mean, (1 - effect) * sd
        x = rng.normal(loc, scale, n)
        y = follow(rng, (x, loc, scale), mean, sd, rho)
        est = bootstrap([x, y], reduction, params, rng, paired=paired)
        outcomes.append(graded(BETTER, [est], ["x vs y"], n, params, paired=paired))
    verdicts = {}
    for correction in CORRECTIONS:
        p = replace(params, multiple_testing=correction)
        adjusted, (m,) = corrected(outcomes, ["paper"] * len(outcomes), p)
        verdicts[correction] = [
            after_correction(o, a, m, "paper", p).verdict
            for o, a in zip(outcomes, adjusted, strict=True)
        ]
    return verdicts


def repetitions(args, rng) -> None:
    effects = [float(e) for e in args.family]
    mean, sd, r = 0.5, 0.05, args.table_replications
    print(
        f"\na table of {len(effects)} rows (effects {' '.join(f'{e:g}' for e in effects)}), "
        f"made twice with independent seeds, {r} replications"
    )
    head = "  ".join(
        f"{c + ': ' + w:>22}"
        for w in ("any null sig.", "rows that change", "tables kept")
        for c in CORRECTIONS
    )
    print(f"{'seeds':>5}  {head}  {'s':>5}")
    null = [i for i, e in enumerate(effects) if e == 0]
    for n in args.seeds:
        params = claim_params(args)
        t0 = time.perf_counter()
        fwer = dict.fromkeys(CORRECTIONS, 0)
        changed = dict.fromkeys(CORRECTIONS, 0)
        kept = dict.fromkeys(CORRECTIONS, 0)
        for _ in range(r):
            first = table_verdicts(effects, n, mean, sd, params, rng, args.correlation)
            second = table_verdicts(effects, n, mean, sd, params, rng, args.correlation)
            for c in CORRECTIONS:
                fwer[c] += any(first[c][i] != INCONCLUSIVE for i in null)
                diff = sum(a != b for a, b in zip(first[c], second[c], strict=True))
                changed[c] += diff
                kept[c] += diff == 0
        cells = [fwer, changed, kept]
        print(
            f"{n:>5}  "
            + "  ".join(f"{cell[c] / r:>22.3f}" for cell in cells for c in CORRECTIONS)
            + f"  {time.perf_counter() - t0:>5.1f}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--replications", type=int, default=1000)
    ap.add_argument("--seeds", type=int, nargs="+", default=[5, 10, 20])
    ap.add_argument("--bootstrap", type=int, default=2000)
    ap.add_argument("--alpha", type=float, default=0.05)
    ap.add_argument("--margin", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--family",
        nargs="+",
        default=["0"] * 7 + ["0.1"] * 2 + ["0.2"] * 6,
        help="the effects of the table's rows (0: no true difference)",
    )
    ap.add_argument("--table-replications", type=int, default=200)
    ap.add_argument(
        "--correlation",
        type=float,
        default=0.0,
        help="correlation of a row's two groups seed by seed (0: independent)",
    )
    ap.add_argument(
        "--pairing",
        choices=PAIRINGS,
        default="none",
        help="results.pairing of the grading: seed (paired bootstrap) or none",
    )
    ap.add_argument(
        "--interval",
        choices=INTERVALS,
        default="expanded",
        help="results.interval of the grading: expanded (the default) or percentile",
    )
    args = ap.parse_args()
    if not -1 < args.correlation < 1:
        ap.error(f"--correlation must be in (-1, 1), got {args.correlation}")
    rng = np.random.default_rng(args.seed)
    mean, sd, r = 0.5, 0.05, args.replications
    print(
        f"{r} replications, {args.bootstrap} resamples, alpha {args.alpha:g}, margin "
        f"{args.margin:g}; samples N({mean}, {sd}), correlated {args.correlation:g} by "
        f"seed, pairing {args.pairing}, interval {args.interval}; nominal error rate "
        f"{args.alpha:g}"
    )
    print(
        f"{'seeds':>5}  {'no diff: holds':>14}  {'contradicted':>12}  {'10 % effect: holds':>18}"
        f"  {'on the margin: equivalent':>25}  {'s':>5}"
    )
    for n in args.seeds:
        params = claim_params(args)
        t0 = time.perf_counter()
        counts = dict.fromkeys(["null_holds", "null_contra", "power", "margin_holds"], 0)
        rho = args.correlation
        for _ in range(r):
            y = rng.normal(mean, sd, n)
            first = (y, mean, sd)
            v = verdict(BETTER, follow(rng, first, mean, sd, rho), y, params, rng)
            counts["null_holds"] += v == HOLDS
            counts["null_contra"] += v == CONTRADICTED
            x = follow(rng, first, 0.9 * mean, 0.9 * sd, rho)
            counts["power"] += verdict(BETTER, x, y, params, rng) == HOLDS
            lower = 1 - args.margin
            x = follow(rng, first, lower * mean, lower * sd, rho)
            counts["margin_holds"] += verdict(EQUIVALENT, x, y, params, rng) == HOLDS
        rate = {k: v / r for k, v in counts.items()}
        print(
            f"{n:>5}  {rate['null_holds']:>14.3f}  {rate['null_contra']:>12.3f}  "
            f"{rate['power']:>18.3f}  {rate['margin_holds']:>25.3f}  "
            f"{time.perf_counter() - t0:>5.1f}"
        )
    repetitions(args, rng)


if __name__ == "__main__":
    main()
