"""Two fingers around a closed triangle mesh (thesis chapter 3).

Modules
-------
mesh       load and validate meshes (defects named with their location), repair
features   vertices, edges (convex / reflex / flat), faces; one id space
nodes      VV, VE, EV, VF, FV, EE nodes and polychoron candidates (vectorised)
contact    lazy contact space: node values, polychoron minima
medial     medial regions M1, M2 and Theorem 3.7.7 (node characterisation)
graph      the lazy augmented caging graph (star and tunnel edges)
tunnels    the tunnel table: every tunnel edge of a mesh, crossable both ways
grasp      target grasps: placement, snapping, squeeze
cage       caging sets around one grasp (lazy search)
grasps     immobilizing grasps near a point or of a whole mesh
full       baseline: the whole graph built first, then searched
synthetic  spools, dimpled slabs, large test meshes
api        ``solve(request) -> dict`` for the service and the CLI
"""

from __future__ import annotations

from ..lazy import lazy_exports

# The public names load their modules on first use, so ``caging --help`` and the CLI's other
# subcommands do not pay for trimesh.
_EXPORTS = {
    "Cage3DResult": "cage",
    "cage3d": "cage",
    "ContactSpace3D": "contact",
    "MeshReport": "mesh",
    "load_mesh": "mesh",
}

__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
