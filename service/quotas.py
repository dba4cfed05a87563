"""Per-tenant quotas: objects stored, bytes stored, jobs queued or running at once.

Checked before a new record is written (a known object or an idempotent resubmit costs
nothing), so concurrent requests of one tenant can overshoot a quota by the number of them
in flight; nothing else can. A quota of 0 is no quota. The problems name the quota, its
setting, the limit and the current use:

* ``quota_objects`` (429): the tenant holds ``CAGING_QUOTA_OBJECTS`` objects;
* ``quota_bytes`` (413): the new object would take the tenant past ``CAGING_QUOTA_BYTES``;
* ``quota_active_jobs`` (429, ``Retry-After``): ``CAGING_QUOTA_ACTIVE_JOBS`` jobs are queued or running.

Deleting objects (``DELETE /v1/objects/{id}``) frees the first two; finishing or cancelling
jobs frees the third.
"""

from __future__ import annotations

from .errors import ServiceError
from .settings import Settings
from .store import Store

__all__ = ["QuotaExceeded", "Quotas"]


class QuotaExceeded(ServiceError):
    status = 429


class Quotas:
    """Checks against the store's current use.

    Parameters
    ----------
    settings : Settings
    store : Store
    """

    def __init__(self, settings: Settings, store: Store):
        self.settings = settings
        self.store = store

    def check_object(self, tenant: str, new_bytes: int) -> None:
        """Raise unless ``tenant`` may store one more object of ``new_bytes`` bytes."""
        max_objects, max_bytes = self.settings.quota_objects, self.settings.quota_bytes
        if not (max_objects or max_bytes):
            return
        count, used = self.store.object_usage(tenant)
        if max_objects and count >= max_objects:
            raise QuotaExceeded(
                "quota_objects",
                f"this tenant stores {count} objects; the quota (CAGING_QUOTA_OBJECTS) is {max_objects}: delete some first",
                {"quota": "objects", "setting": "CAGING_QUOTA_OBJECTS", "limit": max_objects, "used": count},
            )
        if max_bytes and used + new_bytes > max_bytes:
            raise QuotaExceeded(
                "quota_bytes",
                f"this tenant stores {used} bytes and the object takes {new_bytes}; the quota (CAGING_QUOTA_BYTES) is "
                f"{max_bytes}: delete some first",
                {
                    "quota": "bytes",
                    "setting": "CAGING_QUOTA_BYTES",
                    "limit": max_bytes,
                    "used": used,
                    "requested": new_bytes,
                },
                status=413,
            )

    def check_jobs(self, tenant: str) -> None:
        """Raise unless ``tenant`` may queue one more job."""
        limit = self.settings.quota_active_jobs
        if not limit:
            return
        active = self.store.active_jobs(tenant)
        if active >= limit:
            raise QuotaExceeded(
                "quota_active_jobs",
                f"this tenant has {active} jobs queued or running; the quota (CAGING_QUOTA_ACTIVE_JOBS) is {limit}",
                {"quota": "active_jobs", "setting": "CAGING_QUOTA_ACTIVE_JOBS", "limit": limit, "used": active},
                headers={"Retry-After": "5"},
            )
