"""Polygons for the spool comparison (2D test shapes and a few more)."""

import numpy as np

U_SHAPE = [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
H_SHAPE = [(0, 0), (1, 0), (1, 1), (2, 1), (2, 0), (3, 0), (3, 3), (2, 3), (2, 2), (1, 2), (1, 3), (0, 3)]
COMB = [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]
# A hook whose notch walls are not parallel (nothing axis-aligned).
HOOK = [(0, 0), (4, 0.3), (4.4, 3.1), (3.1, 3.4), (2.8, 1.5), (1.5, 1.2), (1.2, 2.9), (0.1, 3.2)]
T_SLOT = [(0, 0), (4, 0), (4, 3), (2.6, 3), (2.6, 2.4), (3.2, 2.4), (3.2, 1.2), (0.8, 1.2), (0.8, 2.4), (1.4, 2.4),
          (1.4, 3), (0, 3)]


def star(n: int = 5, r_out: float = 2.0, r_in: float = 0.8) -> list[tuple[float, float]]:
    """A star polygon with ``n`` points."""
    out = []
    for k in range(2 * n):
        r = r_out if k % 2 == 0 else r_in
        a = np.pi * k / n + 0.1
        out.append((r * np.cos(a), r * np.sin(a)))
    return out


def c_shape(n: int = 9) -> list[tuple[float, float]]:
    """A "C": an annulus sector with its mouth to the right."""
    a = np.linspace(0.6, 2 * np.pi - 0.6, n)
    outer = [(2 * np.cos(t), 2 * np.sin(t)) for t in a]
    inner = [(1.2 * np.cos(t), 1.2 * np.sin(t)) for t in a[::-1]]
    return outer + inner


SPOOL_POLYGONS = {
    "u_shape": U_SHAPE,
    "h_shape": H_SHAPE,
    "comb": COMB,
    "hook": HOOK,
    "t_slot": T_SLOT,
    "star5": star(),
    "c_shape": c_shape(),
}
