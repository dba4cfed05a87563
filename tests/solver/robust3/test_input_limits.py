"""Huge, non-finite and out-of-range input to robust3: right verdicts or clear refusals (issue 16, items 3, 5, 6)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from caging_cli.main import main
from solver.errors import CagingError
from solver.polygon import normalize_polygon
from service.kinds_robust3 import check_json as check_request, solve_json as solve
from solver.robust3.geometry import convex_geometry
from solver.robust3.search import MAX_RANKED, count_spanning_triads, spanning_triads
from solver.robust3.shape_space import sample_h
from solver.robust3.union import RobustUnion

from .polygons import HEXAGON, NONAGON, TRIANGLE, TWO_TRIADS, random_convex

CASES = [(TRIANGLE, [(0, 1, 2)]), (HEXAGON, TWO_TRIADS), (NONAGON, [(0, 3, 6), (1, 3, 6)])]


def _verdicts(polygon: np.ndarray, triads: list, shapes: np.ndarray) -> list[str]:
    out = solve({"polygon": polygon.tolist(), "triads": triads, "shapes": shapes.tolist(), "grid": None})
    return [q["verdict"] for q in out["queries"]]


def _regular(n: int, radius: float = 1.0) -> np.ndarray:
    a = 2 * np.pi * np.arange(n) / n
    return radius * np.column_stack([np.cos(a), np.sin(a)])


@pytest.mark.parametrize("polygon,triads", CASES)
def test_scaling_polygon_and_hand_leaves_every_verdict(polygon, triads) -> None:
    """Metamorphic: (k P, k sigma) has the verdicts of (P, sigma), k from 2^-300 to 1e90."""
    rng = np.random.default_rng(5)
    scale = float(np.ptp(polygon, axis=0).max())
    shapes = rng.uniform(0.2, 2.5, size=(40, 3)) * scale
    base = _verdicts(polygon, triads, shapes)
    assert len(set(base)) >= 2, base  # a mix, so that the relation says something
    for k in (2.0**-300, 1e-50, 1e-7, 1e7, 1e50, 1e90):
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            assert _verdicts(polygon * k, triads, shapes * k) == base, k


@pytest.mark.parametrize("polygon,triads", CASES)
def test_huge_hands_keep_the_verdict_of_large_ones(polygon, triads) -> None:
    """Past a few thousand diameters a hand's verdict no longer changes; it must not change at 1e160 or 1e300
    either (it did: squares of the sides overflowed and 1e160 came out ``infeasible`` with warnings)."""
    rng = np.random.default_rng(7)
    ratios = rng.uniform(0.3, 1.0, size=(30, 3))
    ratios = ratios[np.sort(ratios, axis=1)[:, 2] < np.sort(ratios, axis=1)[:, :2].sum(axis=1)]
    reference = _verdicts(polygon, triads, ratios * 1e4)
    assert set(reference) <= {"escape", "caging", "infeasible"}
    for k in (1e20, 1e100, 1e160, 1e250, 1e300):
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            assert _verdicts(polygon, triads, ratios * k) == reference, k


def test_issue_instance_huge_hand_on_the_unit_hexagon() -> None:
    hexagon = _regular(6)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        v = _verdicts(hexagon, [(0, 2, 4)], np.array([[1e100] * 3, [1e160] * 3, [1e300] * 3]))
    assert v == ["escape"] * 3


@pytest.mark.parametrize("bad", [float("inf"), float("-inf"), float("nan"), 1e308])
def test_non_finite_or_overflowing_shapes_are_refused(bad: float) -> None:
    with pytest.raises(CagingError) as err:
        solve({"polygon": TRIANGLE.tolist(), "triads": [(0, 1, 2)], "shapes": [[bad, 1.0, 1.0]], "grid": None})
    assert err.value.code == "bad_request" and err.value.location["field"] == "shapes.0.0"


def test_cli_refuses_non_finite_shapes(tmp_path, capsys) -> None:
    path = tmp_path / "hexagon.json"
    path.write_text(str(_regular(6).tolist()))
    assert main(["robust3", str(path), "--triad", "0,2,4", "--shape", "inf,inf,inf", "--resolution", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad_shape" in err[0] and "finite" in err[0]
    assert main(["robust3", str(path), "--triad", "0,2,4", "--shape", "1e160,1e160,1e160", "--resolution", "0"]) == 0
    assert "escape" in capsys.readouterr().out


@pytest.mark.parametrize(
    "bounds",
    [
        [[3, 1], [3, 1], [3, 1]],
        [[1, 3], [1, 3], [2, 2]],
        [[-1e308, 1e308], [0.1, 3], [0.1, 3]],
        [[0.1, 3], [0.1, float("inf")], [0.1, 3]],
    ],
)
def test_bad_grid_bounds_are_refused_before_any_sampling(bounds) -> None:
    with pytest.raises(CagingError) as err:
        check_request({"polygon": TRIANGLE.tolist(), "triads": [(0, 1, 2)], "grid": {"bounds": bounds}})
    assert err.value.code == "bad_request" and err.value.location["field"].startswith("grid.bounds")


def test_sample_h_refuses_inverted_bounds_instead_of_looping() -> None:
    union = RobustUnion(convex_geometry(normalize_polygon(TRIANGLE.tolist())[0]), [(0, 1, 2)])
    with pytest.raises(CagingError) as err:
        sample_h(union, 8, np.array([[3.0, 1.0]] * 3))
    assert err.value.code == "bounds_inverted"


@pytest.mark.parametrize("shape,code", [([1e308] * 3, "bad_request"), ([1e200] * 3, "placement_shape_out_of_range")])
def test_huge_placement_shapes_are_refused(shape, code) -> None:
    req = {"polygon": TRIANGLE.tolist(), "triads": [(0, 1, 2)], "grid": None, "placement": {"shape": shape}}
    with pytest.raises(CagingError) as err:
        check_request(req)
    assert err.value.code == code


@pytest.mark.parametrize("triad,code", [((0, 1, 3), "bad_triad"), ((0, -1, 2), "bad_request"), ((0, 1, 10**6), "bad_request")])
def test_triads_outside_the_polygon_are_refused_by_the_check(triad, code) -> None:
    with pytest.raises(CagingError) as err:
        check_request({"polygon": TRIANGLE.tolist(), "triads": [(0, 1, 2), triad]})
    assert err.value.code == code
    if code == "bad_triad":
        assert err.value.location["field"] == "triads.1"


def test_polygon_coordinates_beyond_the_limit_are_refused() -> None:
    with pytest.raises(CagingError) as err:
        check_request({"polygon": (TRIANGLE * 1e150).tolist(), "triads": [(0, 1, 2)]})
    assert err.value.code == "bad_request"


def test_count_of_spanning_triads_matches_the_enumeration() -> None:
    """The O(n^2 log n) count against the n^3 enumeration (which tests the definition directly)."""
    rng = np.random.default_rng(11)
    polygons = [_regular(n) for n in (3, 4, 5, 6, 7, 12, 21)] + [random_convex(rng, n) for n in (5, 8, 12, 16, 24)]
    polygons.append(np.array([[0, 0], [4, 0], [4, 1], [0, 1]], dtype=float))
    for p in polygons:
        geom = convex_geometry(normalize_polygon(p.tolist())[0])
        assert count_spanning_triads(geom) == len(spanning_triads(geom)), len(p)


def test_too_many_triads_is_refused_by_the_check() -> None:
    req = {"polygon": _regular(40).tolist(), "triads": [(0, 13, 26)], "grow": {"start": "ranked"}}
    with pytest.raises(CagingError) as err:
        check_request(req)
    assert err.value.code == "too_many_triads" and err.value.location["triads"] > MAX_RANKED
