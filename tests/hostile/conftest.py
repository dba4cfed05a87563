"""Counts of the hostile-file runs, and a per-case time limit."""

from __future__ import annotations

import contextlib
import os
import signal
from typing import Iterator

PER_FILE = 12
"""Cases per real file in the default run (17 files: 204 cases, outlines read twice)."""

SLOW_PER_FILE = 150
"""Cases per real file under ``-m slow`` (2,550 cases)."""

HTTP_PER_FILE = 8
"""Uploads per real file in the default run (136 requests to a real ``caging serve``)."""

SLOW_HTTP_PER_FILE = 100
"""Uploads per real file under ``-m slow`` (1,700 requests)."""

CASE_LIMIT_S = 20.0
"""A reader that takes longer than this on one file is a hang."""


def seed() -> int:
    """The default run is the same every time; ``CAGING_FUZZ_SEED`` draws other cases."""
    return int(os.environ.get("CAGING_FUZZ_SEED", "0"))


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Raise TimeoutError in the main thread after ``seconds`` (SIGALRM)."""

    def _alarm(signum: int, frame: object) -> None:
        raise TimeoutError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
