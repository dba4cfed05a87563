"""Result and request shapes of two-finger caging of closed triangle meshes.

These models are the contract shared by the CLI's ``--json`` output, the
library's ``to_dict()`` results and the HTTP API, shaped like
:mod:`schemas.cage2d` with 3D points and mesh features.
"""

from __future__ import annotations

from itertools import pairwise
from typing import Annotated, Literal

from pydantic import Field, model_validator

from .base import FiniteModel
from .cage2d import StartVerdict
from .jobs import JobRequestBase

__all__ = [
    "FeatureRef3D",
    "FingerContact3D",
    "Criticality",
    "Grasp3D",
    "CagingSet3D",
    "TraceEntry3D",
    "SolveStats3D",
    "MeshReport",
    "Cage3DResult",
    "ListedGrasp3D",
    "Grasps3DResult",
    "FingerSpec3D",
    "GraspSpec3D",
    "Cage3DOptions",
    "Cage3DJobRequest",
    "Grasps3DOptions",
    "Grasps3DJobRequest",
]

NodeType3D = Literal["VV", "VE", "EV", "VF", "FV", "EE"]

MAX_COORD = 1e100
"""Largest coordinate magnitude anywhere in a request (the service refuses objects beyond it too)."""

MAX_INDEX = 100_000_000
"""Largest feature index a request may name (far above any mesh the limits admit)."""

MAX_NODES = 10_000_000
"""Largest node cap of a search."""

Coord = Annotated[float, Field(ge=-MAX_COORD, le=MAX_COORD, allow_inf_nan=False)]
"""A finite coordinate of at most 1e100 in magnitude."""

Weight = Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)]
Region = Literal["empty", "connected", "disconnected"]


class FeatureRef3D(FiniteModel):
    """A feature of the validated mesh (indices after vertex merging).

    Numbering of answers: over the API, the object's canonical mesh (``GET /v1/objects/{id}``:
    vertices sorted, faces sorted, edges the sorted unique vertex pairs; the registration's
    ``report.index_map`` and ``report.face_map`` send input vertices and faces to it). From
    the library and the CLI, the file's mesh after coincident vertices are merged (and
    ``--repair``), in the file's order. Requests may name features in the caller's own
    numbering (``numbering: input``; docs/numbering.md); points mean the same place in all.
    """

    kind: Literal["vertex", "edge", "face"]
    index: int = Field(ge=0, description="Vertex, unique edge (sorted endpoints) or face index.")


class FingerContact3D(FiniteModel):
    """Where one finger touches the surface (the feature's relative interior)."""

    point: tuple[float, float, float]
    feature: FeatureRef3D


class Criticality(FiniteModel):
    """Theorem 3.7.7 at a double contact, from the medial regions M1 and M2."""

    type: Literal["immobilizing", "puncture", "false_immobilizing", "neither", "escape"]
    m1: Region = Field(description="Free space near finger 1 toward finger 2.")
    m2: Region = Field(description="Free space near finger 2 toward finger 1.")


class Grasp3D(FiniteModel):
    """A two-finger placement on the surface (a point of the 4D contact space)."""

    finger1: FingerContact3D
    finger2: FingerContact3D
    opening: float = Field(ge=0, description="Inter-finger distance.")
    node_type: NodeType3D | None = Field(default=None, description="Feature kinds of the two fingers (V, E, F).")
    critical: Criticality | None = None
    plateau_size: int | None = Field(
        default=None, ge=1, description="Listing only: tied nodes (parallel features) reported as this one grasp."
    )


class CagingSet3D(FiniteModel):
    """One squeezing caging set around the target grasp."""

    kind: Literal["initial", "intermediate", "maximal"]
    max_opening: float = Field(description="The set holds for openings strictly below this value.")
    puncture: Grasp3D
    grasps: list[Grasp3D] = Field(description="Immobilizing grasps the fingers may close onto from this set.")


