"""Request and result shapes of robust three-finger caging (thesis chapter 4).

:class:`Robust3Request` is what ``service.kinds_robust3.solve_json`` takes (the polygon
inline); :class:`Robust3JobRequest` is the service's job kind ``robust3``
(the polygon by object id or inline, as for every job). Both answer with a
:class:`Robust3Result`.

Shapes are ``(sigma1, sigma2, sigma3)`` with ``sigma1 = |f2 - f3|``,
``sigma2 = |f3 - f1|``, ``sigma3 = |f1 - f2|``, fingers counter-clockwise.
Region ``i`` lies beside edge ``i`` (from vertex ``i`` to ``i + 1`` of the
normalised polygon); a triad ``(p, q, r)`` puts f1 in region ``p``, f2 in
``q`` and f3 in ``r``.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, field_validator
from pydantic_core import PydanticCustomError

from .base import Model
from .cage2d import PolygonReport
from .jobs import JobRequestBase

__all__ = [
    "GridSpec",
    "PlacementSpec",
    "GrowSpec",
    "Robust3Options",
    "Robust3Request",
    "Robust3JobRequest",
    "TransitionOut",
    "UnionOut",
    "ShapeQueryOut",
    "BallOut",
    "SurfaceOut",
    "HSearchOut",
    "HRegionOut",
    "FingerRegionOut",
    "PlacementOut",
    "UnionScoreOut",
    "GrowOut",
    "Robust3Result",
    "MAX_LENGTH",
    "MAX_BOUND",
    "MAX_REGION",
]

MAX_LENGTH = 1e300
"""Largest magnitude of a hand-shape distance a request may give (finite, so JSON can carry it)."""
MAX_BOUND = 1e100
"""Largest magnitude of a grid bound: the grid's volume, a product of three ranges, stays finite."""
MAX_REGION = 100_000
"""Largest region index a triad may name (the object's vertex count bounds it further, at submit)."""

Region = Annotated[int, Field(ge=0, le=MAX_REGION)]
Length = Annotated[float, Field(ge=-MAX_LENGTH, le=MAX_LENGTH, allow_inf_nan=False)]
Bound = Annotated[float, Field(ge=-MAX_BOUND, le=MAX_BOUND, allow_inf_nan=False)]
Triad = tuple[Region, Region, Region]
Shape = tuple[Length, Length, Length]
OutTriad = tuple[int, int, int]
OutShape = tuple[float, float, float]


class GridSpec(Model):
    """How to sample the caging region H."""

    resolution: int = Field(default=32, ge=4, le=128, description="Samples per axis (the grid has resolution**3).")
    bounds: tuple[tuple[Bound, Bound], tuple[Bound, Bound], tuple[Bound, Bound]] | None = Field(
        default=None,
        description=(
            "(lo, hi) of sigma1, sigma2, sigma3 with lo < hi; by default a coarse pass and a search "
            "from caging seeds find H's bounding box."
        ),
    )
    surface: bool = Field(default=False, description="Include the triangulated boundary of H.")

    @field_validator("bounds")
    @classmethod
    def _increasing(cls, bounds: Any) -> Any:
        for axis, (lo, hi) in enumerate(bounds or ()):
            if not lo < hi:
                raise PydanticCustomError(
                    "bounds_inverted",
                    "grid.bounds[{axis}] is ({lo}, {hi}): each range needs lo < hi",
                    {"axis": axis, "lo": lo, "hi": hi},
                )
        return bounds


class PlacementSpec(Model):
    """Physical placement regions of the fingers for one shape (Figs. 4.3, 4.5)."""

    shape: Shape | None = Field(default=None, description="Default: the centre of H's inscribed ball.")
    samples: int = Field(default=360, ge=8, le=4096, description="Hand rotations sampled.")


class GrowSpec(Model):
    """Greedy union growth (the thesis's future work)."""

    resolution: int = Field(default=20, ge=8, le=64, description="Grid per axis for scoring each candidate union.")
    max_triads: int = Field(default=8, ge=1, le=32)
    start: Literal["first", "ranked"] = Field(
        default="first",
        description=(
            "first: grow from the request's first triad; ranked: rank every spanning single triad "
            "(at most 2000) and grow from the `top` best."
        ),
    )
    top: int = Field(default=3, ge=1, le=20)


class Robust3Options(Model):
    """What to compute for a union of triads."""

    triads: list[Triad] = Field(
        min_length=1,
        max_length=512,
        description="The union; f1, f2, f3 regions each (region i beside edge i of the canonical polygon, or of the "
        "inline polygon as sent with numbering: input).",
    )
    shapes: list[Shape] = Field(default_factory=list, max_length=10000, description="Hand shapes to classify.")
    grid: GridSpec | None = Field(default_factory=GridSpec, description="Sample H; null to skip.")
    placement: PlacementSpec | None = None
    grow: GrowSpec | None = None


