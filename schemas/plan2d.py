"""Request and result of ``plan2d``: a polygon's caging grasps ranked by robustness.

Every number in the result says how it was obtained: ``band`` is ``kind: "proven"`` (the
containment model of ``docs/scan.md``), capture-region checks are ``kind: "sampled"`` with
their sample counts; nothing sampled is presented as guaranteed.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import ConfigDict, Field

from .base import FiniteModel
from .cage2d import MAX_COORD, CriticalGrasp2D, Extent
from .jobs import JobRequestBase, hole_field

__all__ = [
    "Plan2DJobRequest",
    "Plan2DResult",
    "PlannedGrasp",
    "PlannedCagingSet",
    "CaptureRegions",
    "Band",
    "RegionCheck",
]


class CaptureRegion(FiniteModel):
    """Where one finger may be placed."""

    geojson: dict[str, Any] = Field(description="GeoJSON geometry (Polygon, MultiPolygon or GeometryCollection).")
    area: float = Field(ge=0)


class CaptureRegions(FiniteModel):
    """The two capture regions of a caging set (thesis section 2.9): p1 in finger1's, p2 in finger2's."""

    max_opening: float = Field(description="Placements with opening below this value.")
    finger1: CaptureRegion
    finger2: CaptureRegion


class RegionCheck(FiniteModel):
    """Sampling check of the capture regions (never a proof)."""

    kind: Literal["sampled"] = "sampled"
    samples: int = Field(description="Placements drawn for each of the two checks.")
    inside_ok: int = Field(description="Placements in the regions found caged onto a grasp of the set.")
    inside_total: int = Field(description="Placements drawn in the regions (opening below the limit).")
    caging_in_window: int = Field(description="Placements of the sampling window found in the caging set.")
    coverage: float | None = Field(description="Share of those that the regions hold (None: none found).")


class PlannedCagingSet(FiniteModel):
    kind: Literal["initial", "intermediate", "maximal"]
    max_opening: float
    extent: Extent
    capture_regions: CaptureRegions
    check: RegionCheck | None = None


class BandPlacement(FiniteModel):
    finger1: tuple[float, float]
    finger2: tuple[float, float]
    opening: float


class Band(FiniteModel):
    """The proven window for an outline known to within eps (``docs/scan.md``)."""

    kind: Literal["proven"] = "proven"
    model: str
    eps: float
    placement: BandPlacement = Field(description="The grasp's fingers pushed eps clear of the outline.")
    escape_lower: float | None = Field(
        description="Escape opening against the outline eroded by eps (None: it splits)."
    )
    escape_upper: float | None = Field(description="Escape opening against the outline grown by eps.")
    guaranteed: bool = Field(description="Caged for every object within eps: escape_lower above the opening.")


class PlannedGrasp(FiniteModel):
    rank: int = Field(ge=1)
    grasp: CriticalGrasp2D
    margin: float = Field(description="Escape margin: escape opening minus opening.")
    opening_window: tuple[float, float] = Field(description="[opening, escape opening): openings to command.")
    eps_survived: float = Field(
        description="Largest eps (bisection) at which the proven band still cages; 0 if not computed."
    )
    capture_area: float = Field(description="Smaller capture-region area of the initial caging set.")
    caging_sets: list[PlannedCagingSet]
    band: Band | None = None


class PlanStats(FiniteModel):
    grasps: int
    detailed: int
    nodes_total: int
    elapsed_s: float
    method: Literal["merge_tree"] = "merge_tree"


class Plan2DResult(FiniteModel):
    """Caging grasps ranked by eps survived, then escape margin, then capture-region area."""

    grasps: list[PlannedGrasp]
    eps: float
    score: str
    stats: PlanStats
    outline: dict[str, Any] | None = Field(
        default=None,
        description="When planned from a scan or mesh (CLI): the outline with its eps, eps_kind, method and holes.",
    )


class Plan2DJobRequest(JobRequestBase):
    """A ranked grasp plan of a polygon, with capture regions and, for eps > 0, the proven band."""

    kind: Literal["plan2d"] = "plan2d"
    hole: int | None = hole_field(supported=False)
    eps: float = Field(
        default=0.0,
        ge=0,
        le=MAX_COORD,
        allow_inf_nan=False,
        description="The outline's boundary error (Hausdorff), e.g. a scan outline's eps.",
    )
    top: int = Field(
        default=5, ge=0, le=50, description="Grasps (by margin) given capture regions and the eps bisection."
    )
    samples: int = Field(
        default=0, ge=0, le=10_000, description="Sampling check of each detailed grasp's capture regions."
    )

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "plan2d",
                    "object": {
                        "type": "polygon",
                        "vertices": [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]],
                    },
                    "eps": 0.01,
                }
            ]
        },
    )
