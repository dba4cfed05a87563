"""The single-transition escape test (Section 4.5.2), vectorised over shapes.

Transition ``t``: finger ``f`` crosses bounding line ``b_m`` while the other two
fingers stay in their regions. Shape ``sigma`` is in the escape region
``E_t`` iff some placement of that shape has ``f`` on the ray ``b_m`` and the
other two fingers in their closed regions (docs/design.md#three-finger-escape; no finger is
then inside the polygon).

Parametrise such placements by ``f = v_m + s u_m`` (``s >= 0`` along the ray)
and the hand's rotation ``phi`` about ``f``: the next finger sits at
``f + r_n e(phi)``, the previous one at ``f + r_p e(phi + alpha)`` (``alpha``
the hand's interior angle at ``f``). Each of the six region half-planes
``N . x >= c`` of those fingers reads

    a_k s + rho_k cos(phi - psi_k) - d_k >= 0,    a_k = N_k . u_m,

linear in ``s`` and of the thesis's ``a cos + b sin + c`` form in ``phi``.
Eliminating ``s`` (Fourier-Motzkin: every lower bound on ``s``, ``s >= 0``
included, against every upper bound) leaves constraints
``R cos(phi - psi) >= D`` only: arcs of ``phi``. ``sigma`` escapes iff the
arcs meet (:mod:`.arcs`), which is exact; no sampling is involved.

With ``f`` pinned at the vertex (``s = 0``) the constraints that remain are the
thesis's two checks: a single one of them empty is the two-finger check
``r < dist(v_m, region)`` (a finger at the foot of the perpendicular from
``v_m``), and several that do not meet are the three-finger check. Pinning is
not enough in general, though: a large hand can have ``f`` reach the ray
beyond the vertex while the others slide along their edges (the slow
reference in the tests finds such shapes), so the elimination keeps ``s``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..tolerance import TOL
from .arcs import intersect_arcs
from .geometry import ConvexGeometry
from .hand import interior_angles, spoke_lengths
from .triads import Transition

__all__ = [
    "TransitionSystem",
    "transition_system",
    "escapes",
    "escapes_z",
    "hand_basis",
    "placement_slack",
    "escape_witness",
    "smallest_s",
    "StackedSystems",
]


@dataclass(frozen=True)
class TransitionSystem:
    """Shape-independent data of one transition's test.

    Attributes
    ----------
    transition : Transition
    pivot : (2,) float
        The vertex ``v_m``.
    ray : (2,) float
        Unit direction ``u_m`` of the bounding ray.
    normals : (6, 2) float
        Half-plane unit normals: rows 0-2 the next finger's region, 3-5 the
        previous finger's.
    psi : (6,) float
        Angles of those normals.
    d : (6,) float
        ``c - N . v_m``.
    a : (6,) float
        ``N . u_m``, the slope in ``s``.
    lower, upper, flat : (k,) int
        Constraints bounding ``s`` from below, from above, or not at all; the
        index 6 stands for ``s >= 0``.
    PA, PB : (3, K) float
        The ``K`` eliminated constraints ``A cos + B sin >= D`` of a shape are
        ``A = z @ PA``, ``B = z @ PB`` with ``z = (r_n, r_p cos(alpha),
        r_p sin(alpha))``.
    D0, D1 : (K,) float
        ``D = D0 - eps * D1``.
    """

    transition: Transition
    pivot: np.ndarray
    ray: np.ndarray
    normals: np.ndarray
    psi: np.ndarray
    d: np.ndarray
    a: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    flat: np.ndarray
    PA: np.ndarray
    PB: np.ndarray
    D0: np.ndarray
    D1: np.ndarray


def transition_system(geom: ConvexGeometry, t: Transition) -> TransitionSystem:
    """Precompute the half-planes of one transition and sort them by slope."""
    v = geom.vertices[t.line]
    u = geom.ray_dirs[t.line]
    a_reg = t.source[(t.finger + 1) % 3]
    b_reg = t.source[(t.finger + 2) % 3]
    N = np.concatenate([geom.half_normals[a_reg], geom.half_normals[b_reg]])
    c = np.concatenate([geom.half_offsets[a_reg], geom.half_offsets[b_reg]])
    slope = N @ u
    lower = np.concatenate([np.flatnonzero(slope > TOL.angle), [6]]).astype(int)
    upper = np.flatnonzero(slope < -TOL.angle)
    flat = np.flatnonzero(np.abs(slope) <= TOL.angle)
    psi = np.arctan2(N[:, 1], N[:, 0])
    d = c - N @ v
    # Fourier-Motzkin: (-a_j) beta_i + a_i beta_j >= 0 for every lower bound i
    # and upper bound j, and beta_k >= 0 for the flat ones, as the columns of W.
    a7 = np.concatenate([slope, [1.0]])
    li, uj = (x.ravel() for x in np.meshgrid(lower, upper, indexing="ij"))
    W = np.zeros((7, li.size + flat.size))
    cols = np.arange(li.size)
    np.add.at(W, (li, cols), -a7[uj])
    np.add.at(W, (uj, cols), a7[li])
    W[flat, li.size + np.arange(flat.size)] = 1.0
    cp, sp = np.cos(psi), np.sin(psi)
    # beta_k = X_k cos(phi) + Y_k sin(phi) - d_k, with X, Y linear in z.
    PA = np.stack([cp[:3] @ W[:3], cp[3:] @ W[3:6], sp[3:] @ W[3:6]])
    PB = np.stack([sp[:3] @ W[:3], sp[3:] @ W[3:6], -cp[3:] @ W[3:6]])
    d7 = np.concatenate([d, [0.0]])
    ones7 = np.concatenate([np.ones(6), [0.0]])
    return TransitionSystem(
        transition=t,
        pivot=v,
        ray=u,
        normals=N,
        psi=psi,
        d=d,
        a=slope,
        lower=lower,
        upper=upper,
        flat=flat,
        PA=PA,
        PB=PB,
        D0=d7 @ W,
        D1=ones7 @ W,
    )


def _components(ts: TransitionSystem, sigma: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each constraint as ``X cos(phi) + Y sin(phi) - d >= 0``; row 6 is ``s >= 0``.

    Returns
    -------
    X, Y : (m, 7) float
    d : (7,) float
        With the tolerance: a finger may sit eps inside the polygon.
    """
    r_next, r_prev = spoke_lengths(sigma, ts.transition.finger)
    alpha = interior_angles(sigma)[:, ts.transition.finger]
    ca, sa = np.cos(alpha)[:, None], np.sin(alpha)[:, None]
    cp, sp = np.cos(ts.psi), np.sin(ts.psi)
    m = sigma.shape[0]
    X = np.zeros((m, 7))
    Y = np.zeros((m, 7))
    X[:, :3] = r_next[:, None] * cp[:3]
    Y[:, :3] = r_next[:, None] * sp[:3]
    # The previous finger is at phi + alpha: its normal angles turn back by alpha.
    X[:, 3:6] = r_prev[:, None] * (cp[3:] * ca + sp[3:] * sa)
    Y[:, 3:6] = r_prev[:, None] * (sp[3:] * ca - cp[3:] * sa)
    d = np.concatenate([ts.d - eps, [0.0]])
    return X, Y, d


