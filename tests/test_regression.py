"""The CI regression subset: the summary of config/ci.yaml's whole DAG against the
expected values committed in tests/regression/ci_summary.tsv (exact on the platform of
tests/regression/ci_summary.platform.json, within tolerances elsewhere).

After an intended change of behaviour, refresh them (README, "Tests"):

    snakemake --cores 2 results/ci/tables/summary.tsv --configfile config/ci.yaml
    rliac regression refresh results/ci/tables/summary.tsv
"""

from __future__ import annotations

import itertools
import json
import shutil

import numpy as np
import pandas as pd
import pytest

from rliac.analysis import regression
from rliac.cli import main

from .conftest import REPO

EXPECTED = REPO / "tests" / "regression" / "ci_summary.tsv"
CHECKED = ["auc", "final_error", "corridor_share", "frames"]


def _as_summary(values: pd.DataFrame) -> pd.DataFrame:
    """A summary table (``<q>_mean`` columns) holding ``values``."""
    out = values[["graph", "strategy", "motivation", "seeds"]].copy()
    for q in CHECKED:
        out[f"{q}_mean"] = values[q].to_numpy(float)
    return out


@pytest.fixture(scope="module")
def stored() -> pd.DataFrame:
    return regression.read_expected(EXPECTED)


def smallest_gap(values: pd.DataFrame, q: str) -> float:
    """The smallest non-zero difference of ``q`` between two runs of the same graph."""
    return min(
        abs(a - b)
        for _, rows in values.groupby("graph")
        for a, b in itertools.combinations(rows[q], 2)
        if a != b
    )


def test_the_stored_values_pass_in_both_modes(stored):
    assert regression.compare(_as_summary(stored), stored, exact=True) == []
    assert regression.compare(_as_summary(stored), stored, exact=False) == []


def test_the_stored_table_tells_every_strategy_apart(stored):
    # the check is only worth something if two runs of one graph never share all values
    assert len(stored) == 18
    for _, rows in stored.groupby("graph"):
        assert not rows[CHECKED].duplicated().any()
    assert smallest_gap(stored, "auc") > 0


def test_swapping_two_strategies_runs_is_a_difference(stored):
    for _, rows in stored.groupby("graph"):
        for i, j in itertools.combinations(rows.index, 2):
            swapped = stored.copy()
            swapped.loc[[i, j], CHECKED] = stored.loc[[j, i], CHECKED].to_numpy()
            for exact in (True, False):
                problems = regression.compare(_as_summary(swapped), stored, exact=exact)
                assert problems, (stored.loc[i, "strategy"], stored.loc[j, "strategy"], exact)


@pytest.mark.parametrize("q", CHECKED)
def test_a_move_by_the_smallest_gap_between_strategies_is_a_difference(stored, q):
    gap = smallest_gap(stored, q)
    for i in stored.index:
        for sign in (1, -1):
            moved = stored.copy()
            moved.loc[i, q] += sign * gap
            problems = regression.compare(_as_summary(moved), stored, exact=False)
            name = "/".join(stored.loc[i, ["graph", "strategy", "motivation"]])
            assert len(problems) == 1 and problems[0].startswith(f"{name}: {q} ="), problems


def test_rounding_noise_passes_off_the_platform_only(stored):
    # a change in the 9th digit: what another CPU's rounding could make of the same run
    noisy = stored.copy()
    noisy["auc"] *= 1 + 1e-9
    assert regression.compare(_as_summary(noisy), stored, exact=False) == []
    assert len(regression.compare(_as_summary(noisy), stored, exact=True)) == len(stored)


def test_missing_and_extra_rows_are_differences(stored):
    summary = _as_summary(stored)
    assert "missing" in " ".join(regression.compare(summary.iloc[1:], stored, exact=False))
    extra = regression.compare(summary, stored.iloc[1:], exact=False)
    assert len(extra) == 1 and "not in the expected values" in extra[0]
    fewer = summary.copy()
    fewer.loc[0, "seeds"] = 1
    assert "1 seeds, expected 2" in regression.compare(fewer, stored, exact=False)[0]


