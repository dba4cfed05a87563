"""The dimension-free best-first search and the reading of its closed list (solver/search.py)."""

from __future__ import annotations

import pytest

from solver.search import ClosedList, best_first, interpret


class PathGraph:
    """Nodes 0..k-1 on a line with given values; the last node is the escape."""

    def __init__(self, values, immobilizing=()):
        self.values = list(values)
        self.imm = set(immobilizing)

    def value(self, v):
        return self.values[v]

    def neighbours(self, v):
        return [u for u in (v - 1, v + 1) if 0 <= u < len(self.values)]

    def is_escape(self, v):
        return v == len(self.values) - 1

    def is_immobilizing(self, v):
        return v in self.imm


def closed_of(values, parents=None):
    c = ClosedList(nodes=list(range(len(values))), values=list(values),
                   parents=parents or [-1] + list(range(len(values) - 1)), escaped=True)
    return c


def test_flood_on_a_line_finds_every_puncture_in_order():
    # 0:1 -> 2 (saddle) -> 0.5 (basin) -> 3 (saddle) -> 0 (escape)
    g = PathGraph([1.0, 2.0, 0.5, 3.0, 0.0], immobilizing=[0, 2])
    closed = best_first(g, 0)
    interp = interpret(closed, g, 1e-12)
    assert [p.level for p in interp.punctures] == [2.0, 3.0]
    assert [closed.nodes[p.saddle] for p in interp.punctures] == [1, 3]
    assert interp.escape_opening == 3.0
    assert [closed.nodes[i] for i in interp.grasps_before(interp.punctures[1].descent)] == [0, 2]


def test_plateau_at_the_record_level_is_one_puncture():
    # Climbing to 2, walking along a plateau of 2s, then descending: one puncture at 2.
    interp = interpret(closed_of([1.0, 2.0, 2.0, 2.0, 0.5, 0.0]), PathGraph([0] * 6), 1e-12)
    assert [p.level for p in interp.punctures] == [2.0]
    assert interp.punctures[0].saddle == 3  # the node whose expansion found the lower one


def test_values_within_tolerance_tie():
    eps = 1e-9
    interp = interpret(closed_of([1.0, 2.0, 2.0 + eps / 2, 2.0 - eps / 2, 0.0]), PathGraph([0] * 5), eps)
    assert len(interp.punctures) == 1 and interp.punctures[0].level == pytest.approx(2.0)


def test_a_climb_without_descent_is_no_puncture():
    interp = interpret(closed_of([1.0, 1.5, 2.0, 2.5, 0.0]), PathGraph([0] * 5), 1e-12)
    assert [p.level for p in interp.punctures] == [2.5]


def test_a_second_descent_at_the_same_level_is_the_same_set():
    interp = interpret(closed_of([1.0, 2.0, 0.5, 2.0, 0.7, 3.0, 0.0]), PathGraph([0] * 7), 1e-12)
    assert [p.level for p in interp.punctures] == [2.0, 3.0]


def test_max_nodes_stops_the_search():
    g = PathGraph([1.0, 2.0, 0.5, 3.0, 0.0])
    closed = best_first(g, 0, max_nodes=2)
    assert len(closed.nodes) == 2 and not closed.escaped
    assert interpret(closed, g, 1e-12).escape_opening is None
