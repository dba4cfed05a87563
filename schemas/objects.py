"""Object registration: polygons and meshes, and what the service made of them.

An object is content-addressed: its ``id`` is a hash of the canonical
(normalised, quantised) geometry, so the same shape registered twice, with
another start vertex, the other orientation or from another file format, gets
the same id.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import BaseModel, ConfigDict, Field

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


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


class PolygonInput(_Model):
    """A simple polygon as a vertex list, in either orientation, closed or not."""

    type: Literal["polygon"] = "polygon"
    vertices: list[tuple[float, float]] = Field(
        description="Outer ring (x, y) vertices; fewer than 3 distinct ones are refused with too_few_vertices "
        "(the library's check and code).",
        examples=[[[0, 0], [4, 0], [4, 3], [0, 3]]],
    )


class GeoJSONInput(_Model):
    """A GeoJSON ``Polygon`` geometry or a ``Feature`` holding one (holes are dropped)."""

    type: Literal["geojson"] = "geojson"
    geojson: dict[str, Any] = Field(
        description="GeoJSON Polygon or Feature.",
        examples=[{"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]]}],
    )


class MeshInput(_Model):
    """A closed triangle mesh given inline (files go through the multipart upload)."""

    type: Literal["mesh"] = "mesh"
    vertices: list[tuple[float, float, float]] = Field(description="(x, y, z) vertices.")
    faces: list[tuple[int, int, int]] = Field(
        description="Triangles as vertex indices; the mesh must be closed (not_watertight otherwise: the "
        "library's checks and codes)."
    )


ObjectCreate = Annotated[Union[PolygonInput, GeoJSONInput, MeshInput], Field(discriminator="type")]
"""The JSON body of ``POST /v1/objects`` (discriminated on ``type``)."""


class ValidationCheck(_Model):
    """One validation check on the object and its outcome."""

    name: str = Field(description="e.g. simple, watertight, winding_consistent.")
    passed: bool
    detail: str | None = None


class ObjectReport(_Model):
    """What was checked and what normalisation changed."""

    checks: list[ValidationCheck]
    changes: list[NormalizationChange] = Field(
        default_factory=list, description="Every change made to the input, in order."
    )
    index_map: list[int | None] = Field(
        default_factory=list,
        description="For every input vertex, its index in the canonical geometry (None if removed).",
    )
    holes_ignored: int = 0
    quantum: float = Field(description="Grid step (object units) the coordinates were rounded to before hashing.")


class ObjectGeometry(_Model):
    """The canonical geometry every answer about this object refers to."""

    vertices: list[list[float]] = Field(description="Polygon: (n, 2) counter-clockwise; mesh: (n, 3).")
    faces: list[tuple[int, int, int]] | None = Field(default=None, description="Mesh triangles, outward winding.")


class ObjectOut(_Model):
    """A registered object."""

    id: str = Field(description="Content hash of the canonical geometry.", examples=["ob_3f2a9c..."])
    kind: Literal["polygon", "mesh"]
    n_vertices: int
    n_faces: int | None = None
    created_at: float = Field(description="Unix time the tenant first registered it.")
    report: ObjectReport
    geometry: ObjectGeometry
