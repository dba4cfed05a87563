"""Exact caging computations: pure numpy/scipy/shapely/trimesh, no HTTP.

Subpackages and modules
-----------------------
tolerance   the single tolerance object used by every predicate
errors      the exceptions raised for bad input (with a stable ``code``)
polygon     planar polygon validation and normalisation
formats     which format a file is in: its extension, else its first bytes
readers2d   polygon readers: vertex lists, GeoJSON, WKT, DXF/SVG files
planar      two fingers around a polygon (thesis chapter 2)
spatial     two fingers around a closed triangle mesh (thesis chapter 3)
robust3     three fingers around a convex polygon, robust hand shapes (chapter 4)
scan        point clouds and meshes to outlines with a reported error eps (section 2.10)
plan        grasp plans: the eps band, capture regions (section 2.9), ranking
search      the dimension-free best-first search and closed-list reading
result      the answer of a two-finger caging query (shared by planar, spatial)
drawing     SVG and glTF drawings of every answer (plane, contact space, mesh, robust3)
progress    what long work reports while it runs; progress_bar shows it in the CLI
unionfind   the one union-find (merge tree, 3D plateaus, medial regions)
(the ``caging`` command line lives above this package, in ``caging_cli``)
lazy        package exports loaded on first use (a fast command line)

``SOLVER_VERSION`` prefixes object ids, job ids and cache keys: raise it
whenever an answer or the layout of a cached array (merge tree, tunnel
table, mesh) changes, so that nothing computed by an older solver is reused.
"""

SOLVER_VERSION = "0.4.0"

__all__ = ["SOLVER_VERSION"]
