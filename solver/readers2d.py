"""Read planar outlines from the formats clients send.

Supported: a vertex list, a GeoJSON Polygon (or a Feature holding one), WKT,
and DXF/SVG files read with trimesh; files are recognised by extension or, failing
that, by content (`solver.formats`). The ``*_rings`` readers give the outer ring and the
holes as read; the readers that return a normalised polygon use the outer ring (fingers
outside the object) and count the holes in the report.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import shapely
import shapely.wkt

from .errors import GeometryError
from .formats import MESH_FORMATS, OUTLINE_FORMATS, resolve_format
from .polygon import NormalizationReport, Polygon, normalize_polygon
from .tolerance import TOL, Tolerance

__all__ = [
    "file_bytes",
    "from_vertices",
    "from_geojson",
    "from_wkt",
    "from_file",
    "geojson_rings",
    "read_outline",
    "outline_ring",
    "outline_rings",
    "read_ring",
    "read_rings",
    "read_polygon",
]


def from_vertices(coords: Any, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a plain ``[[x, y], ...]`` vertex list."""
    return normalize_polygon(coords, tol=tol)


def geojson_rings(obj: Any) -> tuple[Any, list[Any]]:
    """The outer ring and the holes (in the object's order, as written) of a GeoJSON Polygon or Feature."""
    if not isinstance(obj, dict):
        raise GeometryError("bad_geojson", "GeoJSON must be an object")
    if obj.get("type") == "Feature":
        obj = obj.get("geometry") or {}
    kind = obj.get("type") if isinstance(obj, dict) else type(obj).__name__
    if kind != "Polygon":
        raise GeometryError("bad_geojson", f"expected a GeoJSON Polygon, got {kind!r}")
    rings = obj.get("coordinates")
    if not isinstance(rings, list) or not rings or not isinstance(rings[0], list):
        raise GeometryError("bad_geojson", "a GeoJSON Polygon needs at least one ring")
    bad = [k for k, ring in enumerate(rings) if not isinstance(ring, list)]
    if bad:
        raise GeometryError("bad_geojson", f"ring {bad[0]} of the GeoJSON Polygon is not a list of positions")
    outer, *holes = ([pt[:2] if isinstance(pt, (list, tuple)) else pt for pt in ring] for ring in rings)
    return outer, holes


def _wkt_outer(text: str) -> tuple[np.ndarray, list[np.ndarray]]:
    """The outer ring, (n, 2) float, and the holes of a WKT POLYGON."""
    try:
        geom = shapely.wkt.loads(text)
    except Exception as exc:  # shapely raises GEOSException subclasses for bad WKT
        raise GeometryError("bad_wkt", f"not valid WKT: {exc}") from None
    if geom.geom_type != "Polygon" or geom.is_empty:
        raise GeometryError("bad_wkt", f"expected a non-empty WKT POLYGON, got {geom.geom_type}")
    return np.asarray(geom.exterior.coords)[:, :2], [np.asarray(r.coords)[:, :2] for r in geom.interiors]


def _geojson_any(obj: dict[str, Any] | str) -> tuple[Any, list[Any]]:
    if isinstance(obj, str):
        try:
            obj = json.loads(obj)
        except (json.JSONDecodeError, RecursionError) as exc:
            raise GeometryError("bad_geojson", f"not valid JSON: {exc}") from None
    return geojson_rings(obj)


def from_geojson(obj: dict[str, Any] | str, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a GeoJSON ``Polygon`` geometry or a ``Feature`` holding one."""
    outer, holes = _geojson_any(obj)
    return normalize_polygon(outer, holes=len(holes), tol=tol)


def from_wkt(text: str, tol: Tolerance = TOL) -> tuple[Polygon, NormalizationReport]:
    """Normalise a WKT ``POLYGON``."""
    outer, holes = _wkt_outer(text)
    return normalize_polygon(outer, holes=len(holes), tol=tol)


def _drawing_outer(data: bytes, fmt: str, part: int | None, name: str) -> tuple[np.ndarray, list[np.ndarray]]:
    """The outer ring and the holes (by decreasing area) of one closed outline of a DXF or SVG drawing."""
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
    holes = sorted(chosen.interiors, key=lambda r: -shapely.Polygon(r).area)
    return np.asarray(chosen.exterior.coords)[:, :2], [np.asarray(r.coords)[:, :2] for r in holes]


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


def outline_rings(
    data: bytes, fmt: str | None, part: int | None = None, name: str = "the data"
) -> tuple[Any, list[Any]]:
    """The outer ring and the holes of an outline file's content, not yet normalised.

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
    holes : list of (m, 2) array-like
        The interior rings as read (a drawing's by decreasing area; GeoJSON and WKT in the
        file's order).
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
        return obj, []
    return geojson_rings(obj)


def outline_ring(data: bytes, fmt: str | None, part: int | None = None, name: str = "the data") -> tuple[Any, int]:
    """The outer ring and the number of holes (see `outline_rings`)."""
    ring, holes = outline_rings(data, fmt, part, name)
    return ring, len(holes)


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


def _file_rings(path: str | Path, part: int | None) -> tuple[Any, list[Any]]:
    path = Path(path)
    data = file_bytes(path)
    return outline_rings(data, resolve_format(path.name, data), part, path.name)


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
    ring, holes = _file_rings(path, part)
    return normalize_polygon(ring, holes=len(holes), tol=tol)


def read_rings(source: str | os.PathLike[str], part: int | None = None) -> tuple[Any, list[Any]]:
    """The outer ring and the holes (as read, not normalised) of a path or of inline WKT, GeoJSON or JSON text.

    Returns
    -------
    ring : (n, 2) array-like
        The caller's own vertex order: what feature references in the input numbering count
        (`solver.numbering.PolygonNumbering`).
    holes : list of (m, 2) array-like
        Interior rings (see `outline_rings` for their order).
    """
    if isinstance(source, os.PathLike):
        return _file_rings(os.fspath(source), part)
    text = source.strip()
    if text.upper().startswith("POLYGON"):
        return _wkt_outer(text)
    if text.startswith("{"):
        return _geojson_any(text)
    if text.startswith("["):
        try:
            return json.loads(text), []
        except (json.JSONDecodeError, RecursionError) as exc:
            raise GeometryError("bad_coordinates", f"not a JSON vertex list: {exc}") from None
    return _file_rings(source, part)


def read_ring(source: str | os.PathLike[str], part: int | None = None) -> tuple[Any, int]:
    """The outer ring and the number of holes (see `read_rings`)."""
    ring, holes = read_rings(source, part)
    return ring, len(holes)


def read_polygon(
    source: str | os.PathLike[str], part: int | None = None, tol: Tolerance = TOL
) -> tuple[Polygon, NormalizationReport]:
    """Read a polygon from a path, or from WKT, GeoJSON or JSON vertex-list text given inline."""
    ring, holes = read_ring(source, part)
    return normalize_polygon(ring, holes=holes, tol=tol)
