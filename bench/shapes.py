"""Random star-shaped polygons with concavities, for benchmarks."""

from __future__ import annotations

import numpy as np

__all__ = ["star_polygon"]


def star_polygon(n: int, seed: int = 0, depth: float = 0.45, lobes: int = 7) -> np.ndarray:
    """A random star-shaped polygon with deep concavities.

    Parameters
    ----------
    n : int
        Number of vertices.
    seed : int
    depth : float
        Relative depth of the lobes (0 gives a circle).
    lobes : int
        Number of large lobes (concavities between them).

    Returns
    -------
    (n, 2) float
        Counter-clockwise vertices.
    """
    rng = np.random.default_rng(seed)
    theta = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    phase = rng.uniform(0.0, 2.0 * np.pi)
    radius = 1.0 + depth * np.sin(lobes * theta + phase) + 0.08 * rng.standard_normal(n)
    radius = np.clip(radius, 0.2, None)
    return np.column_stack([radius * np.cos(theta), radius * np.sin(theta)])