class TraceEntry3D(FiniteModel):
    """One node of the closed list, in the order the search closed it."""

    finger1: tuple[float, float, float]
    finger2: tuple[float, float, float]
    opening: float
    role: Literal["start", "immobilizing", "puncture", "escape", "explored"]
    node_type: NodeType3D


class SolveStats3D(FiniteModel):
    nodes_explored: int
    nodes_total: int | None = None
    tunnel_edges: int = 0
    polychora_evaluated: int = Field(default=0, description="Face-pair polychora whose nodes were computed.")
    elapsed_s: float
    method: Literal["search", "full_graph"] = "search"
    tunnels: Literal["complete", "forward", "off"] = Field(
        default="complete",
        description="Tunnel edges used: the mesh's whole table (crossable both ways), only those generated "
        "forward from expanded nodes, or none.",
    )


class MeshReport(FiniteModel):
    """What loading the mesh changed (merging, repairs) and found."""

    changes: list[dict] = Field(default_factory=list)
    bodies: int = 1
    source_vertices: int = 0
    source_faces: int = 0


class Cage3DResult(StartVerdict):
    """Caging sets around one immobilizing grasp of a mesh."""

    start: Grasp3D = Field(description="The placement as given, snapped onto the surface.")
    squeezed: bool
    immobilizing_grasp: Grasp3D | None
    escape_opening: float | None
    escape_point: Grasp3D | None
    caging_sets: list[CagingSet3D]
    trace: list[TraceEntry3D] = Field(default_factory=list)
    stats: SolveStats3D
    mesh: MeshReport | None = None
    notes: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _ordered(self) -> Cage3DResult:
        openings = [c.max_opening for c in self.caging_sets]
        if any(b < a for a, b in pairwise(openings)):
            raise ValueError("caging sets must be ordered by increasing max_opening")
        return self


class ListedGrasp3D(Grasp3D):
    """A listed immobilizing grasp with what a ``cage3d`` query from it would answer."""

    escape_opening: float | None = Field(
        default=None,
        description="sigma_esc of the grasp (the same search as cage3d); null when not searched or when the "
        "search stopped at options.max_nodes.",
    )
    caged: bool | None = Field(
        default=None,
        description="The grasp is a squeezing cage (escape_opening above its own opening); null when unknown.",
    )


class ListingStats(FiniteModel):
    candidates_kept: int
    elapsed_s: float
    searches: int = Field(default=0, description="Escape searches run (grasps answered by another's search need none).")
    nodes_explored: int = Field(default=0, description="Nodes closed by those searches, in total.")
    tunnels: Literal["complete", "forward", "off"] = Field(
        default="off", description="Tunnel edges the escape searches used (off: no search ran)."
    )


class Grasps3DResult(FiniteModel):
    """Immobilizing grasps of a mesh (all, or with a finger near a point), one per plateau."""

    grasps: list[ListedGrasp3D]
    stats: ListingStats
    mesh: MeshReport | None = None
    notes: list[str] = Field(default_factory=list)