def test_fingerprint_differences_name_the_key():
    here = regression.fingerprint()
    assert here["machine"] and here["llvm_cpu"] and "numpy" in here["packages"]
    assert regression.fingerprint_differences(here, regression.fingerprint()) == []
    other = json.loads(json.dumps(here))
    other["packages"]["numpy"] = "0.0"
    other["llvm_cpu_features"] = other["llvm_cpu_features"][1:]
    diff = regression.fingerprint_differences(other, here)
    assert len(diff) == 2
    assert any(d.startswith("packages.numpy: 0.0 ->") for d in diff)
    assert any(d.startswith("llvm_cpu_features: without none, with [") for d in diff)


@pytest.fixture(scope="module")
def ci_summary(ci_data):
    return ci_data / "results/ci/tables/summary.tsv"


def _cpus_with_values() -> set[str]:
    """The CPUs (numba's LLVM name) that regression values were made on."""
    cpus = set()
    for variant in regression.platform_variants(EXPECTED):
        record = regression.read_platform(regression.platform_path(variant))
        if record is not None:
            cpus.add(record["fingerprint"].get("llvm_cpu"))
    return cpus


def test_ci_summary_matches_the_expected_values(ci_summary):
    check = regression.check_files(ci_summary, EXPECTED)
    cpu = regression.fingerprint()["llvm_cpu"]
    if check.mode == "tolerance" and check.problems and cpu not in _cpus_with_values():
        # On a CPU no values were made on, the perception (and so every run, RND's
        # included) differs by more than any tolerance that still tells two strategies
        # apart: there is nothing to compare with, only values to add.
        pytest.skip(
            f"no regression values were made on this CPU ({cpu}; values for "
            f"{sorted(_cpus_with_values())}), and its runs differ from theirs in "
            f"{len(check.problems)} values; add them with: rliac regression refresh "
            f"results/ci/tables/summary.tsv --expected tests/regression/ci_summary@{cpu}.tsv"
        )
    assert check.problems == [], (
        f"the CI summary departs from tests/regression/ci_summary.tsv ({check.mode} check, "
        f"{check.why}):\n"
        + "\n".join(check.problems)
        + "\nIf the change is intended, refresh the values (see this module's docstring)."
    )


