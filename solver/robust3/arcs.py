"""Is an intersection of circular arcs empty? (the kernel of Section 4.5's tests)

Every constraint of the closed-form tests has the thesis's form

    A cos(phi) + B sin(phi) >= D,

i.e. ``R cos(phi - atan2(B, A)) >= D`` with ``R = hypot(A, B)``: an arc of
angles (empty when ``D > R``, the whole circle when ``D <= -R``). A finite
intersection of closed arcs, when neither empty nor the whole circle, is a
union of closed arcs each starting where one of the given arcs starts, so
testing those starts decides it exactly.
"""

from __future__ import annotations

import numpy as np

from ..tolerance import TOL

__all__ = ["intersect_arcs", "arc_starts"]


def arc_starts(A: np.ndarray, B: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Counter-clockwise start angle of each arc ``A cos + B sin >= D``.

    Parameters
    ----------
    A, B, D : (...,) float

    Returns
    -------
    (...,) float
        ``atan2(B, A) - arccos(D / R)``, with the ratio clipped to [-1, 1].
    """
    R = np.hypot(A, B)
    ratio = np.divide(D, R, out=np.zeros_like(R), where=R > 0)
    return np.arctan2(B, A) - np.arccos(np.clip(ratio, -1.0, 1.0))


def _inside(x: np.ndarray, A: np.ndarray, B: np.ndarray, slackD: np.ndarray) -> np.ndarray:
    """``good[i, a]``: candidate ``x[i, a]`` satisfies every constraint of family ``i``.

    Loops over the few constraints and keeps ``(m, a)`` arrays: much faster
    than one ``(m, a, k)`` temporary.
    """
    cx, sx = np.cos(x), np.sin(x)
    good = np.ones(x.shape, dtype=bool)
    for j in range(A.shape[1]):
        good &= cx * A[:, j : j + 1] + sx * B[:, j : j + 1] >= slackD[:, j : j + 1]
    return good


def intersect_arcs(
    A: np.ndarray, B: np.ndarray, D: np.ndarray, quick: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Decide, for many families of arcs at once, whether each intersection is empty.

    Two cheap stages settle most families before the exact one: an empty
    arc (empty intersection), then the middle and the ends of the narrowest
    arc (a witness when one satisfies every constraint). The rest test every arc
    start against every constraint.

    Parameters
    ----------
    A, B, D : (m, k) float
        Family ``i`` is the constraints ``A[i] cos + B[i] sin >= D[i]``.
    quick : bool, optional
        Run the two cheap stages only; families they do not settle are
        reported as unsettled.

    Returns
    -------
    nonempty : (m,) bool
    witness : (m,) float
        An angle satisfying every constraint where ``nonempty`` (``nan``
        elsewhere).
    settled : (m,) bool
        All True unless ``quick``; where False, ``nonempty`` is unknown.

    Examples
    --------
    >>> ok, x, _ = intersect_arcs(np.array([[1.0, 0.0]]), np.array([[0.0, 1.0]]), np.array([[0.5, 0.5]]))
    >>> bool(ok[0]), round(float(x[0]), 3)
    (True, 0.524)
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    D = np.asarray(D, dtype=float)
    m = A.shape[0]
    R = np.hypot(A, B)
    # Angles within TOL.angle of an arc count as inside it.
    slackD = D - TOL.angle * R
    nonempty = np.zeros(m, dtype=bool)
    settled = np.ones(m, dtype=bool)
    witness = np.full(m, np.nan)
    live = np.flatnonzero(~(slackD > R).any(axis=1))
    if live.size == 0:
        return nonempty, witness, settled
    Al, Bl, Dl, Rl = A[live], B[live], slackD[live], R[live]
    D0 = D[live]
    ratio = np.divide(Dl, Rl, out=np.full_like(Rl, -np.inf), where=Rl > 0)
    narrow = np.argmax(ratio, axis=1)
    rows = np.arange(live.size)
    mid = np.arctan2(Bl[rows, narrow], Al[rows, narrow])
    half = np.arccos(np.clip(ratio[rows, narrow], -1.0, 1.0))
    # The narrowest arc's middle and ends: the intersection usually holds one.
    guesses = np.stack([mid, mid - half, mid + half], axis=1)
    good = _inside(guesses, Al, Bl, Dl)
    hit = good.any(axis=1)
    pick = guesses[rows, np.argmax(good, axis=1)]
    nonempty[live[hit]] = True
    witness[live[hit]] = pick[hit]
    rest = np.flatnonzero(~hit)
    if quick:
        settled[live[rest]] = False
    elif rest.size:
        idx = live[rest]
        Ar, Br, Dr = Al[rest], Bl[rest], Dl[rest]
        # Starts of the exact arcs, tested with the slack: a start then
        # satisfies its own constraint despite rounding.
        starts = arc_starts(Ar, Br, D0[rest])
        good = _inside(starts, Ar, Br, Dr)
        found = good.any(axis=1)
        first = np.argmax(good, axis=1)
        nonempty[idx] = found
        witness[idx] = np.where(found, starts[np.arange(idx.size), first], np.nan)
    return nonempty, witness, settled
