"""The distance function on the whole contact space, vectorised.

Arrays here are indexed by vertex and edge numbers of the polygon and cover
every node of the caging graph at once; they feed the merge tree and the
full listings (immobilizing grasps, critical points).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..polygon import Polygon

__all__ = ["DistanceField", "distance_field"]


@dataclass
class DistanceField:
    """``d`` at every node, on every rectangle side and rectangle.

    Attributes
    ----------
    vv : (n, n) float
        ``d`` at VV(i, j).
    ve : (n, n) float
        ``d`` at VE(i, j) (vertex i, foot on edge j); ``inf`` where the foot
        is not strictly inside the edge. EV(i, j) is ``ve[j, i]``.
    side1 : (n, n) float
        Minimum of ``d`` with finger 1 at vertex k and finger 2 on edge b
        (the side shared by rectangles ``(k - 1, b)`` and ``(k, b)``).
    side1_arg : (n, n) int8
        Which node attains it: 0 VV(k, b), 1 VV(k, b + 1), 2 VE(k, b).
    side2 : (n, n) float
        Minimum of ``d`` with finger 1 on edge a and finger 2 at vertex k
        (shared by rectangles ``(a, k - 1)`` and ``(a, k)``).
    side2_arg : (n, n) int8
        0 VV(a, k), 1 VV(a + 1, k), 2 EV(a, k).
    rect : (n, n) float
        Minimum of ``d`` over rectangle ``(a, b)``.
    rect_arg : (n, n) int8
        Which side attains it: 0 side1[a, b], 1 side1[a+1, b], 2 side2[a, b], 3 side2[a, b+1].
    """

    vv: np.ndarray
    ve: np.ndarray
    side1: np.ndarray
    side1_arg: np.ndarray
    side2: np.ndarray
    side2_arg: np.ndarray
    rect: np.ndarray
    rect_arg: np.ndarray

    @property
    def n(self) -> int:
        return self.vv.shape[0]

    def side1_node(self, k: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Node ids attaining ``side1[k, b]``."""
        n = self.n
        code = self.side1_arg[k, b]
        return np.select(
            [code == 0, code == 1],
            [k * n + b, k * n + (b + 1) % n],
            n * n + k * n + b,
        )

    def side2_node(self, a: np.ndarray, k: np.ndarray) -> np.ndarray:
        """Node ids attaining ``side2[a, k]``."""
        n = self.n
        code = self.side2_arg[a, k]
        return np.select(
            [code == 0, code == 1],
            [a * n + k, ((a + 1) % n) * n + k],
            2 * n * n + a * n + k,
        )

    def rect_node(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Node ids attaining ``rect[a, b]``."""
        n = self.n
        code = self.rect_arg[a, b]
        a1, b1 = (a + 1) % n, (b + 1) % n
        return np.select(
            [code == 0, code == 1, code == 2],
            [self.side1_node(a, b), self.side1_node(a1, b), self.side2_node(a, b)],
            self.side2_node(a, b1),
        )


def distance_field(poly: Polygon) -> DistanceField:
    """Evaluate ``d`` on every node, side and rectangle of contact space.

    Parameters
    ----------
    poly : Polygon

    Returns
    -------
    DistanceField

    Notes
    -----
    Memory is about 60 bytes per vertex pair (1.5 GB at n = 5000).
    """
    v, t, length, eps = poly.vertices, poly.tangents, poly.edge_lengths, poly.eps
    dx = v[:, None, 0] - v[None, :, 0]
    dy = v[:, None, 1] - v[None, :, 1]
    vv = np.hypot(dx, dy)
    # Foot of vertex i on edge j: position along the edge and perpendicular distance.
    along = dx * t[None, :, 0] + dy * t[None, :, 1]
    ve = np.abs(dx * t[None, :, 1] - dy * t[None, :, 0])
    inside = (along > eps) & (along < length[None, :] - eps)
    del dx, dy, along
    ve[~inside] = np.inf
    del inside

    vv_next_col = np.roll(vv, -1, axis=1)
    stack = np.stack([vv, vv_next_col, ve])
    side1_arg = np.argmin(stack, axis=0).astype(np.int8)
    side1 = np.min(stack, axis=0)
    del stack, vv_next_col
    vv_next_row = np.roll(vv, -1, axis=0)
    stack = np.stack([vv, vv_next_row, ve.T])
    side2_arg = np.argmin(stack, axis=0).astype(np.int8)
    side2 = np.min(stack, axis=0)
    del stack, vv_next_row

    stack = np.stack([side1, np.roll(side1, -1, axis=0), side2, np.roll(side2, -1, axis=1)])
    rect_arg = np.argmin(stack, axis=0).astype(np.int8)
    rect = np.min(stack, axis=0)
    del stack
    return DistanceField(vv, ve, side1, side1_arg, side2, side2_arg, rect, rect_arg)
