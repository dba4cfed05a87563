"""The service container: every long-lived component of one app instance."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .answers import TreeAnswers
from .auth import Authenticator, RateLimiter
from .cache import make_cache
from .engine import JobEngine
from .jobs import JobService
from .metrics import Metrics
from .objects import ObjectService
from .settings import Settings
from .store import Store

__all__ = ["Services", "build_services"]


@dataclass
class Services:
    """Components shared by the routes (``request.app.state.services``)."""

    settings: Settings
    store: Store
    cache: Any
    metrics: Metrics
    engine: JobEngine
    objects: ObjectService
    jobs: JobService
    answers: TreeAnswers
    auth: Authenticator
    limiter: RateLimiter


def build_services(settings: Settings) -> Services:
    """Wire the components from ``settings`` (nothing connects yet)."""
    store = Store(settings.database_url)
    cache = make_cache(settings.cache_url)
    metrics = Metrics()
    metrics.watch_store(store.count_by_state)
    engine = JobEngine(settings, store, cache, metrics)
    objects = ObjectService(settings, store)
    return Services(
        settings=settings,
        store=store,
        cache=cache,
        metrics=metrics,
        engine=engine,
        objects=objects,
        jobs=JobService(store, engine, objects),
        answers=TreeAnswers(cache, metrics, settings.tree_memory_items),
        auth=Authenticator(settings),
        limiter=RateLimiter(settings.rate_limit_per_s, settings.rate_burst),
    )
