"""The disc and fingers-anywhere drawings show what the answer says, at the answer's scale."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from solver.drawing.fingers2d import render_discs2d, render_placement2d
from solver.planar.discs import cage_discs, centre_from_contact
from solver.planar.placement import cage_placement
from solver.polygon import normalize_polygon

NS = "{http://www.w3.org/2000/svg}"
U = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]


def _circles(root: ET.Element, title_start: str) -> list[ET.Element]:
    out = []
    for g in root.iter(f"{NS}g"):
        t = g.find(f"{NS}title")
        if t is not None and (t.text or "").startswith(title_start):
            out.append(g.findall(f"{NS}circle")[0])
    return out


@pytest.mark.parametrize("r", [0.05, 0.2])
def test_discs_are_drawn_at_their_radius_and_centres(r: float) -> None:
    poly, _ = normalize_polygon(U)
    c1, c2 = (
        centre_from_contact(poly, (1.5, 1.0), r),
        centre_from_contact(poly, (1.5, 0.0), r),
    )
    res = cage_discs(poly, r, c1, c2).to_dict()
    root = ET.fromstring(render_discs2d(poly.vertices, res))
    polygon = root.find(f".//{NS}polygon")
    xs = [float(p.split(",")[0]) for p in polygon.get("points").split()]
    scale = (max(xs) - min(xs)) / 3.0  # the U is 3 wide: pixels per object unit
    discs = _circles(root, "start disc")
    assert len(discs) == 2
    for disc in discs:
        assert float(disc.get("r")) == pytest.approx(r * scale, rel=1e-2)
    gap = np.hypot(
        float(discs[0].get("cx")) - float(discs[1].get("cx")),
        float(discs[0].get("cy")) - float(discs[1].get("cy")),
    )
    assert gap == pytest.approx(res["opening"] * scale, rel=1e-2)
    text = " ".join(t.text or "" for t in root.iter(f"{NS}text"))
    assert f"{res['escape_opening']:.9g}" in text


def test_placement_drawing_names_the_verdict_and_the_grasp() -> None:
    poly, _ = normalize_polygon(U)
    res = cage_placement(poly, (1.5, 2.0), (1.5, -0.5)).to_dict()
    root = ET.fromstring(render_placement2d(poly.vertices, res))
    text = " ".join(t.text or "" for t in root.iter(f"{NS}text"))
    assert f"caged: {res['caged']}" in text and f"{res['escape_opening']:.6g}" in text
    titles = [t.text or "" for t in root.iter(f"{NS}title")]
    assert any(t.startswith("immobilizing grasp") for t in titles) == (
        res["immobilizing_grasp"] is not None
    )
