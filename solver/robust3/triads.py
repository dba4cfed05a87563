"""Triads, transitions and unions of triads (Sections 4.1.1, 4.2, 4.3, 4.7).

A triad ``(p, q, r)`` puts finger 1 in region ``R_p``, finger 2 in ``R_q`` and
finger 3 in ``R_r``. A transition is one finger crossing one bounding line of
its region: finger ``c`` in ``R_i`` crosses ``b_i`` into ``R_{i-1}`` or
``b_{i+1}`` into ``R_{i+1}``; every triad has six. Given a union of triads, a
transition is internal when it leads to another triad of the union and
external otherwise.

The escape region of a transition depends only on the crossing finger, the
bounding line and the regions of the two other fingers, so the transition
from ``T`` to ``T'`` and the one back from ``T'`` to ``T`` share one escape
region; :attr:`Transition.key` names it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..errors import GraspError
from ..tolerance import TOL
from .geometry import ConvexGeometry

__all__ = ["Triad", "Transition", "transitions", "union_transitions", "spans_plane", "parse_triad"]

Triad = tuple[int, int, int]


@dataclass(frozen=True)
class Transition:
    """Finger ``finger`` (0, 1, 2 for f1, f2, f3) crossing bounding line ``line``.

    Attributes
    ----------
    finger : int
    line : int
        Index ``m`` of the bounding line ``b_m`` (it starts at vertex ``v_m``).
    source, target : Triad
        The triad left and the triad entered.
    """

    finger: int
    line: int
    source: Triad
    target: Triad

    @property
    def key(self) -> tuple[int, int, tuple[int, int]]:
        """``(finger, line, regions of the two other fingers)``: what fixes ``E_t``."""
        others = tuple(self.source[c] for c in range(3) if c != self.finger)
        return (self.finger, self.line, others)  # type: ignore[return-value]

    def to_dict(self) -> dict:
        return {
            "finger": self.finger + 1,
            "bounding_line": self.line,
            "from_triad": list(self.source),
            "to_triad": list(self.target),
        }


def parse_triad(value: Iterable[int], n: int) -> Triad:
    """Validate a triad against a polygon of ``n`` edges."""
    t = tuple(int(x) for x in value)
    if len(t) != 3:
        raise GraspError("bad_triad", f"a triad names three regions, got {len(t)}", {"triad": list(t)})
    for c, r in enumerate(t):
        if not 0 <= r < n:
            raise GraspError(
                "bad_triad",
                f"region {r} of finger {c + 1} does not exist; the polygon has regions 0..{n - 1}",
                {"triad": list(t), "finger": c + 1},
            )
    return t


def transitions(triad: Triad, n: int) -> list[Transition]:
    """The six transitions out of a triad of a polygon with ``n`` edges."""
    out = []
    for c in range(3):
        i = triad[c]
        for line, new in ((i, (i - 1) % n), ((i + 1) % n, (i + 1) % n)):
            target = list(triad)
            target[c] = new
            out.append(Transition(c, line, triad, tuple(target)))  # type: ignore[arg-type]
    return out


def union_transitions(union: Iterable[Triad], n: int) -> tuple[list[Transition], list[Transition]]:
    """Split the transitions of a union into internal and external ones.

    Returns
    -------
    internal, external : list of Transition
        Each internal escape region appears once (the pair ``T -> T'`` and
        ``T' -> T`` is kept once); external transitions are all listed.
    """
    members = set(union)
    internal: list[Transition] = []
    external: list[Transition] = []
    seen: set = set()
    for triad in sorted(members):
        for t in transitions(triad, n):
            if t.target in members:
                if t.key not in seen:
                    seen.add(t.key)
                    internal.append(t)
            else:
                external.append(t)
    return internal, external


def spans_plane(geom: ConvexGeometry, triad: Triad) -> bool:
    """True when the triad's edge normals positively span the plane.

    Otherwise a direction ``d`` has ``d . n >= 0`` for all three normals, and
    translating the hand along ``d`` never brings a finger into the polygon:
    the hand escapes for every shape (Section 4.7), so the triad is pruned. A
    triad with a repeated region never spans.
    """
    if len(set(triad)) < 3:
        return False
    n = geom.normals[list(triad)]
    m = np.roll(n, -1, axis=0)
    cross = n[:, 0] * m[:, 1] - n[:, 1] * m[:, 0]
    return bool((cross > TOL.angle).all() or (cross < -TOL.angle).all())