class FingerSpec3D(FiniteModel):
    """One finger: a point (snapped), a vertex, an edge (+ ``t``) or a face (+ ``barycentric``).

    Indices number the features of the object's canonical mesh (``GET /v1/objects/{id}``:
    its vertices, its faces, and its edges as the sorted unique vertex pairs) or, with the
    request's ``numbering: input``, of the inline mesh as sent (edges again its sorted
    unique vertex pairs; docs/numbering.md); an index beyond them is refused at submit
    with ``bad_feature_index``. ``t`` goes only with
    ``edge`` and ``barycentric`` only with ``face``: any other combination is refused
    (``invalid_request``), never ignored.
    """

    point: tuple[Coord, Coord, Coord] | None = Field(
        default=None, description="Finger point, snapped onto the surface; finite, |x| <= 1e100."
    )
    vertex: int | None = Field(default=None, ge=0, le=MAX_INDEX, description="Vertex index.")
    edge: int | None = Field(default=None, ge=0, le=MAX_INDEX, description="Edge index.")
    face: int | None = Field(default=None, ge=0, le=MAX_INDEX, description="Face index.")
    t: float | None = Field(default=None, gt=0, lt=1, description="With edge only: position along it, in (0, 1).")
    barycentric: tuple[Weight, Weight, Weight] | None = Field(
        default=None, description="With face only: three weights in (0, 1) summing to 1 (within 1e-6)."
    )

    @model_validator(mode="after")
    def _exactly_one(self) -> FingerSpec3D:
        given = [k for k in ("point", "vertex", "edge", "face") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of point, vertex, edge, face (got {given or 'none'})")
        if self.t is not None and self.edge is None:
            raise ValueError(f"t goes with edge only (got t with {given[0]})")
        if self.barycentric is not None and self.face is None:
            raise ValueError(f"barycentric goes with face only (got barycentric with {given[0]})")
        if self.barycentric is not None and abs(sum(self.barycentric) - 1.0) > 1e-6:
            raise ValueError(f"barycentric weights must sum to 1 (they sum to {sum(self.barycentric):.9g})")
        return self


class GraspSpec3D(FiniteModel):
    finger1: FingerSpec3D
    finger2: FingerSpec3D
    snap_tolerance: float | None = Field(
        default=None, gt=0, le=MAX_COORD, description="Largest snapping distance (object units), in (0, 1e100]."
    )


class Cage3DOptions(FiniteModel):
    tunnels: bool = Field(default=True, description="Follow tunnel (retraction) edges; off only to show they matter.")
    trace: bool = Field(default=True, description="Include the closed list.")
    max_nodes: int | None = Field(
        default=None, gt=0, le=MAX_NODES, description="Stop the search after this many nodes (1 to 10,000,000)."
    )
    complete_tunnels: bool | None = Field(
        default=None,
        description="Use the mesh's tunnel table (all tunnel edges, built once per object and cached) so the search "
        "can also cross tunnels from their low end. False: tunnel edges only forward from expanded nodes (as in the "
        "thesis), which skips the table's pair scan on a new mesh but may miss a way out. Default (null): the table "
        "for meshes up to 10,000 faces, forward above (the result's notes say so).",
    )


class Cage3DJobRequest(JobRequestBase):
    """Caging sets, punctures and escape opening around one two-finger grasp of a mesh."""

    kind: Literal["cage3d"] = "cage3d"
    grasp: GraspSpec3D
    options: Cage3DOptions = Field(default_factory=Cage3DOptions)


class Grasps3DOptions(FiniteModel):
    complete_tunnels: bool | None = Field(
        default=None, description="As in Cage3DOptions: the tunnel table for the escape searches."
    )
    max_nodes: int | None = Field(
        default=None, gt=0, le=MAX_NODES, description="Cap of each escape search (null escape_opening beyond it)."
    )


class Grasps3DJobRequest(JobRequestBase):
    """Immobilizing grasps of a mesh (all, or with a finger near a point), each with its escape opening."""

    kind: Literal["grasps3d"] = "grasps3d"
    near: tuple[Coord, Coord, Coord] | None = Field(
        default=None, description="Only grasps with a finger within radius of this point (mesh coordinates)."
    )
    radius: float | None = Field(
        default=None,
        gt=0,
        le=MAX_COORD,
        allow_inf_nan=False,
        description="With near, in (0, 1e100]; default 5 % of the mesh's bounding-box diagonal.",
    )
    escapes: bool = Field(default=True, description="Search each grasp's escape opening and whether it cages.")
    caging_only: bool = Field(default=False, description="List only the grasps that are squeezing cages.")
    options: Grasps3DOptions = Field(default_factory=Grasps3DOptions)

    @model_validator(mode="after")
    def _radius_needs_near(self) -> Grasps3DJobRequest:
        if self.radius is not None and self.near is None:
            raise ValueError("radius needs near")
        return self
