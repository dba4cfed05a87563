"""The compose emulation of scripts/compose_smoke.py: interpolation and host mapping.

The smoke run itself is slow (``test_container_smoke``); these pin the two pure pieces that
decide what it runs: compose variable interpolation and the mapping of compose's service
names and fixed ports onto one shared host network.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("compose_smoke", ROOT / "scripts" / "compose_smoke.py")
compose_smoke = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(compose_smoke)


def test_interpolation_follows_compose() -> None:
    env = {"SET": "x", "EMPTY": ""}
    assert compose_smoke.interpolate("a${SET}b", env) == "axb"
    assert compose_smoke.interpolate("${MISSING:-d}", env) == "d"
    assert compose_smoke.interpolate("${EMPTY:-d}", env) == "d"
    assert compose_smoke.interpolate("${MISSING}", env) == ""
    with pytest.raises(SystemExit, match="needs MISSING"):
        compose_smoke.interpolate("${MISSING:?set it}", env)


def test_localizer_maps_every_service_address_onto_loopback() -> None:
    loc = compose_smoke.Localizer("postgresql+psycopg://u@127.0.0.1/db", "redis://127.0.0.1:6379/11")
    compose = yaml.safe_load((ROOT / "compose.yaml").read_text())["services"]
    for name in ("scheduler", "worker", "api"):
        svc = compose[name]
        argv = [loc.text(str(a)) for a in list(svc.get("entrypoint", [])) + list(svc.get("command", []))]
        env = loc.env({k: compose_smoke.interpolate(str(v), {"CAGING_API_KEYS": "k:t"})
                       for k, v in (svc.get("environment") or {}).items()})
        text = " ".join(argv + list(env.values()))
        left = re.findall(r"(?<![\d.])(?:8786|8787|8789|8000)(?!\d)|0\.0\.0\.0|\b(?:scheduler|postgres|redis):\d", text)
        assert not left, f"{name}: {left} left in {text}"
        if "CAGING_DATABASE_URL" in env:
            assert env["CAGING_DATABASE_URL"] == loc.db_url and env["CAGING_CACHE_URL"] == loc.redis_url
    assert loc.text("tcp://scheduler:8786") == f"tcp://127.0.0.1:{loc.ports[8786]}"
    assert loc.text(":8787") == f"127.0.0.1:{loc.ports[8787]}"
