"""The viewer in a real browser: Debian's Chromium driven by Playwright against ``caging serve``.

No browser is downloaded: Playwright drives the system ``chromium`` (``apt-get install
chromium``). Without it (or without the ``playwright`` package) the tests are skipped
outside CI and fail in CI (``CI=true``), where ``.ci/run`` installs it. Screenshots are
kept as artefacts in the test's temporary folder (or ``CAGING_ARTEFACTS_DIR`` when set);
the path is printed.
"""

from __future__ import annotations

import io
import json
import os
import shutil
from pathlib import Path
from typing import Any, Iterator

import httpx
import numpy as np
import pytest

from tests.datafiles import DATA_3D, WRENCH

from .procs import Api, wait_job

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--no-first-run"]
KEY = "viewer-key"
H = {"X-API-Key": KEY}


def _missing() -> str | None:
    if not Path(CHROMIUM).exists():
        return "Debian's chromium is not installed (apt-get install -y chromium)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the playwright package is not installed (python -m pip install -e '.[test]')"
    return None


@pytest.fixture(scope="module", autouse=True)
def _browser_available() -> None:
    why = _missing()
    if why is None:
        return
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI must run the browser test: {why}")
    pytest.skip(why)


@pytest.fixture(scope="module")
def artefacts(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = Path(os.environ["CAGING_ARTEFACTS_DIR"]) if os.environ.get("CAGING_ARTEFACTS_DIR") else tmp_path_factory.mktemp("viewer-screenshots")
    folder.mkdir(parents=True, exist_ok=True)
    print(f"viewer screenshots in {folder}")
    return folder


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Api]:
    root = tmp_path_factory.mktemp("viewer-server")
    env = {"CAGING_DATABASE_URL": f"sqlite:///{root / 'jobs.sqlite'}", "CAGING_CACHE_URL": str(root / "cache"),
           "CAGING_WORKERS": "1", "CAGING_API_KEYS": f"{KEY}:viewer", "CAGING_LOG_LEVEL": "WARNING"}
    api = Api(env, root / "api.log").start()
    yield api
    api.stop()


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    from playwright.sync_api import sync_playwright

    profile = tmp_path_factory.mktemp("chromium-profile")  # a fresh user-data-dir
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(str(profile), executable_path=CHROMIUM, args=FLAGS, headless=True,
                                                        viewport={"width": 1280, "height": 1400})
        yield context
        context.close()


@pytest.fixture
def page(browser: Any, server: Api) -> Iterator[Any]:
    page = browser.new_page()
    page.set_default_timeout(120_000)
    page.goto(f"{server.url}/viewer/")
    page.wait_for_selector("body[data-ready=true]")
    page.fill("#api-key", KEY)
    yield page
    page.close()


def _register(page: Any, path: Path) -> None:
    page.set_input_files("#object-file", str(path))
    page.click("#register")


def test_wrench_grasp_escape_opening_matches_the_api(page: Any, server: Api, artefacts: Path) -> None:
    _register(page, WRENCH)
    page.wait_for_selector("#grasp-list:not([disabled])")
    object_id = page.text_content("#object-status").split(":")[0]
    with httpx.Client(base_url=server.url, headers=H, timeout=60) as http:
        listing = http.get(f"/v1/objects/{object_id}/grasps").json()
        options = page.eval_on_selector_all("#grasp-list option[value]:not([value=''])", "os => os.length")
        assert options == len(listing["grasps"]) == 6
        # The grasp with the most caging sets of the listing.
        k = max(range(len(listing["grasps"])), key=lambda i: (len(listing["grasps"][i]["punctures"]), -i))
        page.select_option("#grasp-list", str(k))
        page.click("#solve")
        page.wait_for_function("document.getElementById('escape-opening').dataset.value !== undefined")
        page.wait_for_function("(() => { const i = document.getElementById('drawing-contact'); return i.complete && i.naturalWidth > 0; })()")
        shown = float(page.text_content("#escape-opening").split()[0])
        g = listing["grasps"][k]
        body = {"kind": "cage2d", "object_id": object_id, "options": {"method": "search"},
                "grasp": {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}}}
        r = http.post("/v1/jobs", json=body)
        assert r.status_code == 200  # the page submitted exactly this request before
        api = wait_job(http, r.headers["location"], H)["result"]
    assert shown == pytest.approx(api["escape_opening"], rel=5e-9)
    assert float(page.get_attribute("#escape-opening", "data-value")) == api["escape_opening"]
    assert api["escape_opening"] == pytest.approx(g["escape_opening"], rel=1e-12)
    assert page.eval_on_selector_all("#caging-sets li", "ls => ls.length") == len(api["caging_sets"]) >= 2
    assert "succeeded" in page.text_content("#job-status")
    page.screenshot(path=str(artefacts / "viewer-wrench.png"), full_page=True)


FRAME = [[-1, -1], [7, -1], [7, 7], [-1, 7]]
MUSHROOM = [[0, 0], [2.5, 0], [2.5, 2], [1.5, 2], [1.5, 3], [4.5, 3], [4.5, 2], [3.5, 2], [3.5, 0], [6, 0], [6, 6], [0, 6]]
"""A frame whose hole holds a mushroom-shaped peninsula (tests/solver/planar/test_holes.py): both fingers in
the hole, pinching the stem, escape over the cap at sqrt 5."""


