"""API keys to tenants, the loopback rule, and the per-tenant rate limit.

With ``CAGING_API_KEYS`` (or ``CAGING_API_KEY_FILE``) set, every request
under ``/v1`` needs a known key (``X-API-Key: <key>`` or ``Authorization:
Bearer <key>``) and acts as that key's tenant; keys are kept and compared as
hashes (:mod:`service.keys`). Without keys the service is anonymous, which is allowed only
when it is bound to a loopback address, and then only for loopback clients;
:func:`check_bind` refuses to start otherwise.
"""

from __future__ import annotations

import hashlib
import ipaddress
import logging
import math
import threading
import time

from fastapi import Request

from .errors import RateLimited, Unauthorized
from .keys import KeyRing, parse_entries
from .settings import Settings

__all__ = ["is_loopback", "check_bind", "key_ring", "Authenticator", "RateLimiter", "SharedRateLimiter", "make_limiter"]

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
            log.warning(
                "plain API keys configured; use sha256:<hex>:tenant entries outside development (caging hash-key)",
                extra={"plain_keys": self.keys.plain_count},
            )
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
                raise Unauthorized(
                    "unauthorized",
                    "an API key is required (X-API-Key header or Authorization: Bearer)",
                    headers={"WWW-Authenticate": "Bearer"},
                )
            tenant = self.keys.tenant(key)
            if tenant is None:
                raise Unauthorized("unauthorized", "unknown API key", headers={"WWW-Authenticate": "Bearer"})
            return tenant
        client = request.client.host if request.client else None
        if not (self.bind_loopback and is_loopback(client)):
            raise Unauthorized(
                "unauthorized", "anonymous access is only served to loopback clients; configure API keys"
            )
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

    async def acquire(self, tenant: str) -> None:
        """:meth:`take`, awaitable like :meth:`SharedRateLimiter.acquire`."""
        self.take(tenant)

    async def close(self) -> None:
        """Nothing to release (the interface of :class:`SharedRateLimiter`)."""

    def take(self, tenant: str) -> None:
        """Spend one token of ``tenant``; raises :class:`RateLimited` (429 + Retry-After)."""
        now = time.monotonic()
        with self._lock:
            tokens, last = self._buckets.get(tenant, (self.burst, now))
            tokens = min(self.burst, tokens + (now - last) * self.rate)
            if tokens < 1.0:
                wait = (1.0 - tokens) / self.rate if self.rate > 0 else 60.0
                self._buckets[tenant] = (tokens, now)
                raise _limited(self.rate, self.burst, wait)
            self._buckets[tenant] = (tokens - 1.0, now)


def _limited(rate: float, burst: float, wait_s: float) -> RateLimited:
    retry = max(1, math.ceil(wait_s))
    return RateLimited(
        "rate_limited",
        f"this tenant exceeded {rate:g} requests/s (burst {burst:g}); retry in {retry} s",
        headers={"Retry-After": str(retry)},
    )


# One token bucket per tenant in a Redis hash, refilled and spent atomically by this script.
# The clock is Redis's own TIME, so replicas whose clocks differ still share one bucket.
# Returns {allowed (0/1), seconds until one token as a string (Lua numbers become integers)}.
_BUCKET_LUA = """
local rate = tonumber(ARGV[1])
local burst = tonumber(ARGV[2])
local t = redis.call('TIME')
local now = tonumber(t[1]) + tonumber(t[2]) / 1000000
local state = redis.call('HMGET', KEYS[1], 'tokens', 'ts')
local tokens = tonumber(state[1]) or burst
local ts = tonumber(state[2]) or now
tokens = math.min(burst, tokens + math.max(0, now - ts) * rate)
local allowed = 0
local wait = 0
if tokens >= 1 then
  tokens = tokens - 1
  allowed = 1
elseif rate > 0 then
  wait = (1 - tokens) / rate
else
  wait = 60
end
redis.call('HSET', KEYS[1], 'tokens', tostring(tokens), 'ts', tostring(now))
local ttl = 60000
if rate > 0 then ttl = math.ceil(burst / rate * 1000) + 1000 end
redis.call('PEXPIRE', KEYS[1], ttl)
return {allowed, tostring(wait)}
"""


class SharedRateLimiter:
    """The same token bucket, counted in Redis across every API replica.

    The tenant's bucket is the hash ``<prefix><sha256 of the tenant>`` (no tenant name in
    Redis). When Redis cannot be reached the limiter falls back to a per-process bucket for
    :data:`FALLBACK_S` before trying Redis again, so an outage neither fails requests nor
    stalls each one on a timeout.

    Parameters
    ----------
    url : str
        ``redis://host:port/db``.
    rate, burst : float
        As for :class:`RateLimiter`.
    prefix : str
        Key namespace.
    """

    FALLBACK_S = 5.0

    def __init__(self, url: str, rate: float, burst: int, prefix: str = "caging:ratelimit:"):
        import redis.asyncio as aioredis

        self.url = url
        self.rate = float(rate)
        self.burst = float(burst)
        self.prefix = prefix
        self.local = RateLimiter(rate, burst)
        self._redis = aioredis.Redis.from_url(url, socket_timeout=0.5, socket_connect_timeout=0.5)
        self._script = self._redis.register_script(_BUCKET_LUA)
        self._down_until = 0.0

    async def close(self) -> None:
        """Close the Redis connections."""
        await self._redis.aclose()

    def bucket_key(self, tenant: str) -> str:
        return self.prefix + hashlib.sha256(tenant.encode()).hexdigest()[:32]

    async def acquire(self, tenant: str) -> None:
        """Spend one token of ``tenant`` in Redis (or locally during an outage); raises :class:`RateLimited`."""
        import redis

        if time.monotonic() < self._down_until:
            self.local.take(tenant)
            return
        try:
            allowed, wait = await self._script(keys=[self.bucket_key(tenant)], args=[self.rate, self.burst])
        except (redis.exceptions.ConnectionError, redis.exceptions.TimeoutError, OSError) as exc:
            self._down_until = time.monotonic() + self.FALLBACK_S
            log.warning(
                "Redis unreachable; rate limit counted per process for a while",
                extra={"error": type(exc).__name__, "seconds": self.FALLBACK_S},
            )
            self.local.take(tenant)
            return
        if not int(allowed):
            raise _limited(self.rate, self.burst, float(wait))


def make_limiter(settings: Settings) -> RateLimiter | SharedRateLimiter:
    """Shared through Redis when the cache is Redis, else per process."""
    if settings.cache_url.startswith(("redis://", "rediss://", "unix://")):
        return SharedRateLimiter(settings.cache_url, settings.rate_limit_per_s, settings.rate_burst)
    return RateLimiter(settings.rate_limit_per_s, settings.rate_burst)
