"""Polygons and meshes the service tests share."""

from __future__ import annotations

import numpy as np

from tests import datafiles

WAIST = [[0, 0], [4, 0], [4, 1], [3, 1], [3, 2], [4, 2], [4, 3], [0, 3], [0, 2], [1, 2], [1, 1], [0, 1]]
"""An I-beam outline: two fingers at its waist, (1, 1.5) and (3, 1.5), are caged."""

WAIST_GRASP = {"finger1": {"point": [1, 1.5]}, "finger2": {"point": [3, 1.5]}}

WRENCH = str(datafiles.WRENCH)
MESHES = str(datafiles.DATA_3D)
BAD = str(datafiles.DATA_BAD)


def wavy(n: int, seed: float = 0.0) -> list[list[float]]:
    """A star-shaped wavy ring with ``n`` vertices (merge tree cost grows as n^2 log n)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + 0.3 * np.sin(7 * t + seed) + 0.05 * np.cos(31 * t)
    return np.c_[r * np.cos(t), r * np.sin(t)].tolist()


def unique_waist(k: float) -> list[list[float]]:
    """The waist outline scaled by ``k`` (a distinct object per ``k``)."""
    return (np.asarray(WAIST, dtype=float) * k).tolist()
