"""Compiled loops of the robust three-finger diagnostics (numba; imported only when used).

Each loop performs the floating-point operations of its NumPy/SciPy
reference in the same order (numba compiles without fast-math: nothing is
reordered or fused), so the results agree bit for bit; cosines and sines are
computed by NumPy outside and passed in, so both paths use the same ones.

* :func:`dense_best`: the best slack over ``s >= 0`` along each transition's
  ray at every sampled rotation (:func:`.ray.ray_best_reference` per row) and
  the first best sample of each transition (``np.argmax``).
* :func:`brent_advance`: one step of SciPy's bounded Brent minimisation
  (``minimize_scalar(method="bounded")``) in every transition at once; the
  caller evaluates the cosines of the rotations each step asks for.
"""

from __future__ import annotations

import numpy as np

from ..jit import njit

__all__ = ["dense_best", "brent_start", "brent_advance", "row_best", "final_best"]

_SQRT_EPS = float(np.sqrt(2.2e-16))
_GOLDEN = 0.5 * (3.0 - float(np.sqrt(5.0)))
_FIELDS = 13
"""Per-lane Brent state: a, b, fulc, nfc, xf, rat, e, fx, ffulc, fnfc, x (the rotation to evaluate
next), num (evaluations so far), phase (0 before the first evaluation, 1 running, 2 done)."""


@njit
def row_best(
    a: np.ndarray,
    X: np.ndarray,
    Y: np.ndarray,
    d: np.ndarray,
    c: float,
    s: float,
    b: np.ndarray,
    floor: float = -np.inf,
) -> tuple[float, float]:
    """Best slack over ``s >= 0`` at one rotation (``cos = c``, ``sin = s``), and the distance attaining it.

    ``b`` is a scratch array of 7. The candidates are ``s = 0`` and the
    crossings of every two of the lines ``a_k s + b_k`` and ``s`` itself, in
    the reference's order; the first best one wins. Only a result above
    ``floor`` is exact: candidates that cannot exceed it are cut short.
    """
    for k in range(6):
        b[k] = a[k] * 0.0 + X[k] * c + Y[k] * s - d[k]
    b[6] = 0.0
    # Every candidate's computed value is at most b_k for a line with a_k <= 0
    # (a_k s <= 0 for s >= 0, and rounding is monotone): a row capped by the
    # floor cannot matter.
    cap = np.inf
    for k in range(6):
        if a[k] <= 0.0:
            cap = min(cap, b[k])
    if not cap > floor:
        return cap, 0.0
    best = np.inf
    for k in range(6):
        best = min(best, a[k] * 0.0 + b[k])
    arg = 0.0
    for i in range(7):
        ai = a[i] if i < 6 else 1.0
        for j in range(i + 1, 7):
            aj = a[j] if j < 6 else 1.0
            if ai != aj:
                t = (b[j] - b[i]) / (ai - aj)
                # s = 0 repeats the first candidate, which already wins ties.
                if not t > 0:
                    continue
                v = np.inf
                bar = max(best, floor)
                for k in range(6):
                    v = min(v, a[k] * t + b[k])
                    # Only a strictly larger value replaces the best (or matters at all,
                    # past the floor): stop once it cannot be.
                    if not v > bar:
                        break
                if v > best:
                    best, arg = v, t
    return best, arg


