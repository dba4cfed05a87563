"""H is found wherever the exact test finds caging shapes, or the result says it may be incomplete (issue 16, item 2).

The independent evidence is the exact per-shape test itself, applied to random
shapes the sampler never saw (other seeds than its own checks).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from solver.polygon import normalize_polygon
from service.kinds_robust3 import solve_json as solve
from solver.robust3.geometry import convex_geometry
from solver.robust3.search import spanning_triads
from solver.robust3.shape_space import ShapeGrid, sample_h
from solver.robust3.union import CAGING, RobustUnion

from .polygons import HEXAGON, NONAGON, TRIANGLE, TWO_TRIADS, random_convex

FORTY = [[2 * np.cos(2 * np.pi * k / 40), 2 * np.sin(2 * np.pi * k / 40)] for k in range(40)]
HAND = [3.4001, 3.5530, 3.4001]


def _union(polygon, triads) -> RobustUnion:
    return RobustUnion(convex_geometry(normalize_polygon(np.asarray(polygon, dtype=float).tolist())[0]), list(triads))


def _unseen(union: RobustUnion, grid: ShapeGrid, shapes: np.ndarray) -> tuple[int, int]:
    """(caging shapes inside the grid, those with no caging sample within one cell), from the definitions."""
    ax = grid.axes
    shapes = shapes[((shapes >= ax[:, 0]) & (shapes <= ax[:, -1])).all(axis=1)]
    cage = shapes[union.classify(shapes).verdict == CAGING]
    step = ax[:, 1] - ax[:, 0]
    idx = np.clip(np.floor((cage - ax[:, 0]) / step).astype(int), 0, ax.shape[1] - 2)
    near = ndimage.binary_dilation(grid.inside, structure=np.ones((3, 3, 3), dtype=bool))
    seen = np.zeros(len(cage), dtype=bool)
    for corner in np.ndindex(2, 2, 2):
        k = idx + np.array(corner)
        seen |= near[k[:, 0], k[:, 1], k[:, 2]]
    return len(cage), int((~seen).sum())


@pytest.mark.parametrize("resolution", [16, 32])
def test_issue_instance_the_thin_h_of_the_40_gon_is_found(resolution: int) -> None:
    """Regular 40-gon, triad (0, 13, 26): H is a sheet ~0.01 thick; it was reported empty at 16, 32 and 64."""
    out = solve({"polygon": FORTY, "triads": [[0, 13, 26]], "shapes": [HAND], "grid": {"resolution": resolution}})
    assert out["queries"][0]["verdict"] == "caging"
    h = out["h"]
    assert h["samples_inside"] > 0 and h["ball"]["centre"] is not None
    lo, hi = np.array(h["bounds"]).T
    assert (lo <= HAND).all() and (np.array(HAND) <= hi).all()
    # Without the request's shape as a seed the contact-triangle seeds still find it.
    bare = solve({"polygon": FORTY, "triads": [[0, 13, 26]], "grid": {"resolution": resolution}})
    assert bare["h"]["samples_inside"] > 0


def test_issue_instance_caging_shapes_near_the_hand_are_found_or_flagged() -> None:
    union = _union(FORTY, [(0, 13, 26)])
    grid = sample_h(union, 16)
    rng = np.random.default_rng(2026)
    shapes = np.array(HAND) * (1 + rng.uniform(-0.03, 0.03, size=(4000, 3)))
    caging, unseen = _unseen(union, grid, shapes)
    assert caging > 0
    assert unseen == 0 or grid.coverage.missed > 0


def _instances() -> list:
    rng = np.random.default_rng(3)
    out = [(TRIANGLE, [(0, 1, 2)]), (HEXAGON, TWO_TRIADS), (NONAGON, [(0, 3, 6), (1, 3, 6)]), (FORTY, [(0, 13, 26)])]
    while len(out) < 14:
        p = random_convex(rng, int(rng.integers(5, 12)))
        st = spanning_triads(convex_geometry(normalize_polygon(p.tolist())[0]))
        if st:
            out.append((p, [st[int(rng.integers(len(st)))]]))
    return out


@pytest.mark.parametrize("k", range(14))
def test_caging_shapes_near_the_sampled_h_are_found_or_flagged(k: int) -> None:
    """Property: every shape the exact test calls caging within two cells of the sampled H lies within one cell
    of a caging sample, unless the result says H may be incomplete; and H is not reported empty while shapes
    spread over the grid's range cage, unless flagged."""
    polygon, triads = _instances()[k]
    union = _union(polygon, triads)
    grid = sample_h(union, 16)
    flagged = grid.coverage.missed > 0
    rng = np.random.default_rng(100 + k)
    ax = grid.axes
    step = ax[:, 1] - ax[:, 0]
    spread = rng.uniform(ax[:, 0], ax[:, -1], size=(20000, 3))
    caging, _ = _unseen(union, grid, spread)
    if caging:
        assert grid.inside.any() or flagged
    samples = np.array([grid.shape_at(i) for i in np.argwhere(grid.inside)]).reshape(-1, 3)
    if samples.shape[0]:
        near = samples[rng.integers(samples.shape[0], size=20000)] + rng.uniform(-2, 2, size=(20000, 3)) * step
        _, unseen = _unseen(union, grid, near)
        assert unseen == 0 or flagged, (unseen, grid.coverage)
