"""Exact caging computations: pure numpy/scipy/shapely/trimesh, no HTTP.

Subpackages and modules
-----------------------
tolerance   the single tolerance object used by every predicate
errors      the exceptions raised for bad input (with a stable ``code``)
polygon     planar polygon validation and normalisation
readers2d   polygon readers: vertex lists, GeoJSON, WKT, DXF/SVG files
planar      two fingers around a polygon (thesis chapter 2)
"""

SOLVER_VERSION = "0.1.0"

__all__ = ["SOLVER_VERSION"]
