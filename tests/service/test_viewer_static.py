"""The viewer's static files: served at /viewer, self-contained (no CDN), shipped as package data."""

from __future__ import annotations

import fnmatch
import re
import tomllib
from pathlib import Path

import pytest

from service.app import VIEWER_DIR

from .conftest import Api

pytestmark = pytest.mark.anyio
ROOT = Path(__file__).resolve().parents[2]


async def test_page_and_every_module_it_imports_are_served(api: Api) -> None:
    r = await api.client.get("/viewer/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    html = r.text
    targets = re.findall(r'(?:src|href)="([^"]+)"', html) + re.findall(r'"(\./vendor/[^"]+)"', html)
    assert not [t for t in targets if re.match(r"[a-z]+:", t)], "the page loads nothing from another host"
    js = (VIEWER_DIR / "viewer.js").read_text()
    assert not re.search(r"https?://", js.replace("http://www.w3.org/2000/svg", ""))
    for t in targets:
        path = t.removeprefix("./")
        if path.endswith("/"):
            continue
        got = await api.client.get(f"/viewer/{path}")
        assert got.status_code == 200, t
    for addon in ("controls/OrbitControls.js", "loaders/GLTFLoader.js", "utils/BufferGeometryUtils.js"):
        got = await api.client.get(f"/viewer/vendor/three-0.170.0/addons/{addon}")
        assert got.status_code == 200 and "from 'three'" in got.text


def test_every_viewer_file_is_package_data() -> None:
    patterns = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["service"]
    files = [p.relative_to(VIEWER_DIR.parent).as_posix() for p in VIEWER_DIR.rglob("*") if p.is_file()]
    missing = [f for f in files if not any(fnmatch.fnmatch(f, pat) and f.count("/") == pat.count("/") for pat in patterns)]
    assert not missing
    assert (VIEWER_DIR / "vendor" / "three-0.170.0" / "LICENSE").read_text().startswith("The MIT License")


def test_every_control_has_a_label() -> None:
    html = (VIEWER_DIR / "index.html").read_text()
    labelled = set(re.findall(r'<label for="([^"]+)"', html))
    controls = re.findall(r"<(input|select|textarea|progress)\b[^>]*\bid=\"([^\"]+)\"", html)
    assert controls and all(cid in labelled for _, cid in controls), [c for c in controls if c[1] not in labelled]
    for button in re.findall(r"<button\b[^>]*>([^<]*)</button>", html):
        assert button.strip()