def test_refresh_and_check_commands(ci_summary, tmp_path, capsys):
    out = tmp_path / "expected.tsv"
    assert main(["regression", "refresh", str(ci_summary), "--expected", str(out)]) == 0
    platform_file = tmp_path / "expected.platform.json"
    assert json.loads(platform_file.read_text())["fingerprint"] == regression.fingerprint()
    capsys.readouterr()
    assert main(["regression", "check", str(ci_summary), "--expected", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("exact check (the platform the values of expected.tsv were made on")

    # the same values in a summary with other bytes (a column that is not checked)
    summary = pd.read_csv(ci_summary, sep="\t", dtype=str, keep_default_na=False)
    summary.loc[0, "auc_std"] = "0.123"
    other = tmp_path / "summary.tsv"
    summary.to_csv(other, sep="\t", index=False, lineterminator="\n")
    assert main(["regression", "check", str(other), "--expected", str(out)]) == 1
    assert "sha256" in capsys.readouterr().out
    args = ["regression", "check", str(other), "--expected", str(out), "--mode", "tolerance"]
    assert main(args) == 0

    # a moved value: found exactly on this platform; off it, within the tolerance
    expected = regression.read_expected(out)
    tol = regression.tolerances(expected)["frames"]
    assert tol > 0
    # a row whose value no other run of its graph shares (moving one of two equal values
    # makes a new, smaller gap), by a quarter of the tolerance: the recomputed tolerance,
    # half the smallest gap, which the move narrows by at most this much, stays above it
    shared = expected.groupby("graph")["frames"].transform(lambda v: v.duplicated(keep=False))
    i = int(np.flatnonzero(~shared.to_numpy())[0])
    expected.loc[i, "frames"] += tol / 4
    expected.to_csv(out, sep="\t", index=False, lineterminator="\n", float_format="%.10g")
    capsys.readouterr()
    assert main(["regression", "check", str(ci_summary), "--expected", str(out)]) == 1
    assert "frames" in capsys.readouterr().out
    record = json.loads(platform_file.read_text())
    record["fingerprint"]["llvm_cpu"] = "another-cpu"
    platform_file.write_text(json.dumps(record))
    assert main(["regression", "check", str(ci_summary), "--expected", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("tolerance check (another platform than the values'")
    assert "llvm_cpu: " in text and "-> another-cpu" not in text  # stored -> here


def test_check_without_platform_file_is_a_tolerance_check(ci_summary, tmp_path):
    shutil.copy(EXPECTED, tmp_path / "ci_summary.tsv")
    check = regression.check_files(ci_summary, tmp_path / "ci_summary.tsv")
    assert check.mode == "tolerance" and "no platform file" in check.why


def test_the_values_made_on_this_platform_are_chosen_among_several(ci_summary, tmp_path, capsys):
    # the main file made elsewhere (another CPU, a value moved far beyond the tolerance)
    main_file = tmp_path / "ci_summary.tsv"
    assert main(["regression", "refresh", str(ci_summary), "--expected", str(main_file)]) == 0
    expected = regression.read_expected(main_file)
    expected.loc[0, "auc"] += 0.25
    expected.to_csv(main_file, sep="\t", index=False, lineterminator="\n", float_format="%.10g")
    record = json.loads(regression.platform_path(main_file).read_text())
    record["fingerprint"]["llvm_cpu"] = "another-cpu"
    regression.platform_path(main_file).write_text(json.dumps(record))
    check = regression.check_files(ci_summary, main_file)
    assert check.mode == "tolerance" and any("auc" in p for p in check.problems)

    # a variant made on yet another platform is not taken
    stranger = tmp_path / "ci_summary@stranger.tsv"
    shutil.copy(main_file, stranger)
    regression.platform_path(main_file).rename(regression.platform_path(stranger))
    assert regression.platform_variants(main_file) == [main_file, stranger]
    assert regression.check_files(ci_summary, main_file).mode == "tolerance"

    # values made on this CPU with another feature flag: a tolerance check against them
    near = tmp_path / "ci_summary@near.tsv"
    assert main(["regression", "refresh", str(ci_summary), "--expected", str(near)]) == 0
    record = json.loads(regression.platform_path(near).read_text())
    record["fingerprint"]["llvm_cpu_features"].append("a-flag-this-cpu-lacks")
    regression.platform_path(near).write_text(json.dumps(record))
    check = regression.check_files(ci_summary, main_file)
    assert check.mode == "tolerance" and check.problems == [], check.problems
    assert check.expected.endswith("ci_summary@near.tsv")
    near.unlink()
    regression.platform_path(near).unlink()

    # the values of this platform, beside it: an exact check against them
    here = tmp_path / "ci_summary@here.tsv"
    assert main(["regression", "refresh", str(ci_summary), "--expected", str(here)]) == 0
    assert regression.platform_variants(main_file) == [main_file, here, stranger]
    check = regression.check_files(ci_summary, main_file)
    assert check.mode == "exact" and check.problems == [], check.problems
    assert "ci_summary@here.tsv" in check.why
    capsys.readouterr()
    assert main(["regression", "check", str(ci_summary), "--expected", str(main_file)]) == 0
    # a value of this platform's file moved: found exactly
    moved = regression.read_expected(here)
    moved.loc[1, "frames"] += 0.01
    moved.to_csv(here, sep="\t", index=False, lineterminator="\n", float_format="%.10g")
    check = regression.check_files(ci_summary, main_file)
    assert check.mode == "exact" and any("frames" in p for p in check.problems)