class Robust3Request(Robust3Options):
    """``service.kinds_robust3.solve_json`` input: a convex polygon and the options."""

    polygon: list[tuple[Bound, Bound]] = Field(min_length=3, description="Convex outer ring, either orientation.")


class Robust3JobRequest(JobRequestBase, Robust3Options):
    """Job kind ``robust3``: robust three-finger caging of a convex polygon."""

    kind: Literal["robust3"] = "robust3"


class TransitionOut(Model):
    finger: int = Field(ge=1, le=3, description="The finger crossing the bounding line.")
    bounding_line: int = Field(ge=0, description="b_m starts at vertex m.")
    from_triad: OutTriad
    to_triad: OutTriad


class UnionOut(Model):
    triads: list[OutTriad]
    pruned: list[OutTriad] = Field(
        description="Triads whose edge normals do not span the plane (escape for any shape)."
    )
    internal: list[TransitionOut]
    external: list[TransitionOut]


class ShapeQueryOut(Model):
    """Verdict on one shape, and what decided it (see ``solver.robust3.query``)."""

    shape: OutShape
    verdict: Literal["caging", "escape", "infeasible", "invalid"]
    decided_by: dict[str, Any] | None
    transitions: list[dict[str, Any]] | None = Field(
        default=None, description="For caging: every external transition with its (negative) slack, closest first."
    )
    feasibility: list[dict[str, Any]] | None = Field(default=None, description="For infeasible: per-triad checks.")


class BallOut(Model):
    centre: OutShape | None = Field(description="The most robust hand shape (null if H is empty).")
    radius: float = Field(ge=0, description="Ball: Euclidean radius; cube: half-width (each distance's tolerance).")
    checked: int = Field(ge=0, description="Shapes classified exactly to confirm it.")


class SurfaceOut(Model):
    vertices: list[tuple[float, float, float]]
    faces: list[tuple[int, int, int]]
    area: float


class HSearchOut(Model):
    """How H was looked for and how well the grid shows it (all sampled, see ``solver.robust3.h_search``)."""

    seeds: int = Field(
        ge=0, description="Shapes tried as seeds: the request's shapes and the triads' contact triangles."
    )
    explored: int = Field(ge=0, description="Shapes classified while refining around caging shapes.")
    checked: int = Field(
        ge=0, description="Shapes classified to check the grid (cell centres, the band around H, the seeds)."
    )
    caging: int = Field(ge=0, description="Caging shapes known besides the grid samples (checks, seeds, refinement).")
    missed: int = Field(
        ge=0,
        description="Of those, the ones with no caging grid sample within one cell: parts of H the grid does not show.",
    )


class HRegionOut(Model):
    """The shape-space caging region H on a grid."""

    resolution: int
    bounds: list[tuple[float, float]]
    samples_inside: int
    volume: float
    touches_bounds: bool = Field(description="H reaches a face of the grid: the grid may cut it.")
    may_be_incomplete: bool = Field(
        description=(
            "The exact test found caging shapes more than one cell from every caging sample (search.missed > 0): "
            "H is thinner than the grid there; raise grid.resolution or give grid.bounds around them. False is a "
            "sampled statement, not a proof."
        )
    )
    search: HSearchOut
    ball: BallOut = Field(description="Largest inscribed ball.")
    cube: BallOut = Field(description="Largest inscribed cube: each distance may drift by its half-width.")
    surface: SurfaceOut | None = None
    elapsed_s: float


class FingerRegionOut(Model):
    finger: int = Field(ge=1, le=3)
    area: float
    polygons: list[list[tuple[float, float]]] = Field(description="Exterior rings of the region's parts.")


class PlacementOut(Model):
    shape: OutShape
    in_h: bool
    fingers: list[FingerRegionOut]


class UnionScoreOut(Model):
    triads: list[OutTriad]
    volume: float
    ball_radius: float
    ball_centre: OutShape | None


class GrowOut(Model):
    best: UnionScoreOut
    history: list[UnionScoreOut] = Field(
        description="first: the accepted unions in order; ranked: the union grown from each start, best first."
    )


class Robust3Result(Model):
    """Robust three-finger caging of a convex polygon by a union of triads."""

    polygon: PolygonReport
    union: UnionOut
    queries: list[ShapeQueryOut] = Field(default_factory=list)
    h: HRegionOut | None = None
    placement: PlacementOut | None = None
    grow: GrowOut | None = None
    elapsed_s: float
