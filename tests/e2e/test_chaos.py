"""The chaos soak (``bench/chaos.py``) as tests: a short run in the default selection, the
full 2,000-request run on demand (``python -m pytest -m slow tests/e2e/test_chaos.py`` or
``python -m bench.chaos --requests 2000``).

Loopback only, every wait bounded. It needs this machine's PostgreSQL (a fresh schema in the
database ``test``, dropped afterwards) and Redis (database 14 by default, ``CAGING_TEST_CHAOS_REDIS_URL``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.chaos import SoakReport, run_soak

pytestmark = pytest.mark.chaos


def _check(report: SoakReport) -> None:
    table = "\n".join(f"{k}: {v}" for k, v in report.rows())
    print(table)
    assert len(report.faults) == 5, table
    assert report.jobs_accepted > 0 and report.answers_compared > 0, table
    assert not report.jobs_lost, f"lost jobs {report.jobs_lost}\n{table}"
    for job_status in report.jobs_by_status:
        assert job_status in ("succeeded", "failed", "cancelled", "deleted after finishing"), table
    assert "no code" not in report.failed_codes, table
    assert report.duplicate_id_mismatches == 0, table
    assert not report.unexplained_reruns, f"computed twice: {report.unexplained_reruns}\n{table}"
    assert not report.mismatches, f"answers differ from a clean service: {report.mismatches}\n{table}"
    assert not report.bad_5xx, f"5xx outside outages: {report.bad_5xx[:5]}\n{table}"
    assert report.recovery_s < 60, table


def test_short_soak(tmp_path: Path) -> None:
    """200 requests, five faults (two worker SIGKILLs, an API replica restart, Redis and PostgreSQL cut for 3 s)."""
    _check(run_soak(tmp_path, requests=200, seed=15, time_limit_s=300))


@pytest.mark.slow
def test_full_soak(tmp_path: Path) -> None:
    """The 2,000-request soak whose table is in docs/operations.md."""
    _check(run_soak(tmp_path, requests=2000, seed=15, time_limit_s=1800))
