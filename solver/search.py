"""Best-first search of a caging graph and the interpretation of its closed list.

This module is dimension-free: the planar (chapter 2) and spatial (chapter 3)
solvers each provide a graph object with the small protocol
:class:`CagingGraph`, and share the search of Algorithm 2.1 and the reading of
its closed list.

Reading the closed list with ties
---------------------------------
The search pops the open node of smallest opening ``d``. The running maximum
of popped values is the bottleneck opening from the start to each popped node.
A *puncture* happens at the first *descent* (a popped value strictly below the
running maximum, beyond the tolerance) after the running maximum was raised:
the saddle is the node whose expansion discovered the lower node (its parent),
and the caging set's limit is the running maximum. Later descents at the same
level belong to the same caging set, and plateaus of equal values neither
create nor hide a puncture, because equality is judged with the tolerance and
only strict descents count.
"""

from __future__ import annotations

import heapq
from collections.abc import Hashable, Iterable
from dataclasses import dataclass, field
from typing import Generic, Protocol, TypeVar

from . import progress

__all__ = ["CagingGraph", "ClosedList", "Puncture", "Interpretation", "best_first", "interpret"]

N = TypeVar("N", bound=Hashable)


class CagingGraph(Protocol[N]):
    """What the search needs from a caging graph (nodes are hashable keys)."""

    def value(self, node: N) -> float:
        """Opening ``d`` at the node."""

    def neighbours(self, node: N) -> Iterable[N]:
        """Adjacent nodes, tunnel (retraction) edges included."""

    def is_escape(self, node: N) -> bool:
        """True at escape nodes (fingers coincide, ``d = 0``)."""

    def is_immobilizing(self, node: N) -> bool:
        """True at immobilizing grasps (local minima where no finger is free)."""


@dataclass
class ClosedList(Generic[N]):
    """The nodes in the order the search closed them.

    Attributes
    ----------
    nodes : list
        Closed nodes; ``nodes[0]`` is the start.
    values : list of float
        ``d`` of each closed node.
    parents : list of int
        Index (into ``nodes``) of the node whose expansion opened each node;
        ``-1`` for the start.
    escaped : bool
        Whether an escape node was reached.
    """

    nodes: list[N] = field(default_factory=list)
    values: list[float] = field(default_factory=list)
    parents: list[int] = field(default_factory=list)
    escaped: bool = False


@dataclass(frozen=True)
class Puncture:
    """A puncture found in the closed list.

    Attributes
    ----------
    level : float
        The caging set's opening limit (running maximum at the descent).
    saddle : int
        Index of the puncture grasp in the closed list.
    descent : int
        Index of the first node closed below ``level``.
    """

    level: float
    saddle: int
    descent: int


@dataclass
class Interpretation(Generic[N]):
    """Caging sets read from a closed list.

    Attributes
    ----------
    punctures : list of Puncture
        From the initial set's puncture to the maximal one.
    immobilizing : list of int
        Closed-list indices of immobilizing grasps, in closing order.
    escape_opening : float or None
        sigma_esc, the level of the last puncture (None if no escape).
    escape_index : int or None
        Index of the escape node in the closed list.
    """

    punctures: list[Puncture]
    immobilizing: list[int]
    escape_opening: float | None
    escape_index: int | None

    def grasps_before(self, index: int) -> list[int]:
        """Immobilizing grasps closed before closed-list position ``index``."""
        return [i for i in self.immobilizing if i < index]


def best_first(graph: CagingGraph[N], start: N, max_nodes: int | None = None) -> ClosedList[N]:
    """Algorithm 2.1: priority flood from ``start`` until an escape node closes.

    Parameters
    ----------
    graph : CagingGraph
    start : node
    max_nodes : int, optional
        Stop after closing this many nodes (the result then has ``escaped`` False).

    Returns
    -------
    ClosedList
    """
    closed: ClosedList[N] = ClosedList()
    nodes, values, parents = closed.nodes, closed.values, closed.parents
    value, neighbours, is_escape = graph.value, graph.neighbours, graph.is_escape
    push, pop = heapq.heappush, heapq.heappop
    counter = 0
    heap: list[tuple[float, int, N, int]] = [(value(start), counter, start, -1)]
    opened = {start}
    limit = max_nodes if max_nodes is not None else -1
    listener = progress.sink()
    if listener is not None:
        listener(phase="search", fraction=None, nodes=0)
    while heap:
        d, _, node, parent = pop(heap)
        idx = len(nodes)
        nodes.append(node)
        values.append(d)
        parents.append(parent)
        if listener is not None and idx % progress.NODE_REPORT_EVERY == 0:
            listener(phase=None, fraction=None, nodes=idx)
        if is_escape(node):
            closed.escaped = True
            break
        if idx + 1 == limit:
            break
        for nb in neighbours(node):
            if nb not in opened:
                opened.add(nb)
                counter += 1
                push(heap, (value(nb), counter, nb, idx))
    if listener is not None:
        listener(phase=None, fraction=None, nodes=len(nodes))
    return closed


def interpret(closed: ClosedList[N], graph: CagingGraph[N], eps: float) -> Interpretation[N]:
    """Read punctures, immobilizing grasps and the escape from a closed list.

    Parameters
    ----------
    closed : ClosedList
    graph : CagingGraph
        Asked only ``is_immobilizing`` for closed nodes.
    eps : float
        Absolute tolerance on openings: values within ``eps`` tie.

    Returns
    -------
    Interpretation
    """
    punctures: list[Puncture] = []
    running = -float("inf")
    armed = False
    for i, d in enumerate(closed.values):
        if d > running + eps:
            running = d
            armed = True
        elif armed and d < running - eps:
            punctures.append(Puncture(level=running, saddle=closed.parents[i], descent=i))
            armed = False
        running = max(running, d)
    immobilizing = [i for i, node in enumerate(closed.nodes) if graph.is_immobilizing(node)]
    escape_index = len(closed.nodes) - 1 if closed.escaped else None
    escape_opening = punctures[-1].level if (closed.escaped and punctures) else None
    if closed.escaped and not punctures:
        escape_opening = max(closed.values)
    return Interpretation(punctures, immobilizing, escape_opening, escape_index)
