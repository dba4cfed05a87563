"""Compiled loops of the merge tree's listings (numba; imported only when used).

:func:`walk_many` is :meth:`.mergetree.MergeTree._walk` for many grasps at once: the same
comparisons on the same doubles, so the same punctures (the tests compare the two).
"""

from __future__ import annotations

import numpy as np

from ..jit import njit

__all__ = ["walk_many"]


@njit
def walk_many(
    heads: np.ndarray,
    leaves: np.ndarray,
    d0: np.ndarray,
    eps: float,
    parent: np.ndarray,
    level: np.ndarray,
    left: np.ndarray,
    right: np.ndarray,
    sub_min: np.ndarray,
    escape: np.ndarray,
    saddle: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Punctures and escape opening of every grasp, walking from its leaf to the root.

    Parameters
    ----------
    heads, leaves : (g,) int64
        Grasp nodes and their tree leaves.
    d0 : (g,) float
        Their openings.
    eps : float
    parent, left, right, saddle : (t,) int64
    level, sub_min : (t,) float
    escape : (t,) bool

    Returns
    -------
    start : (g + 1,) int64
        Grasp ``i``'s punctures are rows ``start[i]:start[i + 1]`` of the next three.
    levels : (p,) float
    saddles, subtrees : (p,) int64
    esc : (g,) float
        Escape opening, ``nan`` where the walk reaches the root without escaping.
    """
    g = heads.shape[0]
    start = np.zeros(g + 1, dtype=np.int64)
    cap = max(16, 4 * g)
    levels = np.empty(cap)
    saddles = np.empty(cap, dtype=np.int64)
    subtrees = np.empty(cap, dtype=np.int64)
    esc = np.full(g, np.nan)
    n = 0
    for i in range(g):
        start[i] = n
        cur = leaves[i]
        base = n
        done = False
        for step in range(2 * parent.shape[0] + 1):
            if n + 1 >= cap:
                cap *= 2
                levels = np.concatenate((levels, np.empty(cap - levels.shape[0])))
                saddles = np.concatenate((saddles, np.empty(cap - saddles.shape[0], dtype=np.int64)))
                subtrees = np.concatenate((subtrees, np.empty(cap - subtrees.shape[0], dtype=np.int64)))
            if step == 0:
                # The node's own basin already goes lower: a puncture at its level.
                if sub_min[cur] < d0[i] - eps:
                    levels[n], saddles[n], subtrees[n] = d0[i], heads[i], cur
                    n += 1
                    if escape[cur]:
                        esc[i] = d0[i]
                        done = True
                if done:
                    break
                continue
            j = parent[cur]
            if j < 0:
                break
            other = right[j] if left[j] == cur else left[j]
            lv = level[j]
            if sub_min[other] < lv - eps and not (n > base and lv <= levels[n - 1] + eps):
                levels[n], saddles[n], subtrees[n] = lv, saddle[j], cur
                n += 1
            if escape[other]:
                esc[i] = levels[n - 1] if n > base else lv
                break
            cur = j
    start[g] = n
    return start, levels[:n], saddles[:n], subtrees[:n], esc
