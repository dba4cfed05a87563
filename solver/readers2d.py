"""Read planar outlines from the formats clients send.

Supported: a vertex list, a GeoJSON Polygon (or a Feature holding one), WKT,
and DXF/SVG files read with trimesh. Only the outer ring is used: fingers stay
outside the object, so holes are dropped and counted in the report.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import shapely.wkt

from .errors import GeometryError
from .polygon import NormalizationReport, Polygon, normalize_polygon
from .tolerance import TOL, Tolerance

__all__ = ["from_vertices", "from_geojson", "from_wkt", "from_file", "read_polygon"]


def from_vertices(coords: Any, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a plain ``[[x, y], ...]`` vertex list."""
    return normalize_polygon(coords, tol=tol)


def from_geojson(obj: dict[str, Any] | str, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a GeoJSON ``Polygon`` geometry or a ``Feature`` holding one."""
    if isinstance(obj, str):
        try:
            obj = json.loads(obj)
        except json.JSONDecodeError as exc:
            raise GeometryError("bad_geojson", f"not valid JSON: {exc}") from None
    if not isinstance(obj, dict):
        raise GeometryError("bad_geojson", "GeoJSON must be an object")
    if obj.get("type") == "Feature":
        obj = obj.get("geometry") or {}
    if obj.get("type") != "Polygon":
        raise GeometryError("bad_geojson", f"expected a GeoJSON Polygon, got {obj.get('type')!r}")
    rings = obj.get("coordinates")
    if not isinstance(rings, list) or not rings:
        raise GeometryError("bad_geojson", "a GeoJSON Polygon needs at least one ring")
    outer = [pt[:2] if isinstance(pt, (list, tuple)) else pt for pt in rings[0]]
    return normalize_polygon(outer, holes=len(rings) - 1, tol=tol)


def from_wkt(text: str, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a WKT ``POLYGON``."""
    try:
        geom = shapely.wkt.loads(text)
    except Exception as exc:  # shapely raises GEOSException subclasses for bad WKT
        raise GeometryError("bad_wkt", f"not valid WKT: {exc}") from None
    if geom.geom_type != "Polygon":
        raise GeometryError("bad_wkt", f"expected a WKT POLYGON, got {geom.geom_type}")
    return normalize_polygon(np.asarray(geom.exterior.coords)[:, :2], holes=len(geom.interiors), tol=tol)


def from_file(path: str | Path, part: int | None = None, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Read the outer ring of one closed outline in a DXF or SVG file.

    Parameters
    ----------
    path : str or Path
    part : int, optional
        Which closed outline to use when the drawing holds several
        (outlines are numbered by decreasing area).
    """
    import trimesh

    path = Path(path)
    if not path.exists():
        raise GeometryError("file_not_found", f"no such file: {path}")
    try:
        loaded = trimesh.load(str(path))
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise GeometryError("unreadable_file", f"cannot read {path.name}: {exc}") from None
    polys = list(getattr(loaded, "polygons_full", None) or [])
    if not polys:
        raise GeometryError("no_closed_outline", f"{path.name} holds no closed planar outline")
    polys.sort(key=lambda p: -p.area)
    if part is None:
        if len(polys) > 1:
            areas = ", ".join(f"{i}: area {p.area:.4g}" for i, p in enumerate(polys))
            raise GeometryError(
                "several_parts",
                f"{path.name} holds {len(polys)} outlines; choose one with part ({areas})",
                {"parts": len(polys)},
            )
        part = 0
    if not 0 <= part < len(polys):
        raise GeometryError("bad_part", f"part {part} does not exist; {path.name} holds {len(polys)}", {"part": part})
    chosen = polys[part]
    return normalize_polygon(np.asarray(chosen.exterior.coords)[:, :2], holes=len(chosen.interiors), tol=tol)


def read_polygon(source: str, part: int | None = None, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Read a polygon from a path, WKT, GeoJSON or JSON vertex-list text."""
    text = source.strip()
    if text.upper().startswith("POLYGON"):
        return from_wkt(text, tol)
    if text.startswith("{"):
        return from_geojson(text, tol)
    if text.startswith("["):
        try:
            return from_vertices(json.loads(text), tol)
        except json.JSONDecodeError as exc:
            raise GeometryError("bad_coordinates", f"not a JSON vertex list: {exc}") from None
    path = Path(source)
    if path.suffix.lower() == ".json" and path.exists():
        data = json.loads(path.read_text())
        return from_geojson(data, tol) if isinstance(data, dict) else from_vertices(data, tol)
    if path.suffix.lower() == ".wkt" and path.exists():
        return from_wkt(path.read_text(), tol)
    return from_file(path, part=part, tol=tol)
