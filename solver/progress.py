"""Progress of long work, reported to whoever listens (the CLI's bar, a job's resource).

The solver never knows who listens: code that runs long calls :func:`report`
(or asks :func:`sink` once and calls it in a hot loop), which does nothing
unless a caller installed a listener with :func:`reporting`. The listener is
held in a context variable, so concurrent work in threads or tasks reports
to its own listener.

Examples
--------
>>> seen = []
>>> with reporting(lambda **kw: seen.append(kw)):
...     report(phase="search", nodes=512)
>>> seen
[{'phase': 'search', 'fraction': None, 'nodes': 512}]
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Protocol

__all__ = ["Listener", "reporting", "report", "sink", "NODE_REPORT_EVERY"]

NODE_REPORT_EVERY = 512
"""A search reports its closed-node count once every this many closed nodes."""


class Listener(Protocol):
    """``listener(phase=..., fraction=..., nodes=...)``; ``None`` means "unchanged"."""

    def __call__(self, *, phase: str | None, fraction: float | None, nodes: int | None) -> None: ...


_LISTENER: ContextVar[Listener | None] = ContextVar("caging_progress_listener", default=None)


@contextmanager
def reporting(listener: Listener) -> Iterator[None]:
    """Send the :func:`report` calls made inside the block to ``listener``."""
    token = _LISTENER.set(listener)
    try:
        yield
    finally:
        _LISTENER.reset(token)


def sink() -> Listener | None:
    """The current listener, or None (ask once before a hot loop)."""
    return _LISTENER.get()


def report(phase: str | None = None, fraction: float | None = None, nodes: int | None = None) -> None:
    """Tell the current listener, if any, what is happening.

    Parameters
    ----------
    phase : str, optional
        What the work is doing now (``"merge_tree"``, ``"tunnel_table"``, ``"search"``, ...).
    fraction : float, optional
        Share of the phase done, in ``[0, 1]``, when it is known.
    nodes : int, optional
        Nodes explored so far by a search.
    """
    listener = _LISTENER.get()
    if listener is not None:
        listener(phase=phase, fraction=fraction, nodes=nodes)
