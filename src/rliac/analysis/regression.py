"""Regression values: a summary table's key numbers, kept under version control with the
platform they were made on, and compared with a fresh run of the same configuration.

The expected file (``tests/regression/ci_summary.tsv`` for ``config/ci.yaml``) has one row
per graph x strategy x motivation with the number of seeds and each checked quantity of
the summary (:data:`CHECKED`), as the summary writes them. Beside it,
``ci_summary.platform.json`` holds the :func:`fingerprint` of the platform that made them
(machine, the CPU as numba's LLVM and numpy's SIMD dispatch see it, BLAS, Python and the
versions of the numerical packages) and the sha256 of the summary file itself.

Runs are deterministic on one platform, so the check has two modes:

``exact``
    on the platform of the values: every value is identical and the summary file has
    the same bytes.
``tolerance``
    elsewhere (another CPU or library build may round differently): each quantity may
    move by less than half the smallest difference between two rows of the same graph in
    the expected table (:func:`tolerances`). Swapping two strategies' runs, or moving one
    row by the smallest gap between two strategies, is still a difference.

The bits of a run do depend on the platform: on an AMD Zen 3 processor the CI subset's
runs differ from those made on an Intel one by more than any rounding (RND's runs differ,
and their path depends on no floating-point value: the perception differs), so a
tolerance check across such platforms fails. The same configuration's values can
therefore be kept for several platforms: ``<stem>@<tag>.tsv`` beside the expected file,
each with its own platform file (:func:`platform_variants`). The ``auto`` check is
exact against the values made on this platform, whichever file holds them; when none
was made here, a tolerance check against those made on the same CPU (another feature
flag or library build), else against the main file.

Refresh the expected values after an intended change of behaviour, on every platform
that has some (the main file and each ``@<tag>`` one)::

    snakemake --cores 2 results/ci/tables/summary.tsv --configfile config/ci.yaml
    rliac regression refresh results/ci/tables/summary.tsv
    rliac regression refresh results/ci/tables/summary.tsv \
        --expected tests/regression/ci_summary@znver3.tsv   # @znver1, @znver5 on theirs
"""

from __future__ import annotations

import hashlib
import json
import math
import platform
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd

from rliac.atomic import atomic_path
from rliac.errors import DataError
from rliac.formats.tsv import read_tsv, write_tsv

KEYS = ["graph", "strategy", "motivation"]
# the checked quantities of the summary (``<q>_mean`` there)
CHECKED = ("auc", "final_error", "corridor_share", "frames")
# the summary's own number format (rliac.formats.result_tables), so that the values read
# back are the summary's values exactly
FLOAT_FORMAT = "%.6g"
# distributions whose build can change a computed number
PACKAGES = (
    "numpy",
    "numba",
    "llvmlite",
    "scipy",
    "scikit-learn",
    "pandas",
    "open3d-cpu",
    "open3d",
    "opencv-contrib-python-headless",
)
MODES = ("auto", "exact", "tolerance")

DEFAULT_EXPECTED = Path("tests/regression/ci_summary.tsv")


def platform_variants(expected_path: str | Path) -> list[Path]:
    """The expected tables of ``expected_path`` made on each platform: the file itself,
    then every ``<stem>@<tag><suffix>`` beside it (the same configuration's values made
    on another platform, e.g. ``ci_summary@znver3.tsv``), sorted by name."""
    expected_path = Path(expected_path)
    others = expected_path.parent.glob(f"{expected_path.stem}@*{expected_path.suffix}")
    return [expected_path, *sorted(others)]


def platform_path(expected_path: str | Path) -> Path:
    """The platform file beside an expected table: ``<stem>.platform.json``."""
    expected_path = Path(expected_path)
    return expected_path.with_name(f"{expected_path.stem}.platform.json")


