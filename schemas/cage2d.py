"""Result and request shapes of two-finger planar caging.

These models are the contract shared by the CLI's ``--json`` output and the
HTTP API: the solver's ``to_dict()`` output validates against
:class:`Cage2DResult` and :class:`Grasps2DResult`.
"""

from __future__ import annotations

from itertools import pairwise
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .base import FiniteModel

__all__ = [
    "FeatureRef",
    "StartVerdict",
    "FingerContact",
    "Grasp2D",
    "CriticalGrasp2D",
    "Extent",
    "CagingSet",
    "TraceEntry",
    "SolveStats",
    "NormalizationChange",
    "PolygonReport",
    "Cage2DResult",
    "Grasps2DResult",
    "FingerSpec",
    "GraspSpec2D",
]

NodeType = Literal["VV", "VE", "EV"]

MAX_COORD = 1e100
"""Largest coordinate magnitude anywhere in a request (the service refuses objects beyond it too)."""

MAX_INDEX = 100_000_000
"""Largest feature index a request may name."""

Coord = Annotated[float, Field(ge=-MAX_COORD, le=MAX_COORD, allow_inf_nan=False)]
"""A finite coordinate of at most 1e100 in magnitude."""


class FeatureRef(FiniteModel):
    """A boundary feature of the normalised polygon.

    Numbering of answers: over the API, the object's canonical polygon (``GET /v1/objects/{id}``:
    normalised and rotated to start at its lexicographically smallest vertex;
    ``report.index_map`` sends each input vertex to it). From the library and the CLI,
    the polygon as ``normalize_polygon`` left it (``polygon.index_map`` of the result),
    which keeps the input's start vertex. Requests may use the caller's own numbering
    instead (``numbering: input``, CLI ``--numbering file``; docs/numbering.md). An answer
    about fingers inside hole K (the request's ``hole``, CLI ``--hole K``) numbers that
    hole's ring, clockwise: over the API ``geometry.holes[K]`` of the object.
    """

    kind: Literal["vertex", "edge"] = Field(description="Vertex or edge of the normalised polygon.")
    index: int = Field(ge=0, description="Vertex i, or edge i from vertex i to vertex i+1.")


class FingerContact(FiniteModel):
    """Where one finger touches the boundary."""

    point: tuple[float, float] = Field(description="Finger position (x, y).")
    s: float = Field(
        description="Arc-length parameter from vertex 0 of the ring the answer is about: the polygon, "
        "counter-clockwise, or with hole K that hole's ring (geometry.holes[K]), clockwise."
    )
    feature: FeatureRef


class Grasp2D(FiniteModel):
    """A two-finger placement on the boundary (a point of contact space)."""

    finger1: FingerContact
    finger2: FingerContact
    opening: float = Field(ge=0, description="Inter-finger distance d(s1, s2).")
    node_type: NodeType | None = Field(
        default=None, description="VV: both at vertices; VE: finger 2 at the foot on an edge; EV: finger 1 at the foot."
    )


class CriticalGrasp2D(Grasp2D):
    """A node of the caging graph with its classification."""

    critical: Literal["minimum", "saddle", "maximum"] = Field(description="Type of critical point of d.")
    feasible: bool = Field(description="The contact normals oppose (a squeezing or stretching equilibrium).")
    squeezing: bool = Field(description="Each finger is blocked when moving toward the other.")
    immobilizing: bool = Field(description="A local minimum at which neither finger can move toward the other.")
    escape_opening: float | None = Field(default=None, description="For an immobilizing grasp: its sigma_esc.")
    punctures: list[float] = Field(
        default_factory=list,
        description="For an immobilizing grasp: opening limits of its caging sets, initial to maximal.",
    )
    plateau: list[Grasp2D] = Field(
        default_factory=list,
        description="Other end points of the same degenerate grasp (fingers on parallel edges): one grasp, reported once.",
    )


class Extent(FiniteModel):
    """Projection of a caging set onto each finger's boundary parameter."""

    finger1: list[tuple[float, float]] = Field(description="Disjoint intervals [s_lo, s_hi] of s1, within [0, L].")
    finger2: list[tuple[float, float]] = Field(description="Disjoint intervals [s_lo, s_hi] of s2, within [0, L].")


class CagingSet(FiniteModel):
    """One squeezing caging set around the target grasp."""

    kind: Literal["initial", "intermediate", "maximal"]
    max_opening: float = Field(description="The set holds for openings strictly below this value.")
    puncture: Grasp2D = Field(description="The saddle at which the set is punctured.")
    grasps: list[Grasp2D] = Field(description="Immobilizing grasps the fingers may close onto from this set.")
    extent: Extent | None = None


class TraceEntry(FiniteModel):
    """One node of the closed list, in the order the search closed it."""

    finger1: tuple[float, float]
    finger2: tuple[float, float]
    s1: float
    s2: float
    opening: float
    role: Literal["start", "immobilizing", "puncture", "escape", "explored"]
    node_type: NodeType


