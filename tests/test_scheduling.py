"""rliac.scheduling: Snakemake's scheduler keeps one re-evaluation timer pending, not one
per scheduling pass, and does not wait for it at exit."""

from __future__ import annotations

import threading
import time
from types import SimpleNamespace

import pytest

import rliac.scheduling as scheduling

job_scheduler = pytest.importorskip("snakemake.scheduling.job_scheduler")


def _releases(sem: threading.Semaphore) -> int:
    n = 0
    while sem.acquire(blocking=False):
        n += 1
    return n


def _passes(method, calls: int, delay: float = 0.05) -> tuple[int, list, SimpleNamespace]:
    """Releases of the scheduler's semaphore after ``calls`` re-evaluations armed at once,
    and the timer threads they started."""
    fake = SimpleNamespace(_open_jobs=threading.Semaphore(0))
    before = set(threading.enumerate())
    for _ in range(calls):
        method(fake, delay)
    timers = [t for t in threading.enumerate() if t not in before]
    time.sleep(delay + 0.3)
    return _releases(fake._open_jobs), timers, fake


def test_snakemake_arms_one_timer_per_pass_without_the_patch():
    original = job_scheduler.JobScheduler.__dict__["_schedule_reevalutation"]
    if getattr(original, scheduling.PATCHED, False):
        pytest.skip("already patched in this process (the unpatched method is gone)")
    released, timers, _ = _passes(original, 5)
    assert released == 5 and len(timers) == 5  # what the patch is for


def test_the_patched_scheduler_keeps_one_daemon_timer_pending():
    assert scheduling.keep_one_reevaluation_timer()
    assert scheduling.keep_one_reevaluation_timer()  # once only
    method = job_scheduler.JobScheduler._schedule_reevalutation
    assert getattr(method, scheduling.PATCHED)
    released, timers, fake = _passes(method, 5)
    assert released == 1
    assert len(timers) == 1 and timers[0].daemon
    # once it has fired, the next pass arms a new one
    method(fake, 0.05)
    time.sleep(0.35)
    assert _releases(fake._open_jobs) == 1


def test_a_snakemake_without_the_method_is_left_alone(monkeypatch):
    monkeypatch.delattr(job_scheduler.JobScheduler, "_schedule_reevalutation")
    assert scheduling.keep_one_reevaluation_timer() is False
    assert not hasattr(job_scheduler.JobScheduler, "_schedule_reevalutation")
