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

__all__ = ["JIT_HEADROOM_MB", "jit_enabled", "njit"]


@functools.lru_cache(maxsize=1)
def _numba_installed() -> bool:
    return importlib.util.find_spec("numba") is not None


JIT_HEADROOM_MB = 768
"""Address space a process must have left under its ``RLIMIT_AS`` for the compiled kernels.
Loading numba and LLVM maps a few hundred MiB; below that they fail in ways that are not a
``MemoryError`` (measured in a job sandbox: at 96 MiB the process exits in OpenBLAS's set-up, at
200 MiB ``libllvmlite.so`` fails to load, at 400 MiB the load did not finish in a minute; from
600 MiB it loads in under a second), so a tightly limited job runs the NumPy references, whose
large allocations fail with a ``MemoryError`` the service reports as ``memory_limit``."""


def _room_for_jit() -> bool:
    """Whether the address-space limit, if any, leaves :data:`JIT_HEADROOM_MB` above what the process maps."""
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft == resource.RLIM_INFINITY:
            return True
        with open("/proc/self/statm") as f:
            mapped = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (ImportError, OSError, ValueError):
        return True  # no such limit on this platform, or no way to read the mapped size
    return soft - mapped >= JIT_HEADROOM_MB * 2**20


def jit_enabled() -> bool:
    """True when compiled kernels run: numba is installed, ``CAGING_JIT`` is not ``0``, and the
    process's address-space limit leaves room to load them (:data:`JIT_HEADROOM_MB`).

    ``CAGING_JIT=0`` selects the references, to rule the compiler out when hunting a
    discrepancy (and for side-by-side benchmarks).
    """
    return os.environ.get("CAGING_JIT", "1") != "0" and _numba_installed() and _room_for_jit()


def njit(fn: Callable[..., Any]) -> Callable[..., Any]:
    """Compile ``fn`` with numba (imported here, by the kernel modules only), cached on disk where possible."""
    import numba

    try:
        return numba.njit(cache=True, nogil=True)(fn)
    except RuntimeError:
        # No writable cache location (read-only install, no home): compile in memory per process.
        return numba.njit(nogil=True)(fn)
