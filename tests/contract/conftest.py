"""A real ``caging serve`` process for the black-box contract tests (one per test session)."""

from __future__ import annotations

from typing import Iterator

import pytest

from bench.servers import LiveService, embedded_service


@pytest.fixture(scope="session")
def live(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveService]:
    """The service in its embedded default mode, on a free loopback port, with one API key."""
    workdir = tmp_path_factory.mktemp("contract-live")
    with embedded_service(workdir, tenant="contract") as service:
        yield service
