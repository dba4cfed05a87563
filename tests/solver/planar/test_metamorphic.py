"""Metamorphic relations of the planar solver: what must not change, and what must scale.

Rigid motions, mirroring, starting the vertex list elsewhere, reversing its
orientation and inserting collinear vertices leave every opening unchanged;
scaling the object by k scales every opening by k. "Every opening" is the
target grasp's escape opening and caging-set limits, and, for the whole
object, the sorted list of (opening, escape opening) of all immobilizing
grasps.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver.planar import cage2d, immobilizing_grasps
from solver.polygon import normalize_polygon

from .shapes import LADDER, SHAPES, Shape
from .strategies import orthogonal_polygons

REL = 1e-7
"""Relative agreement of openings computed from transformed coordinates."""

CAGED = [s for s in SHAPES if s.caged] + [LADDER]
"""The ladder's six caging sets make the set limits part of every comparison."""


def _openings(vertices: np.ndarray, f1: np.ndarray, f2: np.ndarray) -> dict:
    """Every opening the solver reports for this object and grasp."""
    poly, _ = normalize_polygon(vertices)
    grasp = {"finger1": {"point": f1.tolist()}, "finger2": {"point": f2.tolist()}}
    res = cage2d(poly, grasp).to_dict()
    grasps = sorted(
        (g["opening"], g["escape_opening"] if g["escape_opening"] is not None else math.inf)
        for g in immobilizing_grasps(poly)
    )
    return {
        "caged": res["caged"],
        "escape": res["escape_opening"],
        "grasp": res["immobilizing_grasp"]["opening"] if res["immobilizing_grasp"] else None,
        "sets": [c["max_opening"] for c in res["caging_sets"]],
        "all_grasps": grasps,
    }


def _assert_scaled(base: dict, other: dict, k: float = 1.0) -> None:
    assert other["caged"] == base["caged"]
    for key in ("escape", "grasp"):
        if base[key] is None:
            assert other[key] is None
        else:
            assert other[key] == pytest.approx(k * base[key], rel=REL)
    assert other["sets"] == pytest.approx([k * x for x in base["sets"]], rel=REL)
    _assert_same_listing(base, other, k)


def _assert_same_listing(base: dict, other: dict, k: float = 1.0) -> None:
    """The object's immobilizing grasps: as many, with the same (scaled) openings."""
    assert len(other["all_grasps"]) == len(base["all_grasps"]), (base["all_grasps"], other["all_grasps"])
    assert np.allclose(np.asarray(other["all_grasps"]), k * np.asarray(base["all_grasps"]), rtol=REL, atol=0)


def _assert_same_target(base: dict, other: dict) -> None:
    """The target grasp's openings only (not the whole-object listing)."""
    stripped = {key: val for key, val in base.items() if key != "all_grasps"}
    _assert_scaled({**stripped, "all_grasps": []}, {**other, "all_grasps": []})


def _base(shape: Shape) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    v = np.asarray(shape.vertices, float)
    f1, f2 = np.asarray(shape.finger1, float), np.asarray(shape.finger2, float)
    return v, f1, f2, _openings(v, f1, f2)


def _rigid(angle: float, shift: tuple[float, float], mirror: bool = False):
    c, s = math.cos(angle), math.sin(angle)
    m = np.array([[c, -s], [s, c]]) @ (np.diag([-1.0, 1.0]) if mirror else np.eye(2))
    t = np.asarray(shift, float)
    return lambda p: np.asarray(p, float) @ m.T + t


@pytest.mark.parametrize("shape", CAGED, ids=lambda s: s.name)
@pytest.mark.parametrize(
    "angle, shift, mirror",
    [
        (math.pi / 2, (0, 0), False),
        (0.7, (0, 0), False),
        (0.0, (123.5, -40.25), False),
        (0.0, (0, 0), True),
        (2.1, (-7, 3), True),
    ],
    ids=["quarter_turn", "rotate_0.7", "translate", "mirror", "mirror_rotate_translate"],
)
def test_rigid_motions_and_mirrors_keep_openings(shape, angle, shift, mirror):
    v, f1, f2, base = _base(shape)
    t = _rigid(angle, shift, mirror)
    _assert_scaled(base, _openings(t(v), t(f1), t(f2)))


