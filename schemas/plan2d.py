"""Request and result of ``plan2d``: a polygon's caging grasps ranked by robustness.

Every number in the result says how it was obtained: ``band`` is ``kind: "proven"`` (the
containment model of ``docs/scan.md``), capture-region checks are ``kind: "sampled"`` with
their sample counts; nothing sampled is presented as guaranteed.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import ConfigDict, Field, model_validator

from .base import FiniteModel
from .cage2d import MAX_COORD, CriticalGrasp2D, Extent
from .cage3d import Grasps3DResult
from .jobs import JobRequestBase, hole_field

__all__ = [
    "Plan2DJobRequest",
    "Plan2DResult",
    "PlannedGrasp",
    "PlannedCagingSet",
    "CaptureRegions",
    "Band",
    "RegionCheck",
    "CloudInput",
    "MeshOutlineOptions",
    "ScanOutline",
    "MAX_CLOUD_POINTS",
]

MAX_CLOUD_POINTS = 200_000
"""Largest inline cloud (``cloud.points``; 422 naming the field above). About 6 MB of JSON for 3D
points, within the default body limit (413 above it)."""

Plane = Literal["best_fit", "xy", "stable_pose"] | tuple[float, float, float]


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
    """The proven window for an outline known to within eps (``docs/scan.md``, section 2).

    Guaranteed: with the fingers at ``placement`` and any opening below ``escape_lower``, every
    object B' with ``erode(B, eps) <= B' <= grow(B, eps)`` is caged (the fingers cannot be
    separated from it without opening wider). Not guaranteed: which grasp squeezing closes onto
    (a perturbed object has its own grasps), nor anything for objects outside that model.
    """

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
        description="Largest eps (to 1/64 of the escape margin) at which the proven band still cages; 0 if not "
        "computed. The guarantee is monotone in eps (docs/scan.md, section 2: a smaller eps's model is contained "
        "in a larger one's), so the bisection finds the largest such eps to its step; 'cages' means caged, not "
        "'closes onto this grasp'."
    )
    eps_survived_monotone: bool | None = Field(
        default=None,
        description="Whether the monotonicity lemma's conditions were verified for this grasp (then eps_survived "
        "is the threshold to the bisection's step); None when eps_survived was not computed.",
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


class OutlineFrame(FiniteModel):
    """Plane coordinates of an outline: x = (p - origin) . u, y = (p - origin) . v."""

    origin: tuple[float, float, float]
    u: tuple[float, float, float]
    v: tuple[float, float, float]
    normal: tuple[float, float, float]
    method: str = Field(description="normal, best_fit or stable_pose.")


class ScanOutline(FiniteModel):
    """The outline a cloud or a mesh gave, in its plane's coordinates, and how far it may be off."""

    vertices: list[tuple[float, float]] = Field(description="Outer ring, counter-clockwise.")
    holes: list[list[tuple[float, float]]] = Field(
        description="Hole rings (the two-finger solver uses the outer ring)."
    )
    geojson: dict[str, Any] = Field(description="GeoJSON Polygon of the outline with its holes.")
    area: float = Field(ge=0)
    eps: float = Field(
        ge=0,
        description="Bound on the boundary error (Hausdorff, both ways, holes included); see eps_kind.",
    )
    eps_kind: Literal["proven", "conditional", "estimate"] = Field(
        description="proven: a bound on the distance to the mesh's exact section or silhouette. conditional: "
        "proven for a cloud under the stated sampling assumptions (cloud.density, cloud.feature). estimate: a "
        "cloud without stated assumptions (density measured from the cloud itself), never a guarantee."
    )
    eps_parts: dict[str, float] = Field(description="simplify, and for clouds hull, noise, density, feature.")
    method: Literal["concave_hull", "section", "silhouette"] = Field(description="The stage that made the outline.")
    parameters: dict[str, Any]
    frame: OutlineFrame
    parts: int = Field(ge=1, description="Closed outlines found; the largest is kept.")
    notes: list[str]
    assumptions: list[str] = Field(default_factory=list, description="What eps is conditional on (clouds).")