@njit
def dense_best(
    A: np.ndarray, X: np.ndarray, Y: np.ndarray, D: np.ndarray, cos: np.ndarray, sin: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """First best sampled rotation of each transition.

    Parameters
    ----------
    A, X, Y, D : (T, 6) float
        Per transition: slopes and the shape's half-plane components.
    cos, sin : (p,) float
        Of the sampled rotations.

    Returns
    -------
    k : (T,) int
        Index of the first sample with the largest best slack.
    value : (T,) float
        That slack.
    """
    T, p = A.shape[0], cos.shape[0]
    k = np.zeros(T, dtype=np.int64)
    value = np.empty(T)
    b = np.empty(7)
    for t in range(T):
        top = -np.inf
        for r in range(p):
            # A row matters only if it beats the best so far (the first best row wins).
            v, _ = row_best(A[t], X[t], Y[t], D[t], cos[r], sin[r], b, top)
            if r == 0 or v > top:
                top, k[t] = v, r
        value[t] = top
    return k, value


@njit
def brent_start(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Initial Brent state of each lane on ``[lo, hi]``; column 10 holds the first rotation to evaluate."""
    st = np.zeros((lo.shape[0], _FIELDS))
    for t in range(lo.shape[0]):
        a, b = lo[t], hi[t]
        fulc = a + _GOLDEN * (b - a)
        st[t, 0], st[t, 1], st[t, 2], st[t, 3], st[t, 4] = a, b, fulc, fulc, fulc
        st[t, 10] = fulc
    return st


@njit
def _step(st: np.ndarray, t: int, xatol: float) -> None:
    """After an update: stop the lane or put the next rotation to evaluate in column 10."""
    a, b, fulc, nfc, xf, rat, e, fx, ffulc, fnfc = (
        st[t, 0],
        st[t, 1],
        st[t, 2],
        st[t, 3],
        st[t, 4],
        st[t, 5],
        st[t, 6],
        st[t, 7],
        st[t, 8],
        st[t, 9],
    )
    xm = 0.5 * (a + b)
    tol1 = _SQRT_EPS * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    if not abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        st[t, 12] = 2.0
        return
    golden = True
    if abs(e) > tol1:
        golden = False
        r = (xf - nfc) * (fx - ffulc)
        q = (xf - fulc) * (fx - fnfc)
        p = (xf - fulc) * q - (xf - nfc) * r
        q = 2.0 * (q - r)
        if q > 0.0:
            p = -p
        q = abs(q)
        r = e
        e = rat
        if (abs(p) < abs(0.5 * q * r)) and (p > q * (a - xf)) and (p < q * (b - xf)):
            rat = (p + 0.0) / q
            x = xf + rat
            if ((x - a) < tol2) or ((b - x) < tol2):
                rat = tol1 * (-1.0 if xm - xf < 0 else 1.0)
        else:
            golden = True
    if golden:
        e = a - xf if xf >= xm else b - xf
        rat = _GOLDEN * e
    st[t, 5], st[t, 6] = rat, e
    st[t, 10] = xf + (-1.0 if rat < 0 else 1.0) * max(abs(rat), tol1)


@njit
def brent_advance(
    st: np.ndarray,
    A: np.ndarray,
    X: np.ndarray,
    Y: np.ndarray,
    D: np.ndarray,
    cos: np.ndarray,
    sin: np.ndarray,
    xatol: float,
    maxiter: int,
) -> bool:
    """Feed every running lane the objective (minus the best slack) at its rotation; True while any runs.

    ``cos``, ``sin`` (T,) are of column 10 (the rotations asked for).
    """
    b7 = np.empty(7)
    running = False
    for t in range(st.shape[0]):
        phase = st[t, 12]
        if phase == 2.0:
            continue
        v, _ = row_best(A[t], X[t], Y[t], D[t], cos[t], sin[t], b7)
        fu = -v
        if phase == 0.0:
            st[t, 7] = st[t, 8] = st[t, 9] = fu
            st[t, 11] = 1.0
            st[t, 12] = 1.0
        else:
            x = st[t, 10]
            a, b, fulc, nfc, xf, fx, ffulc, fnfc = (
                st[t, 0],
                st[t, 1],
                st[t, 2],
                st[t, 3],
                st[t, 4],
                st[t, 7],
                st[t, 8],
                st[t, 9],
            )
            st[t, 11] += 1.0
            if fu <= fx:
                if x >= xf:
                    a = xf
                else:
                    b = xf
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = xf, fx
                xf, fx = x, fu
            else:
                if x < xf:
                    a = x
                else:
                    b = x
                if (fu <= fnfc) or (nfc == xf):
                    fulc, ffulc = nfc, fnfc
                    nfc, fnfc = x, fu
                elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                    fulc, ffulc = x, fu
            st[t, 0], st[t, 1], st[t, 2], st[t, 3], st[t, 4], st[t, 7], st[t, 8], st[t, 9] = (
                a,
                b,
                fulc,
                nfc,
                xf,
                fx,
                ffulc,
                fnfc,
            )
            if st[t, 11] >= maxiter:
                st[t, 12] = 2.0
                continue
        _step(st, t, xatol)
        running = running or st[t, 12] != 2.0
    return running


@njit
def final_best(
    A: np.ndarray, X: np.ndarray, Y: np.ndarray, D: np.ndarray, cos: np.ndarray, sin: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`row_best` of transition ``t`` at rotation ``t``: (T,) best slacks and distances along the ray."""
    T = A.shape[0]
    val, dist = np.empty(T), np.empty(T)
    b = np.empty(7)
    for t in range(T):
        val[t], dist[t] = row_best(A[t], X[t], Y[t], D[t], cos[t], sin[t], b)
    return val, dist
