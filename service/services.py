"""The service container: every long-lived component of one app instance."""

from __future__ import annotations

from dataclasses import dataclass

from .answers import TreeAnswers
from .auth import Authenticator, RateLimiter, SharedRateLimiter, make_limiter
from .cache import Cache, make_cache
from .engine import JobEngine
from .jobs import JobService
from .lifecycle import Lifecycle
from .metrics import Metrics
from .objects import ObjectService
from .quotas import Quotas
from .settings import Settings
from .store import Store

__all__ = ["Services", "build_services"]


@dataclass
class Services:
    """Components shared by the routes (``request.app.state.services``)."""

    settings: Settings
    store: Store
    cache: Cache
    metrics: Metrics
    engine: JobEngine
    objects: ObjectService
    jobs: JobService
    answers: TreeAnswers
    auth: Authenticator
    limiter: RateLimiter | SharedRateLimiter
    lifecycle: Lifecycle


def build_services(settings: Settings) -> Services:
    """Wire the components from ``settings`` (nothing connects yet)."""
    store = Store(settings.database_url)
    cache = make_cache(settings.cache_url)
    metrics = Metrics()
    metrics.watch_store(store.count_by_state)
    engine = JobEngine(settings, store, cache, metrics)
    quotas = Quotas(settings, store)
    objects = ObjectService(settings, store, quotas=quotas)
    answers = TreeAnswers(cache, metrics, settings.tree_memory_items)
    return Services(
        settings=settings,
        store=store,
        cache=cache,
        metrics=metrics,
        engine=engine,
        objects=objects,
        jobs=JobService(store, engine, objects, quotas),
        answers=answers,
        auth=Authenticator(settings),
        limiter=make_limiter(settings),
        lifecycle=Lifecycle(settings, store, cache, engine, objects, answers),
    )
