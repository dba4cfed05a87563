"""Which format a file is in: from its extension, else from its first bytes.

Clients name files as they like (``part.geojson``, ``outline.txt``, an upload called
``blob``), so a reader first asks this module what it has been given. The extension decides
when it names a known format; otherwise the content is sniffed. Sniffing looks only at the
start of the data and never parses it: the reader that follows still refuses a file that
merely looks right.
"""

from __future__ import annotations

import re

__all__ = [
    "OUTLINE_FORMATS",
    "MESH_FORMATS",
    "EXTENSIONS",
    "format_from_name",
    "sniff_format",
    "resolve_format",
]

OUTLINE_FORMATS = ("geojson", "json", "wkt", "dxf", "svg")
"""Planar outlines: GeoJSON (RFC 7946), a JSON vertex list or GeoJSON, WKT, DXF and SVG drawings."""

MESH_FORMATS = ("stl", "obj", "ply")
"""Triangle meshes."""

EXTENSIONS = {
    "geojson": "geojson",
    "json": "json",
    "wkt": "wkt",
    "dxf": "dxf",
    "svg": "svg",
    "stl": "stl",
    "obj": "obj",
    "ply": "ply",
}
"""File extension (lower case, no dot) -> format."""

_SNIFF_BYTES = 4096
_WKT = re.compile(rb"^(?:SRID=\d+;)?\s*(?:MULTI)?POLYGON\s*(?:Z|M|ZM)?\s*(?:\(|EMPTY)", re.I)
_DXF_TEXT = re.compile(rb"^\s*(?:0\s*\r?\n\s*SECTION|999\s*\r?\n)", re.I)
_NUMBER = rb"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_OBJ_VERTEX = re.compile(rb"^v[ \t]+" + _NUMBER + rb"[ \t]+" + _NUMBER + rb"[ \t]+" + _NUMBER, re.M)


def format_from_name(name: str | None) -> str | None:
    """The format a file name's extension names, or None (no extension, or an unknown one).

    Examples
    --------
    >>> format_from_name("part.GeoJSON"), format_from_name("scan.stl"), format_from_name("notes.txt")
    ('geojson', 'stl', None)
    """
    if not name or "." not in name:
        return None
    return EXTENSIONS.get(name.rsplit(".", 1)[1].strip().lower())


def sniff_format(data: bytes) -> str | None:
    """The format the first bytes of ``data`` look like, or None.

    Parameters
    ----------
    data : bytes
        The file's content (only the first few kilobytes are read; a binary STL is
        recognised by its length matching its triangle count).

    Returns
    -------
    str or None
        One of `OUTLINE_FORMATS` or `MESH_FORMATS`. JSON that starts with ``{`` is
        ``geojson``; a JSON array is ``json`` (a vertex list).

    Examples
    --------
    >>> sniff_format(b'{"type": "Polygon", "coordinates": []}'), sniff_format(b"POLYGON ((0 0, 1 0, 0 1, 0 0))")
    ('geojson', 'wkt')
    >>> sniff_format(b"  0\\nSECTION\\n  2\\nENTITIES\\n"), sniff_format(b"hello") is None
    ('dxf', True)
    """
    head = data[:_SNIFF_BYTES]
    if head.startswith(b"\xef\xbb\xbf"):
        head = head[3:]
    stripped = head.lstrip()
    if stripped.startswith(b"{"):
        return "geojson"
    if stripped.startswith(b"["):
        return "json"
    if _WKT.match(stripped):
        return "wkt"
    if head.startswith(b"AutoCAD Binary DXF") or _DXF_TEXT.match(head):
        return "dxf"
    if stripped.startswith(b"<") and b"<svg" in head.lower():
        return "svg"
    if head.startswith(b"ply") and head[3:4] in (b"\n", b"\r"):
        return "ply"
    if stripped[:5].lower() == b"solid" and b"facet" in head.lower():
        return "stl"
    if len(data) >= 84:
        count = int.from_bytes(data[80:84], "little")
        if len(data) == 84 + 50 * count:
            return "stl"
    if _OBJ_VERTEX.search(head):
        return "obj"
    return None


def resolve_format(name: str | None, data: bytes, declared: str | None = None) -> str | None:
    """The format to read ``data`` as: the declared one, else the extension's, else sniffed.

    Parameters
    ----------
    name : str or None
        The file's name (only its extension is used).
    data : bytes
        The file's content, sniffed when neither ``declared`` nor the extension names a format.
    declared : str, optional
        A format the caller named explicitly (``file_type``); returned lower-cased even if
        unknown, so the reader can refuse it by name.
    """
    if declared:
        return declared.strip().lower().lstrip(".")
    return format_from_name(name) or sniff_format(data)
