"""The derived-data cache: merge trees and results keyed by object hash.

Two back ends with the same keys and the same bytes: a local directory (the
embedded default; one file per key, written atomically by rename) and Redis
(scaled out). Values are bytes; :func:`dumps_arrays` / :func:`loads_arrays`
encode numpy arrays as ``.npz`` with ``allow_pickle=False`` and JSON values are
plain UTF-8, so nothing a client influences is ever unpickled.

Keys look like ``mergetree/<solver version>/<object id>``; they are built by
:func:`key`, which refuses anything that is not a safe path segment. A key
whose last segment is an object id (``ob_...``) is derived from that object
alone: :meth:`drop_object` removes all of them when no tenant holds the object
any more, and :meth:`sweep` removes entries unused for a given age (the
retention setting), in both back ends.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import re
import tempfile
import time
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from .errors import ServiceUnavailable

__all__ = [
    "Cache",
    "LocalCache",
    "RedisCache",
    "make_cache",
    "key",
    "object_of",
    "dumps_arrays",
    "loads_arrays",
    "dumps_json",
    "loads_json",
    "dumps_response",
]

_SEGMENT = re.compile(r"^[A-Za-z0-9_.-]{1,128}$")
_OBJECT_ID = re.compile(r"^ob_[0-9a-f]{8,64}$")


def key(*parts: str) -> str:
    """Join safe segments into a cache key (no ``/``, ``..`` or empty parts)."""
    for p in parts:
        if not _SEGMENT.match(p) or p in (".", ".."):
            raise ValueError(f"unsafe cache key segment {p!r}")
    return "/".join(parts)


def object_of(k: str) -> str | None:
    """The object id a key is derived from (its last segment when that is an object id), else None."""
    last = k.rsplit("/", 1)[-1]
    return last if _OBJECT_ID.match(last) else None


class Cache(Protocol):
    """Bytes by key."""

    def get(self, k: str) -> bytes | None: ...

    def put(self, k: str, value: bytes) -> None: ...

    def ping(self) -> None: ...

    def drop_object(self, object_id: str) -> int: ...

    def cached_objects(self) -> set[str]: ...

    def sweep(self, max_idle_s: float) -> int: ...


class LocalCache:
    """One file per key under ``root``; writes go to a temporary file then ``os.replace``.

    Entries derived from an object live under ``objects/<object id>/`` so that they can be
    dropped together; a read refreshes the file's modification time, which is therefore the
    entry's last use (what :meth:`sweep` ages by).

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
        oid = object_of(k)
        if oid is not None:
            return self.root / "objects" / oid / digest
        return self.root / digest[:2] / digest

    def get(self, k: str) -> bytes | None:
        path = self._path(k)
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            return None
        with contextlib.suppress(OSError):  # a concurrent drop or sweep; the bytes read are still valid
            os.utime(path)
        return data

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

    def drop_object(self, object_id: str) -> int:
        """Remove every entry derived from ``object_id``; returns how many."""
        folder = self.root / "objects" / object_id
        if not _OBJECT_ID.match(object_id) or not folder.is_dir():
            return 0
        count = 0
        for path in folder.iterdir():
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
                count += 1
        with contextlib.suppress(OSError):  # a worker wrote a new entry meanwhile: the next sweep gets it
            folder.rmdir()
        return count

    def cached_objects(self) -> set[str]:
        """Object ids with at least one entry."""
        folder = self.root / "objects"
        return {p.name for p in folder.iterdir() if _OBJECT_ID.match(p.name)} if folder.is_dir() else set()

    def sweep(self, max_idle_s: float) -> int:
        """Remove entries not read or written for ``max_idle_s`` seconds; returns how many."""
        cutoff = time.time() - max_idle_s
        count = 0
        for path in self.root.rglob("*"):
            try:
                if path.is_file() and path.stat().st_mtime < cutoff:
                    path.unlink()
                    count += 1
            except FileNotFoundError:
                continue
        return count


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
        self.url = url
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

    def _scan(self, pattern: str) -> list[bytes]:
        return self._call(lambda: list(self.client.scan_iter(match=self.prefix + pattern, count=500)))

    def drop_object(self, object_id: str) -> int:
        """Remove every entry derived from ``object_id``; returns how many."""
        if not _OBJECT_ID.match(object_id):
            return 0
        found = self._scan(f"*/{object_id}")
        return int(self._call(self.client.delete, *found)) if found else 0

    def cached_objects(self) -> set[str]:
        """Object ids with at least one entry."""
        out = set()
        for raw in self._scan("*/ob_*"):
            oid = object_of(raw.decode()[len(self.prefix) :])
            if oid is not None:
                out.add(oid)
        return out

    def sweep(self, max_idle_s: float) -> int:
        """Remove entries not read or written for ``max_idle_s`` seconds (Redis ``OBJECT IDLETIME``).

        Under an LFU ``maxmemory-policy`` Redis keeps no idle time; then nothing is swept here
        and Redis's own eviction bounds the cache.
        """
        import redis

        count = 0
        for raw in self._scan("*"):
            try:
                idle = self._call(self.client.object, "idletime", raw)
            except redis.exceptions.ResponseError:
                return count
            if idle is not None and idle >= max_idle_s:
                count += int(self._call(self.client.delete, raw))
        return count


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
    np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})  # type: ignore[arg-type]  # numpy's stub checks **arrays against savez's allow_pickle: bool too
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


def dumps_response(value: Any) -> bytes:
    """Compact UTF-8 JSON as the API sends it (keys in their order; NaN and infinities refused)."""
    return json.dumps(value, separators=(",", ":"), allow_nan=False).encode()
