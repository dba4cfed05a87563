"""The contact-space plot: its shaded caging sets against the solver's exact extents.

The shading is decided by the drawing's own connectivity of ``{d < sigma}``
over rectangles (sides and tunnel edges), the extent by the search's closed
list and a closed form (``solver/planar/extent.py``). Every shaded cell centre
is a point of the caging set, so its ``s1`` and ``s2`` must lie in the exact
extent, and the shading must reach across the extent up to the grid's cell
size (sampled).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from solver.drawing.contact2d import (
    _Panel,
    caging_set_rectangles,
    contact_space_svg,
    distance_grid,
    edge_of,
    tunnel_chords,
    zoom_window,
)
from solver.planar.cage import cage2d
from solver.planar.fields import distance_field
from solver.planar.mergetree import build_merge_tree
from solver.readers2d import read_polygon
from tests.datafiles import WRENCH

NS = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def wrench():
    poly, _ = read_polygon(str(WRENCH))
    tree = build_merge_tree(poly)
    return poly, tree.immobilizing_grasps(), distance_field(poly), tunnel_chords(poly)


def _answer(poly, g):
    spec = {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}}
    return cage2d(poly, spec, trace=True).to_dict()


def _inside(values: np.ndarray, intervals: list, slack: float) -> np.ndarray:
    ok = np.zeros(values.shape, dtype=bool)
    for lo, hi in intervals:
        ok |= (values >= lo - slack) & (values <= hi + slack)
    return ok


def _region(poly, field, chords, res, window, resolution=240):
    pn = _Panel(poly, window, 0, 0, 100, resolution)
    g = res["immobilizing_grasp"]
    out = []
    for cs in res["caging_sets"]:
        level = cs["max_opening"]
        links = [(a, b) for a, b, da, db in chords if da < level and db < level]
        rects = caging_set_rectangles(poly, field, level, (g["finger1"]["s"], g["finger2"]["s"]), links)
        e1, e2 = edge_of(poly, pn.s1), edge_of(poly, pn.s2)
        out.append((cs, pn, (pn.d < level) & rects[e1[:, None], e2[None, :]]))
    return out


def test_shaded_caging_sets_lie_in_and_fill_the_exact_extents(wrench) -> None:
    poly, grasps, field, chords = wrench
    checked = reached = 0
    for g in grasps:
        res = _answer(poly, g)
        if not res["caged"]:
            continue
        window = zoom_window(poly, res) or (0.0, 0.0, poly.perimeter, poly.perimeter)
        for cs, pn, region in _region(poly, field, chords, res, window):
            ext = cs["extent"]
            cell = window[2] / pn.resolution
            i, j = np.nonzero(region)
            assert i.size > 0, cs["kind"]
            s1 = np.mod(pn.s1[i], poly.perimeter)
            s2 = np.mod(pn.s2[j], poly.perimeter)
            assert _inside(s1, ext["finger1"], poly.eps).all()
            assert _inside(s2, ext["finger2"], poly.eps).all()
            # Sampled: the shading reaches across the extent up to a few cells. A set narrows to a
            # point at its tips (the lobes of Fig. 2.10), and a tip narrower than a cell holds no
            # cell centre, so the last cells before a tip may stay blank; a sliver a few cells
            # wide (grasp 5 of the wrench) is not checked for reach at all.
            spans = [hi - lo for lo, hi in (ext["finger1"][0], ext["finger2"][0])]
            if min(spans) > 8 * cell:
                for (lo, hi), s in ((ext["finger1"][0], s1), (ext["finger2"][0], s2)):
                    assert s.min() <= lo + 4 * cell and s.max() >= hi - 4 * cell
                reached += 1
            checked += 1
    assert checked >= 8 and reached >= 6


def test_a_caging_set_never_reaches_an_escape_rectangle(wrench) -> None:
    poly, grasps, field, chords = wrench
    res = _answer(poly, grasps[0])
    g = res["immobilizing_grasp"]
    # At the escape opening itself the grasp's component is the escape set's, so nothing is returned.
    above = res["escape_opening"] * 1.01
    rects = caging_set_rectangles(poly, field, above, (g["finger1"]["s"], g["finger2"]["s"]), [])
    assert not rects.any()
    below = caging_set_rectangles(poly, field, res["escape_opening"], (g["finger1"]["s"], g["finger2"]["s"]), [])
    assert below.any() and not np.diagonal(below).any()


def test_distance_grid_is_symmetric_and_matches_points() -> None:
    poly, _ = read_polygon(str(WRENCH))
    s1, s2, d = distance_grid(poly, (0.0, 0.0, poly.perimeter, poly.perimeter), 64)
    assert np.allclose(d, d.T)
    p = poly.point_at(s1[5])
    q = poly.point_at(s2[40])
    assert d[5, 40] == pytest.approx(float(np.hypot(*(p - q))))


def test_svg_marks_everything_the_answer_names(wrench) -> None:
    poly, grasps, _, _ = wrench
    res = _answer(poly, grasps[1])
    root = ET.fromstring(contact_space_svg(poly, res))
    titles = [t.text or "" for t in root.iter(f"{NS}title")]
    assert any(t.startswith("immobilizing grasp") for t in titles)
    assert sum(t.endswith("puncture, opening " + f"{cs['max_opening']:.6g}") for t in titles for cs in res["caging_sets"]) >= len(res["caging_sets"])
    assert sum("caging set: opening below" in t for t in titles) >= len(res["caging_sets"])
    assert any(t.startswith("closed list:") for t in titles)
    assert any(t.endswith("tunnel edges") for t in titles) or not tunnel_chords(poly)


def test_grasp_listing_on_the_torus(wrench) -> None:
    poly, grasps, _, _ = wrench
    root = ET.fromstring(contact_space_svg(poly, {"grasps": grasps}))
    titles = [t.text or "" for t in root.iter(f"{NS}title")]
    # Every grasp appears once on the whole torus (and again in no zoom: a listing has no caging set).
    assert sum(t.startswith("grasp ") for t in titles) == len(grasps)


def test_large_polygons_leave_out_the_quadratic_tables(wrench, monkeypatch: pytest.MonkeyPatch) -> None:
    import solver.drawing.contact2d as contact2d

    poly, grasps, _, _ = wrench
    res = _answer(poly, grasps[1])
    monkeypatch.setattr(contact2d, "TUNNEL_TABLE_MAX_VERTICES", poly.n - 1)
    svg = contact_space_svg(poly, res)
    titles = [t.text or "" for t in ET.fromstring(svg).iter(f"{NS}title")]
    assert "tunnel edges and caging sets not drawn" in svg
    assert not any("caging set: opening below" in t or t.endswith("tunnel edges") for t in titles)
    assert any(t.startswith("immobilizing grasp") for t in titles)