class CloudInput(FiniteModel):
    """A point cloud sent inline: the service computes its outline and eps, then plans on the outline."""

    type: Literal["cloud"] = "cloud"
    points: list[tuple[float, float] | tuple[float, float, float]] | None = Field(
        default=None,
        max_length=MAX_CLOUD_POINTS,
        description=f"At most {MAX_CLOUD_POINTS} points, all 2D or all 3D, finite (too_few_points below 3 "
        "distinct, bad_coordinates for mixed lengths). The stored request keeps sha256 and count instead.",
    )
    plane: Plane = Field(default="best_fit", description="Projection: best_fit, xy, stable_pose or a normal [x, y, z].")
    pose: int = Field(default=0, ge=0, le=64, description="With stable_pose: which pose, most probable first.")
    noise: float = Field(default=0.0, ge=0, le=MAX_COORD, description="The scanner's point error delta (assumption N).")
    ratio: float = Field(default=0.1, ge=0, le=1, description="shapely concave_hull ratio (0 concave, 1 convex).")
    tolerance: float | None = Field(
        default=None, ge=0, le=MAX_COORD, description="Simplification tolerance (default 0.1 % of the diameter)."
    )
    holes: bool = Field(default=True, description="Keep the outline's holes (and account for them in eps).")
    cells: int = Field(default=150, ge=8, le=4096, description="Thinning grid cells along the longer side.")
    density: float | None = Field(
        default=None,
        gt=0,
        le=MAX_COORD,
        description="Stated sampling density r: every point of the true outline's region lies within r of a "
        "sample. With feature, eps becomes conditional (proven under both); without, r is measured from the "
        "cloud and eps is an estimate.",
    )
    feature: float | None = Field(
        default=None,
        gt=0,
        le=MAX_COORD,
        description="Stated feature size rho: every point outside the true region is within rho of a point at "
        "least rho / 2 from it (gaps and notches at least rho wide, the complement's corners at least 60 degrees). "
        "With density, eps is conditional when rho / 2 exceeds the cloud's largest gap c plus noise.",
    )
    sha256: str | None = Field(
        default=None,
        max_length=64,
        description="Set by the service (refused on input): sha256 of the points as float64, the job's identity.",
    )
    count: int | None = Field(default=None, ge=0, description="Set by the service: the number of points.")
    outline: ScanOutline | None = Field(
        default=None, description="Set by the service (refused on input): the outline it computed."
    )


class MeshOutlineOptions(FiniteModel):
    """For a mesh object: which outline of it to plan on."""

    outline: Literal["section", "silhouette"] = Field(
        default="silhouette",
        description="section: trimesh's cross-section at height; silhouette: the union of the projected triangles.",
    )
    height: float | None = Field(
        default=None,
        le=MAX_COORD,
        ge=-MAX_COORD,
        description="section: distance above the mesh's lowest point along the plane normal (required).",
    )
    plane: Plane = Field(default="xy", description="xy, best_fit, stable_pose or a normal [x, y, z].")
    pose: int = Field(default=0, ge=0, le=64, description="With stable_pose: which pose, most probable first.")
    tolerance: float | None = Field(
        default=None, ge=0, le=MAX_COORD, description="Simplification tolerance (default 0.1 % of the diameter)."
    )

    @model_validator(mode="after")
    def _height(self) -> MeshOutlineOptions:
        if self.outline == "section" and self.height is None:
            raise ValueError("a section needs a height")
        return self


class Plan2DResult(FiniteModel):
    """Caging grasps ranked by eps survived, then escape margin, then capture-region area."""

    grasps: list[PlannedGrasp]
    eps: float
    score: str
    stats: PlanStats
    outline: ScanOutline | None = Field(
        default=None, description="When planned from a cloud or a mesh: the outline planned on, with its eps."
    )
    grasps3d: Grasps3DResult | None = Field(
        default=None, description="A mesh with grasps3d: true: its caging 3D grasps (the grasps3d listing)."
    )


class Plan2DJobRequest(JobRequestBase):
    """A ranked grasp plan of a polygon, a point cloud or a mesh, with capture regions and the proven band.

    Give exactly one of ``object_id``, ``object`` (a polygon, or a mesh with ``mesh`` options) or
    ``cloud``. A cloud's outline is computed when the job is submitted and registered as a polygon
    object (the job's ``object_id``); a mesh's outline is computed by the job.
    """

    kind: Literal["plan2d"] = "plan2d"
    hole: int | None = hole_field(supported=False)
    cloud: CloudInput | None = Field(default=None, description="An inline point cloud to outline and plan on.")
    mesh: MeshOutlineOptions | None = Field(
        default=None, description="For a mesh object: the outline to plan on (default: the silhouette along z)."
    )
    grasps3d: bool = Field(
        default=False, description="For a mesh object: also list its caging 3D grasps (as the grasps3d kind does)."
    )
    eps: float | None = Field(
        default=None,
        ge=0,
        le=MAX_COORD,
        allow_inf_nan=False,
        description="The boundary error (Hausdorff) to plan for; default the outline's eps for a cloud or mesh, "
        "0 for a polygon.",
    )
    top: int = Field(
        default=5, ge=0, le=50, description="Grasps (by margin) given capture regions and the eps bisection."
    )
    samples: int = Field(
        default=0, ge=0, le=10_000, description="Sampling check of each detailed grasp's capture regions."
    )

    @model_validator(mode="after")
    def _one_object(self) -> Plan2DJobRequest:
        # Replaces the base's check: a cloud stands in for the object until the service registers its outline.
        cloud = self.cloud
        given = (
            (self.object_id is not None) + (self.object is not None) + (cloud is not None and cloud.points is not None)
        )
        if given != 1:
            raise ValueError("give exactly one of object_id, object or cloud (with its points)")
        if self.numbering == "input" and self.object is None:
            raise ValueError("numbering=input refers to an inline object")
        if cloud is not None and (self.mesh is not None or self.grasps3d):
            raise ValueError("mesh and grasps3d apply to a mesh object, not to a cloud")
        return self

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
                },
                {
                    "kind": "plan2d",
                    "cloud": {
                        "points": [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3], [1.5, 0.5]],
                        "plane": "xy",
                        "noise": 0.01,
                    },
                },
            ]
        },
    )
