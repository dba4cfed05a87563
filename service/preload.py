"""Dask worker preload: import the job kinds and their solvers once, at worker start.

The embedded cluster passes it to its workers; scaled-out workers take it as
``dask worker tcp://scheduler:8786 --preload service.preload``. Without it the
first job on each worker pays the imports (a second or two), and every
sandbox fork inherits the loaded modules either way.
"""

from __future__ import annotations

from .kinds import load_kinds

__all__ = ["KINDS"]

KINDS = tuple(load_kinds())
"""Names of the kinds this worker can run."""
