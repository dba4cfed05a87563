"""The one tolerance object of the solver.

Every geometric predicate (is a foot inside an edge, is a direction free, do two
openings tie) asks this object instead of using a literal, so that tolerances
are consistent and relative to the size of the object being solved.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Tolerance", "TOL"]


@dataclass(frozen=True)
class Tolerance:
    """Numerical tolerances, relative to an object's size where they are lengths.

    Attributes
    ----------
    rel : float
        Lengths closer than ``rel * scale`` are equal (duplicate vertices,
        feet at an edge's end point, tied openings).
    angle : float
        Unit-vector cross and dot products smaller than this are zero
        (collinear vertices, a direction tangent to an edge).
    snap : float
        Default distance, relative to ``scale``, within which a finger point
        given by a client is snapped onto the boundary; farther is refused.
    ray : float
        Ray hits closer to the ray's origin than ``ray * scale`` are the
        origin's own surface (a retraction ray starts on the boundary).
    mesh_rel, mesh_angle : float
        ``rel`` and ``angle`` for triangle meshes. Mesh files (STL above
        all) store float32 coordinates, about 1e-7 relative noise, so CAD
        faces meant to be parallel or perpendicular are so only to ~1e-7;
        predicates and tied openings on meshes use these coarser values.
    active : float
        At a numerically optimised placement (the robust three-finger
        diagnostics), a constraint within ``active * scale`` of the optimum
        counts as active when naming the equilibrium grasp.
    """

    rel: float = 1e-9
    angle: float = 1e-9
    snap: float = 1e-3
    ray: float = 1e-7
    mesh_rel: float = 1e-7
    mesh_angle: float = 1e-6
    active: float = 1e-6

    def length(self, scale: float) -> float:
        """Absolute length tolerance for an object of size ``scale``."""
        return self.rel * max(float(scale), 1e-300)

    def mesh_length(self, scale: float) -> float:
        """Absolute length tolerance on a mesh of size ``scale``."""
        return self.mesh_rel * max(float(scale), 1e-300)

    def ray_length(self, scale: float) -> float:
        """Absolute distance below which a ray hit is the ray's own origin."""
        return self.ray * max(float(scale), 1e-300)

    def snap_length(self, scale: float) -> float:
        """Absolute snapping distance for an object of size ``scale``."""
        return self.snap * max(float(scale), 1e-300)


TOL = Tolerance()