def _click_at(page: Any, x: float, y: float) -> None:
    """Click the plane where object point (x, y) is drawn."""
    cx, cy = page.evaluate(
        """([x, y]) => { const g = document.querySelector('#plane g'); const svg = document.getElementById('plane');
        const p = svg.createSVGPoint(); p.x = x; p.y = y; const q = p.matrixTransform(g.getScreenCTM());
        return [q.x, q.y]; }""",
        [x, y],
    )
    page.mouse.click(cx, cy)


def test_holes_are_drawn_and_fingers_in_a_hole_ask_for_that_hole(page: Any, server: Api, artefacts: Path) -> None:
    page.fill("#object-text", json.dumps({"vertices": FRAME, "holes": [MUSHROOM]}))
    page.click("#register")
    page.wait_for_selector("#grasp-list:not([disabled])")
    assert page.get_attribute("#plane-object", "fill-rule") == "evenodd"
    assert page.get_attribute("#plane-object", "d").count("M") == 2  # the outer ring and the hole
    object_id = page.text_content("#object-status").split(":")[0]
    _click_at(page, 2.4, 1.0)  # next to the stem's left side, inside the hole
    _click_at(page, 3.6, 1.0)
    assert page.text_content("#fingers").count("on hole 0") == 2
    page.click("#solve")
    page.wait_for_function("document.getElementById('escape-opening').dataset.value !== undefined")
    shown = float(page.get_attribute("#escape-opening", "data-value"))
    with httpx.Client(base_url=server.url, headers=H, timeout=60) as http:
        body = {"kind": "cage2d", "object_id": object_id, "options": {"method": "search"}, "hole": 0,
                "grasp": {"finger1": {"point": [2.5, 1.0]}, "finger2": {"point": [3.5, 1.0]}}}
        r = http.post("/v1/jobs", json=body)
        assert r.status_code in (200, 201, 202)
        api = wait_job(http, r.headers["location"], H)["result"]
    assert shown == pytest.approx(api["escape_opening"], rel=1e-9) and shown == pytest.approx(5**0.5, rel=1e-9)
    page.screenshot(path=str(artefacts / "viewer-hole.png"), full_page=True)
    # One finger in the hole and one outside is another question (ring2d): the page says so.
    _click_at(page, 2.4, 1.0)
    _click_at(page, 7.2, 3.0)
    page.click("#solve")
    page.wait_for_function("document.getElementById('problem').dataset.code === 'fingers_on_two_rings'")


def test_mesh_is_drawn_in_webgl(page: Any, artefacts: Path) -> None:
    from PIL import Image

    _register(page, DATA_3D / "angle_block.STL")
    canvas = page.wait_for_selector("#mesh-view canvas")
    page.wait_for_timeout(1500)
    shot = Image.open(io.BytesIO(canvas.screenshot())).convert("RGB")
    pixels = np.asarray(shot, dtype=float).reshape(-1, 3)
    background = np.array([0xF4, 0xF4, 0xF4], dtype=float)
    drawn = np.abs(pixels - background).max(axis=1) > 12
    # The block covers a good part of the view, in several shades (lit faces).
    assert drawn.mean() > 0.05, drawn.mean()
    assert len(np.unique((pixels[drawn] // 16).astype(int), axis=0)) >= 3
    page.screenshot(path=str(artefacts / "viewer-mesh.png"), full_page=True)


def test_refusals_show_the_problem_code_and_detail(page: Any, server: Api, artefacts: Path) -> None:
    bowtie = [[0, 0], [2, 2], [2, 0], [0, 2]]
    page.fill("#object-text", json.dumps(bowtie))
    page.click("#register")
    page.wait_for_selector("#problem:not([hidden])")
    with httpx.Client(base_url=server.url, headers=H, timeout=60) as http:
        refused = http.post("/v1/objects", json={"type": "polygon", "vertices": bowtie}).json()
    assert page.get_attribute("#problem", "data-code") == refused["code"] == "self_intersection"
    assert refused["detail"] in page.text_content("#problem")
    page.screenshot(path=str(artefacts / "viewer-refusal.png"))
    page.fill("#api-key", "not-a-key")
    page.click("#register")
    page.wait_for_function("document.getElementById('problem').dataset.code === 'unauthorized'")


def test_every_control_is_labelled(page: Any) -> None:
    unlabelled = page.evaluate("""() => {
        const bad = [];
        for (const el of document.querySelectorAll('input, select, textarea, button, progress, output, canvas, img, [role=img]')) {
            const name = (el.labels && el.labels.length ? el.labels[0].textContent : '')
                || el.getAttribute('aria-label') || el.getAttribute('alt')
                || (el.tagName === 'BUTTON' ? el.textContent : '')
                || (el.tagName === 'OUTPUT' ? (el.closest('dd') && el.closest('dd').previousElementSibling.textContent) : '');
            if (!name || !name.trim()) bad.push(el.outerHTML.slice(0, 80));
        }
        return bad;
    }""")
    assert unlabelled == []
    assert page.evaluate("document.documentElement.lang") == "en"
