"""The command of an exploration job (workflow/scripts/simulate.py,
rliac.explore.run_command): it runs the job its request names, to the byte of the job run
in-process, copies a scenario's base run when its conditional keys decided nothing, and
refuses a bad request with a message naming what is wrong, exit 1 and no output."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from rliac.errors import ConfigError
from rliac.explore.run_command import KWARGS, command_args, parse_request, request_json

from .conftest import REPO

COMMAND = REPO / "workflow" / "scripts" / "simulate.py"
PARAMS = {
    "simulation": {"time_budget_s": 40.0},
    "learner": {"n_estimators": 4, "trees_per_update": 2},
    "progress": {},
    "planner": {"episodes": 20, "horizon_s": 50.0},
}


def _kwargs(paths: dict, out: Path, strategy: str = "rliac_backward") -> dict:
    return dict(
        graph_path=paths["graph"],
        frames_paths=paths["frames"],
        centroids_paths=paths["centroids"],
        samples_paths=paths["samples"],
        strategy=strategy,
        motivation="progress",
        seed=3,
        out_table=str(out.with_suffix(".tsv")),
        out_log=str(out.with_suffix(".mcap")),
        **PARAMS,
    )


def _command(
    kwargs: dict, log: Path, cwd: Path, request: str | None = None
) -> subprocess.CompletedProcess:
    """The rule's command for the job of ``kwargs``, its files as options."""
    env = dict(os.environ, RLIAC_WARM_WORKER="0")
    env.pop("PYTHONPATH", None)  # the command finds the checkout's package itself
    request = request_json(kwargs) if request is None else request
    return subprocess.run(
        [sys.executable, str(COMMAND), request, *command_args(kwargs), "--log", str(log)],
        capture_output=True,
        text=True,
        env=env,
        cwd=cwd,
        check=False,
    )


def test_the_command_runs_the_job_of_its_request(tmp_path, tiny_job_inputs):
    from rliac.explore.jobs import simulate_job

    here = _kwargs(tiny_job_inputs, tmp_path / "here" / "seed3")
    simulate_job(**here)
    there = _kwargs(tiny_job_inputs, tmp_path / "there" / "seed3")
    proc = _command(there, tmp_path / "job.log", tmp_path)
    assert proc.returncode == 0, proc.stderr
    for key in ("out_table", "out_log"):
        assert Path(there[key]).read_bytes() == Path(here[key]).read_bytes()
    assert "rliac_backward/progress seed 3" in (tmp_path / "job.log").read_text()


def test_a_conditional_request_copies_the_base_run_only_when_its_keys_decided_nothing(
    tmp_path, tiny_job_inputs
):
    from rliac.explore.jobs import simulate_job

    base = _kwargs(tiny_job_inputs, tmp_path / "base" / "seed3")
    simulate_job(**base)
    scenario = _kwargs(tiny_job_inputs, tmp_path / "scenario" / "seed3")
    request = request_json(
        scenario, ["learner.one_class_start"], base["out_table"], base["out_log"]
    )
    proc = _command(scenario, tmp_path / "copy.log", tmp_path, request)
    assert proc.returncode == 0, proc.stderr
    assert Path(scenario["out_log"]).read_bytes() == Path(base["out_log"]).read_bytes()
    assert "decided nothing in the base run" in (tmp_path / "copy.log").read_text()
    # a base log that does not record the key: the run is simulated, not copied
    Path(scenario["out_table"]).unlink()
    Path(scenario["out_log"]).unlink()
    request = request_json(scenario, ["learner.no_such_key"], base["out_table"], base["out_log"])
    proc = _command(scenario, tmp_path / "sim.log", tmp_path, request)
    assert proc.returncode == 0, proc.stderr
    text = (tmp_path / "sim.log").read_text()
    assert "does not record whether learner.no_such_key" in text
    assert "rliac_backward/progress seed 3" in text
    assert Path(scenario["out_table"]).read_bytes() == Path(base["out_table"]).read_bytes()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda r: "{not json", "the request is not JSON"),
        (lambda r: json.dumps([1, 2]), "the request must be a JSON object"),
        (lambda r: json.dumps({**r, "extra": 1}), "unknown keys ['extra']"),
        (lambda r: json.dumps({k: v for k, v in r.items() if k != "seed"}), "lacks ['seed']"),
        (lambda r: json.dumps({**r, "sede": 3}), "unknown keys ['sede']"),
        (
            lambda r: json.dumps({**r, "conditional": ["learner.one_class_start"]}),
            "need the base run's 'base_table' and 'base_log'",
        ),
    ],
)
def test_a_bad_request_names_what_is_wrong_and_writes_nothing(
    tmp_path, tiny_job_inputs, change, message
):
    kwargs = _kwargs(tiny_job_inputs, tmp_path / "out" / "seed3")
    request = change(json.loads(request_json(kwargs)))
    with pytest.raises(ConfigError, match=re.escape(message)):
        parse_request(request)
    proc = _command(kwargs, tmp_path / "job.log", tmp_path, request)
    assert proc.returncode == 1
    assert proc.stderr.startswith("rliac error: simulate: ") and message in proc.stderr
    assert message in (tmp_path / "job.log").read_text()
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_a_missing_file_option_is_refused_by_name(tmp_path, tiny_job_inputs):
    kwargs = _kwargs(tiny_job_inputs, tmp_path / "out" / "seed3")
    args = command_args(kwargs)
    i = args.index("--samples")
    env = dict(os.environ, RLIAC_WARM_WORKER="0")
    proc = subprocess.run(
        [sys.executable, str(COMMAND), request_json(kwargs), *args[:i]],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    assert proc.returncode == 2 and "--samples" in proc.stderr


def test_a_missing_input_fails_the_job_with_a_message_naming_the_file(tmp_path, tiny_job_inputs):
    kwargs = _kwargs(tiny_job_inputs, tmp_path / "out" / "seed3")
    Path(tiny_job_inputs["samples"][0]).unlink()
    proc = _command(kwargs, tmp_path / "job.log", tmp_path)
    assert proc.returncode == 1
    assert tiny_job_inputs["samples"][0] in proc.stderr
    assert not Path(kwargs["out_table"]).exists() and not Path(kwargs["out_log"]).exists()


def test_the_request_holds_every_argument_of_the_job():
    import inspect

    from rliac.explore.jobs import simulate_job

    params = inspect.signature(simulate_job).parameters
    assert set(KWARGS) == set(params) - {"logger", "world"}
