"""The feasibility test (Section 4.5.1): can a shape be placed in a triad at all?

Shape ``sigma`` is feasible for triad ``T = (p, q, r)`` iff some placement has
every finger in its closed region. Relax the regions to the outer sides of
their edge lines, ``h_c(f_c) >= 0``: with f1 at ``P`` and the hand rotated by
``theta`` this is three half-planes in ``P``. Because the triad's normals
positively span the plane, Farkas' lemma with the unique multipliers
``lambda > 0`` (``sum lambda_c n_c = 0``) says the half-planes meet iff

    G(theta) = sum_c lambda_c n_c . w_c(theta) >= K = sum_c lambda_c n_c . v_c,

and ``G`` has the thesis's form ``a cos(theta) + b sin(theta)``: the relaxed
set ``L`` is non-empty iff ``hypot(a, b) >= K``. Its boundary
``hypot(a, b) = K`` is the immobilizing manifold (all three fingers on their
edges, the hand unable to shrink).

From the relaxation back to the regions: if no transition of ``T`` has
``sigma`` in its escape region, no placement in the closed triad has a finger
on a bounding line, so the placements in the triad are open and closed in
``L``; ``L`` is connected (an arc of rotations, a triangle of positions over
each), so they are all of ``L`` or nothing, and one point of ``L`` decides.
The test takes the most slack rotation ``theta*`` and the incentre of the
position triangle there. If some transition of ``T`` has ``sigma`` in its
escape region, that escape placement already lies in the closed triad.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import ConvexGeometry
from .hand import interior_angles
from .triads import Triad

__all__ = ["TriadFeasibility", "StackedFeasibility", "triad_feasibility", "relaxed_feasible", "canonical_in_triad"]


@dataclass(frozen=True)
class TriadFeasibility:
    """Shape-independent data of one triad's feasibility test.

    Attributes
    ----------
    triad : Triad
    normals : (3, 2) float
        Outward normals of the three edges.
    psi : (3,) float
        Their angles.
    lam : (3,) float
        Farkas multipliers, positive, summing to 1.
    K : float
        ``sum lambda_c n_c . v_c``.
    offsets : (3,) float
        ``n_c . v_c``.
    gaps : (3,) float
        ``gaps[c]`` is the distance between the regions of the two fingers
        other than ``c``: the side ``sigma_c`` can be no shorter.
    """

    triad: Triad
    normals: np.ndarray
    psi: np.ndarray
    lam: np.ndarray
    K: float
    offsets: np.ndarray
    gaps: np.ndarray


def triad_feasibility(geom: ConvexGeometry, triad: Triad) -> TriadFeasibility:
    """Multipliers of a spanning triad (see :func:`.triads.spans_plane`)."""
    n = geom.normals[list(triad)]
    nxt, prv = np.roll(n, -1, axis=0), np.roll(n, 1, axis=0)
    # lambda_c = cross(n_{c+1}, n_{c+2}): then sum_c lambda_c n_c = 0.
    lam = nxt[:, 0] * prv[:, 1] - nxt[:, 1] * prv[:, 0]
    lam = lam / lam.sum()
    offsets = (n * geom.vertices[list(triad)]).sum(axis=1)
    p, q, r = triad
    gaps = np.array([geom.region_distance(q, r), geom.region_distance(r, p), geom.region_distance(p, q)])
    return TriadFeasibility(
        gaps=gaps,
        triad=triad,
        normals=n,
        psi=np.arctan2(n[:, 1], n[:, 0]),
        lam=lam,
        K=float(lam @ offsets),
        offsets=offsets,
    )


def relaxed_feasible(tf: TriadFeasibility, sigma: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The immobilizing-manifold side: is the relaxed set ``L`` non-empty?

    Parameters
    ----------
    sigma : (m, 3) float
        Valid shapes.
    eps : float

    Returns
    -------
    ok : (m,) bool
        The relaxed set is non-empty and every side spans the gap between
        its two fingers' regions (both necessary for feasibility).
    slack : (m,) float
        ``hypot(a, b) - K`` (with the tolerance): a length, >= 0 on the
        feasible side of the immobilizing manifold.
    theta : (m,) float
        The rotation of f1->f2 with the most slack.
    """
    s = np.atleast_2d(np.asarray(sigma, dtype=float))
    alpha1 = interior_angles(s)[:, 0]
    # w2 = sigma3 e(theta), w3 = sigma2 e(theta + alpha1)
    c2 = tf.lam[1] * s[:, 2]
    c3 = tf.lam[2] * s[:, 1]
    a = c2 * np.cos(tf.psi[1]) + c3 * np.cos(tf.psi[2] - alpha1)
    b = c2 * np.sin(tf.psi[1]) + c3 * np.sin(tf.psi[2] - alpha1)
    slack = np.hypot(a, b) - (tf.K - eps)
    spans = (s >= tf.gaps - eps).all(axis=1)
    return (slack >= 0) & spans, slack, np.arctan2(b, a)


