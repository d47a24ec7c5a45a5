"""A workaround for the cost of Snakemake's own scheduling passes on long sweeps.

Snakemake's job scheduler (``snakemake.scheduling.job_scheduler.JobScheduler``, 8.x and
9.x) makes a scheduling pass each time a job finishes, and after *every* pass arms a
timer that makes one more pass once the job-rate limiter's timespan
(``--max-jobs-per-timespan``, default 1 s) is over, so that jobs held back by the limit
are scheduled later.  Each timer's pass arms the next timer, so the timers never die
out: after ``N`` finished jobs there are ``N`` chains of them, and the main process makes
about ``N`` passes a second, each choosing among the ready jobs and checking the sizes
of their inputs.  Over the ablation's 1 480 runs the main process came to use about a
third of one of the 2 cores, which the jobs did not get (``benchmarks/bench_scheduler.py``,
benchmarks/README.md).  Snakemake also waits for the last timers before it exits.

One pending timer is all the rate limiter needs: :func:`keep_one_reevaluation_timer`
makes the scheduler arm a timer only when none is pending, as a daemon thread (nothing
waits for it at exit).  Jobs are chosen by the same rules; only the passes that chose
among the same ready jobs again are gone, and what a job writes never depends on when it
was scheduled.  The workflow applies it when it is loaded (``workflow/rules/common.smk``).
"""

from __future__ import annotations

import threading

PATCHED = "_rliac_one_timer"
"""Attribute marking the patched method (the patch is applied once)."""


def keep_one_reevaluation_timer() -> bool:
    """Make Snakemake's scheduler keep at most one re-evaluation timer pending.

    Returns True if the scheduler is patched (now or before), False if this Snakemake has
    no ``JobScheduler._schedule_reevalutation`` (then nothing is changed).
    """
    try:
        from snakemake.scheduling.job_scheduler import JobScheduler
    except ImportError:
        return False
    original = getattr(JobScheduler, "_schedule_reevalutation", None)
    if original is None:
        return False
    if getattr(original, PATCHED, False):
        return True

    def _schedule_reevalutation(self, delay) -> None:
        if getattr(self, "_rliac_pending_timer", None) is not None:
            return  # a pass is due anyway once the pending timer fires

        def fire() -> None:
            self._rliac_pending_timer = None  # before the pass it starts arms the next
            self._open_jobs.release()

        timer = threading.Timer(delay, fire)
        timer.daemon = True
        self._rliac_pending_timer = timer
        timer.start()

    setattr(_schedule_reevalutation, PATCHED, True)
    _schedule_reevalutation.__doc__ = original.__doc__
    JobScheduler._schedule_reevalutation = _schedule_reevalutation
    return True
