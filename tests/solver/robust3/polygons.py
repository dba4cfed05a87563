"""Test polygons for robust three-finger caging.

The thesis gives its example polygons only as figures, so the examples are
rebuilt from what the text fixes: a polygon with a triad ``T_{2,3,5}`` whose
normals span the plane and a neighbour ``T_{2,3,6}`` (Figs. 4.3-4.6), and one
with eight triads ``R_1|R_2 x R_4|R_5 x R_7|R_8`` (Figs. 4.14-4.15). Regions
here are 0-based, so those are ``(1, 2, 4)``, ``(1, 2, 5)`` and
``{0,1} x {3,4} x {6,7}``.
"""

from __future__ import annotations

import itertools

import numpy as np
import shapely


def from_normals(degrees, support):
    """Convex polygon with edge ``i`` on the line ``n_i . x = support[i]``."""
    a = np.radians(np.asarray(degrees, dtype=float))
    N = np.column_stack([np.cos(a), np.sin(a)])
    h = np.asarray(support, dtype=float)
    out = []
    for i in range(len(a)):
        j = (i - 1) % len(a)
        out.append(np.linalg.solve(np.array([N[j], N[i]]), np.array([h[j], h[i]])))
    return np.array(out)


TRIANGLE = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0]])
HEXAGON = from_normals([-150, -90, 20, 70, 150, 180], [1.0, 1.1, 1.0, 1.2, 0.9, 1.0])
NONAGON = from_normals([-100, -70, -20, 20, 50, 95, 140, 170, 220], [1.0, 1.05, 1.2, 1.0, 1.1, 1.25, 1.0, 1.05, 1.3])

ONE_TRIAD = [(1, 2, 4)]
TWO_TRIADS = [(1, 2, 4), (1, 2, 5)]
EIGHT_TRIADS = [t for t in itertools.product((0, 1), (3, 4), (6, 7))]


def random_convex(rng: np.random.Generator, n: int) -> np.ndarray:
    """A random convex polygon with about ``n`` vertices and thick walls."""
    while True:
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = rng.uniform(0.7, 1.3, n)
        pts = np.column_stack([r * np.cos(ang), r * np.sin(ang)])
        hull = np.asarray(shapely.MultiPoint(pts).convex_hull.exterior.coords)[:-1]
        if len(hull) >= 3:
            return hull
