"""Cache back ends: same keys and bytes, atomic writes, no pickle, outages as 503."""

from __future__ import annotations

import io
import uuid
from pathlib import Path

import numpy as np
import pytest

from service.cache import LocalCache, RedisCache, dumps_arrays, key, loads_arrays, make_cache
from service.errors import ServiceUnavailable


def test_keys_are_safe_segments() -> None:
    assert key("mergetree", "0.1.0", "ob_abc") == "mergetree/0.1.0/ob_abc"
    for bad in ("..", "a/b", "", "x y", "a" * 200):
        with pytest.raises(ValueError):
            key("mergetree", bad)


def test_local_roundtrip_and_no_temp_files_left(tmp_path: Path) -> None:
    c = LocalCache(tmp_path)
    assert c.get("k/1") is None
    c.put("k/1", b"abc")
    c.put("k/1", b"abcd")
    assert c.get("k/1") == b"abcd"
    files = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert len(files) == 1 and not files[0].name.startswith(".tmp-")
    c.ping()


def test_arrays_roundtrip_and_pickle_refused() -> None:
    arrays = {"a": np.arange(5, dtype=np.int64), "b": np.linspace(0, 1, 7).reshape(7, 1)}
    back = loads_arrays(dumps_arrays(arrays))
    assert all(np.array_equal(arrays[k], back[k]) and arrays[k].dtype == back[k].dtype for k in arrays)
    with pytest.raises(TypeError):
        dumps_arrays({"o": np.array([{"x": 1}], dtype=object)})
    buf = io.BytesIO()
    np.savez(buf, o=np.array([{"evil": 1}], dtype=object))
    with pytest.raises(ValueError):
        loads_arrays(buf.getvalue())


def test_redis_same_bytes_as_local(tmp_path: Path) -> None:
    r = make_cache("redis://127.0.0.1:6379/0")
    assert isinstance(r, RedisCache)
    k = key("test", uuid.uuid4().hex)
    blob = dumps_arrays({"x": np.arange(3)})
    r.put(k, blob)
    local = make_cache(str(tmp_path))
    local.put(k, blob)
    assert r.get(k) == local.get(k) == blob
    r.client.delete(r.prefix + k)


def test_redis_down_is_service_unavailable() -> None:
    r = RedisCache("redis://127.0.0.1:1/0")
    for call in (lambda: r.get("a"), lambda: r.put("a", b"x"), r.ping):
        with pytest.raises(ServiceUnavailable) as e:
            call()
        assert e.value.code == "cache_unavailable" and e.value.status == 503
