"""Feature references in the caller's own numbering, mapped onto the solvers' geometry.

A caller numbers the vertices (and edges, faces) of the polygon or mesh it sent. The
solvers number the geometry after normalisation: duplicate, closing and collinear
vertices dropped, a clockwise ring reversed, and, for the service's canonical form,
the ring rotated to its smallest vertex or the mesh's vertices and faces sorted. A
vertex index, an edge index or an arc length therefore means different places in the
two numberings whenever normalisation changed anything.

These classes translate one finger's reference from the input numbering into the
target numbering, by meaning rather than by position:

- a polygon vertex that survived keeps being that vertex; one that was dropped
  (collinear, duplicate, closing) becomes its point, which lies on the boundary;
- a polygon edge becomes the target edge that contains it (a dropped collinear
  vertex merges two input edges into one straight target edge); an edge of zero
  length (between duplicate vertices) is refused;
- an arc length ``s`` is measured along the input ring from input vertex 0 in the
  input's direction and becomes the boundary point it reaches;
- a mesh vertex, face or edge becomes the target feature with the same vertices
  (found by position: merging and grid snapping move vertices by far less than the
  mesh's features are apart), with barycentric weights re-ordered to the target
  face's vertex order and ``t`` measured from the target edge's first vertex; a face
  that normalisation removed (degenerate, repeated) is refused.

Edges of a mesh in the input numbering are, as in the target, the sorted unique
vertex pairs of its faces (``(a, b)`` with ``a < b``, in lexicographic order).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import GraspError
from .tolerance import TOL

__all__ = ["MeshNumbering", "PolygonNumbering", "mesh_edges"]


def mesh_edges(faces: np.ndarray) -> np.ndarray:
    """The unique edges ``(E, 2)`` of triangles ``faces`` ``(m, 3)``: sorted pairs, lexicographic order."""
    corner = np.asarray(faces, dtype=np.int64)[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    return np.unique(np.sort(corner, axis=1), axis=0)


def _checked(index: int, count: int, what: str, where: str, code: str = "bad_feature_index") -> int:
    """``index`` if it numbers one of ``count`` input features, else ``code`` located at ``where``."""
    if not 0 <= int(index) < count:
        raise GraspError(
            code,
            f"{where}: {what} {index} does not exist (the input has {count}, numbered 0 to {count - 1})",
            {"field": where, what: int(index), "count": count},
        )
    return int(index)


def _removed(where: str, what: str, why: str) -> GraspError:
    return GraspError(
        "feature_removed",
        f"{where}: input {what} {why}, so it names no feature of the object",
        {"field": where},
    )


class PolygonNumbering:
    """Translate finger references from an input ring's numbering to a normalised polygon's.

    Parameters
    ----------
    ring : (n, 2) float
        The ring as the caller sent it (closed or not, either orientation).
    vertices : (m, 2) float
        The target polygon, counter-clockwise.
    index_map : sequence of int or None, length n
        Input vertex -> target vertex, None where normalisation dropped it.
    """

    def __init__(self, ring: Any, vertices: np.ndarray, index_map: Sequence[int | None]):
        ring = np.asarray(ring, dtype=np.float64)
        self.vertices = np.asarray(vertices, dtype=np.float64)
        span = float(np.ptp(self.vertices, axis=0).max())
        # Grid snapping (2**-32 of the size) and the solvers' own tolerance are far below this.
        self.eps = max(TOL.length(span), 1e-9 * span)
        closed = len(ring) > 1 and index_map[-1] is None and np.hypot(*(ring[-1] - ring[0])) <= self.eps
        self.ring = ring[:-1] if closed else ring
        self.index_map = list(index_map[: len(self.ring)])

    @property
    def n(self) -> int:
        """Number of input vertices (and edges), the closing repeat not counted."""
        return len(self.ring)

    def _point_on_target(self, p: np.ndarray) -> dict[str, Any]:
        gaps = np.hypot(*(self.vertices - p).T)
        j = int(np.argmin(gaps))
        if gaps[j] <= self.eps:
            return {"vertex": j}
        return {"point": [float(p[0]), float(p[1])]}

    def vertex(self, index: int, where: str = "vertex") -> dict[str, Any]:
        """The target finger spec of input vertex ``index``: ``{"vertex": j}`` or, if dropped, ``{"point": ...}``."""
        i = _checked(index, self.n, "vertex", where)
        j = self.index_map[i]
        return {"vertex": int(j)} if j is not None else self._point_on_target(self.ring[i])

    def edge(self, index: int, where: str = "edge", code: str = "bad_feature_index") -> int:
        """The target edge containing input edge ``index`` (from input vertex ``index`` to the next).

        ``code`` is the error code of an index beyond the input's edges (``bad_triad`` for a
        three-finger region).
        """
        i = _checked(index, self.n, "edge", where, code)
        a, b = self.ring[i], self.ring[(i + 1) % self.n]
        if np.hypot(*(b - a)) <= self.eps:
            raise _removed(where, f"edge {i}", "has zero length (its ends are duplicate vertices)")
        mid = 0.5 * (a + b)
        p, q = self.vertices, np.roll(self.vertices, -1, axis=0)
        d = q - p
        t = np.clip(np.einsum("ij,ij->i", mid - p, d) / np.einsum("ij,ij->i", d, d), 0.0, 1.0)
        gaps = np.hypot(*(p + t[:, None] * d - mid).T)
        return int(np.argmin(gaps))

    def arc_point(self, s: float) -> dict[str, Any]:
        """The target finger spec of the point at arc length ``s`` along the input ring from input vertex 0."""
        p, q = self.ring, np.roll(self.ring, -1, axis=0)
        lengths = np.hypot(*(q - p).T)
        perimeter = float(lengths.sum())
        s = float(s) % perimeter
        ends = np.cumsum(lengths)
        i = min(int(np.searchsorted(ends, s, side="right")), self.n - 1)
        along = s - (ends[i] - lengths[i])
        point = p[i] + (q[i] - p[i]) * (along / lengths[i] if lengths[i] > 0 else 0.0)
        return self._point_on_target(point)

    def finger(self, spec: dict[str, Any], where: str) -> dict[str, Any]:
        """A finger spec (``point``, ``s``, ``vertex`` or ``edge``) in the target numbering."""
        if spec.get("vertex") is not None:
            return self.vertex(spec["vertex"], f"{where}.vertex")
        if spec.get("edge") is not None:
            return {"edge": self.edge(spec["edge"], f"{where}.edge")}
        if spec.get("s") is not None:
            return self.arc_point(spec["s"])
        return {k: v for k, v in spec.items() if v is not None}


class MeshNumbering:
    """Translate finger references from an input mesh's numbering to a normalised mesh's.

    Parameters
    ----------
    in_faces : (m, 3) int
        The caller's triangles.
    faces : (M, 3) int
        The target mesh's triangles.
    vertex_map : sequence of int or None, length n
        Input vertex -> target vertex (None or -1 where normalisation removed it), e.g. a
        registration's ``index_map``; :meth:`by_position` finds it from the coordinates.
    """

    def __init__(self, in_faces: Any, faces: Any, vertex_map: Sequence[int | None] | np.ndarray):
        self.in_faces = np.asarray(in_faces, dtype=np.int64)
        self.faces = np.asarray(faces, dtype=np.int64)
        self.vertex_map = np.array([-1 if j is None else int(j) for j in vertex_map], dtype=np.int64)
        self.in_edges = mesh_edges(self.in_faces)
        self.edge_index = {(int(a), int(b)): k for k, (a, b) in enumerate(mesh_edges(self.faces))}
        self.face_index = {tuple(sorted(map(int, f))): k for k, f in enumerate(self.faces)}

    @classmethod
    def by_position(
        cls, in_vertices: Any, in_faces: Any, vertices: np.ndarray, faces: np.ndarray, snap: float
    ) -> MeshNumbering:
        """Match input vertices to target vertices by position.

        Parameters
        ----------
        in_vertices : (n, 3) float
        in_faces : (m, 3) int
            The mesh as the caller sent it.
        vertices : (N, 3) float
        faces : (M, 3) int
            The target mesh.
        snap : float
            How far normalisation may have moved a vertex (merging and grid snapping);
            input vertices farther than this from every target vertex, or nearest to one
            no target face uses, were removed.
        """
        from scipy.spatial import cKDTree

        faces = np.asarray(faces, dtype=np.int64)
        dist, nearest = cKDTree(np.asarray(vertices, dtype=np.float64)).query(np.asarray(in_vertices, dtype=np.float64))
        used = np.zeros(len(vertices), dtype=bool)
        used[faces.ravel()] = True
        return cls(in_faces, faces, np.where((dist <= snap) & used[nearest], nearest, -1))

    def index_map(self) -> list[int | None]:
        """Input vertex -> target vertex (None if removed)."""
        return [None if j < 0 else int(j) for j in self.vertex_map]

    def face_map(self) -> list[int | None]:
        """Input face -> target face (None if removed)."""
        mapped = self.vertex_map[self.in_faces]
        return [self.face_index.get(tuple(sorted(map(int, f)))) if (f >= 0).all() else None for f in mapped]

    def _vertex(self, i: int, where: str) -> int:
        j = int(self.vertex_map[i])
        if j < 0:
            raise _removed(where, f"vertex {i}", "is used by no face that normalisation kept")
        return j

    def finger(self, spec: dict[str, Any], where: str) -> dict[str, Any]:
        """A finger spec (``point``, ``vertex``, ``edge`` [+ ``t``], ``face`` [+ ``barycentric``]) in the target numbering."""
        if spec.get("vertex") is not None:
            i = _checked(spec["vertex"], len(self.vertex_map), "vertex", f"{where}.vertex")
            return {"vertex": self._vertex(i, f"{where}.vertex")}
        if spec.get("edge") is not None:
            e = _checked(spec["edge"], len(self.in_edges), "edge", f"{where}.edge")
            a, b = (self._vertex(int(v), f"{where}.edge") for v in self.in_edges[e])
            k = self.edge_index.get((min(a, b), max(a, b)))
            if k is None:
                raise _removed(
                    f"{where}.edge",
                    f"edge {e}",
                    "joins vertices that normalisation merged",
                )
            out: dict[str, Any] = {"edge": k}
            if spec.get("t") is not None:
                out["t"] = float(spec["t"]) if a < b else 1.0 - float(spec["t"])
            return out
        if spec.get("face") is not None:
            f = _checked(spec["face"], len(self.in_faces), "face", f"{where}.face")
            corners = [self._vertex(int(v), f"{where}.face") for v in self.in_faces[f]]
            k = self.face_index.get(tuple(sorted(corners)))
            if k is None:
                raise _removed(f"{where}.face", f"face {f}", "was removed (degenerate or repeated)")
            out = {"face": k}
            if spec.get("barycentric") is not None:
                weight = dict(zip(corners, map(float, spec["barycentric"])))
                out["barycentric"] = [weight[int(v)] for v in self.faces[k]]
            return out
        return {k: v for k, v in spec.items() if v is not None}
