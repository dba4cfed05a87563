"""The CLI's progress bar: shown on the terminal for work that lasts over a second.

It listens to :mod:`solver.progress` and shows the phase (the command until
a search starts, then ``search``), the fraction when one is reported (a
pulsing bar otherwise: merge trees, tunnel tables and H grids report no
fraction yet), the nodes a search has explored and the elapsed time. It is
transient (erased at the end), written on standard error, and stays off
with ``--json``, when standard error is not a terminal, and for ``serve``.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager

from .progress import reporting

__all__ = ["progress_bar", "SHOW_AFTER_S", "QUIET_COMMANDS"]

SHOW_AFTER_S = 1.0
"""Work shorter than this never shows a bar."""

QUIET_COMMANDS = frozenset({"serve"})
"""Commands that run for as long as they are left running: no bar."""


@contextmanager
def progress_bar(command: str, quiet: bool = False) -> Iterator[None]:
    """Show a progress bar for the block if it runs over :data:`SHOW_AFTER_S`.

    Parameters
    ----------
    command : str
        The subcommand (the first phase shown).
    quiet : bool
        No bar (``--json``).
    """
    if quiet or command in QUIET_COMMANDS or not sys.stderr.isatty():
        yield
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    # Printing above the bar is right only when standard output is the same terminal: output
    # redirected to a file must reach the file, not the console on standard error.
    bar = Progress(
        SpinnerColumn(),
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.fields[nodes]}"),
        TimeElapsedColumn(),
        console=Console(stderr=True),
        transient=True,
        redirect_stdout=sys.stdout.isatty(),
        redirect_stderr=False,
    )
    task = bar.add_task(command, total=None, nodes="")

    def listener(*, phase: str | None, fraction: float | None, nodes: int | None) -> None:
        changes: dict = {}
        if phase is not None:
            changes["description"] = phase
        if fraction is not None:
            changes.update(total=1.0, completed=fraction)
        if nodes is not None:
            changes["nodes"] = f"{nodes:,} nodes"
        bar.update(task, **changes)

    timer = threading.Timer(SHOW_AFTER_S, bar.start)
    timer.daemon = True
    timer.start()
    try:
        with reporting(listener):
            yield
    finally:
        timer.cancel()
        timer.join()
        if bar.live.is_started:
            bar.stop()
