"""Read planar outlines from the formats clients send.

Supported: a vertex list, a GeoJSON Polygon (or a Feature holding one), WKT,
and DXF/SVG files read with trimesh; files are recognised by extension or, failing
that, by content (`solver.formats`). Only the outer ring is used: fingers stay
outside the object, so holes are dropped and counted in the report.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import shapely.wkt

from .errors import GeometryError
from .formats import MESH_FORMATS, OUTLINE_FORMATS, resolve_format
from .polygon import NormalizationReport, Polygon, normalize_polygon
from .tolerance import TOL, Tolerance

__all__ = ["file_bytes", "from_vertices", "from_geojson", "from_wkt", "from_file", "read_outline", "outline_ring", "read_polygon"]


def from_vertices(coords: Any, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a plain ``[[x, y], ...]`` vertex list."""
    return normalize_polygon(coords, tol=tol)


def _geojson_outer(obj: Any) -> tuple[Any, int]:
    """The outer ring and the number of holes of a GeoJSON Polygon or Feature."""
    if not isinstance(obj, dict):
        raise GeometryError("bad_geojson", "GeoJSON must be an object")
    if obj.get("type") == "Feature":
        obj = obj.get("geometry") or {}
    if obj.get("type") != "Polygon":
        raise GeometryError("bad_geojson", f"expected a GeoJSON Polygon, got {obj.get('type')!r}")
    rings = obj.get("coordinates")
    if not isinstance(rings, list) or not rings or not isinstance(rings[0], list):
        raise GeometryError("bad_geojson", "a GeoJSON Polygon needs at least one ring")
    outer = [pt[:2] if isinstance(pt, (list, tuple)) else pt for pt in rings[0]]
    return outer, len(rings) - 1


def _wkt_outer(text: str) -> tuple[np.ndarray, int]:
    """The outer ring, (n, 2) float, and the number of holes of a WKT POLYGON."""
    try:
        geom = shapely.wkt.loads(text)
    except Exception as exc:  # shapely raises GEOSException subclasses for bad WKT
        raise GeometryError("bad_wkt", f"not valid WKT: {exc}") from None
    if geom.geom_type != "Polygon" or geom.is_empty:
        raise GeometryError("bad_wkt", f"expected a non-empty WKT POLYGON, got {geom.geom_type}")
    return np.asarray(geom.exterior.coords)[:, :2], len(geom.interiors)


