"""Physical placement regions of each finger for one shape (Figs. 4.3, 4.5, 4.14).

For a shape ``sigma`` and a union ``U``, finger ``c``'s region is the set of
positions it takes over all placements of the hand in ``U``. For a fixed
rotation ``theta`` the placements of a triad are a convex polygon of f1
positions, ``R_p & (R_q - w2) & (R_r - w3)`` (``w`` the hand's finger offsets);
each finger's region is the union over rotations of that polygon shifted by
the finger's offset. Rotations are sampled (``samples`` of them), so the
regions are inner approximations that converge as ``samples`` grows. When
``sigma`` lies in ``H`` every such placement is a robust cage.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely import affinity

from .geometry import ConvexGeometry
from .hand import interior_angles
from .union import RobustUnion

__all__ = ["region_polygons", "placement_regions"]


def region_polygons(geom: ConvexGeometry, radius: float) -> list[shapely.Polygon]:
    """Each region clipped to a square of half-width ``radius`` about the polygon's centre."""
    c = geom.vertices.mean(axis=0)
    box = shapely.box(c[0] - radius, c[1] - radius, c[0] + radius, c[1] + radius)
    out = []
    for i in range(geom.n):
        j = (i + 1) % geom.n
        a, b = geom.vertices[i], geom.vertices[j]
        far = 4.0 * radius
        quad = shapely.Polygon([a, b, b + far * geom.ray_dirs[j], a + far * geom.ray_dirs[i]])
        out.append(quad.intersection(box))
    return out


def placement_regions(union: RobustUnion, sigma: np.ndarray, samples: int = 360) -> list[shapely.Geometry]:
    """Union over placements in ``U`` of each finger's position.

    Parameters
    ----------
    union : RobustUnion
    sigma : (3,) float
        A valid shape.
    samples : int
        Rotations sampled.

    Returns
    -------
    list of 3 shapely geometries
        For f1, f2, f3 (possibly empty).
    """
    s = np.asarray(sigma, dtype=float)
    geom = union.geom
    radius = float(np.max(np.linalg.norm(geom.vertices - geom.vertices.mean(axis=0), axis=1))) + 2.0 * float(s.max())
    regions = region_polygons(geom, radius)
    alpha1 = float(interior_angles(s)[0])
    pieces: list[list[shapely.Geometry]] = [[], [], []]
    for theta in np.linspace(0.0, 2 * np.pi, samples, endpoint=False):
        w = np.array(
            [
                [0.0, 0.0],
                s[2] * np.array([np.cos(theta), np.sin(theta)]),
                s[1] * np.array([np.cos(theta + alpha1), np.sin(theta + alpha1)]),
            ]
        )
        for triad in union.triads:
            p = regions[triad[0]]
            for c in (1, 2):
                p = p.intersection(affinity.translate(regions[triad[c]], -w[c, 0], -w[c, 1]))
                if p.is_empty:
                    break
            if p.is_empty:
                continue
            for c in range(3):
                pieces[c].append(affinity.translate(p, w[c, 0], w[c, 1]))
    return [shapely.unary_union(pc) if pc else shapely.Polygon() for pc in pieces]