def canonical_in_triad(
    geom: ConvexGeometry, tf: TriadFeasibility, sigma: np.ndarray, theta: np.ndarray, eps: float
) -> tuple[np.ndarray, np.ndarray]:
    """Place the hand at the incentre of the relaxed position triangle at ``theta``.

    Parameters
    ----------
    sigma : (m, 3) float
    theta : (m,) float

    Returns
    -------
    inside : (m,) bool
        Every finger of that placement lies in its closed region.
    fingers : (m, 3, 2) float
    """
    s = np.atleast_2d(np.asarray(sigma, dtype=float))
    m = s.shape[0]
    alpha1 = interior_angles(s)[:, 0]
    w = np.zeros((m, 3, 2))
    w[:, 1] = s[:, 2, None] * np.stack([np.cos(theta), np.sin(theta)], 1)
    w[:, 2] = s[:, 1, None] * np.stack([np.cos(theta + alpha1), np.sin(theta + alpha1)], 1)
    b = tf.offsets[None, :] - np.einsum("cj,mcj->mc", tf.normals, w)
    # n_c . P - rho = b_c: the point equally deep inside all three half-planes.
    M = np.concatenate([np.broadcast_to(tf.normals, (m, 3, 2)), -np.ones((m, 3, 1))], axis=2)
    sol = np.linalg.solve(M, b[..., None])[..., 0]
    fingers = sol[:, None, :2] + w
    regions = np.broadcast_to(np.array(tf.triad), (m, 3))
    inside = np.asarray(geom.in_region(regions, fingers).all(axis=1))
    return inside, fingers


@dataclass(frozen=True)
class StackedFeasibility:
    """The feasibility data of several triads, to test a few shapes against all at once.

    Attributes
    ----------
    triads : (t, 3) int
    normals : (t, 3, 2) float
    psi, lam, offsets, gaps : (t, 3) float
    K : (t,) float
    """

    triads: np.ndarray
    normals: np.ndarray
    psi: np.ndarray
    lam: np.ndarray
    offsets: np.ndarray
    gaps: np.ndarray
    K: np.ndarray

    @classmethod
    def of(cls, data: list[TriadFeasibility]) -> StackedFeasibility:
        return cls(
            triads=np.array([d.triad for d in data], dtype=int).reshape(-1, 3),
            normals=np.array([d.normals for d in data]).reshape(-1, 3, 2),
            psi=np.array([d.psi for d in data]).reshape(-1, 3),
            lam=np.array([d.lam for d in data]).reshape(-1, 3),
            offsets=np.array([d.offsets for d in data]).reshape(-1, 3),
            gaps=np.array([d.gaps for d in data]).reshape(-1, 3),
            K=np.array([d.K for d in data]),
        )

    def evaluate(self, geom: ConvexGeometry, sigma: np.ndarray, eps: float) -> tuple[np.ndarray, np.ndarray]:
        """:func:`relaxed_feasible` and :func:`canonical_in_triad` for every shape and triad.

        Returns
        -------
        relaxed, inside : (m, t) bool
        """
        s = np.atleast_2d(np.asarray(sigma, dtype=float))
        m, t = s.shape[0], self.K.size
        alpha1 = interior_angles(s)[:, 0][:, None]  # (m, 1)
        c2 = self.lam[None, :, 1] * s[:, 2:3]
        c3 = self.lam[None, :, 2] * s[:, 1:2]
        a = c2 * np.cos(self.psi[None, :, 1]) + c3 * np.cos(self.psi[None, :, 2] - alpha1)
        b = c2 * np.sin(self.psi[None, :, 1]) + c3 * np.sin(self.psi[None, :, 2] - alpha1)
        slack = np.hypot(a, b) - (self.K[None, :] - eps)
        relaxed = (slack >= 0) & (s[:, None, :] >= self.gaps[None] - eps).all(axis=2)
        theta = np.arctan2(b, a)  # (m, t)
        w = np.zeros((m, t, 3, 2))
        w[:, :, 1] = s[:, 2, None, None] * np.stack([np.cos(theta), np.sin(theta)], -1)
        w[:, :, 2] = s[:, 1, None, None] * np.stack([np.cos(theta + alpha1), np.sin(theta + alpha1)], -1)
        rhs = self.offsets[None] - np.einsum("tcj,mtcj->mtc", self.normals, w)
        M = np.concatenate([np.broadcast_to(self.normals, (m, t, 3, 2)), -np.ones((m, t, 3, 1))], axis=3)
        sol = np.linalg.solve(M, rhs[..., None])[..., 0]
        fingers = sol[:, :, None, :2] + w
        regions = np.broadcast_to(self.triads, (m, t, 3))
        inside = np.asarray(geom.in_region(regions, fingers).all(axis=2))
        return relaxed, inside
