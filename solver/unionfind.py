"""Disjoint sets over ``0 .. n-1``: the one union-find of the solvers.

Used by the planar merge tree (Kruskal's joins), the 3D grasp listing (plateaus of tied
grasps) and the medial-region count (regions of a link's boundary walk). Array-backed with
full path compression; :meth:`UnionFind.union` keeps the first argument's root, which the
merge tree relies on to name the joined component.

Examples
--------
>>> uf = UnionFind(5)
>>> uf.union(0, 1), uf.union(3, 4), uf.union(1, 4)
(0, 3, 0)
>>> uf.groups()
[[0, 1, 3, 4], [2]]
"""

from __future__ import annotations

__all__ = ["UnionFind"]


class UnionFind:
    """Disjoint sets of the integers ``0 .. n-1``, each its own set at first.

    Parameters
    ----------
    n : int
        Number of elements.
    """

    __slots__ = ("parent",)

    def __init__(self, n: int) -> None:
        self.parent = list(range(n))

    def find(self, x: int) -> int:
        """The root of ``x``'s set (and every element on the way now points at it)."""
        parent = self.parent
        root = x
        while parent[root] != root:
            root = parent[root]
        while parent[x] != root:
            parent[x], x = root, parent[x]
        return root

    def union(self, a: int, b: int) -> int:
        """Join the sets of ``a`` and ``b``; the root of ``a``'s set stays the root and is returned."""
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[rb] = ra
        return ra

    def groups(self) -> list[list[int]]:
        """The sets, each sorted, in the order of their smallest element."""
        out: dict[int, list[int]] = {}
        for x in range(len(self.parent)):
            out.setdefault(self.find(x), []).append(x)
        return list(out.values())
