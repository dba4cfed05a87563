"""Disc fingers from a cached refinement state, one per (polygon, radius) (docs/fingers.md, disc fingers).

:func:`solver.planar.discs.cage_discs` brackets CB (B grown by r) between P_in and P_out afresh
for every placement, with the centres' directions among the angles. Here the angles are
independent of the placement: per vertex circle a uniform grid of ``steps[i]`` angles plus the
normals of the edges at the vertex. Any such angle set gives P_in inside CB inside P_out (the
straight parts of CB are on both boundaries), so one state, its two approximations and their
merge trees serve every placement whose centres are free for P_out, and

    B_in(P) <= B_CB(P) <= B_out(P)

holds as in the search. A query is then per side one cast and squeeze (the fingers-anywhere
reduction, :func:`solver.planar.discs.reduce_to_grasp`) and one tree walk with the band escape
(:meth:`MergeTree.band_escape`). When the interval is wider than the tolerance the circles
carrying the escape saddle are refined (the search's rule, :func:`~solver.planar.discs.hot_circles`),
both trees are rebuilt, and the refined state is returned for the caller to store.

Refinement only doubles ``steps``, so the grids nest: P_in grows and P_out shrinks, a placement's
interval never widens, and a coarser state is never wrong, only less narrow (two workers storing
different states race harmlessly).

A centre strictly inside P_out (a disc touching a vertex of B, its centre on an arc, inside a
tangent corner) has no place in this state: :func:`cage_discs_cached` answers that placement by
the search, which puts the centre's direction among the angles (``stats.method`` says which).
Trees are built for approximations of at most :data:`MAX_TREE_VERTICES` vertices; a refinement
beyond that finishes the query with the search on the finer approximations, and the state
returned is the last one with trees.

Examples
--------
>>> from solver.polygon import normalize_polygon
>>> u = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
>>> poly, _ = normalize_polygon(u)
>>> trees = DiscTrees.build(poly, 0.1)
>>> res, trees = cage_discs_cached(trees, (1.5, 1.15), (1.5, -0.1))
>>> res.caged, round(res.escape_opening, 4), res.stats["method"]
(True, 1.6556, 'merge_tree')
>>> again, same = cage_discs_cached(trees, (1.5, 1.15), (1.5, -0.1))
>>> same is trees, again.stats["rounds"], again.escape_opening == res.escape_opening
(True, 1, True)
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from ..errors import GeometryError
from ..polygon import Polygon, normalize_polygon
from ..progress import report
from .discs import (
    DEFAULT_STEPS,
    MAX_STEPS,
    DiscResult,
    Side,
    bracket,
    cage_discs,
    check_placement,
    disc_result,
    grown_pair,
    hot_circles,
    reduce_to_grasp,
    refuse_in_hole,
    search_side,
)
from .graph import CagingGraph2D
from .mergetree import MergeTree, build_merge_tree

__all__ = ["MAX_TREE_VERTICES", "Approximations", "DiscTrees", "TreesTooLarge", "cage_discs_cached"]

MAX_TREE_VERTICES = 4000
"""Largest approximation (normalised vertices) given merge trees: a tree stores 12 n^2 bytes
(rectangle labels and minima), so two trees at this size make a cache entry of about 380 MB, and
a compiled build there peaks at about 0.6 GB (measured 0.56 GB, 3.7 s); finer approximations are
searched instead."""

_SIDES = ("inner", "outer")


class TreesTooLarge(ValueError):
    """An approximation has more than :data:`MAX_TREE_VERTICES` vertices."""


@dataclass
class Approximations:
    """P_in and P_out of B grown by r for placement-independent angle steps (no trees).

    Attributes
    ----------
    steps : (n,) int
        Uniform angles per full circle at each vertex (the edge normals are always added).
    inner, outer : Polygon
        P_in's and P_out's outer rings, normalised.
    holes : list of (k, 2) float
        P_out's holes (cavities the growing closed off; a centre there is refused).
    ring_sizes : (2,) int
        Vertices of both outer rings as the union gave them (what the search reports; the
        normalised polygons drop the collinear ones).
    """

    steps: np.ndarray
    inner: Polygon
    outer: Polygon
    holes: list[np.ndarray]
    ring_sizes: np.ndarray

    @classmethod
    def build(cls, poly: Polygon, radius: float, steps: int | np.ndarray) -> Approximations:
        """The approximations with ``steps`` uniform angles per circle (an int for all, or (n,) int)."""
        k = np.broadcast_to(np.asarray(steps, dtype=np.int64), (poly.n,)).copy()
        inner, outer = grown_pair(poly, float(radius), k, [[] for _ in range(poly.n)])
        rings = [np.asarray(inner.exterior.coords), np.asarray(outer.exterior.coords)]
        sizes = np.array([len(ring) - 1 for ring in rings], dtype=np.int64)
        holes = [np.asarray(h.coords) for h in outer.interiors]
        p_in, p_out = (normalize_polygon(ring)[0] for ring in rings)
        return cls(k, p_in, p_out, holes, sizes)

    def finer(self, poly: Polygon, radius: float, vertices: Iterable[int]) -> Approximations:
        """The approximations with the angle step halved on the circles at ``vertices`` (down to 2 pi / MAX_STEPS)."""
        k = self.steps.copy()
        idx = np.fromiter(vertices, dtype=np.int64)
        k[idx] = np.minimum(2 * k[idx], MAX_STEPS)
        return Approximations.build(poly, radius, k)

    def outer_shape(self) -> shapely.Polygon:
        """P_out with its holes."""
        return shapely.Polygon(self.outer.vertices, self.holes)

    def is_free(self, centre: np.ndarray) -> bool:
        """The centre is outside P_out's interior (on its boundary counts as outside)."""
        p = self.outer
        _, dist, _ = p.project(np.asarray(centre, float)[None, :])
        return not (dist[0] > p.eps and bool(shapely.contains_xy(p.shape, centre[0], centre[1])))


