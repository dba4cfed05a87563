"""The stretching drawing: the grasp, the punctures and the caging set's boundary stretches."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import shapely

from solver.drawing.stretch2d import boundary_polyline, render_stretch2d
from solver.planar.stretch import cage2d_stretch
from solver.polygon import normalize_polygon
from tests.solver.planar.shapes_stretch import C138, CUP45

NS = "{http://www.w3.org/2000/svg}"


def test_boundary_polyline_follows_the_outline():
    poly, _ = normalize_polygon(CUP45.vertices)
    ring = shapely.LinearRing(poly.vertices)
    lo, hi = 0.5, poly.perimeter - 0.5
    pts = boundary_polyline(poly.vertices, lo, hi)
    assert all(ring.distance(shapely.Point(p)) < 1e-9 for p in pts)
    length = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    assert abs(length - (hi - lo)) < 1e-9


def test_drawing_shows_grasp_punctures_and_stretches():
    poly, _ = normalize_polygon(C138.vertices)
    res = cage2d_stretch(poly, C138.grasp()).to_dict()
    root = ET.fromstring(render_stretch2d(poly.vertices, res))
    titles = [t.text for t in root.iter(f"{NS}title")]
    assert any(t.startswith("stretching grasp, opening 7.847") for t in titles)
    assert (
        sum(t.endswith("puncture, opening " + f"{c['min_opening']:.6g}") for t in titles for c in res["caging_sets"])
        == 2
    )
    stretches = [e for e in root.iter(f"{NS}polyline")]
    expected = sum(
        len(c["extent"][f]) for c in (res["caging_sets"][0], res["caging_sets"][-1]) for f in ("finger1", "finger2")
    )
    assert len(stretches) == expected > 0
