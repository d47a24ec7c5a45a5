"""The command of one exploration job: ``python workflow/scripts/simulate.py REQUEST``.

Rules ``simulate`` and ``simulate_scenario`` run it as a ``shell:`` command, not as a
Snakemake ``script:``: a script job's process first imports ``snakemake.script`` to
rebuild the ``snakemake`` object, about 0.35 s of CPU on a run of 1-3 s, paid by every
one of the sweep's runs (``benchmarks/bench_job_startup.py``).  This process imports
only the standard library, :mod:`rliac.logs` and :mod:`rliac.worker` before it hands the
run to the warm worker; the simulation's own imports come only when it runs the job
itself.

``REQUEST`` is one JSON object (the rule's ``params.job``, built by the workflow's
``simulate_request``):

``kwargs``       the keyword arguments of :func:`rliac.explore.jobs.simulate_job`
                 (paths, strategy, motivation, seed, the run's configuration sections);
``conditional``  the scenario keys that only decide in some runs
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
import json
import logging
from collections.abc import Mapping, Sequence
from typing import Any

from rliac.errors import ConfigError
from rliac.logs import run_logged

KWARGS = (
    "graph_path",
    "frames_paths",
    "centroids_paths",
    "samples_paths",
    "strategy",
    "motivation",
    "seed",
    "simulation",
    "out_table",
    "out_log",
    "learner",
    "progress",
    "planner",
)
"""The keys of a request's ``kwargs``: every argument of the job but its logger."""


def parse_request(text: str) -> dict[str, Any]:
    """The request ``text`` (JSON) checked: its ``kwargs`` hold exactly :data:`KWARGS`,
    and a non-empty ``conditional`` comes with ``base_table`` and ``base_log``."""
    try:
        request = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"simulate: the request is not JSON ({exc})") from None
    if not isinstance(request, dict) or not isinstance(request.get("kwargs"), dict):
        raise ConfigError("simulate: the request must be a JSON object with a 'kwargs' object")
    unknown = sorted(set(request) - {"kwargs", "conditional", "base_table", "base_log"})
    if unknown:
        raise ConfigError(f"simulate: unknown request keys {unknown}")
    kwargs = request["kwargs"]
    missing = [k for k in KWARGS if k not in kwargs]
    extra = sorted(set(kwargs) - set(KWARGS))
    if missing or extra:
        raise ConfigError(
            f"simulate: the request's kwargs lack {missing} or have unknown keys {extra}"
        )
    conditional = request.get("conditional") or []
    if conditional and not (request.get("base_table") and request.get("base_log")):
        raise ConfigError(
            f"simulate: conditional keys {conditional} need the base run's "
            "'base_table' and 'base_log'"
        )
    return {**request, "conditional": list(conditional)}


def request_json(
    kwargs: Mapping[str, Any],
    conditional: Sequence[str] = (),
    base_table: str | None = None,
    base_log: str | None = None,
) -> str:
    """The request of one job as the command reads it (keys in a fixed order)."""
    request: dict[str, Any] = {"kwargs": {k: kwargs[k] for k in KWARGS}}
    if conditional:
        request.update(conditional=list(conditional), base_table=base_table, base_log=base_log)
    return json.dumps(request, sort_keys=False, separators=(",", ":"))


def run_request(request: Mapping[str, Any], log_path: str | None, logger: logging.Logger) -> None:
    """Run one checked request: copy the base run, or simulate (by the warm worker when
    there is one, else here)."""
    kwargs = dict(request["kwargs"])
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
    from rliac.explore.jobs import simulate_job  # the simulation's imports, only when it runs

    simulate_job(**kwargs, logger=logger)


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="simulate.py", description="One exploration run of the workflow (rule simulate)."
    )
    ap.add_argument("request", help="the job as one JSON object (the rule's params.job)")
    ap.add_argument("--log", help="the job's log file (default: standard error)")
    args = ap.parse_args(argv)
    run_logged(args.log, lambda logger: run_request(parse_request(args.request), args.log, logger))
