"""The derived-data cache: merge trees and results keyed by object hash.

Two back ends with the same keys and the same bytes: a local directory (the
embedded default; one file per key, written atomically by rename) and Redis
(scaled out). Values are bytes; :func:`dumps_arrays` / :func:`loads_arrays`
encode numpy arrays as ``.npz`` with ``allow_pickle=False`` and JSON values are
plain UTF-8, so nothing a client influences is ever unpickled.

Keys look like ``mergetree/<solver version>/<object id>``; they are built by
:func:`key`, which refuses anything that is not a safe path segment.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from .errors import ServiceUnavailable

__all__ = ["Cache", "LocalCache", "RedisCache", "make_cache", "key", "dumps_arrays", "loads_arrays", "dumps_json", "loads_json"]

_SEGMENT = re.compile(r"^[A-Za-z0-9_.-]{1,128}$")


def key(*parts: str) -> str:
    """Join safe segments into a cache key (no ``/``, ``..`` or empty parts)."""
    for p in parts:
        if not _SEGMENT.match(p) or p in (".", ".."):
            raise ValueError(f"unsafe cache key segment {p!r}")
    return "/".join(parts)


class Cache(Protocol):
    """Bytes by key."""

    def get(self, k: str) -> bytes | None: ...

    def put(self, k: str, value: bytes) -> None: ...

    def ping(self) -> None: ...


class LocalCache:
    """One file per key under ``root``; writes go to a temporary file then ``os.replace``.

    Parameters
    ----------
    root : str or Path
        Directory (created if missing).
    """

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)

    def _path(self, k: str) -> Path:
        # Hash the key so the layout does not depend on what characters a key holds.
        digest = hashlib.sha256(k.encode()).hexdigest()
        return self.root / digest[:2] / digest

    def get(self, k: str) -> bytes | None:
        try:
            return self._path(k).read_bytes()
        except FileNotFoundError:
            return None

    def put(self, k: str, value: bytes) -> None:
        path = self._path(k)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-")
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(value)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def ping(self) -> None:
        if not os.access(self.root, os.W_OK):
            raise ServiceUnavailable("cache_unavailable", f"cache directory {self.root} is not writable")


class RedisCache:
    """The same interface on Redis; connection failures raise :class:`ServiceUnavailable`.

    Parameters
    ----------
    url : str
        ``redis://host:port/db``.
    prefix : str
        Namespace prepended to every key.
    """

    def __init__(self, url: str, prefix: str = "caging:"):
        import redis

        self._errors = (redis.exceptions.ConnectionError, redis.exceptions.TimeoutError)
        self.client = redis.Redis.from_url(url, socket_timeout=2.0, socket_connect_timeout=1.0)
        self.prefix = prefix

    def _call(self, fn: Any, *args: Any) -> Any:
        try:
            return fn(*args)
        except self._errors as exc:
            raise ServiceUnavailable("cache_unavailable", f"Redis is unreachable: {exc}") from None

    def get(self, k: str) -> bytes | None:
        return self._call(self.client.get, self.prefix + k)

    def put(self, k: str, value: bytes) -> None:
        self._call(self.client.set, self.prefix + k, value)

    def ping(self) -> None:
        self._call(self.client.ping)


def make_cache(url: str) -> Cache:
    """A cache from a URL: ``redis://...`` or a directory path (``file://`` optional)."""
    if url.startswith(("redis://", "rediss://", "unix://")):
        return RedisCache(url)
    return LocalCache(url.removeprefix("file://"))


def dumps_arrays(arrays: dict[str, np.ndarray]) -> bytes:
    """Encode named arrays as ``.npz`` bytes (object arrays are refused)."""
    for name, arr in arrays.items():
        if np.asarray(arr).dtype == object:
            raise TypeError(f"array {name!r} has dtype object; only plain numeric arrays are cached")
    buf = io.BytesIO()
    np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})
    return buf.getvalue()


def loads_arrays(data: bytes) -> dict[str, np.ndarray]:
    """Decode :func:`dumps_arrays` bytes without ever unpickling."""
    with np.load(io.BytesIO(data), allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def dumps_json(value: Any) -> bytes:
    """Compact, key-sorted UTF-8 JSON."""
    return json.dumps(value, sort_keys=True, separators=(",", ":")).encode()


def loads_json(data: bytes) -> Any:
    return json.loads(data.decode())
