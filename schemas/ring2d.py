"""One finger in a hole, the other outside (thesis Fig. 2.19b): requests and results.

The fingers can never meet (the object's material lies between them), so the object never
escapes; the caging sets of a grasp run until it can turn a full turn between the fingers,
the *rotation opening* (docs/holes.md). Own job kinds rather than a flag on ``cage2d``: the
answer has no escape opening, so a ``cage2d`` client cannot misread one.
"""

from __future__ import annotations

from itertools import pairwise
from typing import Any, Literal

from pydantic import ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from .base import FiniteModel
from .cage2d import MAX_COORD, MAX_INDEX, Coord, FeatureRef, NodeType
from .fingers2d import FingerPoints
from .jobs import JobRequestBase

__all__ = [
    "RingFingerSpec",
    "RingGraspSpec",
    "RingContact",
    "RingGrasp",
    "RingCriticalGrasp",
    "RingCagingSet",
    "Ring2DResult",
    "RingGrasps2DResult",
    "Ring2DJobRequest",
    "RingGrasps2DJobRequest",
    "RingFirstContact",
    "RingPlacement2DResult",
    "RingPlacement2DJobRequest",
]

RING_HOLE_DESCRIPTION = (
    "The hole holding finger 1 (finger 2 is outside the object): K numbers the object's canonical holes "
    "(GET /v1/objects/{id}: geometry.holes; the registration's report.hole_map sends the order sent to it). "
    "A hole the object does not have: bad_hole."
)


class RingFingerSpec(FiniteModel):
    """One finger of a target placement: a point on its ring, or an arc length along it."""

    point: tuple[Coord, Coord] | None = Field(
        default=None, description="Finger point, snapped onto its ring; finite, |x| <= 1e100."
    )
    s: float | None = Field(
        default=None,
        ge=-MAX_COORD,
        le=MAX_COORD,
        description="Arc length from vertex 0 of the finger's ring in canonical numbering: finger 1 clockwise along "
        "geometry.holes[K], finger 2 counter-clockwise along the outer ring; taken modulo the perimeter.",
    )

    @model_validator(mode="after")
    def _exactly_one(self) -> RingFingerSpec:
        if (self.point is None) == (self.s is None):
            raise ValueError("give exactly one of point, s")
        return self


class RingGraspSpec(FiniteModel):
    """Finger 1 on the hole's boundary, finger 2 on the outer ring, and the snapping tolerance."""

    finger1: RingFingerSpec = Field(description="On the boundary of the request's hole.")
    finger2: RingFingerSpec = Field(description="On the object's outer ring.")
    snap_tolerance: float | None = Field(
        default=None,
        gt=0,
        le=MAX_COORD,
        description="Largest distance a point may be snapped onto its ring (object units), in (0, 1e100].",
    )


class RingContact(FiniteModel):
    """Where one finger touches its ring."""

    point: tuple[float, float] = Field(description="Finger position (x, y).")
    s: float = Field(
        description="Arc length from vertex 0 of the finger's ring: the hole's clockwise (geometry.holes[K]) for "
        "finger 1, the outer ring's counter-clockwise for finger 2."
    )
    feature: FeatureRef | None = Field(default=None, description="Vertex or edge of that ring.")
    ring: Literal["hole", "outer"]


class RingGrasp(FiniteModel):
    """A placement with finger 1 on the hole's boundary and finger 2 on the outer ring."""

    finger1: RingContact
    finger2: RingContact
    opening: float = Field(ge=0, description="Inter-finger distance.")
    node_type: NodeType | None = None


class RingCriticalGrasp(RingGrasp):
    """An immobilizing grasp with finger 1 in the hole, with its rotation opening."""

    critical: Literal["minimum"]
    feasible: bool = Field(description="The contact normals oppose.")
    squeezing: bool = Field(description="Each finger is blocked when moving toward the other.")
    immobilizing: bool
    punctures: list[float] = Field(description="Limits of the caging sets below the rotation opening.")
    rotation_opening: float | None = Field(
        description="The least opening at which the object can turn round and round between the fingers."
    )
    rotation_winding: int = Field(description="Turns of the direction finger 1 -> finger 2 along the loop found.")
    coverage_opening: float | None = Field(
        description="The thesis's reading (sublevel set covering both boundaries), for comparison; can be earlier "
        "than the rotation opening (docs/holes.md)."
    )
    plateau: list[RingGrasp] = Field(default_factory=list, description="Other end points of the same grasp.")


class RingCagingSet(FiniteModel):
    """One caging set around the grasp; the maximal one ends at the rotation opening."""

    kind: Literal["initial", "intermediate", "maximal"]
    max_opening: float = Field(description="The set holds for openings strictly below this value.")
    puncture: RingGrasp = Field(description="Where the set is punctured (or the turn becomes possible).")
    grasps: list[RingGrasp] = Field(description="Immobilizing grasps the fingers may close onto from this set.")
    extent: None = None


class RingStats(FiniteModel):
    nodes_total: int
    edges_total: int
    tunnel_edges: int = 0
    elapsed_s: float
    method: Literal["ring_tree"] = "ring_tree"


