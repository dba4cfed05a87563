"""One hand shape against a union: the verdict and what decided it (Section 4.5).

* ``escape``: the deciding external transition and an escape placement (the
  finger on the bounding ray, the others in their regions), with the
  contacts that make it an equilibrium-type grasp.
* ``caging``: for every external transition, how far it is from escaping:
  the best slack over all placements with the finger on the ray (negative),
  the placement attaining it and its grasp type in the thesis's catalogue
  (Section 4.4): ``two_finger`` (the finger at the vertex, one other finger
  at the foot of the perpendicular from the vertex on a line),
  ``three_finger`` (the finger at the vertex, both others on lines) or
  ``ray`` (the finger beyond the vertex on the ray, the others on lines; the
  grasp the pinned thesis test misses). The slack is optimised numerically
  (dense rotations, then a bounded refinement), so it is a diagnostic; the
  verdict itself is the exact test's.
* Both list the thesis's two-finger checks of the transition
  (:func:`two_finger_checks`).
* ``infeasible``: per triad, the slack of the immobilizing-manifold test
  and the pairwise region gaps.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from ..jit import jit_enabled
from ..tolerance import TOL
from .escape import TransitionSystem, escape_witness, placement_slack, smallest_s
from .feasibility import relaxed_feasible
from .slack import TransitionSlack
from .union import CAGING, ESCAPE, INFEASIBLE, VERDICTS, RobustUnion

__all__ = ["query_shape", "best_slack", "two_finger_checks"]

_CONSTRAINT = ("edge", "bounding line (start)", "bounding line (end)")


def _best_over_ray(ts: TransitionSystem, sigma: np.ndarray, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each rotation, the best slack over the distance ``s >= 0`` along the ray (exact)."""
    base = placement_slack(ts, sigma, np.zeros(phi.size), phi)  # (p, 6)
    a = np.concatenate([ts.a, [1.0]])
    b = np.concatenate([base, np.zeros((phi.size, 1))], axis=1)
    cands = [np.zeros(phi.size)]
    for i in range(7):
        for j in range(i + 1, 7):
            if a[i] != a[j]:
                t = (b[:, j] - b[:, i]) / (a[i] - a[j])
                cands.append(np.where(t > 0, t, 0.0))
    S = np.stack(cands, axis=1)
    # Slack of the ray constraint s >= 0 is not a finger's slack: leave it out of the minimum.
    vals = (a[None, None, :6] * S[:, :, None] + b[:, None, :6]).min(axis=2)
    k = np.argmax(vals, axis=1)
    rows = np.arange(phi.size)
    return vals[rows, k], S[rows, k]


def best_slack(ts: TransitionSystem, sigma: np.ndarray, samples: int = 1440) -> tuple[float, float, float]:
    """Largest slack of placements with the crossing finger on the ray.

    Returns
    -------
    slack : float
        Negative when the transition is blocked.
    s, phi : float
        The placement: distance along the ray and rotation.
    """
    phi = np.linspace(-np.pi, np.pi, samples, endpoint=False)
    vals, _ = _best_over_ray(ts, sigma, phi)
    k = int(np.argmax(vals))
    width = 2 * np.pi / samples
    res = minimize_scalar(
        lambda x: -_best_over_ray(ts, sigma, np.array([x]))[0][0],
        bounds=(phi[k] - width, phi[k] + width),
        method="bounded",
        options={"xatol": TOL.angle},
    )
    x = float(res.x) if -res.fun >= vals[k] else float(phi[k])
    v, s = _best_over_ray(ts, sigma, np.array([x]))
    return float(v[0]), float(s[0]), x


def two_finger_checks(union: RobustUnion, ts: TransitionSystem, sigma: np.ndarray) -> list[dict[str, Any]]:
    """The thesis's two-finger checks of a transition (Section 4.5.2).

    With the crossing finger at the vertex ``v_m``, another finger at distance
    ``r`` can lie in its region only if ``r >= sigma* = dist(v_m, region)``
    (``sigma*`` is the distance to the foot of the perpendicular on the edge
    when that foot lies on it). A check that fails blocks the transition at
    the vertex; the exact test also lets the finger move out along the ray.
    """
    t = ts.transition
    out = []
    for who in ((t.finger + 1) % 3, (t.finger + 2) % 3):
        region = t.source[who]
        # The distance between fingers c and who is the side opposite the third finger.
        third = 3 - t.finger - who
        r = float(sigma[third])
        star = union.vertex_region_distance(t.line, region)
        out.append({"finger": who + 1, "region": region, "distance": r, "sigma_star": star, "reaches": r >= star})
    return out