@dataclass
class DiscTrees:
    """The refinement state of one polygon and one radius: its approximations and their merge trees.

    Build with :meth:`build`, refine with :meth:`refined`, store with :meth:`to_arrays` and
    :meth:`from_arrays` (plain arrays, for npz caches).

    Attributes
    ----------
    poly : Polygon
        B.
    radius : float
        r.
    approx : Approximations
    inner, outer : MergeTree
        The merge trees of ``approx.inner`` and ``approx.outer``.
    build_s : float
        Seconds the approximations and trees took to build (0 for a state loaded from arrays).
    """

    poly: Polygon
    radius: float
    approx: Approximations
    inner: MergeTree
    outer: MergeTree
    build_s: float = 0.0

    @classmethod
    def build(cls, poly: Polygon, radius: float, steps: int | np.ndarray = DEFAULT_STEPS) -> DiscTrees:
        """The state with ``steps`` uniform angles per circle (an int for all, or (n,) int).

        Parameters
        ----------
        poly : Polygon
            B (normalised).
        radius : float
            r > 0 (checked by the queries, not here).
        steps : int or (n,) int

        Returns
        -------
        DiscTrees

        Raises
        ------
        TreesTooLarge
            An approximation has more than :data:`MAX_TREE_VERTICES` vertices.
        """
        t0 = time.perf_counter()
        return cls.with_trees(poly, radius, Approximations.build(poly, radius, steps), t0)

    @classmethod
    def with_trees(cls, poly: Polygon, radius: float, approx: Approximations, t0: float | None = None) -> DiscTrees:
        """The state of given approximations: their merge trees built (``t0``: when the build began).

        Raises
        ------
        TreesTooLarge
            An approximation has more than :data:`MAX_TREE_VERTICES` vertices.
        """
        t0 = time.perf_counter() if t0 is None else t0
        size = max(approx.inner.n, approx.outer.n)
        if size > MAX_TREE_VERTICES:
            raise TreesTooLarge(f"an approximation has {size} vertices, above {MAX_TREE_VERTICES}")
        inner, outer = build_merge_tree(approx.inner), build_merge_tree(approx.outer)
        return cls(poly, float(radius), approx, inner, outer, time.perf_counter() - t0)

    def refined(self, vertices: Iterable[int]) -> DiscTrees:
        """A finer state: the angle step halved on the circles at ``vertices`` (see :meth:`Approximations.finer`)."""
        t0 = time.perf_counter()
        return DiscTrees.with_trees(self.poly, self.radius, self.approx.finer(self.poly, self.radius, vertices), t0)

    # -- storage ---------------------------------------------------------
    def to_arrays(self) -> dict[str, np.ndarray]:
        """Plain arrays for an npz cache entry (no pickle needed)."""
        a = self.approx
        sizes = [len(h) for h in a.holes]
        out = {
            "vertices": self.poly.vertices,
            "radius": np.array(self.radius),
            "steps": a.steps,
            "ring_sizes": a.ring_sizes,
            "holes": np.concatenate(a.holes) if a.holes else np.zeros((0, 2)),
            "hole_offsets": np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64),
        }
        for side in _SIDES:
            tree: MergeTree = getattr(self, side)
            out.update({f"{side}_{k}": v for k, v in tree.to_arrays().items()})
        return out

    @classmethod
    def from_arrays(cls, poly: Polygon, radius: float, arrays: Mapping[str, np.ndarray]) -> DiscTrees:
        """Rebuild from :meth:`to_arrays` output; the polygon and the radius must be the same.

        Raises
        ------
        ValueError
            The arrays belong to another polygon or radius; KeyError when one is missing.
        """
        if arrays["vertices"].shape != poly.vertices.shape or not np.array_equal(arrays["vertices"], poly.vertices):
            raise ValueError("cached disc trees belong to another polygon")
        if float(arrays["radius"]) != float(radius):
            raise ValueError("cached disc trees belong to another radius")
        steps = np.asarray(arrays["steps"], dtype=np.int64)
        if steps.shape != (poly.n,):
            raise ValueError("cached disc trees have the wrong number of circles")
        flat = np.asarray(arrays["holes"])
        holes = [flat[i:j] for i, j in itertools.pairwise(np.asarray(arrays["hole_offsets"]).tolist())]
        trees = []
        for side in _SIDES:
            prefix = f"{side}_"
            sub = {k[len(prefix) :]: v for k, v in arrays.items() if k.startswith(prefix)}
            # The stored vertices are the normalised polygon the tree was built on (normalising
            # again would cost more than the rest of the load on large approximations).
            trees.append(MergeTree.from_arrays(Polygon(np.asarray(sub["vertices"])), sub))
        sizes = np.asarray(arrays["ring_sizes"], dtype=np.int64)
        approx = Approximations(steps, trees[0].poly, trees[1].poly, holes, sizes)
        return cls(poly, float(radius), approx, trees[0], trees[1])


