"""Keys at rest: hashed entries, constant-time lookup, plain keys with a warning, ``caging hash-key``,
and neither keys nor tenants in logs or problem bodies."""

from __future__ import annotations

import hashlib
import logging
import subprocess
import sys
from pathlib import Path
from typing import AsyncIterator, Iterator

import pytest

from service.auth import check_bind
from service.keys import KeyRing, hash_key, parse_entries
from service.logs import JsonFormatter
from service.settings import Settings

from .conftest import Api, open_api, settings_for
from .shapes import WAIST

KEY_A = "sk-alpha-7Qm2Vt9XbL4pR8sN"
KEY_B = "sk-bravo-3Hk8Wd1ZcF6yJ0uE"
TENANT_A = "tenant-orchid-51"
TENANT_B = "tenant-quartz-84"
PLAIN_KEY = "sk-plain-Lw5Tg2Rn7Ya4Xe"
PLAIN_TENANT = "tenant-plain-26"


def _digest(key: str) -> str:
    return hashlib.sha256(key.encode()).hexdigest()


def test_hash_key_is_sha256_hex_of_the_key() -> None:
    assert hash_key("abc") == "sha256:ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"


def test_ring_resolves_hashed_and_plain_entries_and_nothing_else(tmp_path: Path) -> None:
    key_file = tmp_path / "keys"
    key_file.write_text(f"# operators' keys\n\nsha256:{_digest('from-file')}:filed\n")
    ring = KeyRing(parse_entries(f"sha256:{_digest(KEY_A)}:{TENANT_A}, {PLAIN_KEY}:{PLAIN_TENANT}", str(key_file)))
    assert ring.tenant(KEY_A) == TENANT_A
    assert ring.tenant(PLAIN_KEY) == PLAIN_TENANT
    assert ring.tenant("from-file") == "filed"
    assert ring.plain_count == 1
    # The stored digest is not a key; near misses and empty keys are unknown.
    for wrong in (_digest(KEY_A), f"sha256:{_digest(KEY_A)}", KEY_A[:-1], KEY_A + " ", "", "\udcff"):
        assert ring.tenant(wrong) is None
    # The tenant part may itself hold colons (only the first two separate).
    assert KeyRing(parse_entries(f"sha256:{_digest('k')}:org:team")).tenant("k") == "org:team"


def test_malformed_entries_are_refused_without_echoing_them(tmp_path: Path) -> None:
    for bad in (f"sha256:{_digest(KEY_A)[:-2]}:{TENANT_A}", f"sha256:{KEY_A}", KEY_A, f":{TENANT_A}"):
        with pytest.raises(ValueError) as info:
            parse_entries(f"ok:t,{bad}")
        assert "entry 2" in str(info.value) and KEY_A not in str(info.value) and TENANT_A not in str(info.value)
    with pytest.raises(SystemExit) as stop:
        check_bind(Settings(host="0.0.0.0", api_keys=KEY_A))
    assert KEY_A not in str(stop.value)
    with pytest.raises(ValueError, match="CAGING_API_KEY_FILE cannot be read"):
        parse_entries("", str(tmp_path / "missing"))
    (tmp_path / "bad").write_text(f"# fine\n{KEY_B}\n")
    with pytest.raises(ValueError, match="line 2") as info:
        parse_entries("", str(tmp_path / "bad"))
    assert KEY_B not in str(info.value)
    # A key file alone is enough to serve on a non-loopback bind.
    (tmp_path / "good").write_text(f"sha256:{_digest(KEY_B)}:{TENANT_B}\n")
    check_bind(Settings(host="0.0.0.0", api_keys="", api_key_file=str(tmp_path / "good")))


def test_lookup_compares_with_every_entry(monkeypatch: pytest.MonkeyPatch) -> None:
    """Constant time: the number of digest comparisons does not depend on which entry matches."""
    import service.keys as keys_mod

    ring = KeyRing(parse_entries(",".join(f"sha256:{_digest(f'k{i}')}:t{i}" for i in range(20))))
    calls: list[int] = []
    real = keys_mod.hmac.compare_digest

    def counting(a: bytes, b: bytes) -> bool:
        calls.append(1)
        return real(a, b)

    monkeypatch.setattr(keys_mod.hmac, "compare_digest", counting)
    counts = []
    for key in ("k0", "k19", "k7", "nobody"):
        calls.clear()
        ring.tenant(key)
        counts.append(len(calls))
    assert counts == [20, 20, 20, 20]


