"""The uncertainty band against the exact solver on randomly perturbed outlines.

For each shape and grasp, the fingers are pushed eps clear of the outline and the band
[B_erode(P), B_grow(P)] is computed (`solver.plan.band`). Each perturbation moves every
vertex by a random vector of length below eps; it is kept when it is a simple polygon lying
between the offset polygons the band was computed on (the model's hypothesis, checked with
shapely), and its exact escape level B'(P) (the placement query on the perturbed polygon)
must lie in the band. 40 perturbations per shape by default, 1,000 under ``-m slow``.
"""

from __future__ import annotations

import numpy as np
import pytest

from solver.errors import CagingError
from solver.planar import build_merge_tree, cage_placement
from solver.plan.band import band_for_grasp, offset_polygon
from solver.polygon import normalize_polygon
from solver.readers2d import from_vertices

SHAPES = {
    "u_slot": [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)],
    "notched_bar": [(0, 0), (4, 0), (4, 1), (2.4, 1), (2.2, 0.6), (1.8, 0.6), (1.6, 1), (0, 1)],
}


def _check(name: str, count: int) -> tuple[int, int]:
    poly, _ = from_vertices(SHAPES[name])
    tree = build_merge_tree(poly)
    grasp = max((g for g in tree.immobilizing_grasps() if g["escape_opening"] is not None),
                key=lambda g: g["escape_opening"] - g["opening"])
    eps = 0.1 * (grasp["escape_opening"] - grasp["opening"])
    band = band_for_grasp(poly, grasp, eps)
    assert band.guaranteed and band.lower <= band.upper
    inner, outer = offset_polygon(poly.shape, -eps), offset_polygon(poly.shape, eps)
    p1, p2 = band.placement["finger1"], band.placement["finger2"]
    rng = np.random.default_rng(11)
    kept = tried = 0
    tol = 1e-9 * 4
    while kept < count:
        tried += 1
        assert tried < 20 * count, "too few perturbations satisfy the model"
        r = eps * 0.999 * np.sqrt(rng.uniform(size=poly.n))
        a = rng.uniform(0, 2 * np.pi, size=poly.n)
        moved = poly.vertices + np.column_stack([r * np.cos(a), r * np.sin(a)])
        try:
            perturbed, _ = normalize_polygon(moved)
        except CagingError:
            continue
        if not (outer.shape.contains(perturbed.shape) and perturbed.shape.contains(inner.shape)):
            continue
        kept += 1
        escape = cage_placement(perturbed, p1, p2).escape_opening
        assert band.lower - tol <= escape <= band.upper + tol, (name, kept, band.lower, escape, band.upper)
        assert escape > band.placement["opening"]  # caged, as guaranteed
    return kept, tried


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_perturbed_outlines_stay_in_the_band(name):
    kept, _ = _check(name, 40)
    assert kept == 40


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SHAPES))
def test_perturbed_outlines_stay_in_the_band_thousand(name):
    kept, tried = _check(name, 1000)
    assert kept == 1000


def _grasps(poly, count: int):
    tree = build_merge_tree(poly)
    caging = [g for g in tree.immobilizing_grasps() if g["escape_opening"] is not None]
    caging.sort(key=lambda g: -(g["escape_opening"] - g["opening"]))
    return caging[:count]


@pytest.mark.parametrize("name", sorted(SHAPES) + ["wrench"])
def test_the_guarantee_is_monotone_in_eps_and_the_bisection_finds_its_end(name):
    """The lemma of `solver.plan.band` checked against a dense scan of eps, not assumed.

    For each of the widest-margin grasps whose lemma conditions hold (`monotone_for`), the band is
    computed at 32 evenly spaced eps in (0, margin]: the eps where it is guaranteed must form a
    prefix (a down-set), and the bisection's answer must sit at the prefix's end to within its step.
    """
    from solver.plan.band import largest_eps_survived, monotone_up_to
    from solver.readers2d import read_polygon
    from tests.datafiles import WRENCH

    poly = read_polygon(str(WRENCH))[0] if name == "wrench" else from_vertices(SHAPES[name])[0]
    checked = 0
    for grasp in _grasps(poly, 3):
        hi = grasp["escape_opening"] - grasp["opening"]
        top = monotone_up_to(poly, grasp, hi)
        if top == 0:
            continue
        checked += 1
        grid = top * np.arange(1, 33) / 32
        held = [band_for_grasp(poly, grasp, e, upper=False).guaranteed for e in grid]
        ends = held.index(False) if False in held else len(held)
        assert held == [True] * ends + [False] * (len(held) - ends), (name, held)
        eps, monotone = largest_eps_survived(poly, grasp, hi)
        assert eps == 0 or band_for_grasp(poly, grasp, eps, upper=False).guaranteed
        if monotone:
            # Every scanned eps below the answer holds, every one a step above it fails.
            assert all(h for e, h in zip(grid, held) if e <= eps)
            assert not any(h for e, h in zip(grid, held) if e >= eps + hi / 64)
    assert checked >= 1, f"no grasp of {name} met the lemma's conditions"
