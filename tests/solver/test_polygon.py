"""Polygon validation and normalisation (solver/polygon.py, solver/readers2d.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.datafiles import DATA_2D
from solver.errors import GeometryError
from solver.polygon import normalize_polygon
from solver.readers2d import from_geojson, from_wkt, read_polygon

DATA = DATA_2D
U_SHAPE = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]


def kinds(report):
    return [c["kind"] for c in report.changes]


def test_clockwise_closed_ring_is_reversed_and_opened():
    ring = U_SHAPE[::-1] + [U_SHAPE[-1]]
    poly, report = normalize_polygon(ring)
    assert kinds(report) == ["closing_vertex_removed", "orientation_reversed"]
    assert poly.n == 8 and poly.shape.exterior.is_ccw
    # index_map sends every kept input vertex to the vertex with the same coordinates
    for old, new in enumerate(report.index_map):
        if new is not None:
            assert tuple(poly.vertices[new]) == tuple(ring[old])


def test_duplicates_and_collinear_vertices_are_removed_and_reported():
    ring = [(0, 0), (1.5, 0), (3, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3), (0, 1.5)]
    poly, report = normalize_polygon(ring)
    assert poly.n == 8
    assert kinds(report).count("collinear_vertex_removed") == 2
    assert kinds(report).count("duplicate_vertex_removed") == 1
    assert report.index_map[1] is None and report.index_map[3] is None and report.index_map[10] is None


@pytest.mark.parametrize(
    "ring, code",
    [
        ([(0, 0), (1, 1)], "too_few_vertices"),
        ([(0, 0), (0, 0), (0, 0), (0, 0)], "too_few_vertices"),
        ([(0, 0), (2, 2), (2, 0), (0, 2)], "self_intersection"),
        ([(0, 0), (1, 0), (2, 0)], "zero_area"),
        ([(0, 0), (1, float("nan")), (1, 1)], "non_finite_coordinate"),
        ([(0, 0), (1, float("inf")), (1, 1)], "non_finite_coordinate"),
        ([[0, 0, 0], [1, 0, 0], [1, 1, 0]], "bad_coordinates"),
        ([("a", 0), (1, 0), (1, 1)], "bad_coordinates"),
    ],
)
def test_bad_rings_are_refused_with_a_code(ring, code):
    with pytest.raises(GeometryError) as err:
        normalize_polygon(ring)
    assert err.value.code == code


def test_self_intersection_names_the_point():
    with pytest.raises(GeometryError) as err:
        normalize_polygon([(0, 0), (2, 2), (2, 0), (0, 2)])
    assert err.value.location["point"] == [1.0, 1.0]


def test_non_finite_names_the_vertex():
    with pytest.raises(GeometryError) as err:
        normalize_polygon([(0, 0), (1, 0), (1, 1), (np.nan, 1)])
    assert err.value.location == {"vertex": 3}


def test_geojson_wkt_and_vertex_list_agree_and_count_holes():
    outer = [list(p) for p in U_SHAPE] + [list(U_SHAPE[0])]
    hole = [[0.2, 0.2], [0.4, 0.2], [0.4, 0.4], [0.2, 0.2]]
    gj = {"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [outer, hole]}}
    p1, r1 = from_geojson(gj)
    wkt = "POLYGON ((" + ", ".join(f"{x} {y}" for x, y in outer) + "), (" + ", ".join(f"{x} {y}" for x, y in hole) + "))"
    p2, r2 = from_wkt(wkt)
    p3, _ = read_polygon(json.dumps(U_SHAPE))
    assert np.array_equal(p1.vertices, p2.vertices) and np.array_equal(p1.vertices, p3.vertices)
    assert r1.holes_ignored == r2.holes_ignored == 1


@pytest.mark.parametrize("text, code", [("{not json", "bad_geojson"), ('{"type": "Point"}', "bad_geojson"),
                                        ("POLYGON ((0 0, 1", "bad_wkt")])
def test_malformed_text_is_refused(text, code):
    with pytest.raises(GeometryError) as err:
        read_polygon(text)
    assert err.value.code == code


def test_dxf_outline_with_a_hole(tmp_path):
    poly, report = read_polygon(str(DATA / "wrench.dxf"))
    assert poly.n > 50 and report.holes_ignored == 1


def test_drawing_with_several_parts_needs_a_part():
    with pytest.raises(GeometryError) as err:
        read_polygon(str(DATA / "sliding-base.dxf"))
    assert err.value.code == "several_parts" and err.value.location["parts"] == 4
    poly, _ = read_polygon(str(DATA / "sliding-base.dxf"), part=1)
    assert poly.n >= 3
    with pytest.raises(GeometryError) as err:
        read_polygon(str(DATA / "sliding-base.dxf"), part=9)
    assert err.value.code == "bad_part"


def test_svg_outline(tmp_path):
    path = tmp_path / "u.svg"
    d = "M " + " L ".join(f"{x * 10} {y * 10}" for x, y in U_SHAPE) + " Z"
    path.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40"><path d="{d}"/></svg>')
    poly, _ = read_polygon(str(path))
    assert poly.n == 8
    assert np.isclose(poly.shape.area, 700.0)


def test_missing_file():
    with pytest.raises(GeometryError) as err:
        read_polygon("/nonexistent/outline.dxf")
    assert err.value.code == "file_not_found"


def test_parametrisation_round_trip():
    poly, _ = normalize_polygon(U_SHAPE)
    s = np.linspace(0, poly.perimeter, 37, endpoint=False)
    back, dist, _ = poly.project(poly.point_at(s))
    assert np.allclose(dist, 0, atol=1e-12)
    assert np.allclose(np.mod(back - s + poly.perimeter / 2, poly.perimeter) - poly.perimeter / 2, 0, atol=1e-12)
