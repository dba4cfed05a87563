"""Object registration: parse, check limits, canonicalise, store per tenant.

Inputs: a polygon vertex list, a GeoJSON polygon, an inline mesh, or an
uploaded file (STL, OBJ, PLY meshes; GeoJSON, JSON, WKT, DXF, SVG outlines; the
format from the declared type, else the extension, else the content). Size limits are
checked on the raw input before any geometry work, so an oversized object
costs almost nothing to refuse.
"""

from __future__ import annotations

import io
import json
import threading
import time
from collections import OrderedDict
from typing import Any

import numpy as np

from schemas.objects import GeoJSONInput, MeshInput, ObjectOut, PolygonInput
from solver.errors import GeometryError
from solver.formats import MESH_FORMATS, OUTLINE_FORMATS, resolve_format
from solver.readers2d import geojson_rings, outline_rings

from .errors import LimitExceeded, NotFound, ServiceError
from .hashing import CanonicalObject, canonical_mesh, canonical_polygon
from .quotas import Quotas
from .settings import Settings
from .store import Store

__all__ = ["MESH_FORMATS", "OUTLINE_FORMATS", "ObjectService", "MEMORY_TTL_S"]

MEMORY_TTL_S = 1.0
"""How long a record read from the store is served from this process's memory. Records never
change, but a tenant may delete one on another replica: that replica answers 404 at once, the
others within this time."""


