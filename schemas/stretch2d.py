"""Stretching cages of a polygon (thesis Section 2.11): requests and results.

The fingers push apart; a caging set holds while the opening stays *above* its limit, and the
object escapes when the fingers close to the escape opening. The result models mirror
``Cage2DResult`` and ``Grasps2DResult`` with the inequalities turned round, so a client cannot
read a stretching limit as a squeezing one.
"""

from __future__ import annotations

from itertools import pairwise
from typing import Literal

from pydantic import ConfigDict, Field, model_validator

from .base import FiniteModel
from .cage2d import CriticalGrasp2D, Extent, Grasp2D, GraspSpec2D, PolygonReport, SolveStats, TraceEntry
from .fingers2d import FingerPoints, FirstContact
from .jobs import JobRequestBase

__all__ = [
    "StretchCagingSet",
    "Stretch2DResult",
    "StretchGrasps2DResult",
    "Stretch2DOptions",
    "Stretch2DJobRequest",
    "StretchGrasps2DJobRequest",
    "StretchPlacement2DResult",
    "StretchPlacement2DJobRequest",
]


class StretchCagingSet(FiniteModel):
    """One stretching caging set around the target grasp."""

    kind: Literal["initial", "intermediate", "maximal"]
    min_opening: float = Field(description="The set holds for openings strictly above this value.")
    puncture: Grasp2D = Field(description="The saddle at which the set is punctured.")
    grasps: list[Grasp2D] = Field(description="Stretching immobilizing grasps the fingers may open onto from this set.")
    extent: Extent | None = None


class Stretch2DResult(FiniteModel):
    """Stretching caging sets around one stretching immobilizing grasp of a polygon."""

    caged: bool = Field(
        description="The start placement is caged at its own opening: its opening is above the escape opening "
        "of the grasp it opens onto."
    )
    grasp_caged: bool = Field(description="The grasp the start opens onto has a stretching cage.")
    caged_above: float | None = Field(
        description="The opening above which the start, opened onto its grasp, is inside the cage (the grasp's "
        "escape opening); null when the grasp is not caged. The start is caged iff start.opening > caged_above."
    )
    start: Grasp2D = Field(description="The placement as given, snapped onto the boundary.")
    opened: bool = Field(description="True when the start was not a stretching grasp and was opened onto one.")
    immobilizing_grasp: Grasp2D | None
    escape_opening: float | None = Field(
        description="The largest opening at which the fingers can close and carry the object off."
    )
    caging_sets: list[StretchCagingSet] = Field(description="Ordered from initial to maximal (decreasing limits).")
    trace: list[TraceEntry] = Field(default_factory=list)
    stats: SolveStats
    polygon: PolygonReport | None = None
    notes: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _ordered(self) -> Stretch2DResult:
        openings = [c.min_opening for c in self.caging_sets]
        if any(b > a for a, b in pairwise(openings)):
            raise ValueError("stretching caging sets must be ordered by decreasing min_opening")
        return self


class StretchPlacement2DResult(FiniteModel):
    """Whether two point fingers pushing apart anywhere outside the polygon cage it."""

    caged: bool = Field(description="Caged at its own opening: the grasp it opens onto escapes below that opening.")
    opening: float = Field(ge=0, description="|p1 - p2|.")
    escape_opening: float = Field(
        description="S(P) = min(opening, grasp_escape_opening): the fingers cannot close to carry the object off "
        "while the opening stays above it (equals opening when not caged)."
    )
    start: FingerPoints
    first_contact: FirstContact | None = Field(
        description="The first finger to touch the object when both move apart along their line; null when one "
        "never touches (it is carried off: not caged)."
    )
    contact: Grasp2D | None = Field(description="Both fingers' first contacts (a contact-space placement).")
    immobilizing_grasp: Grasp2D | None = Field(description="The stretching grasp opening from the contacts ends at.")
    grasp_escape_opening: float | None = Field(description="That grasp's escape opening.")
    caging_sets: list[StretchCagingSet] = Field(description="The grasp's caging sets that contain the placement.")
    stats: SolveStats
    polygon: PolygonReport | None = None
    notes: list[str] = Field(default_factory=list)


class StretchGrasps2DResult(FiniteModel):
    """All stretching immobilizing grasps of a polygon (``critical="maximum"``), widest first."""

    grasps: list[CriticalGrasp2D]
    stats: SolveStats


class Stretch2DOptions(FiniteModel):
    """How to answer a stretching query."""

    tunnels: bool = Field(
        default=True,
        description="Follow tunnel edges between contact placements (the escape edges are always followed).",
    )
    trace: bool = Field(default=True, description="Include the closed list of the search.")


class Stretch2DJobRequest(JobRequestBase):
    """Stretching caging sets, punctures and escape opening around one two-finger grasp of a polygon."""

    kind: Literal["stretch2d"] = "stretch2d"
    grasp: GraspSpec2D
    options: Stretch2DOptions = Field(default_factory=Stretch2DOptions)

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "stretch2d",
                    "object": {
                        "type": "polygon",
                        "vertices": [[0, 0], [6, 0], [6, 2], [4, 2], [5, 1], [1, 1], [2, 2], [0, 2]],
                    },
                    "grasp": {"finger1": {"point": [1, 1]}, "finger2": {"point": [5, 1]}},
                }
            ]
        },
    )


class StretchGrasps2DJobRequest(JobRequestBase):
    """All stretching immobilizing grasps of a polygon with their escape openings."""

    kind: Literal["stretchgrasps2d"] = "stretchgrasps2d"

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"kind": "stretchgrasps2d", "object_id": "ob_c5066b760e9b66eb181516ae483357e33b6c8055"}]
        },
    )


class StretchPlacement2DJobRequest(JobRequestBase):
    """Two point fingers anywhere outside a polygon pushing apart: caged, above which opening, onto which grasp."""

    kind: Literal["stretchplacement2d"] = "stretchplacement2d"
    fingers: FingerPoints

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "kind": "stretchplacement2d",
                    "object": {
                        "type": "polygon",
                        "vertices": [[0, 0], [5, 0], [5, 3], [3, 3], [4, 1], [1, 1], [2, 3], [0, 3]],
                    },
                    "fingers": {"finger1": [1.05, 1.05], "finger2": [3.95, 1.05]},
                }
            ]
        },
    )
