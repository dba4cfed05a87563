"""API keys at rest: only their SHA-256 digests are kept, compared in constant time.

An entry is ``sha256:<64 hex digits>:<tenant>`` (the production form: the
configuration never holds a usable key) or ``<key>:<tenant>`` (plain, accepted
for development; the service logs a warning, without the key, when it loads
any). Entries come from ``CAGING_API_KEYS`` (comma-separated) and from the file
named by ``CAGING_API_KEY_FILE`` (one entry per line, ``#`` comments). Plain
keys are hashed as they are loaded, so a key is never held in memory after
start-up either way.

A presented key is hashed and compared with every stored digest by
:func:`hmac.compare_digest`, without stopping at the first match, so the time
taken does not depend on which entry (if any) matched. Keys are high-entropy
secrets (``caging hash-key`` makes 256-bit ones), so an unsalted hash is what
is needed: it hides the key from whoever reads the configuration, and nobody
can invert it by guessing.
"""

from __future__ import annotations

import hashlib
import hmac
import re
import secrets
from dataclasses import dataclass
from pathlib import Path

__all__ = ["KeyRing", "hash_key", "new_key", "parse_entries"]

_HASHED = re.compile(r"^sha256:([0-9a-fA-F]{64}):(.+)$")


def hash_key(key: str) -> str:
    """The stored form of ``key``: ``sha256:<hex digest of its UTF-8 bytes>``."""
    return "sha256:" + hashlib.sha256(key.encode()).hexdigest()


def new_key() -> str:
    """A fresh random key (32 bytes, URL-safe base64)."""
    return secrets.token_urlsafe(32)


@dataclass(frozen=True)
class _Entry:
    digest: bytes
    tenant: str
    plain: bool


def _parse_one(text: str, where: str) -> _Entry:
    m = _HASHED.match(text)
    if m:
        return _Entry(bytes.fromhex(m.group(1)), m.group(2), plain=False)
    if text.startswith("sha256:"):
        raise ValueError(f"{where}: a hashed entry is sha256:<64 hex digits>:tenant")
    key, sep, tenant = text.partition(":")
    if not sep or not key or not tenant:
        raise ValueError(f"{where}: entries are sha256:<hex>:tenant (or key:tenant in development)")
    return _Entry(hashlib.sha256(key.encode()).digest(), tenant, plain=True)


def parse_entries(api_keys: str, key_file: str | None = None) -> list[_Entry]:
    """Every entry of the ``CAGING_API_KEYS`` string and the key file; raises ``ValueError``.

    Messages name the entry's position, never its text (it may be a key).
    """
    out = [
        _parse_one(p, f"CAGING_API_KEYS entry {i + 1}")
        for i, p in enumerate(filter(None, (p.strip() for p in api_keys.split(","))))
    ]
    if key_file:
        try:
            lines = Path(key_file).expanduser().read_text().splitlines()
        except OSError as exc:
            raise ValueError(f"CAGING_API_KEY_FILE cannot be read: {exc.strerror}") from None
        for n, line in enumerate(lines, 1):
            line = line.strip()
            if line and not line.startswith("#"):
                out.append(_parse_one(line, f"CAGING_API_KEY_FILE line {n}"))
    return out


class KeyRing:
    """Digest -> tenant, looked up in constant time.

    Parameters
    ----------
    entries : list
        From :func:`parse_entries`.
    """

    def __init__(self, entries: list[_Entry]):
        self._entries = tuple(entries)

    def __bool__(self) -> bool:
        return bool(self._entries)

    @property
    def plain_count(self) -> int:
        """How many entries were configured as plain keys."""
        return sum(e.plain for e in self._entries)

    def tenant(self, key: str) -> str | None:
        """The tenant of ``key``, or None; compares against every entry whatever matches."""
        digest = hashlib.sha256(key.encode("utf-8", "surrogateescape")).digest()
        found: str | None = None
        for entry in self._entries:
            if hmac.compare_digest(digest, entry.digest) and found is None:
                found = entry.tenant
        return found