class SolveStats(FiniteModel):
    nodes_explored: int = Field(description="Nodes closed by the search (0 for a merge-tree lookup).")
    nodes_total: int | None = Field(default=None, description="Nodes of the whole caging graph, where known.")
    tunnel_edges: int = Field(default=0, description="Retraction (tunnel) edges followed or built.")
    elapsed_s: float
    method: Literal["search", "merge_tree"] = "search"


class NormalizationChange(BaseModel):
    model_config = ConfigDict(extra="allow")
    kind: str


class PolygonReport(FiniteModel):
    """The normalised polygon the answer refers to."""

    vertices: list[tuple[float, float]]
    perimeter: float
    changes: list[NormalizationChange] = Field(default_factory=list)
    index_map: list[int | None] = Field(default_factory=list)
    holes_ignored: int = 0


class StartVerdict(FiniteModel):
    """Whether a start placement is caged, as the planar and spatial results both report it."""

    caged: bool = Field(
        description="The start placement is caged at its own opening: its opening is below the escape opening of "
        "the grasp it squeezes onto (the bottleneck from the start exceeds its opening). False when the fingers "
        "can escape from the start, or when squeezing lets them meet."
    )
    grasp_caged: bool = Field(
        description="The immobilizing grasp the start squeezes onto has a squeezing cage (whatever the start's opening).",
    )
    caged_below: float | None = Field(
        description="The opening below which the squeeze from the start is inside the cage (the grasp's escape "
        "opening); null when the grasp is not caged. The start is caged iff start.opening < caged_below.",
    )


class Cage2DResult(StartVerdict):
    """Caging sets around one immobilizing grasp of a polygon."""

    start: Grasp2D = Field(description="The placement as given, snapped onto the boundary.")
    squeezed: bool = Field(description="True when the start was not an immobilizing grasp and was squeezed onto one.")
    immobilizing_grasp: Grasp2D | None
    escape_opening: float | None = Field(description="sigma_esc: the smallest opening at which the object escapes.")
    escape_point: Grasp2D | None = Field(description="The escape node (both fingers at one point) reached.")
    caging_sets: list[CagingSet] = Field(description="Ordered from initial to maximal.")
    trace: list[TraceEntry] = Field(default_factory=list)
    stats: SolveStats
    polygon: PolygonReport | None = None
    notes: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _ordered(self) -> Cage2DResult:
        openings = [c.max_opening for c in self.caging_sets]
        if any(b < a for a, b in pairwise(openings)):
            raise ValueError("caging sets must be ordered by increasing max_opening")
        return self


class Grasps2DResult(FiniteModel):
    """All immobilizing grasps of a polygon, or all critical points."""

    grasps: list[CriticalGrasp2D]
    escape_openings: list[float | None] | None = Field(
        default=None, description="For each grasp (same order), its escape opening from the merge tree."
    )
    stats: SolveStats
    polygon: PolygonReport | None = None


class FingerSpec(FiniteModel):
    """One finger of a target grasp: a point, an arc-length value, or a feature.

    Indices and ``s`` number the object's canonical polygon (``GET /v1/objects/{id}``)
    or, with the request's ``numbering: input``, the inline object as sent (its vertex
    order, start and direction; docs/numbering.md); an index beyond them is refused at
    submit with ``bad_feature_index``. With the request's ``hole: K`` they number that
    hole's ring instead (``geometry.holes[K]``, or the hole as sent).
    """

    point: tuple[Coord, Coord] | None = Field(
        default=None, description="Finger point, snapped onto the boundary; finite, |x| <= 1e100."
    )
    s: float | None = Field(
        default=None,
        ge=-MAX_COORD,
        le=MAX_COORD,
        description="Arc length from vertex 0, counter-clockwise along the canonical polygon (numbering: input: along "
        "the ring as sent, in its direction), taken modulo the perimeter. With the request's hole K: along that "
        "hole's ring, clockwise along geometry.holes[K] (numbering: input: the hole's ring as sent).",
    )
    vertex: int | None = Field(default=None, ge=0, le=MAX_INDEX, description="Vertex index.")
    edge: int | None = Field(default=None, ge=0, le=MAX_INDEX, description="Edge index (edge i: vertex i to i+1).")

    @model_validator(mode="after")
    def _exactly_one(self) -> FingerSpec:
        given = [k for k in ("point", "s", "vertex", "edge") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of point, s, vertex, edge (got {given or 'none'})")
        return self


class GraspSpec2D(FiniteModel):
    """A target grasp: one spec per finger, plus the snapping tolerance."""

    finger1: FingerSpec
    finger2: FingerSpec
    snap_tolerance: float | None = Field(
        default=None,
        gt=0,
        le=MAX_COORD,
        description="Largest distance a point may be snapped onto the boundary (object units), in (0, 1e100].",
    )
