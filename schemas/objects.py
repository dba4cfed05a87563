"""Object registration: polygons and meshes, and what the service made of them.

An object is content-addressed: its ``id`` is a hash of the canonical
(normalised, quantised) geometry, so the same shape registered twice, with
another start vertex, the other orientation or from another file format, gets
the same id.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from .base import Model
from .cage2d import NormalizationChange

__all__ = [
    "PolygonInput",
    "GeoJSONInput",
    "MeshInput",
    "ObjectCreate",
    "ValidationCheck",
    "ObjectReport",
    "ObjectGeometry",
    "ObjectOut",
]


# Coordinates and face indices of an object are bounded by the geometry checks the
# library, the CLI and the API share (so that one defect gets one code everywhere,
# solver.errors.CODES), not by the schema: NaN or infinity -> non_finite_coordinate,
# |x| > 1e100 -> coordinate_out_of_range, a face index outside [0, n) -> bad_face_index.
# The schema states the ranges (JSON Schema minimum/maximum) for generated clients.
def _bounded_items(**bounds: float) -> Any:
    """``json_schema_extra`` that adds ``bounds`` to each number of a list of tuples."""

    def extra(schema: dict[str, Any]) -> None:
        for item in schema.get("items", {}).get("prefixItems", []):
            item.update(bounds)

    return extra


def _bounded_rings(**bounds: float) -> Any:
    """``json_schema_extra`` that adds ``bounds`` to each number of a list of lists of tuples."""

    def extra(schema: dict[str, Any]) -> None:
        for item in schema.get("items", {}).get("items", {}).get("prefixItems", []):
            item.update(bounds)

    return extra


class PolygonInput(Model):
    """A simple polygon as a vertex list, in either orientation, closed or not, optionally with holes."""

    type: Literal["polygon"] = "polygon"
    vertices: list[tuple[float, float]] = Field(
        description="Outer ring (x, y) vertices, finite, |x| <= 1e100 (non_finite_coordinate, "
        "coordinate_out_of_range); fewer than 3 distinct ones are refused with too_few_vertices.",
        json_schema_extra=_bounded_items(minimum=-1e100, maximum=1e100),
        examples=[[[0, 0], [4, 0], [4, 3], [0, 3]]],
    )
    holes: list[list[tuple[float, float]]] = Field(
        default_factory=list,
        description="Interior rings (holes), each like vertices (either orientation, closed or not), in any order. "
        "They must lie inside the outer ring without crossing it or each other (invalid_hole); a hole's own defects "
        "carry its input index in the location. Kept: jobs may put both fingers inside hole K (the job's hole field).",
        json_schema_extra=_bounded_rings(minimum=-1e100, maximum=1e100),
    )


class GeoJSONInput(Model):
    """A GeoJSON ``Polygon`` geometry or a ``Feature`` holding one; its interior rings are kept as holes."""

    type: Literal["geojson"] = "geojson"
    geojson: dict[str, Any] = Field(
        description="GeoJSON Polygon or Feature. Interior rings are the object's holes (input hole k: the "
        "(k+1)-th ring of coordinates).",
        examples=[{"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]]}],
    )


class MeshInput(Model):
    """A closed triangle mesh given inline (files go through the multipart upload)."""

    type: Literal["mesh"] = "mesh"
    vertices: list[tuple[float, float, float]] = Field(
        description="(x, y, z) vertices, finite, |x| <= 1e100 (non_finite_coordinate, coordinate_out_of_range).",
        json_schema_extra=_bounded_items(minimum=-1e100, maximum=1e100),
    )
    faces: list[tuple[int, int, int]] = Field(
        description="Triangles as vertex indices in [0, len(vertices)) (bad_face_index); the mesh must be closed "
        "(not_watertight otherwise: the library's checks and codes).",
        json_schema_extra=_bounded_items(minimum=0),
    )


ObjectCreate = Annotated[PolygonInput | GeoJSONInput | MeshInput, Field(discriminator="type")]
"""The JSON body of ``POST /v1/objects`` (discriminated on ``type``)."""


class ValidationCheck(Model):
    """One validation check on the object and its outcome."""

    name: str = Field(description="e.g. simple, watertight, winding_consistent.")
    passed: bool
    detail: str | None = None


class ObjectReport(Model):
    """What was checked and what normalisation changed."""

    checks: list[ValidationCheck]
    changes: list[NormalizationChange] = Field(
        default_factory=list, description="Every change made to the input, in order."
    )
    index_map: list[int | None] = Field(
        default_factory=list,
        description="For every input vertex, its index in the canonical geometry (None if removed).",
    )
    face_map: list[int | None] = Field(
        default_factory=list,
        description="Mesh only: for every input triangle, its index in the canonical faces (None if removed as "
        "degenerate or repeated). Empty for polygons.",
    )
    holes: int = Field(default=0, ge=0, description="Holes (interior rings) kept: geometry.holes.")
    hole_map: list[int] = Field(
        default_factory=list,
        description="For every input hole (GeoJSON and WKT: the file's order of interior rings; DXF/SVG: by "
        "decreasing area; polygon: the order of holes), its index in geometry.holes. The hole field of a job "
        "counts geometry.holes (or, with numbering: input, the input holes).",
    )
    hole_index_maps: list[list[int | None]] = Field(
        default_factory=list,
        description="For every input hole, for each of its vertices, the vertex of its canonical hole "
        "(geometry.holes[hole_map[k]]) it became (None if removed).",
    )
    holes_ignored: int = Field(
        default=0,
        ge=0,
        description="Interior rings dropped. 0 since holes are kept; an object registered by an earlier version "
        "shows how many it dropped (its geometry has no holes).",
    )
    quantum: float = Field(
        gt=0,
        allow_inf_nan=False,
        description="Grid step (object units) the coordinates were rounded to before hashing.",
    )


class ObjectGeometry(Model):
    """The canonical geometry every answer about this object refers to."""

    vertices: list[list[float]] = Field(description="Polygon: (n, 2) counter-clockwise; mesh: (n, 3).")
    faces: list[tuple[int, int, int]] | None = Field(default=None, description="Mesh triangles, outward winding.")
    holes: list[list[list[float]]] = Field(
        default_factory=list,
        description="Polygon: the holes, each (m, 2) clockwise (the object to the left of each edge) starting at its "
        "lexicographically smallest vertex, the holes sorted by their coordinates. Hole K of a job is holes[K], and "
        "its vertex i, edge i (vertex i to i+1) and arc length s (from vertex 0, clockwise) number this ring. Empty "
        "for meshes.",
    )


class ObjectOut(Model):
    """A registered object."""

    id: str = Field(description="Content hash of the canonical geometry.", examples=["ob_3f2a9c..."])
    kind: Literal["polygon", "mesh"]
    n_vertices: int = Field(ge=3)
    n_faces: int | None = Field(default=None, ge=4)
    created_at: float = Field(ge=0, allow_inf_nan=False, description="Unix time the tenant first registered it.")
    report: ObjectReport
    geometry: ObjectGeometry
