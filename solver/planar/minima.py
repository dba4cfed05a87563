"""Local minima of ``d`` over the whole contact space, and the immobilizing grasps.

A node is a local minimum exactly when it is the minimum (ties included) of
every rectangle it lies on (``d`` is convex on each rectangle). An
immobilizing grasp is a local minimum where neither finger can move toward
the other; the other local minima are the starts of tunnel edges.
"""

from __future__ import annotations

import numpy as np

from .contact import ContactSpace
from .fields import DistanceField
from .graph import free_fingers

__all__ = ["local_minima", "split_minima"]


def local_minima(field: DistanceField, eps: float) -> np.ndarray:
    """Node ids of all local minima of ``d`` with ``d > eps``.

    Parameters
    ----------
    field : DistanceField
    eps : float
        Length tolerance.

    Returns
    -------
    (m,) int64
        Sorted node ids.
    """
    n = field.n
    r = field.rect
    r_up = np.roll(r, 1, axis=0)  # rectangle (i - 1, j)
    r_left = np.roll(r, 1, axis=1)  # rectangle (i, j - 1)
    r_diag = np.roll(r_up, 1, axis=1)  # rectangle (i - 1, j - 1)
    vv_min = (field.vv <= np.minimum(np.minimum(r, r_up), np.minimum(r_left, r_diag)) + eps) & (field.vv > eps)
    ve_min = np.isfinite(field.ve) & (field.ve <= np.minimum(r, r_up) + eps) & (field.ve > eps)
    ev = field.ve.T
    ev_min = np.isfinite(ev) & (ev <= np.minimum(r, r_left) + eps) & (ev > eps)
    ids = [np.flatnonzero(m.ravel()) + kind * n * n for kind, m in enumerate((vv_min, ve_min, ev_min))]
    return np.concatenate(ids).astype(np.int64)


def split_minima(space: ContactSpace, minima: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Separate immobilizing grasps from non-feasible local minima.

    Returns
    -------
    immobilizing : (k,) int64
    non_feasible : (m - k,) int64
    """
    free = np.array([any(free_fingers(space, int(v))) for v in minima], dtype=bool)
    return minima[~free], minima[free]
