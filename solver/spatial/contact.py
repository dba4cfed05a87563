"""Contact space of a mesh: node values and polychoron minima, computed lazily.

A node ``(a, b)`` lies on every polychoron ``P_ij`` with face ``i`` incident
to ``a`` and face ``j`` incident to ``b``. The minimum of ``d`` over ``P_ij``
is attained at one of its boundary nodes (``d`` is convex on ``P_ij``,
Lemma 3.9.1, and an interior minimum needs parallel faces, whose minimum set
then also reaches the boundary), so each polychoron's minimum node is the
smallest of its 42 candidates. Minima are cached per polychoron; node values
are cached as nodes are met.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import trimesh

from .features import EDGE, FACE, Features
from .medial import LinkCache
from .nodes import node_points, polychoron_nodes

if TYPE_CHECKING:  # the table module builds on this one
    from .tunnels import TunnelTable

__all__ = ["ContactSpace3D"]


class ContactSpace3D:
    """Lazy contact space of one mesh.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        A mesh accepted by :func:`solver.spatial.mesh.load_mesh`.
    features : Features, optional
        Reuse precomputed features.
    """

    def __init__(self, mesh: trimesh.Trimesh, features: Features | None = None):
        self.mesh = mesh
        self.feat = features or Features.from_mesh(mesh)
        self.links = LinkCache(self.feat)
        self.nf = self.feat.n_features
        self.eps = self.feat.eps
        self._values: dict[int, float] = {}
        self._minima: dict[int, tuple[int, float]] = {}
        self.polychora_evaluated = 0
        self.tunnel_table: TunnelTable | None = None  # set by tunnels.table_for: every tunnel edge of the mesh

    # -- nodes -------------------------------------------------------------
    def features_of(self, key: int) -> tuple[int, int]:
        """Global feature ids ``(a, b)`` of a node."""
        return key // self.nf, key % self.nf

    def key(self, a: int, b: int) -> int:
        """Node key of feature pair ``(a, b)``."""
        return int(a) * self.nf + int(b)

    def value(self, key: int) -> float:
        """Opening ``d`` at a node."""
        v = self._values.get(key)
        if v is None:
            p1, p2 = node_points(self.feat, key)
            v = float(np.linalg.norm(p1 - p2))
            self._values[key] = v
        return v

    def points(self, key: int) -> tuple[np.ndarray, np.ndarray]:
        """Finger positions, two (3,) float arrays."""
        return node_points(self.feat, key)

    def node_type(self, key: int) -> str:
        """``"VV"``, ``"VE"``, ``"EV"``, ``"VF"``, ``"FV"`` or ``"EE"``."""
        a, b = self.features_of(key)
        ka, kb = self.feat.kind(a)[0], self.feat.kind(b)[0]
        return "VEF"[ka] + "VEF"[kb]

    def is_escape(self, key: int) -> bool:
        """Both fingers at one point (``d = 0``)."""
        return self.value(key) <= self.eps

    def escape_node(self, fid: int) -> int:
        """An escape node reachable at ``d = 0`` from a finger pair meeting on ``fid``."""
        v = self.feat.a_vertex(fid)
        return self.key(v, v)

    # -- polychora ----------------------------------------------------------
    def polychora(self, key: int) -> tuple[np.ndarray, np.ndarray]:
        """Face pairs ``(i, j)`` of the polychora holding the node, two (m,) int arrays."""
        a, b = self.features_of(key)
        fa, fb = self.feat.incident_faces(a), self.feat.incident_faces(b)
        return np.repeat(fa, len(fb)), np.tile(fb, len(fa))

    def minima(self, fi: np.ndarray, fj: np.ndarray) -> tuple[list[int], list[float]]:
        """Minimum node and its value of each polychoron ``P_ij`` (cached)."""
        F = self.feat.n_faces
        ids = (fi.astype(np.int64) * F + fj).tolist()
        todo = [k for k, pid in enumerate(ids) if pid not in self._minima]
        if todo:
            keys, vals = polychoron_nodes(self.feat, fi[todo], fj[todo])
            self.polychora_evaluated += len(todo)
            arg = np.argmin(vals, axis=1)
            rows = np.arange(len(todo))
            mk, mv = keys[rows, arg].tolist(), vals[rows, arg].tolist()
            for k, key, val in zip(todo, mk, mv):
                self._minima[ids[k]] = (key, val)
                self._values.setdefault(key, val)
        out = [self._minima[pid] for pid in ids]
        return [k for k, _ in out], [v for _, v in out]

    def candidates(self, fi: np.ndarray, fj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The 42 candidates of each polychoron (see ``polychoron_nodes``), values recorded."""
        keys, vals = polychoron_nodes(self.feat, fi, fj)
        self.polychora_evaluated += len(fi)
        ok = np.isfinite(vals)
        self._values.update(zip(keys[ok].tolist(), vals[ok].tolist()))
        return keys, vals

    def nodes_of(self, fi: np.ndarray, fj: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """All boundary nodes of the given polychora: keys (k,) int and values (k,) float."""
        keys, vals = polychoron_nodes(self.feat, fi, fj)
        ok = np.isfinite(vals)
        keys, vals = keys[ok], vals[ok]
        for key, val in zip(keys.tolist(), vals.tolist()):
            self._values.setdefault(key, val)
        return keys, vals

    def cell_minimum(self, a: int, b: int) -> int:
        """The node minimising ``d`` over the closed cell ``a x b`` (sub-feature pairs).

        Parameters
        ----------
        a, b : int
            Global feature ids (any kinds, faces included).
        """
        sa, sb = self._closure(a), self._closure(b)
        fa = self.feat.incident_faces(a)
        fb = self.feat.incident_faces(b)
        keys, vals = self.nodes_of(np.repeat(fa, len(fb)), np.tile(fb, len(fa)))
        inside = np.isin(keys // self.nf, sa) & np.isin(keys % self.nf, sb)
        keys, vals = keys[inside], vals[inside]
        return int(keys[int(np.argmin(vals))])

    def _closure(self, fid: int) -> np.ndarray:
        feat = self.feat
        k, i = feat.kind(fid)
        if k == EDGE:
            return np.array([fid, *feat.edges[i]])
        if k == FACE:
            return np.array([fid, *feat.faces[i], *(feat.n_vertices + feat.face_edges[i])])
        return np.array([fid])
