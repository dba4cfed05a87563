"""Features of a closed triangle mesh: vertices, edges and faces with one numbering.

Feature ids are global: vertices ``0..V-1``, edges ``V..V+E-1``, faces
``V+E..V+E+F-1``. An edge between two coplanar triangles is *flat*: it is a
feature of the triangulation, not of the solid, and nodes on it are ordinary
points of contact space (the graph stays correct with them, and
:mod:`solver.spatial.medial` classifies them as plain surface points), which
is why answers do not change when a flat region is re-triangulated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from ..tolerance import TOL

__all__ = ["Features", "VERTEX", "EDGE", "FACE"]

VERTEX, EDGE, FACE = 0, 1, 2


@dataclass
class Features:
    """Topology and geometry of a validated mesh.

    Attributes
    ----------
    vertices : (V, 3) float
    faces : (F, 3) int
        Outward (counter-clockwise seen from outside) winding.
    normals : (F, 3) float
        Unit outward face normals.
    edges : (E, 2) int
        Unique edges, each ``(a, b)`` with ``a < b``.
    face_edges : (F, 3) int
        Edge of face corners ``(k, k+1)``.
    edge_faces : (E, 2) int
        The two faces of each edge.
    edge_kind : (E,) int
        ``+1`` convex, ``-1`` reflex (concave), ``0`` flat (coplanar faces).
    vertex_faces : list of (k,) int
        Faces around each vertex.
    inward : (F, 3, 3) float
        For side ``k`` of each face (corner ``k`` to ``k+1``), the unit vector
        in the face's plane, perpendicular to the side, pointing into the face.
    scale : float
        Diagonal of the bounding box.
    eps : float
        Length tolerance (``TOL.mesh_length(scale)``).
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    edges: np.ndarray
    face_edges: np.ndarray
    edge_faces: np.ndarray
    edge_kind: np.ndarray
    vertex_faces: list[np.ndarray]
    inward: np.ndarray
    scale: float
    eps: float

    @classmethod
    def from_mesh(cls, mesh: trimesh.Trimesh) -> Features:
        """Build from a mesh accepted by :func:`solver.spatial.mesh.load_mesh`."""
        v = np.asarray(mesh.vertices, dtype=float)
        f = np.asarray(mesh.faces, dtype=np.int64)
        tri = v[f]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        corner = np.stack([f, np.roll(f, -1, axis=1)], axis=2).reshape(-1, 2)
        edges, inverse = np.unique(np.sort(corner, axis=1), axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        face_edges = inverse.reshape(-1, 3)
        order = np.argsort(inverse, kind="stable")
        edge_faces = (order // 3).reshape(-1, 2)
        scale = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
        na, nb = n[edge_faces[:, 0]], n[edge_faces[:, 1]]
        cos = np.einsum("ij,ij->i", na, nb)
        # Face b's corner off the edge lies below face a's plane at a convex edge.
        off = _opposite_corner(f, edge_faces[:, 1], edges)
        height = np.einsum("ij,ij->i", v[off] - v[edges[:, 0]], na)
        kind = np.where(height < 0, 1, -1)
        kind[cos >= 1.0 - TOL.mesh_angle] = 0
        vf_order = np.argsort(f.reshape(-1), kind="stable")
        counts = np.bincount(f.reshape(-1), minlength=len(v))
        splits = np.cumsum(counts)[:-1]
        vertex_faces = np.split(vf_order // 3, splits)
        side = np.roll(tri, -1, axis=1) - tri
        inward = np.cross(n[:, None, :], side)
        inward /= np.linalg.norm(inward, axis=2, keepdims=True)
        return cls(
            v,
            f,
            n,
            edges,
            face_edges,
            edge_faces,
            kind.astype(np.int8),
            vertex_faces,
            inward,
            scale,
            TOL.mesh_length(scale),
        )

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_edges(self) -> int:
        return len(self.edges)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def n_features(self) -> int:
        return self.n_vertices + self.n_edges + self.n_faces

    def kind(self, fid: int) -> tuple[int, int]:
        """``(VERTEX|EDGE|FACE, local index)`` of a global feature id."""
        if fid < self.n_vertices:
            return VERTEX, fid
        if fid < self.n_vertices + self.n_edges:
            return EDGE, fid - self.n_vertices
        return FACE, fid - self.n_vertices - self.n_edges

    def fid(self, kind: int, index: int) -> int:
        """Global feature id of a local ``(kind, index)``."""
        return index + (0, self.n_vertices, self.n_vertices + self.n_edges)[kind]

    def incident_faces(self, fid: int) -> np.ndarray:
        """Faces whose closure contains the feature."""
        k, i = self.kind(fid)
        if k == VERTEX:
            return self.vertex_faces[i]
        if k == EDGE:
            return self.edge_faces[i]
        return np.array([i])

    def a_vertex(self, fid: int) -> int:
        """One vertex of the feature (escape nodes sit at vertices)."""
        k, i = self.kind(fid)
        if k == VERTEX:
            return i
        if k == EDGE:
            return int(self.edges[i, 0])
        return int(self.faces[i, 0])

    def name(self, fid: int) -> tuple[str, int]:
        """``("vertex"|"edge"|"face", index)``."""
        k, i = self.kind(fid)
        return ("vertex", "edge", "face")[k], i


def _opposite_corner(faces: np.ndarray, which: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """For each edge, the corner of face ``which`` that is not on the edge."""
    tri = faces[which]
    on = (tri == edges[:, :1]) | (tri == edges[:, 1:])
    return tri[~on]
