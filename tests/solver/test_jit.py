"""When the compiled kernels run (solver.jit): numba present, CAGING_JIT not 0, room under RLIMIT_AS."""

from __future__ import annotations

import resource
from pathlib import Path

import pytest

from solver import jit


def _mapped() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[0]) * jit.os.sysconf("SC_PAGE_SIZE")


@pytest.mark.skipif(not jit._numba_installed(), reason="numba missing: never compiled")
@pytest.mark.skipif(not Path("/proc/self/statm").exists(), reason="the mapped size is read from Linux's /proc")
def test_a_tight_address_space_limit_selects_the_references(monkeypatch: pytest.MonkeyPatch) -> None:
    """A job sandbox limited to less than JIT_HEADROOM_MB above what it maps must not load numba: at 96 MiB
    loading it kills the process instead of raising MemoryError (tests/service/test_job_limits.py)."""
    monkeypatch.delenv("CAGING_JIT", raising=False)
    room = jit.JIT_HEADROOM_MB * 2**20
    monkeypatch.setattr(resource, "getrlimit", lambda which: (_mapped() + room // 2, resource.RLIM_INFINITY))
    assert not jit.jit_enabled()
    monkeypatch.setattr(resource, "getrlimit", lambda which: (_mapped() + 2 * room, resource.RLIM_INFINITY))
    assert jit.jit_enabled()
    monkeypatch.setattr(resource, "getrlimit", lambda which: (resource.RLIM_INFINITY, resource.RLIM_INFINITY))
    assert jit.jit_enabled()
    monkeypatch.setenv("CAGING_JIT", "0")
    assert not jit.jit_enabled()
