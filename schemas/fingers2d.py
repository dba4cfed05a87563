"""Requests and results of the planar modes beyond boundary grasps (thesis 2.11).

* ``placement2d`` -- two point fingers anywhere outside the polygon
  (:func:`solver.planar.placement.cage_placement`);
* ``discs2d`` -- two disc fingers of radius ``finger_radius``, given by their
  centres or by contact points on the polygon
  (:func:`solver.planar.discs.cage_discs`).

The solver's ``to_dict()`` output validates against :class:`Placement2DResult`
and :class:`Discs2DResult`.
"""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field, model_validator

from .base import Model
from .cage2d import MAX_INDEX, CagingSet, FeatureRef, Grasp2D, PolygonReport, SolveStats
from .jobs import JobRequestBase, hole_field

__all__ = [
    "FingerPoints",
    "FirstContact",
    "Placement2DResult",
    "Placement2DOptions",
    "Placement2DJobRequest",
    "DiscGraspFinger",
    "DiscGrasp",
    "DiscFirstContact",
    "DiscStats",
    "Discs2DResult",
    "Discs2DJobRequest",
]

Point = tuple[float, float]


class FingerPoints(Model):
    """Two points, one per finger."""

    finger1: Point
    finger2: Point


class FirstContact(Model):
    """The first finger to touch the object when both close along the line between them."""

    finger: Literal[1, 2]
    point: Point
    s: float = Field(description="Arc-length parameter of the contact.")
    feature: FeatureRef
    travel: float = Field(ge=0, description="Distance the finger moved before touching.")


class Placement2DResult(Model):
    """Whether two point fingers placed anywhere outside the polygon cage it."""

    caged: bool = Field(description="Caged at its own opening: escape_opening > opening.")
    opening: float = Field(ge=0, description="|p1 - p2|.")
    escape_opening: float = Field(
        description="B(P): caged for every opening limit below it (equals opening when not caged)."
    )
    start: FingerPoints
    first_contact: FirstContact | None = Field(description="None when the fingers meet without touching the object.")
    contact: Grasp2D | None = Field(description="Both fingers' first contacts (a contact-space placement).")
    immobilizing_grasp: Grasp2D | None = Field(description="The grasp squeezing from the contacts ends at.")
    grasp_escape_opening: float | None = Field(description="sigma_esc of that grasp.")
    caging_sets: list[CagingSet] = Field(description="The grasp's caging sets that contain the placement.")
    stats: SolveStats
    polygon: PolygonReport | None = None
    notes: list[str] = Field(default_factory=list)


class Placement2DOptions(Model):
    """How to answer a fingers-anywhere query."""

    method: Literal["auto", "search", "merge_tree"] = Field(
        default="auto", description="merge_tree (auto): look up the object's cached merge tree; search: lazy search."
    )


class Placement2DJobRequest(JobRequestBase):
    """Two point fingers anywhere outside a polygon: caged, up to which opening, onto which grasp."""

    kind: Literal["placement2d"] = "placement2d"
    fingers: FingerPoints
    hole: int | None = Field(
        default=None,
        ge=0,
        le=MAX_INDEX,
        description="Both finger points inside hole K of the object (null, the default: both outside it). K numbers "
        "the object's canonical holes (GET /v1/objects/{id}: geometry.holes). The segment between the fingers is cast "
        "against the hole's boundary and the squeeze runs in the hole's contact space (its merge tree is cached per "
        "(object, hole)); escape means the fingers meet inside the hole. A finger outside hole K: "
        "finger_outside_hole; a hole the object does not have: bad_hole. Without hole, a finger inside a hole is "
        "refused with finger_in_hole.",
    )
    options: Placement2DOptions = Field(default_factory=Placement2DOptions)

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "placement2d",
                    "object": {
                        "type": "polygon",
                        "vertices": [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]],
                    },
                    "fingers": {"finger1": [1.5, 1.2], "finger2": [1.5, -0.1]},
                }
            ]
        },
    )


