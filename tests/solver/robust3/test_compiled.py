"""The compiled diagnostics (solver.robust3.slack + kernels) against the NumPy/SciPy reference.

The reference is :func:`solver.robust3.query.best_slack` one transition at a
time (dense scan, then ``scipy.optimize.minimize_scalar``); the compiled path
must return the same numbers bit for bit, so the comparisons use ``==``.
"""

import numpy as np
import pytest

from solver.jit import jit_enabled
from solver.polygon import normalize_polygon
from solver.robust3.escape import escape_witness, placement_slack
from solver.robust3.geometry import convex_geometry
from solver.robust3.hand import valid_shape
from service.kinds_robust3 import solve_json as solve
from solver.robust3.api import COMPILE_AFTER
from solver.robust3.query import best_slack, query_shape
from solver.robust3.slack import kernels_loaded
from solver.robust3.search import spanning_triads
from solver.robust3.union import CAGING, RobustUnion

from .polygons import EIGHT_TRIADS, HEXAGON, NONAGON, TWO_TRIADS, random_convex

pytestmark = pytest.mark.skipif(not jit_enabled(), reason="numba missing or CAGING_JIT=0: nothing compiled to compare")


def _unions():
    rand = convex_geometry(normalize_polygon(random_convex(np.random.default_rng(6), 7))[0])
    return {
        "hexagon": RobustUnion.of(convex_geometry(normalize_polygon(HEXAGON)[0]), TWO_TRIADS),
        "nonagon": RobustUnion.of(convex_geometry(normalize_polygon(NONAGON)[0]), EIGHT_TRIADS),
        "random7": RobustUnion.of(rand, spanning_triads(rand)[::5][:3]),
    }


UNIONS = _unions()


def _shapes(union: RobustUnion, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    scale = union.geom.polygon.scale
    s = rng.uniform(0.2, 2.5, size=(4 * count, 3)) * scale
    return s[valid_shape(s, union.geom.eps)][:count]


@pytest.mark.parametrize("name", sorted(UNIONS))
def test_every_transition_slack_is_the_references_bit_for_bit(name: str) -> None:
    union = UNIONS[name]
    systems = [union.external_system(k) for k in range(len(union.external))]
    for sigma in _shapes(union, 6, 1):
        for ts, got in zip(systems, union.slack_batch.best(sigma)):
            slack, s, phi = best_slack(ts, sigma)
            assert (got.slack, got.s, got.phi) == (slack, s, phi)
            assert np.array_equal(got.constraints, placement_slack(ts, sigma, np.array([s]), np.array([phi]))[0])
            assert np.array_equal(got.fingers, escape_witness(ts, sigma, phi, s))


def _caging_shapes(union: RobustUnion, count: int) -> np.ndarray:
    s = _shapes(union, 16000, 2)
    return s[union.classify(s).verdict == CAGING][:count]


@pytest.mark.parametrize("name", sorted(UNIONS))
def test_full_query_matches_the_reference_path(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    union = UNIONS[name]
    shapes = _caging_shapes(union, 3)
    assert len(shapes), "the comparison needs caging shapes"
    compiled = [query_shape(union, s) for s in shapes]
    monkeypatch.setenv("CAGING_JIT", "0")
    assert not jit_enabled()
    reference = [query_shape(union, s) for s in shapes]
    assert compiled == reference


def test_a_request_with_many_caging_shapes_answers_as_the_reference(monkeypatch: pytest.MonkeyPatch) -> None:
    union = UNIONS["nonagon"]
    shapes = _caging_shapes(union, COMPILE_AFTER)
    assert len(shapes) == COMPILE_AFTER, "the request must be large enough to take the compiled path"
    request = {"polygon": NONAGON.tolist(), "triads": [list(t) for t in EIGHT_TRIADS], "shapes": shapes.tolist(), "grid": None}
    compiled = solve(request)
    monkeypatch.setenv("CAGING_JIT", "0")
    reference = solve(request)
    assert kernels_loaded()
    for out in (compiled, reference):
        out.pop("elapsed_s")
    assert [q["verdict"] for q in compiled["queries"]] == ["caging"] * COMPILE_AFTER
    assert compiled == reference
