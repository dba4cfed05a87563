"""Slow, independent references for robust three-finger caging.

Written from the definitions, sharing no code with ``solver.robust3``:

* :func:`escape_reference` decides ``E_t`` by a dense search over placements:
  the crossing finger anywhere on the bounding ray (the distance along the ray
  is optimised exactly, the slack being piecewise linear in it) and the hand
  rotated about it at ``n_phi`` angles. The result is certified: the true
  best slack lies in ``[margin, margin + uncertainty]``.
* :func:`feasible_reference` decides feasibility of a triad by a dense search
  over the hand's rotation, solving the placement LP exactly at each angle by
  vertex enumeration.
* :func:`fixed_shape_cage` is a brute-force cage test for one fixed shape: an
  occupancy grid over the hand's configuration ``(x, y, theta)`` labelled into
  connected components.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy import ndimage


def _unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def region_lines(vertices):
    """Each region as three lines ``(point, unit inward normal)``; from vertices only."""
    v = np.asarray(vertices, dtype=float)
    n = len(v)
    tan = _unit(np.roll(v, -1, axis=0) - v)
    ray = _unit(np.roll(tan, 1, axis=0) - tan)  # outward exterior bisector at each vertex
    lines = []
    for i in range(n):
        j = (i + 1) % n
        inward_edge = np.array([tan[i][1], -tan[i][0]])  # right of a CCW edge = outside
        lines_i = [(v[i], inward_edge)]
        for k, other in ((i, v[j]), (j, v[i])):
            nrm = np.array([-ray[k][1], ray[k][0]])
            if np.dot(nrm, other - v[k]) < 0:
                nrm = -nrm
            lines_i.append((v[k], nrm))
        lines.append(lines_i)
    return lines, ray


def hand_offsets(sigma, finger):
    """Offsets of all three fingers from ``finger`` in a canonical frame (CCW hand)."""
    s1, s2, s3 = sigma
    x3 = (s2 * s2 + s3 * s3 - s1 * s1) / (2 * s3)
    y3 = np.sqrt(max(s2 * s2 - x3 * x3, 0.0))
    pts = np.array([[0.0, 0.0], [s3, 0.0], [x3, y3]])
    return pts - pts[finger]


def escape_reference(vertices, triad, finger, line, sigmas, n_phi=1024, pin=False):
    """Best slack of placements with ``finger`` on bounding ray ``line``, for many shapes.

    For every rotation ``phi`` of the hand about the finger (``n_phi`` of
    them) the slack of the other two fingers is piecewise linear in the
    distance ``t >= 0`` along the ray, and its maximum over ``t`` is taken
    exactly (at ``t = 0`` or where two constraints cross).

    Parameters
    ----------
    sigmas : (m, 3) float
    pin : bool
        Keep the finger at the vertex (``t = 0``), as a pinned test would.

    Returns
    -------
    margin : (m,) float
        Best slack found (>= 0: an escape placement exists, certainly).
    uncertainty : (m,) float
        The true best slack is at most ``margin + uncertainty``.
    """
    lines, ray = region_lines(vertices)
    v = np.asarray(vertices, dtype=float)
    origin, u = v[line], ray[line]
    sig = np.atleast_2d(np.asarray(sigmas, dtype=float))
    phi = np.linspace(0.0, 2 * np.pi, n_phi, endpoint=False)
    c, s = np.cos(phi), np.sin(phi)
    margins, unc = [], []
    for sigma in sig:
        offs = hand_offsets(sigma, finger)
        const, slope = [], []
        for k in range(3):
            if k == finger:
                continue
            o = offs[k]
            pos = origin + np.stack([c * o[0] - s * o[1], s * o[0] + c * o[1]], axis=1)  # (P, 2) at t = 0
            for p0, nrm in lines[triad[k]]:
                const.append((pos - p0) @ nrm)
                slope.append(float(np.dot(u, nrm)))
        A = np.array(slope)  # (K,) slack = A t + B
        B = np.array(const).T  # (P, K)
        cands = [np.zeros(n_phi)]
        for i, j in itertools.combinations(range(A.size), 2):
            if A[i] != A[j] and not pin:
                t = (B[:, j] - B[:, i]) / (A[i] - A[j])
                cands.append(np.where(t > 0, t, 0.0))
        T = np.stack(cands, axis=1)  # (P, C)
        vals = (A[None, None, :] * T[:, :, None] + B[:, None, :]).min(axis=2)
        margins.append(float(vals.max()))
        unc.append(float(max(np.linalg.norm(offs, axis=1)) * np.pi / n_phi))
    return np.array(margins), np.array(unc)


def feasible_reference(vertices, triad, sigma, n_theta=2048):
    """Best slack of placements of ``sigma`` with every finger in its region.

    For each rotation the placement problem is a linear programme in f1's
    position: maximise ``rho`` with every finger at least ``rho`` inside each
    of its region's lines. It is solved exactly by enumerating the vertices
    (triples of constraints). Rotations are sampled.

    Returns
    -------
    margin : float
        >= 0: a placement exists (certainly).
    uncertainty : float
        The true best slack is at most ``margin + uncertainty``.
    """
    lines, _ = region_lines(vertices)
    offs = hand_offsets(sigma, 0)
    theta = np.linspace(0.0, 2 * np.pi, n_theta, endpoint=False)
    c, s = np.cos(theta), np.sin(theta)
    normals, rhs = [], []
    for k in range(3):
        o = offs[k]
        w = np.stack([c * o[0] - s * o[1], s * o[0] + c * o[1]], axis=1)  # (T, 2)
        for p0, nrm in lines[triad[k]]:
            normals.append(nrm)
            rhs.append(nrm @ p0 - w @ nrm)  # nrm . P >= rhs + rho
    N = np.array(normals)  # (9, 2)
    b = np.array(rhs).T  # (T, 9)
    best = np.full(n_theta, -np.inf)
    for tri in itertools.combinations(range(9), 3):
        M = np.column_stack([N[list(tri)], -np.ones(3)])
        if abs(np.linalg.det(M)) < 1e-12:
            continue
        sol = np.linalg.solve(M[None], b[:, list(tri), None])[..., 0]  # (T, 3): P, rho
        slack = sol[:, None, :2] @ N.T  # (T, 1, 9)
        ok = (slack[:, 0, :] - b - sol[:, 2:3] >= -1e-9).all(axis=1)
        best = np.where(ok & (sol[:, 2] > best), sol[:, 2], best)
    r = max(np.linalg.norm(offs, axis=1))
    return float(best.max()), float(r * np.pi / n_theta)


def _inside_polygon(vertices, pts):
    """Strictly inside a convex CCW polygon (by more than ``tol``)."""
    v = np.asarray(vertices, dtype=float)
    e = np.roll(v, -1, axis=0) - v
    rel = pts[..., None, :] - v
    cross = e[:, 0] * rel[..., 1] - e[:, 1] * rel[..., 0]
    return (cross > 0).all(axis=-1)


def fixed_shape_cage(vertices, sigma, start, n_xy=140, n_theta=160):
    """Brute-force cage test for one fixed hand shape.

    Samples the configuration ``(x, y, theta)`` of the hand (f1 at ``(x, y)``,
    f1->f2 at angle ``theta``) on a grid over a box large enough that a hand
    on its border is far from the polygon, marks the placements with no finger
    inside the polygon, and labels 6-connected components (``theta``
    periodic). The hand started at ``start`` is caged iff its component does
    not reach the border of the box.

    Parameters
    ----------
    start : (x, y, theta)

    Returns
    -------
    caged : bool
    cell_size : (float, float)
        Grid steps in ``x, y`` and in ``theta`` (radians).
    """
    v = np.asarray(vertices, dtype=float)
    centre = v.mean(axis=0)
    span = np.max(np.linalg.norm(v - centre, axis=1))
    half = span + 1.5 * max(sigma) + 0.1 * span
    xs = centre[0] + np.linspace(-half, half, n_xy)
    ys = centre[1] + np.linspace(-half, half, n_xy)
    ths = np.linspace(0.0, 2 * np.pi, n_theta, endpoint=False)
    offs = hand_offsets(sigma, 0)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    base = np.stack([X, Y], axis=-1)
    free = np.zeros((n_xy, n_xy, n_theta), dtype=bool)
    for k, th in enumerate(ths):
        rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        blocked = np.zeros((n_xy, n_xy), dtype=bool)
        for o in offs:
            blocked |= _inside_polygon(v, base + rot @ o)
        free[:, :, k] = ~blocked
    labels, count = ndimage.label(free)
    # theta is periodic: merge labels across the seam.
    parent = np.arange(count + 1)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    seam = (labels[:, :, 0] > 0) & (labels[:, :, -1] > 0)
    for a, b in zip(labels[:, :, 0][seam], labels[:, :, -1][seam]):
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
    roots = np.array([find(i) for i in range(count + 1)])
    lab = roots[labels]
    i = int(np.argmin(np.abs(xs - start[0])))
    j = int(np.argmin(np.abs(ys - start[1])))
    k = int(np.argmin(np.abs(np.angle(np.exp(1j * (ths - start[2]))))))
    own = lab[i, j, k]
    if own == 0:
        raise ValueError("the start placement is not free on the grid")
    border = np.concatenate([lab[0].ravel(), lab[-1].ravel(), lab[:, 0].ravel(), lab[:, -1].ravel()])
    return bool(own not in set(border.tolist())), (float(xs[1] - xs[0]), float(ths[1] - ths[0]))
