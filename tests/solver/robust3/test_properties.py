"""Hypothesis: random convex polygons, triads and shapes never crash, and answers are consistent."""

import numpy as np
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver.errors import CagingError
from service.kinds_robust3 import solve_json as solve

coords = st.floats(min_value=-100, max_value=100, allow_nan=False, allow_infinity=False)
points = st.lists(st.tuples(coords, coords), min_size=3, max_size=14)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(points, st.data())
def test_random_convex_inputs_never_crash(pts, data):
    hull = shapely.MultiPoint(pts).convex_hull
    if hull.geom_type != "Polygon":
        return
    ring = np.asarray(hull.exterior.coords)[:-1].tolist()
    n = len(ring)
    triads = data.draw(st.lists(st.tuples(*[st.integers(0, n + 1)] * 3), min_size=1, max_size=4))
    span = float(np.ptp(np.asarray(ring), axis=0).max()) or 1.0
    shapes = data.draw(st.lists(st.tuples(*[st.floats(0.0, 3 * span, allow_nan=False)] * 3), max_size=6))
    try:
        out = solve({"polygon": ring, "triads": [list(t) for t in triads], "shapes": [list(s) for s in shapes], "grid": {"resolution": 8}})
    except CagingError as exc:
        assert exc.code in {"bad_triad", "too_few_vertices", "zero_area", "self_intersection", "not_convex", "bad_request"}
        return
    assert len(out["queries"]) == len(shapes)
    for q in out["queries"]:
        assert q["verdict"] in {"caging", "escape", "infeasible", "invalid"}
    if out["union"]["pruned"]:
        assert out["h"]["samples_inside"] == 0
