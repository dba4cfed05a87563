"""Classify nodes of contact space as minima, saddles or maxima of ``d``.

Around a node, ``d`` is linear to first order in each quadrant of directions
(each rectangle the node lies on), so the set of directions in which ``d``
decreases is determined by its sign on the four axis rays — finger 1 forward
or back, finger 2 forward or back. A finger at the foot of a perpendicular
has zero first-order change along its edge and rises at second order, so its
rays never decrease. The number of separate runs of decreasing rays around
the circle gives the type: none, a minimum; one, a regular point; two or
more, a saddle; all four, a maximum. Minima are taken from the exact
rectangle test of :mod:`.minima` so both agree with ties.
"""

from __future__ import annotations

import numpy as np

from ..polygon import Polygon
from .contact import EV, VE, ContactSpace, finger_directions
from .predicates import in_normal_cone

__all__ = ["ray_slopes", "classify_nodes", "feasibility"]


def ray_slopes(
    poly: Polygon, kind: np.ndarray, i: np.ndarray, j: np.ndarray, p1: np.ndarray, p2: np.ndarray
) -> np.ndarray:
    """First-order change of ``d`` along the four axis rays of each node.

    Parameters
    ----------
    kind, i, j : (m,) int
        Node kinds and indices.
    p1, p2 : (m, 2) float
        Finger positions.

    Returns
    -------
    (m, 4) float
        Slopes along finger 1 forward, finger 2 forward, finger 1 back,
        finger 2 back (counter-clockwise order of the rays); ``+inf`` where
        the finger sits at a foot.
    """
    w = p1 - p2
    w /= np.linalg.norm(w, axis=1)[:, None]
    t = poly.tangents
    n = poly.n
    out = np.empty((kind.size, 4))
    out[:, 0] = np.einsum("ij,ij->i", w, t[i])
    out[:, 2] = -np.einsum("ij,ij->i", w, t[(i - 1) % n])
    out[:, 1] = -np.einsum("ij,ij->i", w, t[j])
    out[:, 3] = np.einsum("ij,ij->i", w, t[(j - 1) % n])
    out[kind == EV, 0] = np.inf
    out[kind == EV, 2] = np.inf
    out[kind == VE, 1] = np.inf
    out[kind == VE, 3] = np.inf
    return out


def classify_nodes(poly: Polygon, slopes: np.ndarray) -> np.ndarray:
    """``"maximum"``, ``"saddle"`` or ``"regular"`` from the ray slopes (minima decided elsewhere).

    Parameters
    ----------
    slopes : (m, 4) float

    Returns
    -------
    (m,) str
    """
    lower = slopes < -poly.tol.angle
    runs = (lower & ~np.roll(lower, 1, axis=1)).sum(axis=1)
    out = np.full(slopes.shape[0], "regular", dtype=object)
    out[runs >= 2] = "saddle"
    out[lower.all(axis=1)] = "maximum"
    return out


def feasibility(space: ContactSpace, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Do the contact normals oppose (feasible), and does each finger push toward the other (squeezing)?

    Parameters
    ----------
    nodes : (m,) int

    Returns
    -------
    feasible, squeezing : (m,) bool
    """
    v1, i, v2, j, u, apart = finger_directions(space, nodes)
    poly = space.polygon
    squeezing = in_normal_cone(poly, v1, i, u) & in_normal_cone(poly, v2, j, -u)
    stretching = in_normal_cone(poly, v1, i, -u) & in_normal_cone(poly, v2, j, u)
    return (squeezing | stretching) & apart, squeezing & apart
