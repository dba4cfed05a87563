"""Render the PNGs of docs/: each drawing, and the viewer in Chromium.

    python docs/screenshots.py      # needs Debian's chromium and the test extra (playwright)

Drawings are made by :mod:`solver.drawing` (the files ``--svg`` writes) and photographed
by the system Chromium; the viewer is driven against a ``caging serve`` started here on
a free port with a temporary store. The PNGs are shrunk and reduced to a palette so that
they stay small.
"""

from __future__ import annotations

import itertools
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np
from PIL import Image
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from solver.drawing.contact2d import contact_space_svg  # noqa: E402
from solver.drawing.mesh3d import cage3d_svg  # noqa: E402
from solver.drawing.plane2d import render_cage2d  # noqa: E402
from solver.drawing.robust3 import robust3_svg  # noqa: E402
from solver.planar.cage import cage2d  # noqa: E402
from solver.readers2d import read_polygon  # noqa: E402
from service.kinds_robust3 import solve_json as solve_robust3  # noqa: E402
from solver.spatial.api import solve as solve_cage3d  # noqa: E402
from solver.spatial.mesh import load_mesh  # noqa: E402

DOCS = ROOT / "docs"
WRENCH = ROOT / "tests" / "data" / "2d" / "wrench.dxf"
BLOCK = ROOT / "tests" / "data" / "3d" / "angle_block.STL"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--no-first-run"]


def nonagon() -> list:
    deg = np.radians([-100, -70, -20, 20, 50, 95, 140, 170, 220])
    h = np.array([1.0, 1.05, 1.2, 1.0, 1.1, 1.25, 1.0, 1.05, 1.3])
    n = np.column_stack([np.cos(deg), np.sin(deg)])
    return [np.linalg.solve(np.array([n[i - 1], n[i]]), [h[i - 1], h[i]]).tolist() for i in range(len(h))]


def drawings() -> dict[str, str]:
    poly, _ = read_polygon(str(WRENCH))
    res = cage2d(poly, {"finger1": {"point": (4.27, 4.80)}, "finger2": {"point": (4.24, 5.08)}}, trace=True).to_dict()
    mesh, _ = load_mesh(str(BLOCK))
    grasp = {"finger1": {"point": (-0.3345, 0.079, -1.03073)}, "finger2": {"point": (-0.0769381, 0.206178, -1.03073)}}
    r3 = solve_robust3({"polygon": nonagon(), "triads": [list(t) for t in itertools.product((0, 1), (3, 4), (6, 7))],
                        "grid": {"resolution": 32}})
    return {
        "drawing_plane2d": render_cage2d(poly.vertices, res),
        "drawing_contact2d": contact_space_svg(poly, res),
        "drawing_mesh3d": cage3d_svg(mesh, solve_cage3d({"mesh": str(BLOCK), "grasp": grasp})),
        "drawing_robust3": robust3_svg(r3),
    }


def small_png(png: bytes, out: Path, width: int = 900) -> None:
    from io import BytesIO

    img = Image.open(BytesIO(png)).convert("RGB")
    if img.width > width:
        img = img.resize((width, round(img.height * width / img.width)), Image.LANCZOS)
    img.quantize(colors=96).save(out, optimize=True)
    print(f"wrote {out.relative_to(ROOT)} ({out.stat().st_size // 1024} KiB)")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(str(Path(tmp) / "profile"), executable_path="/usr/bin/chromium",
                                                        args=FLAGS, headless=True, viewport={"width": 1200, "height": 700})
        page = context.new_page()
        for name, svg in drawings().items():
            path = Path(tmp) / f"{name}.svg"
            path.write_text(svg)
            page.goto(path.as_uri())
            small_png(page.locator("svg").first.screenshot(), DOCS / f"{name}.png")
        port = free_port()
        env = dict(os.environ, CAGING_PORT=str(port), CAGING_API_KEYS="docs:docs", CAGING_WORKERS="1",
                   CAGING_DATABASE_URL=f"sqlite:///{tmp}/jobs.sqlite", CAGING_CACHE_URL=f"{tmp}/cache")
        server = subprocess.Popen([sys.executable, "-m", "caging_cli", "serve"], cwd=ROOT, env=env,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            url = f"http://127.0.0.1:{port}"
            for _ in range(600):
                try:
                    if httpx.get(url + "/readyz", timeout=2).status_code == 200:
                        break
                except httpx.HTTPError:
                    time.sleep(0.2)
            page.set_viewport_size({"width": 1280, "height": 1400})
            page.set_default_timeout(120_000)
            page.goto(url + "/viewer/")
            page.wait_for_selector("body[data-ready=true]")
            page.fill("#api-key", "docs")
            page.set_input_files("#object-file", str(WRENCH))
            page.click("#register")
            page.wait_for_selector("#grasp-list:not([disabled])")
            page.select_option("#grasp-list", "1")
            page.click("#solve")
            page.wait_for_function("(() => { const i = document.getElementById('drawing-contact'); return i.complete && i.naturalWidth > 0; })()")
            small_png(page.screenshot(full_page=True), DOCS / "viewer_planar.png")
            page.set_input_files("#object-file", str(BLOCK))
            page.click("#register")
            canvas = page.wait_for_selector("#mesh-view canvas")
            box = canvas.bounding_box()
            page.mouse.click(box["x"] + box["width"] * 0.42, box["y"] + box["height"] * 0.45)
            page.mouse.click(box["x"] + box["width"] * 0.55, box["y"] + box["height"] * 0.5)
            page.click("#solve")
            page.wait_for_function("document.getElementById('escape-opening').textContent !== '-'")
            page.wait_for_timeout(1500)
            small_png(page.locator("#mesh-view").screenshot(), DOCS / "viewer_mesh.png", width=700)
        finally:
            server.terminate()
            server.wait(30)
        context.close()


if __name__ == "__main__":
    main()
