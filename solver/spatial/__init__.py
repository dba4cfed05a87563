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

from .cage import Cage3DResult, cage3d
from .contact import ContactSpace3D
from .mesh import MeshReport, load_mesh

__all__ = ["Cage3DResult", "ContactSpace3D", "MeshReport", "cage3d", "load_mesh"]
