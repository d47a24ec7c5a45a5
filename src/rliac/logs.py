"""Logging set-up shared by the ``rliac`` command and the workflow scripts.

A workflow script runs its work through :func:`run_script` (a job's command through
:func:`run_logged`): log lines go to the rule's ``log:`` file, and an error caused by
bad input (a :class:`~rliac.errors.RliacError`) is written there as one clear message
and ends the job with a non-zero exit, without a Python traceback.  Unexpected errors
keep their traceback.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rliac.errors import RliacError, os_error_message

FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


def configure(
    log_path: str | Path | None = None, level: int = logging.INFO, mode: str = "w"
) -> logging.Logger:
    """Send the ``rliac`` loggers to ``log_path`` (written afresh, or appended to with
    ``mode="a"``) or to standard error."""
    root = logging.getLogger("rliac")
    root.setLevel(level)
    for h in list(root.handlers):
        root.removeHandler(h)
        h.close()
    if log_path is not None:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        handler: logging.Handler = logging.FileHandler(log_path, mode=mode, encoding="utf-8")
    else:
        handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter(FORMAT, datefmt="%H:%M:%S"))
    root.addHandler(handler)
    root.propagate = False
    return root


def run_script(snakemake: Any, main: Callable[[Any, logging.Logger], None]) -> None:
    """Run ``main(snakemake, logger)`` with logging to the rule's log file
    (:func:`run_logged`)."""
    log_path = snakemake.log[0] if len(snakemake.log) else None
    run_logged(log_path, lambda logger: main(snakemake, logger))


def run_logged(log_path: str | Path | None, main: Callable[[logging.Logger], None]) -> None:
    """Run ``main(logger)`` with logging to ``log_path`` (or standard error).

    On a :class:`RliacError` or an :class:`OSError` (the file system's), the message is
    logged (and echoed to standard error, so it is shown in Snakemake's own output) and
    the process exits with status 1.
    """
    logger = configure(log_path)
    try:
        main(logger)
    except RliacError as exc:
        logger.error("%s", exc)
        print(f"rliac error: {exc}", file=sys.stderr)
        raise SystemExit(1) from None
    except OSError as exc:  # the file system: read-only, full, a name too long, ...
        logger.error("%s", os_error_message(exc))
        print(f"rliac error: {os_error_message(exc)}", file=sys.stderr)
        raise SystemExit(1) from None
    except Exception:
        logger.exception("unexpected error")
        raise
