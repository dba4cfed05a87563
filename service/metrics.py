"""Prometheus metrics of one app instance (its own registry, so apps never clash).

Under ``caging serve --api-workers N`` every process counts into the Prometheus multiprocess
directory (``PROMETHEUS_MULTIPROC_DIR``, made by the command), and a scrape, whichever process
answers it, reports the sums over all of them.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from typing import Any

from prometheus_client import CollectorRegistry, Counter, Histogram, generate_latest
from prometheus_client.core import GaugeMetricFamily
from prometheus_client.multiprocess import MultiProcessCollector

__all__ = ["Metrics"]


class _JobStates:
    """Jobs by state and kind, read from the store at scrape time."""

    def __init__(self, counts: Callable[[], list[tuple[str, str, int]]]):
        self._counts = counts

    def collect(self) -> Iterable[Any]:
        g = GaugeMetricFamily("caging_jobs", "Jobs in the store by kind and status.", labels=["kind", "status"])
        try:
            for kind, status, n in self._counts():
                g.add_metric([kind, status], n)
        except Exception:  # a store outage must not break the scrape; /readyz reports it
            pass
        yield g


class Metrics:
    """All service metrics.

    Attributes
    ----------
    registry : CollectorRegistry
    requests : Histogram
        ``caging_http_request_duration_seconds{method, route, status}``.
    jobs_submitted : Counter
        ``caging_jobs_submitted_total{kind}``: attempts handed to Dask.
    jobs_finished : Counter
        ``caging_jobs_finished_total{kind, status}``.
    job_duration : Histogram
        ``caging_job_duration_seconds{kind, status}`` (worker wall-clock).
    cache : Counter
        ``caging_cache_requests_total{what, result, where}``; ``result`` is
        hit or miss, ``where`` api or worker.
    """

    def __init__(self) -> None:
        self.registry = CollectorRegistry()
        self._job_states: _JobStates | None = None
        self.requests = Histogram(
            "caging_http_request_duration_seconds",
            "HTTP request duration.",
            ["method", "route", "status"],
            registry=self.registry,
            buckets=(0.002, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30),
        )
        self.jobs_submitted = Counter(
            "caging_jobs_submitted", "Job attempts handed to Dask.", ["kind"], registry=self.registry
        )
        self.jobs_finished = Counter(
            "caging_jobs_finished", "Jobs that reached a final status.", ["kind", "status"], registry=self.registry
        )
        self.job_duration = Histogram(
            "caging_job_duration_seconds",
            "Job attempt wall-clock on the worker.",
            ["kind", "status"],
            registry=self.registry,
            buckets=(0.01, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120, 300),
        )
        self.cache = Counter(
            "caging_cache_requests",
            "Cache lookups of derived data.",
            ["what", "result", "where"],
            registry=self.registry,
        )

    def watch_store(self, counts: Callable[[], list[tuple[str, str, int]]]) -> None:
        """Export job counts by state and kind from ``counts()``."""
        self._job_states = _JobStates(counts)
        self.registry.register(self._job_states)

    def exposition(self) -> bytes:
        """The text exposition of a scrape: this registry, or the sums over every API process."""
        directory = os.environ.get("PROMETHEUS_MULTIPROC_DIR")
        if not directory:
            return generate_latest(self.registry)
        registry = CollectorRegistry()
        MultiProcessCollector(registry, path=directory)
        if self._job_states is not None:  # read from the shared store: reported once, not summed
            registry.register(self._job_states)
        return generate_latest(registry)
