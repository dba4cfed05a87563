"""The one union-find, against connected components computed by breadth-first search."""

from __future__ import annotations

from collections import deque

from hypothesis import given
from hypothesis import strategies as st

from solver.unionfind import UnionFind


def _components(n: int, edges: list[tuple[int, int]]) -> list[list[int]]:
    adjacent: list[list[int]] = [[] for _ in range(n)]
    for a, b in edges:
        adjacent[a].append(b)
        adjacent[b].append(a)
    seen = [False] * n
    out = []
    for s in range(n):
        if seen[s]:
            continue
        seen[s], queue, comp = True, deque([s]), []
        while queue:
            x = queue.popleft()
            comp.append(x)
            for y in adjacent[x]:
                if not seen[y]:
                    seen[y] = True
                    queue.append(y)
        out.append(sorted(comp))
    return out


@st.composite
def graphs(draw: st.DrawFn) -> tuple[int, list[tuple[int, int]]]:
    n = draw(st.integers(1, 40))
    edge = st.tuples(st.integers(0, n - 1), st.integers(0, n - 1))
    return n, draw(st.lists(edge, max_size=60))


@given(graphs())
def test_sets_are_the_connected_components(graph: tuple[int, list[tuple[int, int]]]) -> None:
    n, edges = graph
    uf = UnionFind(n)
    for a, b in edges:
        root = uf.union(a, b)
        assert root == uf.find(a) == uf.find(b)
    assert uf.groups() == _components(n, edges)


@given(graphs())
def test_union_keeps_the_first_arguments_root(graph: tuple[int, list[tuple[int, int]]]) -> None:
    n, edges = graph
    uf = UnionFind(n)
    for a, b in edges:
        before = uf.find(a)
        assert uf.union(a, b) == before
