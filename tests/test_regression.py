"""The CI regression subset: the summary of config/ci.yaml's whole DAG against the
expected values committed in tests/regression/ci_summary.tsv.

After an intended change of behaviour, refresh them (README, "Tests"):

    snakemake --cores 2 results/ci/tables/summary.tsv --configfile config/ci.yaml
    rliac regression refresh results/ci/tables/summary.tsv
"""

from __future__ import annotations

import pytest

from rliac.analysis import regression
from rliac.cli import main
from rliac.formats.result_tables import read_summary

from .conftest import REPO

EXPECTED = REPO / "tests" / "regression" / "ci_summary.tsv"


@pytest.fixture(scope="module")
def summary(ci_data):
    return read_summary(ci_data / "results/ci/tables/summary.tsv")


def test_ci_summary_matches_the_expected_values(summary):
    problems = regression.compare(summary, regression.read_expected(EXPECTED))
    assert problems == [], (
        "the CI summary departs from tests/regression/ci_summary.tsv:\n"
        + "\n".join(problems)
        + "\nIf the change is intended, refresh the values (see this module's docstring)."
    )


def test_a_departure_is_reported(summary):
    expected = regression.read_expected(EXPECTED)
    moved = expected.copy()
    moved.loc[0, "auc"] += 2 * moved.loc[0, "auc_tol"]
    problems = regression.compare(summary, moved)
    assert len(problems) == 1 and "auc" in problems[0]
    assert regression.compare(summary, expected.iloc[1:]) != []  # a row too many


def test_tolerances_follow_the_seed_spread(summary):
    exp = regression.expected_from_summary(summary)
    for q, floor in regression.CHECKED.items():
        for graph, rows in summary.groupby("graph"):
            pooled_sd = ((rows[f"{q}_std"] ** 2).mean()) ** 0.5
            want = max(regression.TOL_SE * pooled_sd / rows["seeds"].iloc[0] ** 0.5, floor)
            got = exp.loc[exp["graph"] == graph, f"{q}_tol"]
            assert (got - want).abs().max() < 1e-9, (q, graph)


def test_refresh_and_check_commands(ci_data, tmp_path, capsys):
    src = ci_data / "results/ci/tables/summary.tsv"
    out = tmp_path / "expected.tsv"
    assert main(["regression", "refresh", str(src), "--expected", str(out)]) == 0
    assert main(["regression", "check", str(src), "--expected", str(out)]) == 0
    lines = out.read_text().splitlines()
    header = lines[0].split("\t")
    i = header.index("frames")
    row = lines[1].split("\t")
    row[i] = str(float(row[i]) + 100)
    out.write_text("\n".join([lines[0], "\t".join(row), *lines[2:]]) + "\n")
    assert main(["regression", "check", str(src), "--expected", str(out)]) == 1
    assert "frames" in capsys.readouterr().out