def from_geojson(obj: dict[str, Any] | str, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a GeoJSON ``Polygon`` geometry or a ``Feature`` holding one."""
    if isinstance(obj, str):
        try:
            obj = json.loads(obj)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise GeometryError("bad_geojson", f"not valid JSON: {exc}") from None
    outer, holes = _geojson_outer(obj)
    return normalize_polygon(outer, holes=holes, tol=tol)


def from_wkt(text: str, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a WKT ``POLYGON``."""
    outer, holes = _wkt_outer(text)
    return normalize_polygon(outer, holes=holes, tol=tol)


def _drawing_outer(data: bytes, fmt: str, part: int | None, name: str) -> tuple[np.ndarray, int]:
    """The outer ring and hole count of one closed outline of a DXF or SVG drawing."""
    import trimesh

    try:
        drawing = trimesh.load_path(io.BytesIO(data), file_type=fmt)
    except Exception as exc:  # trimesh raises many types for malformed drawings
        raise GeometryError("unreadable_file", f"cannot read {name} as {fmt.upper()}: {exc}") from None
    if len(getattr(drawing, "entities", ())) == 0:
        raise GeometryError("no_closed_outline", f"{name} holds no drawing entities")
    # Outlines are assembled lazily, and broken entities fail only then (inside numpy/shapely).
    try:
        polys = list(getattr(drawing, "polygons_full", None) or [])
    except Exception as exc:
        raise GeometryError("unreadable_file", f"cannot assemble the outlines of {name}: {exc}") from None
    polys = [p for p in polys if p is not None and not p.is_empty and np.isfinite(p.area) and p.area > 0]
    if not polys:
        raise GeometryError("no_closed_outline", f"{name} holds no closed planar outline")
    polys.sort(key=lambda p: -p.area)
    if part is None:
        if len(polys) > 1:
            areas = ", ".join(f"{i}: area {p.area:.4g}" for i, p in enumerate(polys))
            raise GeometryError(
                "several_parts",
                f"{name} holds {len(polys)} outlines; choose one with part ({areas})",
                {"parts": len(polys)},
            )
        part = 0
    if not 0 <= part < len(polys):
        raise GeometryError("bad_part", f"part {part} does not exist; {name} holds {len(polys)}", {"part": part})
    chosen = polys[part]
    return np.asarray(chosen.exterior.coords)[:, :2], len(chosen.interiors)


def _text(data: bytes, name: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise GeometryError("unreadable_file", f"{name} is not UTF-8 text (byte {exc.start})") from None


def _json(data: bytes, name: str) -> Any:
    try:
        return json.loads(_text(data, name))
    except (json.JSONDecodeError, RecursionError) as exc:
        raise GeometryError("bad_json", f"{name} is not valid JSON: {exc}") from None


def outline_ring(data: bytes, fmt: str | None, part: int | None = None, name: str = "the data") -> tuple[Any, int]:
    """The outer ring and hole count of an outline file's content, not yet normalised.

    Parameters
    ----------
    data : bytes
        The file's content.
    fmt : str or None
        One of `solver.formats.OUTLINE_FORMATS` (see `solver.formats.resolve_format`);
        None when the format could not be told, which is refused.
    part : int, optional
        Which closed outline of a drawing (numbered by decreasing area).
    name : str
        How errors name the file.

    Returns
    -------
    ring : (n, 2) array-like
        The outer ring as read (closing vertex, duplicates and orientation untouched).
    holes : int
        How many holes the outline had.
    """
    if fmt is None or fmt not in OUTLINE_FORMATS:
        told = "could not be told from its name or content" if fmt is None else f"{fmt!r}"
        hint = " (a mesh: use cage3d)" if fmt in MESH_FORMATS else ""
        raise GeometryError(
            "unsupported_format",
            f"{name}: format {told}{hint}; outlines are read from {', '.join('.' + f for f in OUTLINE_FORMATS)}",
            {"formats": list(OUTLINE_FORMATS)},
        )
    if fmt in ("dxf", "svg"):
        return _drawing_outer(data, fmt, part, name)
    if fmt == "wkt":
        return _wkt_outer(_text(data, name))
    obj = _json(data, name)
    if isinstance(obj, list):
        return obj, 0
    return _geojson_outer(obj)


def read_outline(
    data: bytes, fmt: str | None, part: int | None = None, name: str = "the data", tol: Tolerance = TOL
) -> tuple[Polygon, NormalizationReport]:
    """Normalise the outline in a file's content (see `outline_ring` for the parameters)."""
    ring, holes = outline_ring(data, fmt, part, name)
    return normalize_polygon(ring, holes=holes, tol=tol)


def file_bytes(path: str | Path) -> bytes:
    """A file's content; ``file_not_found`` or ``unreadable_file`` instead of an OSError."""
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise GeometryError("file_not_found", f"no such file: {path}") from None
    except OSError as exc:
        raise GeometryError("unreadable_file", f"cannot read {path}: {exc.strerror or exc}") from None


def from_file(path: str | Path, part: int | None = None, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Read one closed outline from a file: GeoJSON, JSON vertex list, WKT, DXF or SVG.

    The extension names the format (``.geojson``, ``.json``, ``.wkt``, ``.dxf``, ``.svg``);
    any other extension, or none, is decided from the content (`solver.formats.sniff_format`).

    Parameters
    ----------
    path : str or Path
    part : int, optional
        Which closed outline to use when the drawing holds several
        (outlines are numbered by decreasing area).
    """
    path = Path(path)
    data = file_bytes(path)
    return read_outline(data, resolve_format(path.name, data), part=part, name=path.name, tol=tol)


def read_polygon(source: str, part: int | None = None, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Read a polygon from a path, or from WKT, GeoJSON or JSON vertex-list text given inline."""
    text = source.strip()
    if text.upper().startswith("POLYGON"):
        return from_wkt(text, tol)
    if text.startswith("{"):
        return from_geojson(text, tol)
    if text.startswith("["):
        try:
            return from_vertices(json.loads(text), tol)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise GeometryError("bad_coordinates", f"not a JSON vertex list: {exc}") from None
    return from_file(source, part=part, tol=tol)
