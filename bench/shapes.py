"""Random star-shaped polygons with concavities, for benchmarks."""

from __future__ import annotations

import numpy as np

__all__ = ["star_polygon"]


def star_polygon(n: int, seed: int = 0, depth: float = 0.4, lobes: int = 7, roughness: float = 0.25) -> np.ndarray:
    """A random star-shaped polygon with deep concavities between lobes.

    Parameters
    ----------
    n : int
        Number of vertices.
    seed : int
    depth : float
        Relative depth of the lobes (0 gives a circle).
    lobes : int
        Number of large lobes (a concavity between each two).
    roughness : float
        Radial noise in units of the mean vertex spacing (scanner-like
        roughness that does not grow with n).

    Returns
    -------
    (n, 2) float
        Counter-clockwise vertices.
    """
    rng = np.random.default_rng(seed)
    theta = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    ph = rng.uniform(0.0, 2.0 * np.pi, 2)
    radius = (1.0 + depth * np.sin(lobes * theta + ph[0]) + 0.3 * depth * np.sin(2 * lobes * theta + ph[1])
              + roughness * (2.0 * np.pi / n) * rng.standard_normal(n))
    return np.column_stack([radius * np.cos(theta), radius * np.sin(theta)])
