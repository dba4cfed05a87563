"""Closed-form tests (Section 4.5) against the slow dense reference.

The reference (``reference.py``) searches placements densely and certifies
its answer: a best slack ``>= 0`` is an escape placement found, a best slack
below ``-uncertainty`` proves the transition blocked. Shapes in between lie
within ``uncertainty`` (a length: the finger slack, ``r_max * pi / n_phi``)
of the region's boundary and are excluded from the comparison, and counted.

Default run: 600 shapes per polygon. ``-m slow``: 10,000 shapes per polygon
for the escape test and 1,500 per polygon for feasibility.
"""

import numpy as np
import pytest

from solver.polygon import normalize_polygon
from solver.robust3.escape import escape_witness, escapes
from solver.robust3.geometry import convex_geometry
from solver.robust3.hand import valid_shape
from solver.robust3.search import spanning_triads
from solver.robust3.union import RobustUnion

from .polygons import EIGHT_TRIADS, HEXAGON, NONAGON, TRIANGLE, TWO_TRIADS, random_convex
from .reference import escape_reference, feasible_reference, region_lines


def _cases():
    rand = random_convex(np.random.default_rng(5), 7)
    g = convex_geometry(normalize_polygon(rand)[0])
    return {
        "triangle": (TRIANGLE, [(0, 1, 2)]),
        "hexagon": (HEXAGON, TWO_TRIADS),
        "nonagon": (NONAGON, EIGHT_TRIADS),
        "random7": (g.vertices, spanning_triads(g)[::7][:4]),
    }


CASES = _cases()


def _setup(name):
    vertices, triads = CASES[name]
    poly, _ = normalize_polygon(vertices)
    geom = convex_geometry(poly)
    union = RobustUnion.of(geom, triads)
    systems = {}
    for t in union.internal + union.external:
        systems.setdefault(t.key, (t, union.system(t)))
    return poly, geom, union, list(systems.values())


def _shapes(rng, scale, count):
    out = np.zeros((0, 3))
    while out.shape[0] < count:
        s = rng.uniform(0.05, 1.6, (2 * count, 3)) * scale
        out = np.vstack([out, s[valid_shape(s, 1e-9)]])
    return out[:count]


def _agreement(name, count, seed):
    poly, geom, union, systems = _setup(name)
    rng = np.random.default_rng(seed)
    shapes = _shapes(rng, poly.scale, count)
    stats = {"shapes": count, "agree": 0, "disagree": 0, "uncertain": 0, "escape": 0}
    worst_unc = 0.0
    for k, (t, ts) in enumerate(systems):
        sub = shapes[k :: len(systems)]
        if sub.size == 0:
            continue
        fast, phi, _ = escapes(ts, sub, geom.eps)
        margin, unc = escape_reference(poly.vertices, t.source, t.finger, t.line, sub)
        worst_unc = max(worst_unc, float(unc.max()))
        sure_escape = margin >= 0
        sure_block = margin < -unc
        certain = sure_escape | sure_block
        stats["uncertain"] += int((~certain).sum())
        stats["agree"] += int((certain & (fast == sure_escape)).sum())
        bad = certain & (fast != sure_escape)
        stats["disagree"] += int(bad.sum())
        stats["escape"] += int(fast.sum())
        # every escape answer carries a placement that the reference's own geometry accepts
        lines, _ = region_lines(poly.vertices)
        for i in np.flatnonzero(fast)[:20]:
            pts = escape_witness(ts, sub[i], phi[i])
            for c in range(3):
                if c == t.finger:
                    continue
                for p0, nrm in lines[t.source[c]]:
                    assert (pts[c] - p0) @ nrm >= -1e-7 * poly.scale
            assert np.isclose(np.linalg.norm(pts[1] - pts[2]), sub[i][0])
    stats["uncertainty"] = worst_unc / poly.scale
    return stats


RUNS = [pytest.param(600, 1, 0.03, id="600"), pytest.param(10000, 2, 0.02, id="10k", marks=pytest.mark.slow)]


@pytest.mark.parametrize("count, seed, allowed", RUNS)
@pytest.mark.parametrize("name", sorted(CASES))
def test_escape_closed_form_matches_reference(name, count, seed, allowed):
    stats = _agreement(name, count, seed=seed)
    print(name, stats)
    assert stats["disagree"] == 0, stats
    assert stats["uncertain"] <= allowed * stats["shapes"], stats
    assert 0 < stats["escape"] < stats["shapes"], stats


def _feasibility(name, count, seed):
    poly, geom, union, _ = _setup(name)
    rng = np.random.default_rng(seed)
    shapes = _shapes(rng, poly.scale, count)
    triads = [t for t in union.triads if t not in union.pruned]
    stats = {"shapes": count, "agree": 0, "disagree": 0, "uncertain": 0, "feasible": 0}
    for k, triad in enumerate(triads):
        sub = shapes[k :: len(triads)]
        fast = union.feasible_for(triad, sub)
        for s, f in zip(sub, fast):
            margin, unc = feasible_reference(poly.vertices, triad, s, n_theta=720)
            if margin >= 0 or margin < -unc:
                ok = (margin >= 0) == bool(f)
                stats["agree" if ok else "disagree"] += 1
            else:
                stats["uncertain"] += 1
            stats["feasible"] += int(f)
    return stats


FEAS_RUNS = [pytest.param(120, 3, id="120"), pytest.param(1500, 4, id="1500", marks=pytest.mark.slow)]


@pytest.mark.parametrize("count, seed", FEAS_RUNS)
@pytest.mark.parametrize("name", sorted(CASES))
def test_feasibility_matches_reference(name, count, seed):
    stats = _feasibility(name, count, seed=seed)
    print(name, stats)
    assert stats["disagree"] == 0, stats
    assert stats["uncertain"] <= 0.03 * stats["shapes"], stats
    assert 0 < stats["feasible"] < stats["shapes"], stats


def test_pinning_the_finger_at_the_vertex_misses_escapes():
    """Section 4.5 tests the finger at the vertex; large hands also escape beyond it."""
    missed = 0
    for name in sorted(CASES):
        poly, geom, union, systems = _setup(name)
        shapes = _shapes(np.random.default_rng(6), poly.scale, 300)
        for k, (t, ts) in enumerate(systems):
            sub = shapes[k :: len(systems)]
            if sub.size == 0:
                continue
            full, unc = escape_reference(poly.vertices, t.source, t.finger, t.line, sub, n_phi=512)
            pinned, _ = escape_reference(poly.vertices, t.source, t.finger, t.line, sub, n_phi=512, pin=True)
            beyond = (full >= 0) & (pinned < -unc)
            assert escapes(ts, sub[beyond], geom.eps)[0].all()
            missed += int(beyond.sum())
    print("escapes only beyond the vertex:", missed)
    assert missed > 0
