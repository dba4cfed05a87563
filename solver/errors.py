"""Exceptions for input the solver refuses, and the one catalogue of error codes.

Each error carries a stable machine-readable ``code`` and, where it applies, a
``location`` (a vertex index, a coordinate, a face index) so that the service
can turn it into an RFC 9457 problem body without parsing messages.

:data:`CODES` lists every code the library, the CLI (``error [code]`` and
``{"error": {"code": ...}}``) and the API (the problem body's ``code``) use.
One defect has one code everywhere: the service validates meshes and
polygons with the library's own checks, so the same file is refused with the
same code by all three (tested on every file of ``tests/data/bad`` and on
hand-made bad inputs, ``tests/test_error_codes.py``, which also checks that
every code raised in ``solver/`` and ``service/`` is listed here).
"""

from __future__ import annotations

from typing import Any

__all__ = ["CagingError", "GeometryError", "GraspError", "LimitError", "CODES"]


class CagingError(ValueError):
    """Base class: a request the solver cannot answer, with a stable code.

    Parameters
    ----------
    code : str
        Stable identifier such as ``"self_intersection"``.
    message : str
        Human-readable explanation naming the problem.
    location : dict, optional
        Where the problem is, e.g. ``{"vertex": 3}`` or ``{"point": [x, y]}``.
    """

    def __init__(self, code: str, message: str, location: dict[str, Any] | None = None):
        super().__init__(message)
        self.code = code
        self.message = message
        self.location = location or {}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``{"code", "message", "location"}``."""
        return {"code": self.code, "message": self.message, "location": self.location}


class GeometryError(CagingError):
    """The object (polygon or mesh) is invalid for caging."""


class GraspError(CagingError):
    """The target grasp cannot be placed on the object."""


class LimitError(CagingError):
    """The request exceeds a configured size limit."""


CODES: dict[str, str] = {
    # polygons (library, CLI, API)
    "too_few_vertices": "a polygon with fewer than 3 distinct vertices",
    "self_intersection": "the polygon's boundary crosses itself (location: the point)",
    "non_finite_coordinate": "a NaN or infinite coordinate (location: the vertex)",
    "zero_area": "all vertices on one line, or coincident",
    "bad_coordinates": "coordinates that are not an (n, 2) or (n, 3) array of numbers",
    "bad_geojson": "GeoJSON that is not a Polygon or a Feature holding one",
    "bad_json": "an outline file that is not valid JSON",
    "bad_wkt": "WKT that is not a POLYGON",
    "no_closed_outline": "a drawing without a closed outline",
    "several_parts": "a drawing with several outlines and no part chosen",
    "bad_part": "the chosen part does not exist",
    # meshes (library, CLI, API)
    "not_watertight": "an edge with only one face (location: the edge, its point, open_edges)",
    "non_manifold_edge": "an edge shared by more than two faces (location: the edge)",
    "inconsistent_winding": "neighbouring faces wound in opposite directions (library without repair)",
    "non_positive_volume": "the surface encloses no positive volume (inward faces, library without repair)",
    "cavity": "an inner shell (cavity) or an inverted body",
    "degenerate_face": "a zero-area face (library without repair)",
    "empty_mesh": "no triangles",
    "bad_faces": "faces that are not an (m, 3) array of integers (or fewer than 4)",
    "bad_face_index": "a face refers to a vertex that does not exist (location: the face)",
    "mesh_degenerate": "triangles collapse on the service's hashing grid (features below it)",
    # files (library, CLI, API)
    "file_not_found": "no such file",
    "unreadable_file": "the file cannot be parsed in its format",
    "unsupported_format": "a file type that is not read (415 over HTTP)",
    # grasps and requests (library, CLI, API)
    "bad_grasp": "a grasp that is malformed or contradictory (e.g. t with vertex)",
    "bad_feature_index": "a vertex, edge or face index outside the object",
    "feature_removed": "a feature named in the input numbering that normalisation removed (zero-length edge, degenerate face)",
    "grasp_off_boundary": "a planar finger point farther from the boundary than the snap tolerance",
    "off_surface": "a spatial finger point farther from the surface than the snap tolerance",
    "bad_request": "a malformed request mapping given to a library solve() (the API says invalid_request)",
    "too_many_faces": "listing all 3D grasps of a mesh above the listing limit (give a point)",
    # fingers anywhere and disc fingers (library, CLI, API)
    "finger_inside_object": "a free finger point or a disc centre inside the object (location: finger, point)",
    "bad_radius": "a disc radius that is not a positive finite number",
    "discs_overlap": "disc centres closer than 2 r",
    "ambiguous_contact": "a disc given by a contact point at a vertex (give the centre)",
    "bad_hole": "a hole index the outline does not have",
    "stretch_unsupported": "an option that stretching cages do not support (fingers anywhere, holes, drawings)",
    "invalid_hole": "holes that cross the outer ring or each other",
    "finger_in_hole": "a finger inside a hole where the request does not put it there (fingers anywhere without "
    "hole: K, disc fingers, plans), or a disc in a cavity closed off by the grown object",
    "finger_outside_hole": "a finger point that is not inside the hole the request names (location: field, hole)",
    "no_escape": "an internal check: the search around the grown object found no escape (a bug if seen)",
    "interval_inverted": "an internal check: the outer disc bound fell below the inner one (a bug if seen)",
    # three fingers (library, CLI, API)
    "not_convex": "robust3 needs a convex polygon (location: a reflex vertex)",
    "bad_triad": "a triad that is malformed or out of range",
    "empty_union": "no triad given",
    "no_shape": "no hand shape to classify",
    "too_many_triads": "a union larger than the configured limit",
    "bounds_inverted": "H grid bounds without finite lo < hi on every axis",
    "placement_shape_out_of_range": "a placement hand shape longer than 1e6 polygon diameters",
    # scans (library, CLI, API)
    "too_few_points": "a point cloud with fewer than 3 distinct points",
    "bad_plane": "a projection plane with a zero or non-finite normal, an unknown name, or no stable pose",
    "empty_section": "the section plane misses the mesh or cuts no closed outline (location: height)",
    # service: objects and limits
    "coordinate_out_of_range": "a coordinate beyond +-1e100 (squared distances would overflow); robust3 too",
    "object_too_small": "an object smaller than 1e-100",
    "vertex_limit": "more vertices than CAGING_MAX_VERTICES (polygons) or CAGING_MAX_MESH_VERTICES (meshes)",
    "face_limit": "more mesh faces than CAGING_MAX_FACES",
    "wrong_object_kind": "e.g. a mesh given to a planar job",
    # service: requests
    "invalid_request": "the body or a parameter fails the schema (location: the field)",
    "malformed_body": "the body cannot be decoded at all",
    "unsupported_media_type": "a content type the route does not take",
    "body_too_large": "the body exceeds CAGING_MAX_BODY_BYTES",
    "invalid_cursor": "a job-listing cursor that does not decode",
    "unauthorized": "missing or unknown API key",
    "not_found": "no such resource for this tenant (404)",
    "method_not_allowed": "the path does not take this method (405)",
    "job_not_finished": "a rendering of a job that has no result yet",
    "job_finished": "cancelling a job that has already finished (409)",
    "no_rendering": "the job's kind has no rendering",
    "unknown_view": "a drawing view the job's kind does not offer (422, naming the views)",
    "rate_limited": "per-tenant rate limit (429 with Retry-After)",
    "database_unavailable": "the job store cannot be reached",
    "cache_unavailable": "the cache cannot be reached",
    "scheduler_unavailable": "the Dask scheduler cannot be reached",
    "internal_error": "a bug; logged with the request id",
    # service: job outcomes (the job's problem)
    "time_limit": "the job attempt exceeded CAGING_JOB_TIMEOUT_S",
    "memory_limit": "the job attempt exceeded CAGING_JOB_MEMORY_MB",
    "worker_lost": "the job's worker died CAGING_JOB_MAX_ATTEMPTS times",
    "job_crashed": "the job's process ended without an answer",
    "job_error": "the job failed without a more specific code",
    "object_missing": "the job's object is gone",
    "cancelled": "the job was cancelled",
}
"""Every error code of the library, the CLI and the API, with what it means."""
