"""API keys to tenants, the loopback rule, and the per-tenant rate limit.

With ``CAGING_API_KEYS`` (or ``CAGING_API_KEY_FILE``) set, every request
under ``/v1`` needs a known key (``X-API-Key: <key>`` or ``Authorization:
Bearer <key>``) and acts as that key's tenant; keys are kept and compared as
hashes (:mod:`service.keys`). Without keys the service is anonymous, which is allowed only
when it is bound to a loopback address, and then only for loopback clients;
:func:`check_bind` refuses to start otherwise.
"""

from __future__ import annotations

import ipaddress
import logging
import math
import threading
import time

from fastapi import Request

from .errors import RateLimited, Unauthorized
from .keys import KeyRing, parse_entries
from .settings import Settings

__all__ = ["is_loopback", "check_bind", "key_ring", "Authenticator", "RateLimiter"]

log = logging.getLogger("caging.auth")


def is_loopback(host: str | None) -> bool:
    """True for 127.0.0.0/8, ::1 and ``localhost``."""
    if not host:
        return False
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def key_ring(settings: Settings) -> KeyRing:
    """The configured keys (``ValueError`` for a malformed entry, naming its position only)."""
    return KeyRing(parse_entries(settings.api_keys, settings.api_key_file))


def check_bind(settings: Settings) -> None:
    """Refuse an anonymous service on a non-loopback bind (and malformed keys)."""
    try:
        keys = key_ring(settings)
    except ValueError as exc:
        raise SystemExit(str(exc)) from None
    if not keys and not is_loopback(settings.host):
        raise SystemExit(
            f"refusing to serve without API keys on {settings.host}: set CAGING_API_KEYS=sha256:<hex>:tenant,... "
            "(caging hash-key makes one) or bind to 127.0.0.1"
        )


class Authenticator:
    """Resolve the tenant of a request."""

    def __init__(self, settings: Settings):
        self.keys = key_ring(settings)
        if self.keys.plain_count:
            log.warning("plain API keys configured; use sha256:<hex>:tenant entries outside development (caging hash-key)",
                        extra={"plain_keys": self.keys.plain_count})
        self.anonymous = settings.anonymous_tenant
        self.bind_loopback = is_loopback(settings.host)

    def tenant(self, request: Request) -> str:
        """The tenant of ``request``; raises :class:`Unauthorized` (401)."""
        key = request.headers.get("x-api-key")
        if key is None:
            auth = request.headers.get("authorization", "")
            scheme, _, token = auth.partition(" ")
            if scheme.lower() == "bearer" and token:
                key = token.strip()
        if self.keys:
            if key is None:
                raise Unauthorized("unauthorized", "an API key is required (X-API-Key header or Authorization: Bearer)",
                                   headers={"WWW-Authenticate": "Bearer"})
            tenant = self.keys.tenant(key)
            if tenant is None:
                raise Unauthorized("unauthorized", "unknown API key", headers={"WWW-Authenticate": "Bearer"})
            return tenant
        client = request.client.host if request.client else None
        if not (self.bind_loopback and is_loopback(client)):
            raise Unauthorized("unauthorized", "anonymous access is only served to loopback clients; configure API keys")
        return self.anonymous


class RateLimiter:
    """A token bucket per tenant (per API process).

    Parameters
    ----------
    rate : float
        Tokens added per second.
    burst : int
        Bucket size.
    """

    def __init__(self, rate: float, burst: int):
        self.rate = float(rate)
        self.burst = float(burst)
        self._buckets: dict[str, tuple[float, float]] = {}
        self._lock = threading.Lock()

    def take(self, tenant: str) -> None:
        """Spend one token of ``tenant``; raises :class:`RateLimited` (429 + Retry-After)."""
        now = time.monotonic()
        with self._lock:
            tokens, last = self._buckets.get(tenant, (self.burst, now))
            tokens = min(self.burst, tokens + (now - last) * self.rate)
            if tokens < 1.0:
                wait = (1.0 - tokens) / self.rate if self.rate > 0 else 60.0
                self._buckets[tenant] = (tokens, now)
                retry = max(1, math.ceil(wait))
                raise RateLimited(
                    "rate_limited",
                    f"this tenant exceeded {self.rate:g} requests/s (burst {self.burst:g}); retry in {retry} s",
                    headers={"Retry-After": str(retry)},
                )
            self._buckets[tenant] = (tokens - 1.0, now)