def _restarts(v: np.ndarray) -> list[np.ndarray]:
    """The ring started at other vertices, and reversed."""
    return [np.roll(v, k, axis=0) for k in range(1, len(v))] + [v[::-1], np.roll(v[::-1], 3, axis=0)]


@pytest.mark.parametrize("shape", CAGED, ids=lambda s: s.name)
def test_start_vertex_and_orientation_keep_the_target_openings(shape):
    v, f1, f2, base = _base(shape)
    for ring in _restarts(v):
        _assert_same_target(base, _openings(ring, f1, f2))


@pytest.mark.parametrize("shape", CAGED, ids=lambda s: s.name)
def test_start_vertex_and_orientation_keep_the_grasp_listing(shape):
    """A parallel-edge plateau is one grasp wherever the vertex list starts."""
    v, f1, f2, base = _base(shape)
    for ring in _restarts(v):
        _assert_same_listing(base, _openings(ring, f1, f2))


@pytest.mark.parametrize("shape", CAGED, ids=lambda s: s.name)
def test_collinear_and_repeated_vertices_do_not_matter(shape):
    """Midpoints inserted on every edge, a closing repeat and a duplicate vertex."""
    v, f1, f2, base = _base(shape)
    mid = (v + np.roll(v, -1, axis=0)) / 2
    subdivided = np.empty((2 * len(v), 2))
    subdivided[0::2], subdivided[1::2] = v, mid
    _assert_scaled(base, _openings(subdivided, f1, f2))
    noisy = np.vstack([v[:3], v[2:3], v[3:], v[:1]])
    _assert_scaled(base, _openings(noisy, f1, f2))


@pytest.mark.parametrize("shape", CAGED, ids=lambda s: s.name)
@pytest.mark.parametrize("k", [1e-3, 3.7, 1e3])
def test_scaling_scales_every_opening(shape, k):
    v, f1, f2, base = _base(shape)
    _assert_scaled(base, _openings(k * v, k * f1, k * f2), k)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("shape", CAGED, ids=lambda s: s.name)
def test_seeded_random_rigid_transforms(shape, seed):
    rng = np.random.default_rng(seed)
    v, f1, f2, base = _base(shape)
    t = _rigid(rng.uniform(0, 2 * math.pi), tuple(rng.uniform(-1e3, 1e3, 2)), bool(rng.integers(2)))
    _assert_scaled(base, _openings(t(v), t(f1), t(f2)))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(orthogonal_polygons(), st.integers(0, 40), st.booleans(), st.floats(0, 2 * math.pi))
def test_random_orthogonal_polygons_keep_their_listing(v, start, reverse, angle):
    """Ties everywhere (parallel walls, equal slots): restarting, reversing and rotating the
    ring leaves the immobilizing grasps and their escape openings unchanged."""
    ring = np.roll(v, start % len(v), axis=0)
    ring = ring[::-1] if reverse else ring
    t = _rigid(angle, (3.0, -2.0))

    def listing(vertices):
        poly, _ = normalize_polygon(vertices)
        return sorted((g["opening"], g["escape_opening"]) for g in immobilizing_grasps(poly))

    base, other = listing(v), listing(t(ring))
    assert len(other) == len(base)
    for a, b in zip(sorted(x for x, _ in base), sorted(x for x, _ in other)):
        assert b == pytest.approx(a, rel=REL, abs=REL)
    for a, b in zip(sorted(e for _, e in base), sorted(e for _, e in other)):
        assert b == pytest.approx(a, rel=REL, abs=REL)