class DiscGraspFinger(Model):
    """One disc of a grasp: its centre and where it touches the polygon."""

    centre: Point
    contacts: list[Point] = Field(description="Points of the polygon the disc touches (two in a concave corner).")


class DiscGrasp(Model):
    """The grasp of two discs the squeeze ends at."""

    finger1: DiscGraspFinger
    finger2: DiscGraspFinger
    opening: float = Field(description="Centre distance.")
    gap: float = Field(description="Centre distance minus 2 r.")


class DiscFirstContact(Model):
    """The first disc to touch the polygon when both close along the line between the centres."""

    finger: Literal[1, 2]
    centre: Point
    contacts: list[Point]
    travel: float = Field(ge=0)


class DiscStats(Model):
    """Cost of the certified refinement."""

    rounds: int = Field(
        ge=1, description="Refinement rounds run (merge_tree: 1 when the cached state was fine enough)."
    )
    vertices_inner: int
    vertices_outer: int
    max_steps_per_circle: int
    elapsed_s: float
    method: Literal["search", "merge_tree"] = Field(
        default="search",
        description=(
            "merge_tree: read from the object's cached state for this radius (refined and rebuilt when too "
            "coarse); search: the lazy search refined from scratch (a centre on an arc of the grown object, "
            "or approximations too large for trees)."
        ),
    )
    tree_build_s: float = Field(
        default=0.0, ge=0, description="Seconds this query spent building refined approximations and their trees."
    )


class Discs2DResult(Model):
    """Two disc fingers of radius r: a certified interval for the escape opening."""

    caged: bool | None = Field(description="True/False when certain; None when the opening is inside the interval.")
    exact: bool = Field(description="The interval has zero width.")
    finger_radius: float = Field(gt=0)
    opening: float = Field(description="Centre distance of the placement.")
    gap: float = Field(description="Centre distance minus 2 r.")
    escape_opening: float = Field(description="Certified lower bound of B(P) (centre distance).")
    escape_opening_upper: float = Field(description="Certified upper bound of B(P).")
    escape_gap: float = Field(description="escape_opening - 2 r.")
    escape_gap_upper: float
    interval_width: float = Field(ge=0)
    tolerance: float = Field(gt=0, description="Target width (object units).")
    converged: bool
    start: FingerPoints = Field(description="Disc centres.")
    immobilizing_grasp: DiscGrasp | None
    first_contact: DiscFirstContact | None
    stats: DiscStats
    notes: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _ordered(self) -> Discs2DResult:
        if self.escape_opening_upper < self.escape_opening:
            raise ValueError("escape_opening_upper must not be below escape_opening")
        return self


class Discs2DJobRequest(JobRequestBase):
    """Two disc fingers around a polygon, by centres or by contact points on its boundary."""

    kind: Literal["discs2d"] = "discs2d"
    finger_radius: float = Field(gt=0, description="Disc radius r (object units).")
    hole: int | None = hole_field(supported=False)
    centres: FingerPoints | None = Field(default=None, description="Disc centres, at least r from the polygon.")
    contacts: FingerPoints | None = Field(
        default=None,
        description="Contact points on the polygon's edges (not at vertices); centres are r along the normal.",
    )
    tolerance: float | None = Field(default=None, gt=0, description="Interval width; default 1e-6 of the diameter.")

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "discs2d",
                    "object": {
                        "type": "polygon",
                        "vertices": [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]],
                    },
                    "finger_radius": 0.1,
                    "contacts": {"finger1": [1.5, 1.0], "finger2": [1.5, 0.0]},
                }
            ]
        },
    )

    @model_validator(mode="after")
    def _one_grasp(self) -> Discs2DJobRequest:
        if (self.centres is None) == (self.contacts is None):
            raise ValueError("give exactly one of centres or contacts")
        return self