def test_hash_key_command_prints_a_new_key_and_its_entry() -> None:
    cmd = [sys.executable, "-m", "caging_cli", "hash-key", TENANT_A]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.splitlines()
    assert out[0].startswith("key=") and out[1].startswith("entry=sha256:")
    key, entry = out[0][4:], out[1][6:]
    assert len(key) >= 40 and entry == f"sha256:{_digest(key)}:{TENANT_A}"
    assert KeyRing(parse_entries(entry)).tenant(key) == TENANT_A
    again = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.splitlines()
    assert again[0] != out[0]
    got = subprocess.run(cmd + ["--stdin"], input=KEY_B + "\n", capture_output=True, text=True, check=True).stdout
    assert got == f"entry=sha256:{_digest(KEY_B)}:{TENANT_A}\n"
    bad = subprocess.run([sys.executable, "-m", "caging_cli", "hash-key", "a,b"], capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "error" in bad.stderr and "Traceback" not in bad.stderr


class _Capture(logging.Handler):
    def __init__(self) -> None:
        super().__init__()
        self.setFormatter(JsonFormatter())
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(self.format(record))


@pytest.fixture(scope="module")
def captured() -> Iterator[_Capture]:
    cap = _Capture()
    logger = logging.getLogger("caging")
    logger.addHandler(cap)
    yield cap
    logger.removeHandler(cap)


@pytest.fixture(scope="module")
async def hashed(tmp_path_factory: pytest.TempPathFactory, anyio_backend: str, captured: _Capture) -> AsyncIterator[Api]:
    entries = f"sha256:{_digest(KEY_A)}:{TENANT_A},sha256:{_digest(KEY_B).upper()}:{TENANT_B},{PLAIN_KEY}:{PLAIN_TENANT}"
    s = settings_for(tmp_path_factory.mktemp("keys"), api_keys=entries, rate_limit_per_s=1.0, rate_burst=40)
    async for a in open_api(s):
        yield a


@pytest.mark.anyio
async def test_keys_and_tenants_never_in_logs_or_problem_bodies(hashed: Api, captured: _Capture) -> None:
    c = hashed.client
    a, b, plain = {"X-API-Key": KEY_A}, {"Authorization": f"Bearer {KEY_B}"}, {"X-API-Key": PLAIN_KEY}
    bodies: list[str] = []

    async def call(method: str, url: str, **kw: object) -> int:
        r = await c.request(method, url, **kw)  # type: ignore[arg-type]
        bodies.append(r.text + " " + " ".join(f"{k}: {v}" for k, v in r.headers.items()))
        return r.status_code

    assert await call("POST", "/v1/objects", json={"type": "polygon", "vertices": WAIST}, headers=a) == 201
    oid = (await c.post("/v1/objects", json={"type": "polygon", "vertices": WAIST}, headers=a)).json()["id"]
    assert await call("GET", f"/v1/objects/{oid}", headers=plain) == 404          # another tenant
    assert await call("GET", f"/v1/objects/{oid}", headers=b) == 404
    assert await call("GET", "/v1/jobs", headers={"X-API-Key": KEY_A + "x"}) == 401  # near miss
    assert await call("GET", "/v1/jobs", headers={"X-API-Key": _digest(KEY_A)}) == 401  # the digest is no key
    assert await call("GET", "/v1/jobs") == 401
    assert await call("POST", "/v1/objects", json={"type": "polygon", "vertices": [[0, 0], [1, 1], [1, 0], [0, 1]]}, headers=b) == 422
    assert await call("POST", "/v1/jobs", json={"kind": "cage2d", "object_id": oid, "grasp": {}}, headers=a) == 422
    assert await call("GET", "/v1/jobs/jb_nothing", headers=b) == 404
    assert await call("DELETE", "/v1/jobs/jb_nothing", headers=plain) == 404
    codes = [await call("GET", "/v1/jobs", headers=a) for _ in range(45)]
    assert 429 in codes
    secrets = (KEY_A, KEY_B, PLAIN_KEY, TENANT_A, TENANT_B, PLAIN_TENANT, _digest(KEY_A), _digest(KEY_B))
    text = "\n".join(captured.lines + bodies)
    assert captured.lines and any('"status": 404' in line for line in captured.lines)
    for secret in secrets:
        assert secret not in text and secret.upper() not in text
    # The plain keys were warned about, by count only.
    warned = [line for line in captured.lines if "plain API keys configured" in line]
    assert warned and '"plain_keys": 1' in warned[0]