class Ring2DResult(FiniteModel):
    """Caging sets of the grasp a placement closes onto, with finger 1 in a hole and finger 2 outside."""

    caged: bool = Field(description="The start's opening is below the rotation opening of the grasp it closes onto.")
    start: RingGrasp | None
    squeezed: bool = Field(description="The start was not an immobilizing grasp and was closed onto one.")
    immobilizing_grasp: RingGrasp | None
    rotation_opening: float | None = Field(
        description="The least opening at which the object can turn round and round between the fingers (there is "
        "no escape opening: the fingers never meet)."
    )
    rotation_grasp: RingGrasp | None = Field(description="Where the full turn first becomes possible.")
    rotation_winding: int
    coverage_opening: float | None = Field(description="The thesis's covering reading, for comparison.")
    caging_sets: list[RingCagingSet] = Field(description="Ordered from initial to maximal (increasing limits).")
    stats: RingStats
    notes: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _ordered(self) -> Ring2DResult:
        openings = [c.max_opening for c in self.caging_sets]
        if any(b < a for a, b in pairwise(openings)):
            raise ValueError("caging sets must be ordered by increasing max_opening")
        return self


class RingFirstContact(FiniteModel):
    """The first finger to touch the object when both close along the line between them."""

    finger: Literal[1, 2]
    point: tuple[float, float]
    s: float = Field(description="Arc length along the ring it touches (as in RingContact).")
    ring: Literal["hole", "outer"]
    travel: float = Field(ge=0, description="Distance the finger moved before touching.")


class RingPlacement2DResult(FiniteModel):
    """Whether finger 1 anywhere in a hole and finger 2 anywhere outside keep the object from turning round."""

    caged: bool = Field(description="The object cannot turn round between the fingers: rotation_opening > opening.")
    opening: float = Field(ge=0, description="|p1 - p2|.")
    rotation_opening: float | None = Field(
        description="R(P) = max(opening, the rotation opening of the grasp the fingers close onto): the object cannot "
        "turn round below it. None when that grasp never lets it (or the fingers close onto no grasp)."
    )
    start: FingerPoints
    contact: RingGrasp = Field(
        description="Where closing along the line between the fingers first touches: finger 1 leaving the hole, "
        "finger 2 reaching the outer ring."
    )
    first_contact: RingFirstContact
    immobilizing_grasp: RingGrasp | None = Field(description="The grasp closing from the contacts ends at.")
    grasp_rotation_opening: float | None = Field(description="That grasp's rotation opening.")
    rotation_grasp: RingGrasp | None = Field(description="Where the full turn first becomes possible.")
    caging_sets: list[RingCagingSet] = Field(description="The grasp's caging sets that contain the placement.")
    stats: RingStats
    notes: list[str] = Field(default_factory=list)


class RingGrasps2DResult(FiniteModel):
    """Every immobilizing grasp with finger 1 in the hole, by opening."""

    grasps: list[RingCriticalGrasp]
    stats: RingStats


_RING_EXAMPLE: dict[str, Any] = {
    "type": "polygon",
    "vertices": [[0, 0], [6, 0], [6, 6], [0, 6]],
    "holes": [[[2, 2], [4, 2], [4, 4], [2, 4]]],
}


class _RingRequest(JobRequestBase):
    """What both ring kinds ask: the hole holding finger 1, in canonical numbering."""

    hole: int = Field(ge=0, le=MAX_INDEX, description=RING_HOLE_DESCRIPTION)

    @model_validator(mode="after")
    def _canonical_only(self) -> _RingRequest:
        # The generic translation maps both fingers on one ring; here they are on two.
        if self.numbering == "input":
            raise PydanticCustomError(
                "numbering_unsupported",
                "numbering=input is not supported for fingers on two rings: give points, or s and hole in "
                "canonical numbering (GET /v1/objects/{id})",
            )
        return self


class Ring2DJobRequest(_RingRequest):
    """Caging sets until the object can turn round, finger 1 inside a hole and finger 2 outside."""

    kind: Literal["ring2d"] = "ring2d"
    grasp: RingGraspSpec

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "ring2d",
                    "object": _RING_EXAMPLE,
                    "hole": 0,
                    "grasp": {"finger1": {"point": [2, 4]}, "finger2": {"point": [2, 6]}},
                }
            ]
        },
    )


class RingGrasps2DJobRequest(_RingRequest):
    """Every immobilizing grasp with finger 1 inside a hole and finger 2 outside, with its rotation opening."""

    kind: Literal["ringgrasps2d"] = "ringgrasps2d"

    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"kind": "ringgrasps2d", "object": _RING_EXAMPLE, "hole": 0}]}
    )


class RingPlacement2DJobRequest(_RingRequest):
    """Finger 1 anywhere inside a hole, finger 2 anywhere outside the object: can the object turn round?"""

    kind: Literal["ringplacement2d"] = "ringplacement2d"
    fingers: FingerPoints = Field(
        description="finger1 inside hole K (on its boundary is allowed), finger2 outside the outer ring (or on it). "
        "A finger on the wrong side: finger_outside_hole, finger_inside_object."
    )

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "ringplacement2d",
                    "object": _RING_EXAMPLE,
                    "hole": 0,
                    "fingers": {"finger1": [3, 3.8], "finger2": [3, 6.3]},
                }
            ]
        },
    )
