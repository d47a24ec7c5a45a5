"""The command of one exploration job (rules ``simulate`` and ``simulate_scenario``)::

    python workflow/scripts/simulate.py REQUEST --graph G --frames F... --centroids C...
        --samples S... --table T --mcap M --log FILE

The rules run it as a ``shell:`` command, not as a Snakemake ``script:``: a script job's
process first imports ``snakemake.script`` to rebuild the ``snakemake`` object, CPU paid
by every one of the sweep's runs (``benchmarks/bench_job_startup.py``).  This process
imports only the standard library, :mod:`rliac.logs` and :mod:`rliac.worker` before it
hands the run to the warm worker; the simulation's own imports come only when it runs
the job itself.

The files are options (the rule's inputs and outputs); ``REQUEST`` is one JSON object,
the rule's ``params.job`` (built from the wildcards alone, so that Snakemake reruns a
run whose parameters changed), with

``strategy``, ``motivation``, ``seed``
                 the run;
``simulation``, ``learner``, ``progress``, ``planner``
                 the sections of the configuration a run reads;
``conditional``  (optional) the scenario keys that only decide in some runs
                 (:data:`rliac.scenarios.CONDITIONAL`): when non-empty, the base run
                 (``base_table``, ``base_log``) is copied if its log says they decided
                 nothing (:func:`rliac.scenarios.reuse_base_run`), else simulated.

``--log FILE`` sends the job's log lines there (the rule's ``log:``).  A bad request or
bad input (a :class:`~rliac.errors.RliacError`) is one clear message in the log and on
standard error and exit status 1; an unexpected error keeps its traceback
(:func:`rliac.logs.run_logged`).
"""

from __future__ import annotations

import argparse
import gc
import json
import logging
import os
from collections.abc import Mapping, Sequence
from typing import Any

from rliac.errors import ConfigError
from rliac.logs import run_logged

PATHS = {
    "graph_path": "--graph",
    "frames_paths": "--frames",
    "centroids_paths": "--centroids",
    "samples_paths": "--samples",
    "out_table": "--table",
    "out_log": "--mcap",
}
"""The job's files: argument of :func:`rliac.explore.jobs.simulate_job` -> option."""

REQUEST = ("strategy", "motivation", "seed", "simulation", "learner", "progress", "planner")
"""The keys of a request: the job's other arguments (all but its logger)."""

KWARGS = tuple(PATHS) + REQUEST
"""Every argument of the job but its logger."""

ENVIRONMENT = ("RLIAC_JOB_PYTHON", "RLIAC_SIMULATE_COMMAND")
"""The variables of the rule's command, ``"$RLIAC_JOB_PYTHON" "$RLIAC_SIMULATE_COMMAND"
REQUEST ...``: not params, so that a checkout or an interpreter in another folder reruns
no run (Snakemake reruns a job whose params changed)."""


def set_command_environment(python: str, command: str | os.PathLike) -> None:
    """Set :data:`ENVIRONMENT` for the jobs this process starts: the Python that runs
    the command and the command's file (the workflow calls it as it parses, also on a
    cluster's nodes)."""
    os.environ[ENVIRONMENT[0]] = str(python)
    os.environ[ENVIRONMENT[1]] = str(command)


def parse_request(text: str) -> dict[str, Any]:
    """The request ``text`` (JSON) checked: it holds exactly :data:`REQUEST` (and
    optionally ``conditional``), and a non-empty ``conditional`` comes with
    ``base_table`` and ``base_log``."""
    try:
        request = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"simulate: the request is not JSON ({exc})") from None
    if not isinstance(request, dict):
        raise ConfigError("simulate: the request must be a JSON object")
    optional = {"conditional", "base_table", "base_log"}
    missing = [k for k in REQUEST if k not in request]
    unknown = sorted(set(request) - set(REQUEST) - optional)
    if missing or unknown:
        raise ConfigError(f"simulate: the request lacks {missing} or has unknown keys {unknown}")
    conditional = request.get("conditional") or []
    if conditional and not (request.get("base_table") and request.get("base_log")):
        raise ConfigError(
            f"simulate: conditional keys {conditional} need the base run's "
            "'base_table' and 'base_log'"
        )
    return {**request, "conditional": list(conditional)}


def request_json(
    params: Mapping[str, Any],
    conditional: Sequence[str] = (),
    base_table: str | None = None,
    base_log: str | None = None,
) -> str:
    """The request of one job (``params`` holds :data:`REQUEST`) as the command reads
    it: canonical JSON (every object's keys sorted), so that the same job gives the
    same text whatever the order of the configuration's keys."""
    request: dict[str, Any] = {k: params[k] for k in REQUEST}
    if conditional:
        request.update(conditional=list(conditional), base_table=base_table, base_log=base_log)
    return json.dumps(request, sort_keys=True, separators=(",", ":"))


def command_args(kwargs: Mapping[str, Any]) -> list[str]:
    """The command's file options for the job of ``kwargs`` (:data:`KWARGS`), as the
    rule writes them."""
    args: list[str] = []
    for key, option in PATHS.items():
        value = kwargs[key]
        args += (
            [option, *map(str, value)] if isinstance(value, list | tuple) else [option, str(value)]
        )
    return args


def run_request(
    request: Mapping[str, Any],
    paths: Mapping[str, Any],
    log_path: str | None,
    logger: logging.Logger,
) -> None:
    """Run one checked request on its files ``paths`` (:data:`PATHS`): copy the base
    run, or simulate (by the warm worker when there is one, else here)."""
    kwargs = {**dict(paths), **{k: request[k] for k in REQUEST}}
    if request["conditional"]:
        from rliac.scenarios import reuse_base_run

        copied, reason = reuse_base_run(
            request["conditional"],
            request["base_table"],
            request["base_log"],
            kwargs["out_table"],
            kwargs["out_log"],
        )
        logger.info("%s", reason)
        if copied:
            return
    from rliac.worker import submit  # the warm worker, when the workflow runs locally

    status = submit("simulate", kwargs, log_path)
    if status is not None:
        if status:
            raise SystemExit(status)
        return
    # The simulation's imports, only when it runs.  What they make (about 200 000
    # objects: numba's, pandas', the kernels') lives as long as the process, so the
    # garbage collector is kept off while they run and then told to leave them alone
    # (gc.freeze): its full collections traverse only the run's own objects.
    gc.disable()
    try:
        from rliac.explore.jobs import simulate_job
    finally:
        gc.freeze()
        gc.enable()
    simulate_job(**kwargs, logger=logger)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="simulate.py", description="One exploration run of the workflow (rule simulate)."
    )
    ap.add_argument("request", help="the run and its configuration, one JSON object")
    for key, option in PATHS.items():
        many = key.endswith("_paths") and key != "graph_path"
        ap.add_argument(option, dest=key, required=True, nargs="+" if many else None)
    ap.add_argument("--log", help="the job's log file (default: standard error)")
    args = ap.parse_args(argv)
    paths = {key: getattr(args, key) for key in PATHS}
    run_logged(
        args.log, lambda logger: run_request(parse_request(args.request), paths, args.log, logger)
    )
