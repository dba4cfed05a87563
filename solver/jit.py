"""Compiled kernels: numba, loaded on first use, with a NumPy reference beside each.

A hot loop of the solver is written twice: a vectorised NumPy reference (the
definition, and what the tests compare against) and a plain loop compiled by
numba that performs the same floating-point operations in the same order, so
the two agree bit for bit (numba compiles without fast-math, so no operation
is reordered or fused). :func:`kernel` picks one at call time:

* the compiled loop when numba imports and ``CAGING_JIT`` is not ``0``;
* the reference otherwise (``CAGING_JIT=0`` to rule the compiler out when
  hunting a discrepancy).

numba is imported, and a kernel compiled, only on the first call, so modules
that define kernels stay cheap to import (``caging --help`` loads no numpy);
compiled code is cached on disk (``cache=True``), so later processes load it
instead of compiling again.
"""

from __future__ import annotations

import functools
import os
from typing import Any, Callable

__all__ = ["kernel", "jit_enabled"]


@functools.lru_cache(maxsize=1)
def _numba() -> Any:
    try:
        import numba
    except ImportError:
        return None
    return numba


def jit_enabled() -> bool:
    """True when kernels run compiled (numba importable and ``CAGING_JIT`` not ``0``)."""
    return os.environ.get("CAGING_JIT", "1") != "0" and _numba() is not None


def kernel(reference: Callable[..., Any]) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Decorate a loop to be compiled; ``reference`` is its NumPy definition.

    The decorated function calls the compiled loop when :func:`jit_enabled`,
    else ``reference``, with the same arguments. ``.reference`` and
    ``.compiled()`` reach each one directly (for the tests).
    """

    def wrap(loop: Callable[..., Any]) -> Callable[..., Any]:
        @functools.lru_cache(maxsize=1)
        def compiled() -> Callable[..., Any]:
            return _numba().njit(cache=True, nogil=True)(loop)

        @functools.wraps(loop)
        def call(*args: Any) -> Any:
            return compiled()(*args) if jit_enabled() else reference(*args)

        call.reference = reference  # type: ignore[attr-defined]
        call.compiled = compiled  # type: ignore[attr-defined]
        return call

    return wrap