def fingerprint() -> dict:
    """What decides the bits of a run on this machine: a JSON-ready dict (no host name).

    ``llvm_cpu`` and ``llvm_cpu_features`` are the CPU numba compiles for; ``numpy_simd``
    the instruction sets numpy dispatches to; ``blas`` the BLAS numpy links."""
    import llvmlite.binding as llvm

    config = np.show_config(mode="dicts")
    simd = config.get("SIMD Extensions", {})
    blas = config.get("Build Dependencies", {}).get("blas", {})
    packages = {}
    for name in PACKAGES:
        try:
            packages[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    features = llvm.get_host_cpu_features().flatten().split(",")
    return {
        "machine": platform.machine(),
        "system": platform.system(),
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "packages": packages,
        "llvm_cpu": llvm.get_host_cpu_name(),
        "llvm_cpu_features": sorted(f[1:] for f in features if f.startswith("+")),
        "numpy_simd": {
            "baseline": list(simd.get("baseline", [])),
            "found": list(simd.get("found", [])),
        },
        "blas": f"{blas.get('name', '?')} {blas.get('version', '?')}",
    }


def fingerprint_differences(stored: dict, here: dict, prefix: str = "") -> list[str]:
    """Where two fingerprints differ, one ``key: stored -> here`` line each."""
    out = []
    for key in sorted(set(stored) | set(here)):
        a, b = stored.get(key), here.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            out += fingerprint_differences(a, b, f"{prefix}{key}.")
        elif a != b:
            if isinstance(a, list) and isinstance(b, list):
                gone, new = sorted(set(a) - set(b)), sorted(set(b) - set(a))
                out.append(f"{prefix}{key}: without {gone or 'none'}, with {new or 'none'}")
            else:
                out.append(f"{prefix}{key}: {a} -> {b}")
    return out


def expected_from_summary(summary: pd.DataFrame) -> pd.DataFrame:
    """The expected values of a summary table (:mod:`rliac.analysis.summary`)."""
    out = summary[KEYS + ["seeds"]].copy()
    for q in CHECKED:
        out[q] = summary[f"{q}_mean"].astype(float)
    return out.sort_values(KEYS).reset_index(drop=True)


def write_expected(path: str | Path, expected: pd.DataFrame) -> None:
    write_tsv(expected, path, float_format=FLOAT_FORMAT)


def read_expected(path: str | Path) -> pd.DataFrame:
    return read_tsv(path, KEYS + ["seeds", *CHECKED], "regression table")


def _sha256(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def write_platform(path: str | Path, summary_path: str | Path) -> None:
    """The platform file: this machine's :func:`fingerprint` and the summary's sha256."""
    record = {"fingerprint": fingerprint(), "summary_sha256": _sha256(summary_path)}
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")


def read_platform(path: str | Path) -> dict | None:
    """The platform file's record, or None if there is none."""
    path = Path(path)
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: not a regression platform file: {exc}") from None
    if not isinstance(record, dict) or not isinstance(record.get("fingerprint"), dict):
        raise DataError(f"{path}: not a regression platform file (no 'fingerprint' object)")
    return record


def tolerances(expected: pd.DataFrame) -> dict[str, float]:
    """Per checked quantity, the largest change accepted off the values' platform: half
    the smallest non-zero difference between two rows of the same graph of ``expected``
    (0 when no two rows differ), so that no two runs can be taken for each other."""
    out = {}
    for q in CHECKED:
        gaps = []
        for _, rows in expected.groupby("graph"):
            values = np.unique(rows[q].to_numpy(float))
            values = values[np.isfinite(values)]
            steps = np.diff(values)
            gaps += list(steps[steps > 0])
        out[q] = float(min(gaps)) / 2 if gaps else 0.0
    return out


def compare(summary: pd.DataFrame, expected: pd.DataFrame, *, exact: bool) -> list[str]:
    """Every difference between a summary and the expected values, one line each (empty
    when they agree): identical values when ``exact``, else within :func:`tolerances`."""
    problems = []
    got = summary.set_index(KEYS)
    want = expected.set_index(KEYS)
    tol = {q: 0.0 for q in CHECKED} if exact else tolerances(expected)
    for key in want.index.difference(got.index):
        problems.append(f"{'/'.join(key)}: expected in the summary, missing")
    for key in got.index.difference(want.index):
        problems.append(f"{'/'.join(key)}: in the summary, not in the expected values")
    for key in want.index.intersection(got.index).sort_values():
        w, g = want.loc[key], got.loc[key]
        name = "/".join(key)
        if int(g["seeds"]) != int(w["seeds"]):
            problems.append(f"{name}: {int(g['seeds'])} seeds, expected {int(w['seeds'])}")
        for q in CHECKED:
            value, ref = float(g[f"{q}_mean"]), float(w[q])
            if math.isnan(value) and math.isnan(ref):
                continue
            if math.isnan(value) != math.isnan(ref) or abs(value - ref) > tol[q]:
                bound = "exactly" if exact else f"+- {tol[q]:.3g}"
                problems.append(f"{name}: {q} = {value:.6g}, expected {ref:.6g} {bound}")
    return problems


@dataclass
class Check:
    """The outcome of :func:`check_files`: the mode used, why, the differences, and the
    expected file compared with (the one made on this platform, if some was)."""

    mode: str
    why: str
    problems: list[str] = field(default_factory=list)
    expected: str = ""


def check_files(summary_path: str | Path, expected_path: str | Path, mode: str = "auto") -> Check:
    """:func:`compare` of two files (the summary written by the workflow). ``mode``
    ``auto`` is ``exact`` on the platform of the expected values (the fingerprint in
    their platform file) and ``tolerance`` elsewhere; in ``exact`` mode the summary's
    bytes must also be those the values were made from. ``auto`` takes, among
    ``expected_path`` and its variants (:func:`platform_variants`), the values made on
    this platform, else those made on the same CPU (numba's ``llvm_cpu``; a tolerance
    check: another feature flag or library build), else ``expected_path``'s."""
    from rliac.formats.result_tables import read_summary

    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    summary = read_summary(summary_path)
    if mode == "auto":  # the values made on this platform, else on this CPU, if some are
        here = fingerprint()
        same_cpu = None
        for variant in platform_variants(expected_path)[1:]:
            other = read_platform(platform_path(variant))
            if other is None:
                continue
            if not fingerprint_differences(other["fingerprint"], here):
                expected_path = variant
                break
            if same_cpu is None and other["fingerprint"].get("llvm_cpu") == here["llvm_cpu"]:
                same_cpu = variant
        else:
            if same_cpu is not None:  # a tolerance check against this CPU's values
                expected_path = same_cpu
    try:
        expected = read_expected(expected_path)
    except DataError as exc:
        raise DataError(f"{exc} (make it with: rliac regression refresh {summary_path})") from None
    record = read_platform(platform_path(expected_path))
    if mode == "auto":
        if record is None:
            mode, why = "tolerance", f"no platform file {platform_path(expected_path)}"
        else:
            diff = fingerprint_differences(record["fingerprint"], fingerprint())
            mode = "tolerance" if diff else "exact"
            why = (
                "another platform than the values' (" + "; ".join(diff) + ")"
                if diff
                else f"the platform the values of {Path(expected_path).name} were made on"
            )
    else:
        why = "asked for"
    problems = compare(summary, expected, exact=mode == "exact")
    if mode == "exact" and record is not None:
        want = record.get("summary_sha256")
        got = _sha256(summary_path)
        if want and got != want:
            problems.append(
                f"{summary_path}: sha256 {got}, the expected values were made from {want}"
            )
    if mode == "tolerance":
        tol = tolerances(expected)
        why += "; tolerances " + ", ".join(f"{q} +- {tol[q]:.3g}" for q in CHECKED)
    return Check(mode, why, problems, str(expected_path))
