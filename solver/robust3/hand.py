"""The hand triangle of a shape ``sigma`` (Section 4.1, Fig. 4.1).

``sigma1 = |f2 - f3|``, ``sigma2 = |f3 - f1|``, ``sigma3 = |f1 - f2|`` and the
fingers are numbered counter-clockwise, so a shape fixes the hand up to a rigid
motion. Finger ``c``'s *next* finger is ``c + 1`` and its *previous* one
``c - 1`` (mod 3); turning counter-clockwise about finger ``c`` from the
direction of the next finger to the direction of the previous one sweeps the
interior angle at ``c``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["valid_shape", "interior_angles", "spoke_lengths"]


def valid_shape(sigma: np.ndarray, eps: float) -> np.ndarray:
    """True where ``sigma`` is a (possibly flat) triangle with positive sides.

    Parameters
    ----------
    sigma : (..., 3) float
    eps : float
        Length tolerance.

    Returns
    -------
    (...,) bool
    """
    s = np.sort(np.asarray(sigma, dtype=float), axis=-1)
    # longest <= sum of the other two; written without 2 * max so that sides
    # near the largest double do not overflow.
    finite = np.isfinite(s).all(axis=-1)
    return finite & (s[..., 0] > eps) & (s[..., 2] <= s[..., 0] + s[..., 1] + eps)


def interior_angles(sigma: np.ndarray) -> np.ndarray:
    """Interior angle of the hand triangle at each finger.

    Parameters
    ----------
    sigma : (..., 3) float
        Valid shapes.

    Returns
    -------
    (..., 3) float
        ``alpha_c`` at finger ``c`` (opposite side ``sigma_c``), by the law
        of cosines, clipped for flat triangles.

    Notes
    -----
    The angles depend only on the ratios of the sides, so each shape is
    divided by its longest side first: squares of sides near 1e155 and
    above would overflow, and of tiny ones underflow.
    """
    s = np.asarray(sigma, dtype=float)
    top = s.max(axis=-1, keepdims=True)
    s = s / np.where(top > 0, top, 1.0)
    a, b, c = s[..., 0], s[..., 1], s[..., 2]
    cos1 = (b * b + c * c - a * a) / (2.0 * b * c)
    cos2 = (c * c + a * a - b * b) / (2.0 * c * a)
    cos3 = (a * a + b * b - c * c) / (2.0 * a * b)
    return np.arccos(np.clip(np.stack([cos1, cos2, cos3], axis=-1), -1.0, 1.0))


def spoke_lengths(sigma: np.ndarray, finger: int) -> tuple[np.ndarray, np.ndarray]:
    """Distances from ``finger`` to its next and its previous finger.

    Parameters
    ----------
    sigma : (..., 3) float
    finger : int
        0, 1 or 2.

    Returns
    -------
    to_next, to_prev : (...,) float
    """
    s = np.asarray(sigma, dtype=float)
    # |f_c - f_{c+1}| is the side opposite finger c+2, and so on.
    return s[..., (finger + 2) % 3], s[..., (finger + 1) % 3]
