"""Exact spatial pruning of the receding pair scan: whole groups of partners skipped at once.

The pair scan of :mod:`solver.spatial.receding` tests every pair of features
of two kinds. Most pairs fail for a reason that holds for a whole region of
space: the other finger lies beyond one of the planes that bound a
feature's receding cone, or outside the prism over a triangle. This module
groups the features of each kind into small, spatially compact groups
(Morton order of their centres) with bounding boxes, and before the scan
of a group of rows it drops

* every group of columns that each row of the group provably rejects, and
* every column that provably rejects the rows' bounding box.

A pair is dropped only when :func:`solver.spatial.receding.confirm` is
certain to reject it, so the scan's answer is unchanged. The argument,
for one linear constraint ``s . x - c`` of feature ``a`` and a box ``B``
holding the partner ``b`` (inflated by the rounding margin ``margin``):

* *Receding.* Every link direction ``s`` of a vertex ``a`` (with
  ``c = s . x_a``), and both in-face perpendiculars ``s`` of an edge ``a``
  (with ``c = s . b_0``, the same at every point of the edge's line, as
  ``s`` is perpendicular to the edge), satisfy ``s . (p_b - p_a) = s . p_b
  - c`` for the node's contact points. ``confirm`` accepts a pair only if
  both contact points lie in their features (so ``p_b`` lies in ``B``) and
  ``s . (p_b - p_a) <= tol |p_b - p_a|``. If the minimum of ``s . x - c``
  over ``B`` exceeds ``tol * D + margin``, with ``D`` the diagonal of the
  mesh's bounding box plus the margin (no two contact points are farther
  apart), no pair of ``a`` with a feature inside ``B`` can pass.
  A sum of such constraints is one too, at the summed threshold. At a
  convex edge the sum of its two perpendiculars (at a convex vertex, of
  its link directions) points into the body, and says that the partner
  lies in front of the tangent plane there: on a smooth convex surface,
  where each single constraint is nearly tangent and rules out little, the
  sum rules out most of the surface.
* *Prism.* ``confirm`` accepts a vertex-face pair only if the foot of the
  vertex lies inside the triangle: ``inward_s . (x - t_s) > eps`` for each
  side ``s`` (``inward_s`` lies in the face's plane, so the foot and the
  vertex give the same value). If ``inward_s . (x - t_s) < eps - margin``
  over the whole box of a group of vertices, none of them can pass.

The margin (1 % of the length tolerance plus a bound on the rounding of
coordinates of the mesh's magnitude) is far above the rounding of these
few products, and of ``confirm``'s own, so the test errs only toward keeping
a pair. The output is sorted back into the order of the unpruned scan.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["FeatureGroups", "ROW_GROUP", "COL_GROUP", "SUPER", "morton_order", "pruned_pairs"]

ROW_GROUP = 16
"""Rows scanned together: a smaller group keeps fewer partners alive, a larger one costs fewer calls."""

COL_GROUP = 32
"""Partners per bounding box."""

SUPER = 16
"""Partner groups per coarse box, tested first."""


def morton_order(points: np.ndarray) -> np.ndarray:
    """Order of points along a Z-order (Morton) curve of their bounding box.

    Parameters
    ----------
    points : (n, 3) float

    Returns
    -------
    (n,) int
        A permutation; neighbours in it are mostly neighbours in space.
    """
    if len(points) == 0:
        return np.zeros(0, dtype=np.int64)
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    q = np.minimum(((points - lo) / span * 1024.0).astype(np.int64), 1023)
    code = np.zeros(len(points), dtype=np.int64)
    for bit in range(10):
        for axis in range(3):
            code |= ((q[:, axis] >> bit) & 1) << (3 * bit + axis)
    return np.argsort(code, kind="stable")


class FeatureGroups:
    """Features of one kind with the linear constraints that can rule a partner out.

    Parameters
    ----------
    corners : (n, m, 3) float
        The points whose hull is each feature (1 for a vertex, 2 for an
        edge, 3 for a triangle), in the scan's centred coordinates.
    H : (n, k, 3) float
        Constraint directions (zero rows never rule anything out).
    c : (n, k) float
        Offsets: a partner point ``x`` is ruled out by constraint ``j`` when
        ``H[:, j] . x - c[:, j]`` exceeds the threshold.
    weight : (n, k) float
        Threshold multiplier of each constraint: a sum of ``w`` receding
        constraints is itself one, at ``w`` times the threshold.
    count : (n,) int
        Constraints of each feature (the rest of its row is zero padding,
        which never rules anything out).
    prism : bool
        Thresholds ``margin - eps`` (the prism test of a face) instead of
        ``weight * (tol * D + margin)`` (the receding test of a vertex or
        an edge, ``D`` the bounding box's diagonal plus the margin).
    tol, eps, margin : float
        ``TOL.mesh_angle``, the length tolerance and the rounding margin.
    """

    def __init__(
        self,
        corners: np.ndarray,
        H: np.ndarray,
        c: np.ndarray,
        weight: np.ndarray,
        count: np.ndarray,
        prism: bool,
        tol: float,
        eps: float,
        margin: float,
    ):
        self.corners = corners
        self.centre = corners.mean(axis=1)
        self.H, self.c, self.absH, self.weight = H, c, np.abs(H), np.asarray(weight, dtype=float)
        self.count = np.asarray(count, dtype=np.int64)
        if prism:
            self.threshold = np.full(c.shape, margin - eps)
        else:
            # Any two points of the mesh are at most its bounding box's diagonal apart.
            span = corners.reshape(-1, 3).max(axis=0) - corners.reshape(-1, 3).min(axis=0)
            self.threshold = self.weight * (tol * (float(np.linalg.norm(span)) + margin) + margin)
        self.prism, self.tol, self.eps, self.margin = prism, tol, eps, margin
        self.order = morton_order(self.centre)

    def groups(self, subset: np.ndarray, size: int) -> list[np.ndarray]:
        """The features of ``subset`` (local ids) in Morton order, cut into groups of ``size``."""
        keep = np.zeros(len(self.centre), dtype=bool)
        keep[subset] = True
        ordered = self.order[keep[self.order]]
        return [ordered[i : i + size] for i in range(0, len(ordered), size)]

    def boxes(self, groups: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Corners of the groups' bounding boxes, inflated by the margin: low and high, two (g, 3) float."""
        lo = np.array([self.corners[g].reshape(-1, 3).min(axis=0) for g in groups]).reshape(-1, 3)
        hi = np.array([self.corners[g].reshape(-1, 3).max(axis=0) for g in groups]).reshape(-1, 3)
        return lo - self.margin, hi + self.margin

    def rules_out(self, rows: np.ndarray, mid: np.ndarray, half: np.ndarray) -> np.ndarray:
        """Whether feature ``rows[i]`` rules out every partner inside box ``j``: (len(rows), len(mid)) bool.

        Parameters
        ----------
        rows : (r,) int
            Local ids of this kind.
        mid, half : (b, 3) float
            Centres and half-extents of the partners' boxes.
        """
        k = int(self.count[rows].max())
        H, absH, c = self.H[rows, :k], self.absH[rows, :k], self.c[rows, :k]
        r = len(rows)
        low = (H.reshape(-1, 3) @ mid.T - absH.reshape(-1, 3) @ half.T).reshape(r, k, -1) - c[:, :, None]
        return np.any(low > self.threshold[rows, :k, None], axis=1)


def pruned_pairs(
    row_groups: FeatureGroups,
    rows: np.ndarray,
    col_groups: FeatureGroups,
    cols: np.ndarray,
    scan: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
) -> tuple[np.ndarray, np.ndarray]:
    """Candidate pairs of ``scan`` over ``rows x cols`` with provably hopeless pairs skipped.

    Columns are cut into groups of :data:`COL_GROUP` and those into runs of
    :data:`SUPER` groups; each group of :data:`ROW_GROUP` rows tests the
    runs' boxes first and the groups' boxes only inside runs it keeps, then
    every partner left against the rows' box, and scans the rows against the
    partners that are left.

    Parameters
    ----------
    row_groups, col_groups : FeatureGroups
        Of the rows' kind and the columns' kind.
    rows, cols : (r,) int, (c,) int
        Local ids.
    scan : callable
        ``scan(rows, cols) -> (a, b)``: the dense candidate scan of a block
        (both sorted).

    Returns
    -------
    a, b : (m,) int
        What ``scan(rows, cols)`` returns, up to order.
    """
    out_a, out_b = [], []
    col_sets = col_groups.groups(cols, COL_GROUP)
    if not col_sets:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    glo, ghi = col_groups.boxes(col_sets)
    starts = np.arange(0, len(col_sets), SUPER)
    slo, shi = np.minimum.reduceat(glo, starts, axis=0), np.maximum.reduceat(ghi, starts, axis=0)
    members = [np.arange(i, min(i + SUPER, len(col_sets))) for i in starts.tolist()]
    for group in row_groups.groups(rows, ROW_GROUP):
        (lo,), (hi,) = row_groups.boxes([group])
        alive_super = ~np.all(row_groups.rules_out(group, 0.5 * (slo + shi), 0.5 * (shi - slo)), axis=0)
        if not alive_super.any():
            continue
        cand = np.concatenate([members[j] for j in np.flatnonzero(alive_super).tolist()])
        clo, chi = glo[cand], ghi[cand]
        alive = ~np.all(row_groups.rules_out(group, 0.5 * (clo + chi), 0.5 * (chi - clo)), axis=0)
        if not alive.any():
            continue
        partners = np.concatenate([col_sets[j] for j in cand[alive].tolist()])
        partners = partners[~col_groups.rules_out(partners, 0.5 * (lo + hi)[None], 0.5 * (hi - lo)[None])[:, 0]]
        if len(partners) == 0:
            continue
        a, b = scan(np.sort(group), np.sort(partners))
        out_a.append(a)
        out_b.append(b)
    if not out_a:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(out_a).astype(np.int64), np.concatenate(out_b).astype(np.int64)
