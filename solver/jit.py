"""Whether the solver's compiled kernels (numba) run, or their NumPy references.

A hot loop of the solver exists twice: a NumPy/SciPy reference (the
definition, which the tests compare against) and a loop compiled by numba that
performs the same floating-point operations in the same order, so that both
give the same bits (numba compiles without fast-math: nothing is reordered or
fused). Modules holding compiled loops import numba at their top and are
themselves imported only inside the function that needs them, so ``caging
--help`` and the modules that merely define the solver stay cheap to import;
compiled code is cached on disk (``cache=True``), so later processes load it
instead of compiling again.
"""

from __future__ import annotations

import functools
import importlib.util
import os
from collections.abc import Callable
from typing import Any

__all__ = ["jit_enabled", "njit"]


@functools.lru_cache(maxsize=1)
def _numba_installed() -> bool:
    return importlib.util.find_spec("numba") is not None


def jit_enabled() -> bool:
    """True when compiled kernels run: numba is installed and ``CAGING_JIT`` is not ``0``.

    ``CAGING_JIT=0`` selects the references, to rule the compiler out when hunting a
    discrepancy (and for side-by-side benchmarks).
    """
    return os.environ.get("CAGING_JIT", "1") != "0" and _numba_installed()


def njit(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Compile ``fn`` with numba (imported here, by the kernel modules only), cached on disk where possible."""
    import numba

    try:
        return numba.njit(cache=True, nogil=True)(fn)
    except RuntimeError:
        # No writable cache location (read-only install, no home): compile in memory per process.
        return numba.njit(nogil=True)(fn)
