"""Real outlines: the outer rings of the wrench and the laser-cut panel LM2.

Every immobilizing grasp is solved without error (from the merge tree for all
of them; by the lazy search for a seeded sample in CI and for all of them
under ``-m slow``), and the answers are invariant under seeded random rigid
transforms of the outline.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.datafiles import DATA_2D
from schemas.cage2d import Cage2DResult
from solver.planar import build_merge_tree, cage2d
from solver.polygon import normalize_polygon
from solver.readers2d import from_file

DATA = DATA_2D
OUTLINES = {"wrench": ("wrench.dxf", 1), "LM2": ("LM2.dxf", 39)}
"""File and number of holes the reader must report as ignored."""

REL = 1e-7
SAMPLE = 12
"""Grasps per outline answered by the (slower) lazy search in the default run."""

pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason=f"real outlines not found at {DATA}")


@pytest.fixture(scope="module", params=sorted(OUTLINES))
def outline(request):
    name = request.param
    path, holes = OUTLINES[name]
    poly, report = from_file(DATA / path)
    tree = build_merge_tree(poly)
    return name, poly, report, holes, tree, tree.immobilizing_grasps()


def _by_s(g: dict) -> dict:
    return {"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}}


def _by_point(p1, p2) -> dict:
    return {"finger1": {"point": list(map(float, p1))}, "finger2": {"point": list(map(float, p2))}}


def _sample(grasps: list, k: int, seed: int = 0) -> list:
    if len(grasps) <= k:
        return grasps
    idx = np.random.default_rng(seed).choice(len(grasps), size=k, replace=False)
    return [grasps[i] for i in sorted(idx)]


def _check_answer(res: dict, g: dict, slack: float) -> None:
    Cage2DResult.model_validate(res)
    assert res["caged"] is True
    assert res["escape_opening"] == pytest.approx(g["escape_opening"], abs=slack)
    limits = [g["opening"]] + [c["max_opening"] for c in res["caging_sets"]]
    assert all(b >= a - slack for a, b in zip(limits, limits[1:]))


def test_outer_ring_read_with_holes_ignored(outline):
    name, poly, report, holes, _, grasps = outline
    assert report.holes_ignored == holes
    assert poly.n > 50
    assert grasps, f"{name} has concavities, so it has immobilizing grasps"


def test_every_immobilizing_grasp_is_solved_from_the_tree(outline):
    _, poly, _, _, tree, grasps = outline
    slack = REL * poly.scale
    for g in grasps:
        _check_answer(tree.query(_by_s(g)).to_dict(), g, slack)


def test_lazy_search_agrees_on_a_sample(outline):
    _, poly, _, _, _, grasps = outline
    for g in _sample(grasps, SAMPLE):
        _check_answer(cage2d(poly, _by_s(g)).to_dict(), g, REL * poly.scale)


@pytest.mark.slow
def test_lazy_search_solves_every_immobilizing_grasp(outline):
    _, poly, _, _, _, grasps = outline
    for g in grasps:
        _check_answer(cage2d(poly, _by_s(g)).to_dict(), g, REL * poly.scale)


@pytest.mark.parametrize("seed", [11, 12])
def test_random_rigid_transform_changes_nothing(outline, seed):
    _, poly, _, _, tree, grasps = outline
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, 2 * math.pi)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    shift = rng.uniform(-10, 10, 2) * poly.scale

    def move(p):
        return np.asarray(p, float) @ rot.T + shift

    moved, _ = normalize_polygon(move(poly.vertices))
    moved_tree = build_merge_tree(moved)
    slack = REL * poly.scale

    def key(gs):
        # Sorted separately: ties in opening would otherwise order pairs by float noise.
        return np.sort([g["opening"] for g in gs]), np.sort([g["escape_opening"] for g in gs])

    moved_grasps = moved_tree.immobilizing_grasps()
    assert len(moved_grasps) == len(grasps)
    for a, b in zip(key(moved_grasps), key(grasps)):
        assert np.allclose(a, b, rtol=REL, atol=slack)
    for g in grasps:
        res = moved_tree.query(_by_point(move(g["finger1"]["point"]), move(g["finger2"]["point"]))).to_dict()
        assert res["escape_opening"] == pytest.approx(g["escape_opening"], abs=slack)
    for g in _sample(grasps, SAMPLE // 2, seed):
        res = cage2d(moved, _by_point(move(g["finger1"]["point"]), move(g["finger2"]["point"]))).to_dict()
        assert res["escape_opening"] == pytest.approx(g["escape_opening"], abs=slack)