def escapes(
    ts: TransitionSystem, sigma: np.ndarray, eps: float, quick: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Is each shape in the escape region ``E_t``? Exact, vectorised.

    Parameters
    ----------
    ts : TransitionSystem
    sigma : (m, 3) float
        Valid shapes.
    eps : float
        Length tolerance.
    quick : bool, optional
        Only the cheap stages of :func:`.arcs.intersect_arcs`.

    Returns
    -------
    escape : (m,) bool
    phi : (m,) float
        Where escaping, a rotation admitting an escape placement (``nan``
        elsewhere); :func:`escape_witness` turns it into finger positions.
    settled : (m,) bool
        False where ``quick`` left the answer open.
    """
    sigma = np.atleast_2d(np.asarray(sigma, dtype=float))
    return escapes_z(ts, hand_basis(sigma, ts.transition.finger), eps, quick)


def hand_basis(sigma: np.ndarray, finger: int) -> np.ndarray:
    """(m, 3) float: ``z = (r_n, r_p cos(alpha), r_p sin(alpha))`` about ``finger``.

    Every eliminated constraint of a transition of ``finger`` is linear in
    ``z``; computing it once per shape serves all of that finger's transitions.
    """
    r_next, r_prev = spoke_lengths(sigma, finger)
    alpha = interior_angles(sigma)[:, finger]
    return np.stack([r_next, r_prev * np.cos(alpha), r_prev * np.sin(alpha)], axis=1)


def escapes_z(
    ts: TransitionSystem, z: np.ndarray, eps: float, quick: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`escapes` for shapes given by their :func:`hand_basis` about the crossing finger."""
    z0, z1, z2 = z[:, 0:1], z[:, 1:2], z[:, 2:3]
    A = z0 * ts.PA[0] + z1 * ts.PA[1] + z2 * ts.PA[2]
    B = z0 * ts.PB[0] + z1 * ts.PB[1] + z2 * ts.PB[2]
    D = np.broadcast_to(ts.D0 - eps * ts.D1, A.shape)
    return intersect_arcs(A, B, D, quick=quick)


def placement_slack(ts: TransitionSystem, sigma: np.ndarray, s: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Slack of the six half-planes at placements ``(s, phi)`` of one shape.

    Parameters
    ----------
    sigma : (3,) float
    s, phi : (p,) float

    Returns
    -------
    (p, 6) float
        Signed distances of the two free fingers into their half-planes.
    """
    X, Y, d = _components(ts, np.asarray(sigma, dtype=float)[None, :], 0.0)
    ph = np.asarray(phi, dtype=float)[:, None]
    return ts.a[None, :] * np.asarray(s, dtype=float)[:, None] + X[:, :6] * np.cos(ph) + Y[:, :6] * np.sin(ph) - d[:6]


def smallest_s(ts: TransitionSystem, sigma: np.ndarray, phi: float) -> float:
    """Smallest distance along the ray that the lower-bound constraints admit at rotation ``phi``."""
    base = placement_slack(ts, np.asarray(sigma, dtype=float), np.zeros(1), np.array([phi]))[0]
    return max([0.0] + [-base[i] / ts.a[i] for i in ts.lower if i < 6])


def escape_witness(ts: TransitionSystem, sigma: np.ndarray, phi: float, s: float | None = None) -> np.ndarray:
    """Finger positions of a placement with the crossing finger on the ray.

    Parameters
    ----------
    sigma : (3,) float
    phi : float
        Rotation: direction from the crossing finger to the next finger.
    s : float, optional
        Distance along the ray; by default the smallest one the other
        fingers' lower bounds admit at this rotation (an escape placement
        when ``phi`` came from :func:`escapes`).

    Returns
    -------
    (3, 2) float
        ``f1, f2, f3``.
    """
    sigma = np.asarray(sigma, dtype=float)
    if s is None:
        s = smallest_s(ts, sigma, phi)
    f = ts.pivot + s * ts.ray
    r_next, r_prev = spoke_lengths(sigma, ts.transition.finger)
    alpha = float(interior_angles(sigma)[ts.transition.finger])
    c = ts.transition.finger
    pts = np.zeros((3, 2))
    pts[c] = f
    pts[(c + 1) % 3] = f + r_next * np.array([np.cos(phi), np.sin(phi)])
    pts[(c + 2) % 3] = f + r_prev * np.array([np.cos(phi + alpha), np.sin(phi + alpha)])
    return pts


@dataclass(frozen=True)
class StackedSystems:
    """Several transitions' tests stacked, to decide a few shapes in one pass.

    Constraint lists are padded to a common length with ``0 >= -1``, which
    always holds and never becomes the narrowest arc.

    Attributes
    ----------
    fingers : (t,) int
    PA, PB : (t, 3, K) float
    D0, D1 : (t, K) float
    """

    fingers: np.ndarray
    PA: np.ndarray
    PB: np.ndarray
    D0: np.ndarray
    D1: np.ndarray

    @classmethod
    def of(cls, systems: list[TransitionSystem]) -> StackedSystems:
        k = max((ts.PA.shape[1] for ts in systems), default=1)
        t = len(systems)
        PA, PB = np.zeros((t, 3, k)), np.zeros((t, 3, k))
        D0, D1 = np.full((t, k), -1.0), np.zeros((t, k))
        for i, ts in enumerate(systems):
            w = ts.PA.shape[1]
            PA[i, :, :w], PB[i, :, :w], D0[i, :w], D1[i, :w] = ts.PA, ts.PB, ts.D0, ts.D1
        fingers = np.array([ts.transition.finger for ts in systems], dtype=int)
        return cls(fingers, PA, PB, D0, D1)

    def escapes(self, sigma: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
        """Escape of every shape through every stacked transition.

        Parameters
        ----------
        sigma : (m, 3) float
            Valid shapes.

        Returns
        -------
        escape, phi : (m, t)
        """
        m, t = sigma.shape[0], self.fingers.size
        if t == 0:
            return np.zeros((m, 0), dtype=bool), np.zeros((m, 0))
        z = np.stack([hand_basis(sigma, c) for c in range(3)], axis=1)[:, self.fingers]  # (m, t, 3)
        A = np.einsum("mtj,tjk->mtk", z, self.PA).reshape(m * t, -1)
        B = np.einsum("mtj,tjk->mtk", z, self.PB).reshape(m * t, -1)
        D = np.broadcast_to(self.D0 - eps * self.D1, (m, t, self.D0.shape[1])).reshape(m * t, -1)
        ok, phi, _ = intersect_arcs(A, B, D)
        return ok.reshape(m, t), phi.reshape(m, t)