class ObjectService:
    """Register and read objects of a tenant."""

    def __init__(self, settings: Settings, store: Store, memory_items: int = 256, quotas: Quotas | None = None):
        self.settings = settings
        self.store = store
        self.quotas = quotas
        # Records never change once stored (content-addressed), so a process-local LRU of
        # (tenant, id) -> (record, read at) is valid until the tenant deletes the object:
        # entries expire after MEMORY_TTL_S, and a delete here forgets its entry at once.
        self._memory: OrderedDict[tuple[str, str], tuple[dict[str, Any], float]] = OrderedDict()
        self._memory_items = memory_items
        self._lock = threading.Lock()

    # limits ------------------------------------------------------------------
    def _check_vertices(self, n: int) -> None:
        self._check("vertex_limit", "vertices", "max_vertices", n)

    def _check_mesh_vertices(self, n: int) -> None:
        self._check("vertex_limit", "vertices", "max_mesh_vertices", n)

    def _check_faces(self, m: int) -> None:
        self._check("face_limit", "faces", "max_faces", m)

    def _check(self, code: str, what: str, setting: str, n: int) -> None:
        limit = getattr(self.settings, setting)
        if n > limit:
            raise LimitExceeded(
                code,
                f"the object has {n} {what}; the limit (CAGING_{setting.upper()}) is {limit}",
                {"limit": setting, "max": limit, "got": n},
            )

    # parsing -----------------------------------------------------------------
    def canonical_from_json(self, body: PolygonInput | GeoJSONInput | MeshInput) -> CanonicalObject:
        """Canonicalise a JSON object body."""
        if isinstance(body, PolygonInput):
            self._check_vertices(len(body.vertices) + sum(len(h) for h in body.holes))
            return canonical_polygon(body.vertices, holes=body.holes)
        if isinstance(body, GeoJSONInput):
            ring, holes = geojson_rings(body.geojson)
            self._check_vertices(_ring_vertices(ring, holes))
            return canonical_polygon(ring, holes=holes)
        self._check_faces(len(body.faces))
        self._check_mesh_vertices(len(body.vertices))
        return canonical_mesh(body.vertices, body.faces)

    def canonical_from_file(
        self, filename: str, data: bytes, fmt: str | None = None, part: int | None = None
    ) -> CanonicalObject:
        """Canonicalise an uploaded mesh or outline file."""
        ext = resolve_format(filename, data, fmt)
        if ext in MESH_FORMATS:
            return self._mesh_file(data, ext)
        if ext in OUTLINE_FORMATS:
            return self._outline_file(data, ext, part, filename or "the upload")
        told = f"{ext!r}" if ext else "a format that neither its name nor its content tells"
        raise ServiceError(
            "unsupported_format",
            f"cannot read {told}; send one of {', '.join(MESH_FORMATS + OUTLINE_FORMATS)}",
            {"field": "file"},
            status=415,
        )

    def _mesh_file(self, data: bytes, ext: str) -> CanonicalObject:
        import trimesh

        try:
            loaded = trimesh.load(io.BytesIO(data), file_type=ext, process=False, force="mesh")
        except Exception as exc:  # trimesh raises many types for malformed files
            raise GeometryError("unreadable_file", f"cannot read the {ext.upper()} file: {exc}") from None
        vertices = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))))
        faces = np.asarray(getattr(loaded, "faces", np.empty((0, 3))))
        if vertices.size == 0 or faces.size == 0:
            raise GeometryError("empty_mesh", f"the {ext.upper()} file holds no triangles")
        self._check_faces(len(faces))
        # STL repeats each vertex per triangle; the limit is on distinct vertices.
        self._check_mesh_vertices(len(np.unique(vertices, axis=0)))
        return canonical_mesh(vertices, faces)

    def _outline_file(self, data: bytes, ext: str, part: int | None, name: str) -> CanonicalObject:
        ring, holes = outline_rings(data, ext, part, name)
        self._check_vertices(_ring_vertices(ring, holes))
        return canonical_polygon(ring, holes=holes)

    # storage -----------------------------------------------------------------
    def save(self, tenant: str, obj: CanonicalObject) -> tuple[ObjectOut, bool]:
        """Store ``obj`` for ``tenant`` (idempotent); returns its description and whether it was new."""
        geometry: dict[str, Any] = {
            "vertices": obj.vertices.tolist(),
            "faces": None if obj.faces is None else obj.faces.tolist(),
        }
        if obj.kind == "polygon":
            geometry["holes"] = [h.tolist() for h in obj.holes]
        record = {
            "id": obj.id,
            "kind": obj.kind,
            "geometry": geometry,
            "report": {
                "checks": obj.checks,
                "changes": obj.changes,
                "index_map": obj.index_map,
                "face_map": obj.face_map,
                "holes": len(obj.holes),
                "hole_map": obj.hole_map,
                "hole_index_maps": obj.hole_index_maps,
                "holes_ignored": obj.holes_ignored,
                "quantum": obj.quantum,
            },
            "n_vertices": int(obj.vertices.shape[0]),
            "n_faces": None if obj.faces is None else int(obj.faces.shape[0]),
        }
        if self.quotas is not None and self.store.get_object(tenant, obj.id) is None:
            self.quotas.check_object(tenant, len(json.dumps(record["geometry"])) + len(json.dumps(record["report"])))
        row, created = self.store.put_object(tenant, record)
        # The report describes this registration, even when the object was known.
        row["report"] = record["report"]
        return to_out(row), created

    def peek(self, tenant: str, object_id: str) -> dict[str, Any] | None:
        """The record if this process has it in memory (no I/O; for the hot path), else None."""
        with self._lock:
            entry = self._memory.get((tenant, object_id))
        if entry is None or time.monotonic() - entry[1] > MEMORY_TTL_S:
            return None
        return dict(entry[0])

    def forget(self, tenant: str, object_id: str) -> None:
        """Drop the in-memory record (after a delete)."""
        with self._lock:
            self._memory.pop((tenant, object_id), None)

    def get(self, tenant: str, object_id: str) -> dict[str, Any]:
        """The stored record; 404 ``not_found`` for another tenant's or an unknown id."""
        key = (tenant, object_id)
        with self._lock:
            entry = self._memory.get(key)
            if entry is not None and time.monotonic() - entry[1] <= MEMORY_TTL_S:
                self._memory.move_to_end(key)
                return dict(entry[0])
        row = self.store.get_object(tenant, object_id)
        if row is None:
            self.forget(tenant, object_id)
            raise NotFound("not_found", f"no object {object_id!r}", {"object_id": object_id})
        with self._lock:
            self._memory[key] = (row, time.monotonic())
            self._memory.move_to_end(key)
            while len(self._memory) > self._memory_items:
                self._memory.popitem(last=False)
        return dict(row)


def to_out(row: dict[str, Any]) -> ObjectOut:
    """The API view of a stored object record."""
    return ObjectOut(
        id=row["id"],
        kind=row["kind"],
        n_vertices=row["n_vertices"],
        n_faces=row["n_faces"],
        created_at=row["created_at"],
        report=row["report"],
        geometry=row["geometry"],
    )


def _ring_vertices(ring: Any, holes: list[Any]) -> int:
    """Vertices of all rings, for the vertex limit (before any geometry work, so a ragged ring counts as read)."""
    return sum(len(r) if hasattr(r, "__len__") else 1 for r in [ring, *holes])


def object_holes(geometry: dict[str, Any]) -> list[Any]:
    """The canonical holes of a stored polygon (none for records registered before holes were kept)."""
    return list(geometry.get("holes") or [])