def tree_side(tree: MergeTree, c1: np.ndarray, c2: np.ndarray, band: float) -> Side:
    """B(P) with band escape for point fingers outside one approximation, read from its merge tree."""
    side, node, _ = reduce_to_grasp(tree.poly, c1, c2, band, lambda: CagingGraph2D(tree.space, tree.table))
    if node is None:
        return side
    esc, saddle = tree.band_escape(node, band + tree.poly.eps)
    if esc is None:
        raise GeometryError("no_escape", "the merge tree has no escape around the grown object")
    side.bottleneck = max(side.bottleneck, float(esc))
    side.saddle = saddle
    return side


def cage_discs_cached(
    trees: DiscTrees,
    c1: Sequence[float],
    c2: Sequence[float],
    *,
    tolerance: float | None = None,
    max_rounds: int = 12,
) -> tuple[DiscResult, DiscTrees]:
    """:func:`~solver.planar.discs.cage_discs` answered from a refinement state; the state it ends with.

    Parameters
    ----------
    trees : DiscTrees
        The state of the polygon and radius (see :meth:`DiscTrees.build`).
    c1, c2 : (2,) float
        Disc centres, at distance at least r from B and at least 2 r apart.
    tolerance : float, optional
        Target interval width (object units); default 1e-6 of B's diameter.
    max_rounds : int
        Rounds at most: the first reads the given state, each further one refines it.

    Returns
    -------
    result : DiscResult
        ``stats.method`` is ``merge_tree``; ``search`` when a centre is inside P_out (the
        whole query is then :func:`~solver.planar.discs.cage_discs`) or when the refinement
        outgrew :data:`MAX_TREE_VERTICES` (the last rounds searched the finer approximations).
    trees : DiscTrees
        The given state if it sufficed, else the finest refined one with trees (to store in
        place of the given).

    Raises
    ------
    GraspError
        ``bad_radius``, ``finger_inside_object``, ``discs_overlap``, ``finger_in_hole``.
    """
    t0 = time.perf_counter()
    poly = trees.poly
    r, a, b = check_placement(poly, trees.radius, c1, c2)
    tol = float(tolerance) if tolerance is not None else 1e-6 * poly.scale
    band = 2.0 * r
    approx = trees.approx
    refuse_in_hole(approx.outer_shape(), (a, b))
    if not (approx.is_free(a) and approx.is_free(b)):
        res = cage_discs(poly, r, c1, c2, tolerance=tol, max_rounds=max_rounds)
        res.notes.insert(
            0,
            "a disc centre is inside a tangent corner of the cached outer approximation (the disc touches a "
            "vertex of the object): answered by the search",
        )
        return res, trees
    notes: list[str] = []
    rounds, built_s = 0, 0.0
    previous = math.inf
    latest = trees  # the finest state with trees, returned for the caller to store
    current: DiscTrees | None = trees
    while True:
        rounds += 1
        if current is not None:
            lo_side, hi_side = (tree_side(t, a, b, band) for t in (current.inner, current.outer))
        else:
            lo_side, hi_side = (search_side(p, a, b, band) for p in (approx.inner, approx.outer))
        lo, hi = bracket(poly, lo_side, hi_side)
        if hi - lo <= tol or rounds >= max_rounds:
            break
        hot = hot_circles(poly, r, (lo_side, hi_side), hi - lo, previous)
        previous = hi - lo
        grow = [i for i in hot if approx.steps[i] < MAX_STEPS]
        if not grow:
            notes.append("the finest angle step is reached on the limiting arcs")
            break
        t_build = time.perf_counter()
        report(phase="refining disc_trees")
        approx = approx.finer(poly, r, grow)
        refuse_in_hole(approx.outer_shape(), (a, b))
        if current is not None:
            try:
                current = latest = DiscTrees.with_trees(poly, r, approx, t_build)
            except TreesTooLarge:
                current = None
                notes.append(
                    f"the refined approximations have more than {MAX_TREE_VERTICES} vertices: "
                    "the last rounds ran the search"
                )
        built_s += time.perf_counter() - t_build
    stats = {
        "rounds": rounds,
        "vertices_inner": int(approx.ring_sizes[0]),
        "vertices_outer": int(approx.ring_sizes[1]),
        "max_steps_per_circle": int(approx.steps.max()),
        "elapsed_s": time.perf_counter() - t0,
        "method": "merge_tree" if current is not None else "search",
        "tree_build_s": built_s,
    }
    return disc_result(poly, r, a, b, lo, hi, hi_side, tol, notes, stats), latest
