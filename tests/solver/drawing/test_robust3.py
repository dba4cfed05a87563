"""The three-finger drawing: placement regions and slices of H as the solver computes them."""

from __future__ import annotations

import itertools
import xml.etree.ElementTree as ET

import numpy as np

from solver.drawing.robust3 import robust3_svg
from service.kinds_robust3 import solve_json as solve

NS = "{http://www.w3.org/2000/svg}"


def _nonagon() -> list:
    deg = np.radians([-100, -70, -20, 20, 50, 95, 140, 170, 220])
    h = np.array([1.0, 1.05, 1.2, 1.0, 1.1, 1.25, 1.0, 1.05, 1.3])
    n = np.column_stack([np.cos(deg), np.sin(deg)])
    return [np.linalg.solve(np.array([n[i - 1], n[i]]), [h[i - 1], h[i]]).tolist() for i in range(len(h))]


def test_regions_placements_and_slices_are_drawn() -> None:
    triads = [list(t) for t in itertools.product((0, 1), (3, 4), (6, 7))]
    res = solve({"polygon": _nonagon(), "triads": triads, "grid": {"resolution": 24}, "placement": {"samples": 90}})
    root = ET.fromstring(robust3_svg(res))
    titles = [t.text or "" for t in root.iter(f"{NS}title")]
    assert sum(t.startswith("bounding line b") for t in titles) == 9
    for name, finger in zip(("f1", "f2", "f3"), res["placement"]["fingers"]):
        assert (f"placements of {name}" in titles) == bool(finger["polygons"])
    slices = [t for t in titles if t.startswith("H at sigma3 = ")]
    assert 2 <= len(slices) <= 4
    assert "most robust shape (ball centre)" in titles
    labels = [t.text for t in root.iter(f"{NS}text")]
    assert sum(1 for s in labels if s and s.startswith("R") and s[1:].isdigit()) == 9


def test_without_h_the_drawing_says_so() -> None:
    res = solve({"polygon": [[0, 0], [4, 0], [2, 3]], "triads": [[0, 1, 2]], "grid": None})
    svg = robust3_svg(res)
    assert "no H in this answer" in svg and ET.fromstring(svg) is not None
