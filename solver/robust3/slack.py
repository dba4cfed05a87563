"""Every external transition's best slack for one shape at once (the compiled path of :mod:`.query`).

:func:`.query.best_slack` treats one transition at a time: a dense scan of
the rotations, then SciPy's bounded Brent refinement around the best sample,
each evaluation a handful of small NumPy calls. Here the same computation
runs for all transitions together: the shape's half-plane components of
every transition in one set of array operations, the dense scan in one
compiled loop and the Brent refinement in lockstep (each step one NumPy
cosine of every lane's rotation and one compiled update). Every value is
computed by the same floating-point operations as in the reference, so the
results are the reference's bit for bit (the tests compare them).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from ..tolerance import TOL
from .escape import TransitionSystem
from .hand import interior_angles

__all__ = ["SlackBatch", "TransitionSlack", "kernels_loaded"]

_MAXITER = 500
"""SciPy's default ``maxiter`` of the bounded method."""


def kernels_loaded() -> bool:
    """Whether this process has loaded the compiled kernels already (later uses are free)."""
    return f"{__package__}.kernels" in sys.modules


@dataclass(frozen=True)
class TransitionSlack:
    """Best placement of one transition with the crossing finger on the ray.

    Attributes
    ----------
    slack : float
        Negative when the transition is blocked.
    s, phi : float
        Distance along the ray and rotation.
    constraints : (6,) float
        Slack of the two free fingers' six half-planes there.
    fingers : (3, 2) float
        ``f1, f2, f3``.
    """

    slack: float
    s: float
    phi: float
    constraints: np.ndarray
    fingers: np.ndarray


class SlackBatch:
    """The shape-independent data of several transitions, stacked.

    Parameters
    ----------
    systems : list of TransitionSystem
    """

    def __init__(self, systems: list[TransitionSystem]) -> None:
        self.systems = systems
        self.finger = np.array([ts.transition.finger for ts in systems], dtype=int)
        self.a = np.stack([ts.a for ts in systems])
        self.d = np.stack([ts.d for ts in systems])
        psi = np.stack([ts.psi for ts in systems])
        self.cp, self.sp = np.cos(psi), np.sin(psi)
        self.pivot = np.stack([ts.pivot for ts in systems])
        self.ray = np.stack([ts.ray for ts in systems])

    def _components(self, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``X, Y, d`` of :func:`.escape._components` for every transition (eps = 0), and the hand's angles."""
        f = self.finger
        r_next, r_prev = sigma[(f + 2) % 3][:, None], sigma[(f + 1) % 3][:, None]
        alpha = interior_angles(sigma[None, :])[0]
        ca, sa = np.cos(alpha)[f][:, None], np.sin(alpha)[f][:, None]
        cp, sp = self.cp, self.sp
        X = np.concatenate([r_next * cp[:, :3], r_prev * (cp[:, 3:] * ca + sp[:, 3:] * sa)], axis=1)
        Y = np.concatenate([r_next * sp[:, :3], r_prev * (sp[:, 3:] * ca - cp[:, 3:] * sa)], axis=1)
        return X, Y, self.d - 0.0, alpha

    def best(self, sigma: np.ndarray, samples: int = 1440) -> list[TransitionSlack]:
        """:func:`.query.best_slack` of every transition, with the placement's constraints and fingers.

        Parameters
        ----------
        sigma : (3,) float
            A valid shape.
        samples : int, optional
            Rotations of the dense scan.
        """
        from .kernels import brent_advance, brent_start, dense_best, final_best

        sigma = np.asarray(sigma, dtype=float).reshape(3)
        if not self.systems:
            return []
        X, Y, D, alpha = self._components(sigma)
        A = self.a
        phi = np.linspace(-np.pi, np.pi, samples, endpoint=False)
        k, top = dense_best(A, X, Y, D, np.cos(phi), np.sin(phi))
        width = 2 * np.pi / samples
        state = brent_start(phi[k] - width, phi[k] + width)
        while True:
            x = state[:, 10]
            if not brent_advance(state, A, X, Y, D, np.cos(x), np.sin(x), TOL.angle, _MAXITER):
                break
        # As the reference: the refined rotation unless it is worse than the best sample.
        x = np.where(-state[:, 7] >= top, state[:, 4], phi[k])
        cx, sx = np.cos(x), np.sin(x)
        val, s = final_best(A, X, Y, D, cx, sx)
        cons = A * s[:, None] + X * cx[:, None] + Y * sx[:, None] - D
        fingers = self._witnesses(sigma, alpha, s, x)
        return [
            TransitionSlack(float(val[t]), float(s[t]), float(x[t]), cons[t], fingers[t])
            for t in range(len(self.systems))
        ]

    def _witnesses(self, sigma: np.ndarray, alpha: np.ndarray, s: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """:func:`.escape.escape_witness` of every transition: (T, 3, 2) finger positions."""
        f = self.finger
        T = f.size
        r_next, r_prev = sigma[(f + 2) % 3][:, None], sigma[(f + 1) % 3][:, None]
        base = self.pivot + s[:, None] * self.ray
        turned = phi + alpha[f]
        pts = np.zeros((T, 3, 2))
        rows = np.arange(T)
        pts[rows, f] = base
        pts[rows, (f + 1) % 3] = base + r_next * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        pts[rows, (f + 2) % 3] = base + r_prev * np.stack([np.cos(turned), np.sin(turned)], axis=1)
        return pts