def _placement(ts: TransitionSystem, sigma: np.ndarray, slack: float, s: float, phi: float) -> TransitionSlack:
    """A placement with the finger on the ray, with its constraints' slack and its fingers."""
    vals = placement_slack(ts, sigma, np.array([s]), np.array([phi]))[0]
    return TransitionSlack(slack, s, phi, vals, escape_witness(ts, sigma, phi, s))


def _grasp(union: RobustUnion, ts: TransitionSystem, placed: TransitionSlack) -> dict[str, Any]:
    """Finger positions and contacts of a placement with the finger on the ray."""
    t = ts.transition
    scale = union.geom.polygon.scale
    tol = max(TOL.active * scale, union.geom.eps)
    vals, fingers, s, slack = placed.constraints, placed.fingers, placed.s, placed.slack
    at_vertex = s <= tol
    contacts = []
    for k, who in ((0, (t.finger + 1) % 3), (3, (t.finger + 2) % 3)):
        region = t.source[who]
        for j in range(3):
            if vals[k + j] <= slack + tol:
                contacts.append({"finger": who + 1, "region": region, "on": _CONSTRAINT[j]})
    others = {c["finger"] for c in contacts}
    if not at_vertex:
        kind = "ray"
    elif len(others) >= 2:
        kind = "three_finger"
    else:
        kind = "two_finger"
    return {
        "kind": kind,
        "fingers": fingers.tolist(),
        "finger_at_vertex": bool(at_vertex),
        "distance_along_ray": float(s),
        "contacts": contacts,
    }


def query_shape(union: RobustUnion, sigma: Any, compiled: bool | None = None) -> dict[str, Any]:
    """Classify one shape and explain the verdict.

    Parameters
    ----------
    union : RobustUnion
    sigma : (3,) float
    compiled : bool, optional
        The compiled path for a caging shape's diagnostics (the same answer; by default
        when :func:`solver.jit.jit_enabled`). Its first use in a process costs loading
        (or compiling) the kernels: a one-off query may do better without.

    Returns
    -------
    dict
        ``{"shape", "verdict", "decided_by", "transitions", "feasibility"}``
        (see the module docstring); JSON-ready.
    """
    s = np.asarray(sigma, dtype=float).reshape(3)
    c = union.classify(s[None, :])
    verdict = int(c.verdict[0])
    out: dict[str, Any] = {"shape": s.tolist(), "verdict": VERDICTS[verdict], "decided_by": None}
    if verdict == ESCAPE and union.pruned:
        out["decided_by"] = {
            "reason": "pruned_triad",
            "triads": [list(t) for t in union.pruned],
            "detail": "the triad's edge normals do not span the plane: translating the hand escapes for every shape",
        }
        return out
    if verdict == ESCAPE:
        k = int(c.transition[0])
        ts = union.external_system(k)
        phi = float(c.phi[0])
        s_ray = smallest_s(ts, s, phi)
        slack = float(placement_slack(ts, s, np.array([s_ray]), np.array([phi]))[0].min())
        grasp = _grasp(union, ts, _placement(ts, s, slack, s_ray, phi))
        out["decided_by"] = {
            "reason": "external_transition",
            "transition": ts.transition.to_dict(),
            "grasp": grasp,
            "two_finger_checks": two_finger_checks(union, ts, s),
        }
        return out
    if verdict == CAGING:
        systems = [union.external_system(k) for k in range(len(union.external))]
        if jit_enabled() if compiled is None else compiled:
            placed = union.slack_batch.best(s)
        else:
            placed = [_placement(ts, s, *best_slack(ts, s)) for ts in systems]
        rows: list[dict[str, Any]] = []
        for ts, best in zip(systems, placed):
            rows.append(
                {
                    "transition": ts.transition.to_dict(),
                    "slack": best.slack,
                    "grasp": _grasp(union, ts, best),
                    "two_finger_checks": two_finger_checks(union, ts, s),
                }
            )
        rows.sort(key=lambda r: -r["slack"])
        out["transitions"] = rows
        out["decided_by"] = {"reason": "all_external_transitions_blocked", "closest": rows[0] if rows else None}
        return out
    if verdict == INFEASIBLE:
        feas = []
        for triad in union.triads:
            tf = union.feasibility_data(triad)
            ok, imm_slack, _ = relaxed_feasible(tf, s[None, :], union.geom.eps)
            feas.append(
                {
                    "triad": list(triad),
                    "immobilizing_slack": float(imm_slack[0]),
                    "region_gaps": tf.gaps.tolist(),
                    "relaxed_feasible": bool(ok[0]),
                }
            )
        out["feasibility"] = feas
        out["decided_by"] = {"reason": "no_placement_in_union"}
        return out
    out["decided_by"] = {
        "reason": "not_a_triangle",
        "detail": "sides must be positive and obey the triangle inequality",
    }
    return out
