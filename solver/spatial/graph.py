"""The augmented caging graph of a mesh, generated lazily as the search expands it.

Edges: every boundary node of a polychoron is joined to the polychoron's
minimum node (a star: for bottleneck paths equivalent to the thesis's
complete graph on the polychoron's nodes, since ``d`` is convex there), and
every local minimum of ``d`` in contact space gets a tunnel (retraction)
edge per finger that can leave the surface straight toward the other finger
(Section 3.9.5): the finger retracts along the grasp line until it hits the
surface (a trimesh ray cast that ignores the hit at its own origin); the
edge ends at the minimum node of the polychoron holding the hit
configuration, or at an escape node when the finger reaches the other one.
The opening only decreases along a retraction, so every such edge is a real
path in free space. Tunnel edges are found from the node the search expands;
to cross one from its low end, give the graph the reverse edges of a
:class:`~solver.spatial.tunnels.TunnelTable` (all tunnels of the mesh).
"""

from __future__ import annotations

import numpy as np
import trimesh

from ..tolerance import TOL
from .contact import ContactSpace3D
from .medial import classify_contact_pair, direction_state, surface_approaches

__all__ = ["CagingGraph3D", "RayCaster"]


class RayCaster:
    """First surface hit of rays leaving the surface (trimesh ray module).

    Parameters
    ----------
    mesh : trimesh.Trimesh
    scale : float
        Object size, for the origin tolerance ``TOL.ray_length(scale)``.
    """

    def __init__(self, mesh: trimesh.Trimesh, scale: float):
        self.intersector = trimesh.ray.ray_triangle.RayMeshIntersector(mesh)
        self.skip = TOL.ray_length(scale)
        self.cast = 0

    def first_hits(self, origins: np.ndarray, directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance and face of the first hit beyond each ray's origin.

        Parameters
        ----------
        origins, directions : (k, 3) float
            Directions unit length.

        Returns
        -------
        t : (k,) float
            ``inf`` where nothing is hit.
        face : (k,) int
            ``-1`` where nothing is hit.
        """
        k = len(origins)
        t = np.full(k, np.inf)
        face = np.full(k, -1, dtype=np.int64)
        self.cast += k
        locations, ray_idx, tri_idx = self.intersector.intersects_location(origins, directions, multiple_hits=True)
        if len(ray_idx):
            dist = np.einsum("ij,ij->i", locations - origins[ray_idx], directions[ray_idx])
            keep = dist > self.skip
            for r, dd, f in zip(ray_idx[keep].tolist(), dist[keep].tolist(), tri_idx[keep].tolist()):
                if dd < t[r]:
                    t[r], face[r] = dd, f
        return t, face


class CagingGraph3D:
    """Lazy augmented caging graph of a mesh (implements ``search.CagingGraph``).

    Parameters
    ----------
    space : ContactSpace3D
    tunnels : bool, optional
        Add tunnel edges (default); off only to show they are needed.
    reverse_tunnels : dict, optional
        ``{target: [sources]}`` from a :class:`~solver.spatial.tunnels.TunnelTable`:
        lets the search cross tunnel edges from their low end too.
    """

    def __init__(self, space: ContactSpace3D, tunnels: bool = True,
                 reverse_tunnels: dict[int, list[int]] | None = None):
        self.space = space
        self.tunnels = tunnels
        self.reverse_tunnels = reverse_tunnels if tunnels else None
        self.tunnel_edges = 0
        self._rays: RayCaster | None = None
        self._tunnels: dict[int, list[int]] = {}
        self._classes: dict[int, dict] = {}

    def value(self, node: int) -> float:
        """Opening at the node."""
        return self.space.value(node)

    def is_escape(self, node: int) -> bool:
        """Fingers coincide."""
        return self.space.is_escape(node)

    def neighbours(self, node: int) -> list[int]:
        """Star neighbours on every polychoron of the node, plus its tunnel targets.

        All polychora of the node are evaluated in one vectorised call: the
        minimum of each, and every node of those whose minimum the node is.
        """
        sp = self.space
        fi, fj = sp.polychora(node)
        keys, vals = sp.candidates(fi, fj)
        d = sp.value(node)
        arg = np.argmin(vals, axis=1)
        rows = np.arange(len(fi))
        mins = vals[rows, arg]
        out = [m for m in keys[rows, arg].tolist() if m != node]
        at_min = mins >= d - sp.eps
        if at_min.any():
            sub_k, sub_v = keys[at_min], vals[at_min]
            out.extend(sub_k[np.isfinite(sub_v)].tolist())
        if self.tunnels and at_min.all() and d > sp.eps:
            out.extend(self.tunnel_targets(node))
        if self.reverse_tunnels:
            out.extend(self.reverse_tunnels.get(node, ()))
        return out

    def is_local_min(self, node: int) -> bool:
        """The node is a minimum of every polychoron it lies on (ties included)."""
        sp = self.space
        _, vals = sp.minima(*sp.polychora(node))
        return min(vals) >= sp.value(node) - sp.eps

    def classify(self, node: int) -> dict:
        """Theorem 3.7.7 at the node (see :func:`medial.classify_contact_pair`), cached."""
        c = self._classes.get(node)
        if c is None:
            a, b = self.space.features_of(node)
            p1, p2 = self.space.points(node)
            c = classify_contact_pair(self.space.links, a, b, p1, p2)
            self._classes[node] = c
        return c

    def is_immobilizing(self, node: int) -> bool:
        """Both medial regions empty (and ``d > 0``)."""
        sp = self.space
        if sp.is_escape(node):
            return False
        a, b = sp.features_of(node)
        p1, p2 = sp.points(node)
        w = (p2 - p1) / np.linalg.norm(p2 - p1)
        # Cheap necessary condition first: no surface direction approaches the other finger.
        if surface_approaches(sp.links(a), w) or surface_approaches(sp.links(b), -w):
            return False
        return self.classify(node)["type"] == "immobilizing"

    def tunnel_targets(self, node: int) -> list[int]:
        """End nodes of the retraction edges leaving the node (cached)."""
        cached = self._tunnels.get(node)
        if cached is not None:
            return cached
        sp = self.space
        a, b = sp.features_of(node)
        p1, p2 = sp.points(node)
        d = float(np.linalg.norm(p2 - p1))
        w = (p2 - p1) / d
        movers = []
        if direction_state(sp.links(a), w) == "free":
            movers.append((0, p1, w))
        if direction_state(sp.links(b), -w) == "free":
            movers.append((1, p2, -w))
        out: list[int] = []
        if movers:
            if self._rays is None:
                self._rays = RayCaster(sp.mesh, sp.feat.scale)
            origins = np.array([m[1] for m in movers])
            dirs = np.array([m[2] for m in movers])
            t, face = self._rays.first_hits(origins, dirs)
            for (finger, _, _), tf, f in zip(movers, t.tolist(), face.tolist()):
                still = b if finger == 0 else a
                if f < 0 or tf >= d - sp.eps:
                    out.append(sp.escape_node(still))
                    continue
                other = sp.feat.incident_faces(still)
                hit = np.full(len(other), f)
                fi, fj = (hit, other) if finger == 0 else (other, hit)
                mins, _ = sp.minima(fi, fj)
                out.extend(m for m in mins if m != node)
        self.tunnel_edges += len(out)
        self._tunnels[node] = out
        return out
