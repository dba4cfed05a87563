"""A union of triads and the classification of hand shapes against it (Section 4.3).

Shape ``sigma`` is

* ``invalid`` when it is not a triangle with positive sides;
* ``escape`` when it lies in the escape region of some external transition
  (or when some triad of the union is pruned: it escapes for every shape);
* ``infeasible`` when no triad of the union admits a placement of it;
* ``caging`` otherwise: it is in the caging region ``H`` of the union, and a
  hand started in the union keeps the object caged while its shape varies
  in ``H``.

The classification of many shapes eliminates them progressively: each
external transition is tested only on the shapes no earlier one has decided,
which keeps the shape-space grid cheap (most shapes escape through the first
transitions tried).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from ..errors import GraspError
from .escape import StackedSystems, TransitionSystem, escapes, escapes_z, hand_basis, transition_system
from .feasibility import StackedFeasibility, TriadFeasibility, canonical_in_triad, relaxed_feasible, triad_feasibility
from .geometry import ConvexGeometry
from .hand import valid_shape
from .slack import SlackBatch
from .triads import Transition, Triad, parse_triad, spans_plane, transitions, union_transitions

__all__ = ["RobustUnion", "Classification", "INVALID", "ESCAPE", "INFEASIBLE", "CAGING", "VERDICTS"]

INVALID, ESCAPE, INFEASIBLE, CAGING = 0, 1, 2, 3
VERDICTS = ("invalid", "escape", "infeasible", "caging")
SMALL = 64
"""Up to this many shapes, :meth:`RobustUnion.classify` tests every transition at once."""


@dataclass
class Classification:
    """Per-shape outcome of :meth:`RobustUnion.classify`.

    Attributes
    ----------
    verdict : (m,) int
        ``INVALID``, ``ESCAPE``, ``INFEASIBLE`` or ``CAGING``.
    transition : (m,) int
        For escapes, the index into :attr:`RobustUnion.external` of the
        deciding transition; ``-1`` elsewhere (and for pruned unions).
    phi : (m,) float
        For escapes, the rotation of the escape placement (``nan`` elsewhere).
    """

    verdict: np.ndarray
    transition: np.ndarray
    phi: np.ndarray


@dataclass
class RobustUnion:
    """A union of triads of one convex polygon, ready to classify shapes.

    Parameters
    ----------
    geom : ConvexGeometry
    triads : iterable of Triad

    Attributes
    ----------
    triads : list of Triad
        Sorted, without repeats.
    pruned : list of Triad
        Triads whose edge normals do not positively span the plane.
    internal, external : list of Transition
    """

    geom: ConvexGeometry
    triads: list[Triad]
    pruned: list[Triad] = field(init=False)
    internal: list[Transition] = field(init=False)
    external: list[Transition] = field(init=False)

    def __post_init__(self) -> None:
        if not list(self.triads):
            raise GraspError("empty_union", "a union needs at least one triad")
        self.triads = sorted({parse_triad(t, self.geom.n) for t in self.triads})
        self.pruned = [t for t in self.triads if not spans_plane(self.geom, t)]
        self.internal, self.external = union_transitions(self.triads, self.geom.n)
        self._ext = [transition_system(self.geom, t) for t in self.external]
        self._int = {t.key: transition_system(self.geom, t) for t in self.internal}
        self._ext_stack = StackedSystems.of(self._ext)
        self._int_keys = list(self._int)
        self._int_stack = StackedSystems.of([self._int[k] for k in self._int_keys])
        self._feas: dict[Triad, TriadFeasibility] = {
            t: triad_feasibility(self.geom, t) for t in self.triads if t not in self.pruned
        }
        self._feas_stack = StackedFeasibility.of(list(self._feas.values()))
        self.slack_batch = SlackBatch(self._ext)
        self._vertex_region: dict[tuple[int, int], float] = {}
        col = {k: i for i, k in enumerate(self._int_keys)}
        # via[c, j]: internal transition c leaves (or enters) triad j.
        self._via = np.zeros((len(self._int_keys), len(self._feas)), dtype=bool)
        for j, triad in enumerate(self._feas):
            for t in transitions(triad, self.geom.n):
                if t.key in col:
                    self._via[col[t.key], j] = True

    @classmethod
    def of(cls, geom: ConvexGeometry, triads: Iterable[Iterable[int]]) -> RobustUnion:
        """Build from any iterable of index triples."""
        return cls(geom, [tuple(int(x) for x in t) for t in triads])  # type: ignore[misc]

    def system(self, t: Transition) -> TransitionSystem:
        """The prepared test of an external or internal transition."""
        if t.key in self._int:
            return self._int[t.key]
        return self._ext[self.external.index(t)]

    def external_system(self, k: int) -> TransitionSystem:
        """The prepared test of external transition ``k`` (as in :attr:`Classification.transition`)."""
        return self._ext[k]

    def vertex_region_distance(self, vertex: int, region: int) -> float:
        """Distance from a polygon vertex to a closed region (cached: queries ask for the same few)."""
        key = (vertex, region)
        if key not in self._vertex_region:
            self._vertex_region[key] = self.geom.point_region_distance(region, self.geom.vertices[vertex])
        return self._vertex_region[key]

    def feasibility_data(self, triad: Triad) -> TriadFeasibility:
        """The prepared feasibility test of a spanning triad of the union."""
        return self._feas[triad]

    def classify(self, sigma: np.ndarray) -> Classification:
        """Classify many shapes at once.

        Parameters
        ----------
        sigma : (m, 3) float

        Returns
        -------
        Classification
        """
        s = np.atleast_2d(np.asarray(sigma, dtype=float))
        m = s.shape[0]
        eps = self.geom.eps
        verdict = np.full(m, INVALID, dtype=np.int8)
        which = np.full(m, -1, dtype=np.int32)
        phi = np.full(m, np.nan)
        ok = valid_shape(s, eps)
        if self.pruned:
            verdict[ok] = ESCAPE
            return Classification(verdict, which, phi)
        open_ = np.flatnonzero(ok)
        if open_.size <= SMALL:
            self._classify_small(s, open_, verdict, which, phi)
            return Classification(verdict, which, phi)
        # The relaxed test is necessary for feasibility: shapes failing it for
        # every triad are infeasible without any escape test.
        relaxed = np.zeros(open_.size, dtype=bool)
        for tf in self._feas.values():
            relaxed |= relaxed_feasible(tf, s[open_], eps)[0]
        verdict[open_[~relaxed]] = INFEASIBLE
        open_ = open_[relaxed]
        basis = [hand_basis(s[open_], c) for c in range(3)]
        zmap = np.full(m, -1)
        zmap[open_] = np.arange(open_.size)
        # Pass 1, cheap: a witness at the narrowest arc settles most escapes,
        # an empty arc settles that transition as blocked.
        pending = np.ones((m, len(self._ext)), dtype=bool)
        for k in self._order(s[open_]):
            ts = self._ext[k]
            if open_.size == 0:
                break
            z = basis[ts.transition.finger][zmap[open_]]
            esc, ph, settled = escapes_z(ts, z, eps, quick=True)
            pending[open_[settled & ~esc], k] = False
            hit = open_[esc]
            verdict[hit], which[hit], phi[hit] = ESCAPE, k, ph[esc]
            open_ = open_[~esc]
        # Pass 2, exact, only where pass 1 left a transition open.
        for k, ts in enumerate(self._ext):
            todo = open_[pending[open_, k]]
            if todo.size == 0:
                continue
            esc, ph, _ = escapes_z(ts, basis[ts.transition.finger][zmap[todo]], eps)
            hit = todo[esc]
            verdict[hit], which[hit], phi[hit] = ESCAPE, k, ph[esc]
            open_ = np.setdiff1d(open_, hit, assume_unique=True)
        feasible = self._feasible(s[open_])
        verdict[open_] = np.where(feasible, CAGING, INFEASIBLE)
        return Classification(verdict, which, phi)

    def _classify_small(
        self, s: np.ndarray, idx: np.ndarray, verdict: np.ndarray, which: np.ndarray, phi: np.ndarray
    ) -> None:
        """A few shapes: every transition at once (stacked), no elimination order needed."""
        if idx.size == 0:
            return
        sub = s[idx]
        esc, ph = self._ext_stack.escapes(sub, self.geom.eps)
        any_esc = esc.any(axis=1)
        first = np.argmax(esc, axis=1)
        rows = np.flatnonzero(any_esc)
        verdict[idx[rows]] = ESCAPE
        which[idx[rows]] = first[rows]
        phi[idx[rows]] = ph[rows, first[rows]]
        rest = np.flatnonzero(~any_esc)
        if rest.size == 0:
            return
        shapes = sub[rest]
        internal, _ = self._int_stack.escapes(shapes, self.geom.eps)
        relaxed, inside = self._feas_stack.evaluate(self.geom, shapes, self.geom.eps)
        via = (internal.astype(np.int32) @ self._via.astype(np.int32)) > 0
        feasible = (relaxed & (inside | via)).any(axis=1)
        verdict[idx[rest]] = np.where(feasible, CAGING, INFEASIBLE)

    def feasible_for(self, triad: Triad, sigma: np.ndarray) -> np.ndarray:
        """Feasibility of shapes for one triad of the union (Section 4.5.1).

        Parameters
        ----------
        triad : Triad
            A spanning triad of the union.
        sigma : (m, 3) float
            Valid shapes.

        Returns
        -------
        (m,) bool
        """
        s = np.atleast_2d(np.asarray(sigma, dtype=float))
        eps = self.geom.eps
        tf = self._feas[triad]
        relaxed, _, theta = relaxed_feasible(tf, s, eps)
        inside, _ = canonical_in_triad(self.geom, tf, s, theta, eps)
        found = relaxed & inside
        for t in transitions(triad, self.geom.n):
            idx = np.flatnonzero(relaxed & ~found)
            if idx.size == 0:
                break
            found[idx] |= escapes(self.system(t), s[idx], eps)[0]
        return found

    def _order(self, s: np.ndarray, sample: int = 2048) -> list[int]:
        """External transitions ordered greedily by how many shapes they settle as escapes.

        Only the order of work depends on the sample, never a verdict.
        """
        k = len(self._ext)
        if s.shape[0] <= sample or k <= 1:
            return list(range(k))
        pick = np.linspace(0, s.shape[0] - 1, sample).astype(int)
        esc = np.stack([escapes(ts, s[pick], self.geom.eps, quick=True)[0] for ts in self._ext])
        order: list[int] = []
        left = np.ones(sample, dtype=bool)
        rest = list(range(k))
        while rest:
            best = max(rest, key=lambda j: int((esc[j] & left).sum()))
            order.append(best)
            rest.remove(best)
            left &= ~esc[best]
        return order

    def _feasible(self, s: np.ndarray) -> np.ndarray:
        """Feasible for at least one triad (the shapes escape no external transition).

        The canonical placement of the relaxed test, when it lies in the
        triad, is a placement; when it does not, the shape is feasible iff
        some transition of the triad has it in its escape region (see
        :mod:`.feasibility`), and only the internal ones can, the external
        ones being blocked for these shapes.
        """
        eps = self.geom.eps
        found = np.zeros(s.shape[0], dtype=bool)
        undecided: dict[Triad, np.ndarray] = {}
        for triad in self.triads:
            todo = np.flatnonzero(~found)
            tf = self._feas[triad]
            relaxed, _, theta = relaxed_feasible(tf, s[todo], eps)
            inside, _ = canonical_in_triad(self.geom, tf, s[todo], theta, eps)
            found[todo[relaxed & inside]] = True
            undecided[triad] = todo[relaxed & ~inside]
        for triad, idx in undecided.items():
            keys = [t.key for t in transitions(triad, self.geom.n) if t.key in self._int]
            for quick in (True, False):
                for key in keys:
                    idx = idx[~found[idx]]
                    if idx.size == 0:
                        break
                    esc, _, _ = escapes(self._int[key], s[idx], eps, quick=quick)
                    found[idx[esc]] = True
        return found
