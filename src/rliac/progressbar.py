"""Progress reporting for long jobs.

Long jobs write a progress line to their logger at most every ``every_s`` seconds
and at the end (Snakemake sends it to the rule's ``log:`` file); when standard error
is a terminal, a tqdm progress bar is shown as well.
"""

from __future__ import annotations

import logging
import sys
import time
from types import TracebackType

from tqdm import tqdm


class Progress:
    """Count work items, log progress lines and, on a terminal, draw a bar.

    >>> with Progress(total=3, desc="render", logger=logging.getLogger("x")) as p:
    ...     for _ in range(3):
    ...         p.update()
    """

    def __init__(
        self,
        total: int,
        desc: str,
        logger: logging.Logger | None = None,
        every_s: float = 5.0,
        unit: str = "frame",
        bar: bool | None = None,
    ) -> None:
        self.total = int(total)
        self.desc = desc
        self.logger = logger or logging.getLogger("rliac")
        self.every_s = every_s
        self.unit = unit
        self.done = 0
        self._start = time.perf_counter()
        self._last = self._start
        show_bar = sys.stderr.isatty() if bar is None else bar
        self._bar = tqdm(total=self.total, desc=desc, unit=unit, leave=False) if show_bar else None

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
        now = time.perf_counter()
        if now - self._last >= self.every_s and self.done < self.total:
            self._last = now
            self._log(now)

    def _log(self, now: float) -> None:
        elapsed = now - self._start
        rate = self.done / elapsed if elapsed > 0 else float("inf")
        pct = 100.0 * self.done / self.total if self.total else 100.0
        self.logger.info(
            "%s: %d/%d %ss (%.0f%%), %.1f %ss/s, %.1f s elapsed",
            self.desc,
            self.done,
            self.total,
            self.unit,
            pct,
            rate,
            self.unit,
            elapsed,
        )

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        self._log(time.perf_counter())

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        elif self._bar is not None:
            self._bar.close()
