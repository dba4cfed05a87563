"""Content-addressed object ids: canonical geometry and its hash.

Canonical form
--------------
Polygon
    Coordinates must be finite and at most :data:`MAX_ABS_COORD` in size. They are rounded to the grid (below), then
    normalised by :func:`solver.polygon.normalize_polygon` (closing and
    duplicate vertices dropped, counter-clockwise, collinear vertices
    dropped), and the ring is rotated to start at its lexicographically
    smallest vertex (as shapely's ``normalize`` does). A rotated start vertex
    or the reversed orientation therefore gives the same canonical ring.
    Holes (interior rings) are kept: each is rounded to the same grid and
    normalised the same way, then made clockwise (the object to the left of
    each edge, as RFC 7946 and the solver's hole boundary have it) and rotated
    to start at its smallest vertex; the holes are sorted by their grid
    coordinates (lexicographic over the whole ring). Another order of the
    holes, start vertex or direction of a hole gives the same canonical form.
    The object with its holes must be a valid polygon (``invalid_hole``).
Mesh
    Coincident vertices merged (before snapping, so that two noisy copies of
    one vertex cannot land in neighbouring cells and open the mesh),
    degenerate and duplicate triangles dropped, unused vertices dropped; the
    mesh must be watertight and bound a volume; winding made consistent and
    outward; coordinates rounded to float32 (an STL file's precision) and then
    to the grid; vertices sorted lexicographically, each triangle rotated to
    start at its smallest index (keeping its winding), triangles sorted.

Grid
    ``quantum = 2 ** (ceil(log2(diag)) - GRID_BITS[kind])`` object units,
    ``diag`` the bounding-box diagonal: 2**-32 to 2**-31 of the size for
    polygons (JSON and GeoJSON carry float64 exactly), 2**-16 to 2**-15 for
    meshes, coarse enough that the same mesh written as STL (float32), OBJ
    (decimal text) or PLY lands on the same grid points (checked on every
    mesh in ``data/3d``). A power of two, so the rounding is exact. Any grid
    has cell boundaries: two files whose round-off of one coordinate straddles
    a boundary get different ids (rare for CAD coordinates, possible for
    scans).

Hash
    ``sha256`` of the prefix ``b"caging-object|<schema>|<solver version>|<kind>|"``,
    the quantum exponent, and the canonical integer grid coordinates
    (``<i8``, little-endian) followed, for meshes, by the faces (``<i8``) and,
    for a polygon with holes, by ``b"holes|"``, their count and each hole's
    vertex count and grid coordinates. A polygon without holes hashes exactly
    as before holes were kept, so its id did not change; one with holes hashes
    more bytes than its outer ring alone and gets an id of its own.
    The id is ``"ob_"`` and the first 40 hex digits.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.validation import explain_validity

from solver import SOLVER_VERSION
from solver.errors import GeometryError

__all__ = [
    "OBJECT_SCHEMA",
    "GRID_BITS",
    "MAX_ABS_COORD",
    "MIN_SIZE",
    "CanonicalObject",
    "quantum_for",
    "canonical_polygon",
    "canonical_mesh",
    "mesh_numbering",
    "object_id",
]

OBJECT_SCHEMA = "1"
"""Bumped whenever the canonical form changes (ids change with it)."""

GRID_BITS = {"polygon": 32, "mesh": 16}
"""The grid has about ``2 ** GRID_BITS[kind]`` steps across the bounding-box diagonal."""

MAX_ABS_COORD = 1e100
"""Larger coordinates are refused (``coordinate_out_of_range``): the solvers square distances."""

MIN_SIZE = 1e-100
"""Smaller objects (bounding-box diagonal) are refused (``object_too_small``)."""


@dataclass
class CanonicalObject:
    """A canonical polygon or mesh and what was done to get there.

    Attributes
    ----------
    kind : {"polygon", "mesh"}
    vertices : (n, 2) or (n, 3) float
        Canonical vertices (exact multiples of ``quantum``).
    faces : (m, 3) int or None
    quantum : float
    changes : list of dict
        Normalisation changes, in order.
    index_map : list of int or None
        Input vertex -> canonical vertex.
    face_map : list of int or None
        Mesh only: input face -> canonical face.
    checks : list of dict
        ``{"name", "passed", "detail"}`` validation checks.
    holes_ignored : int
        Interior rings dropped (none since holes are kept; see :class:`schemas.objects.ObjectReport`).
    face_map : list of int or None
        Mesh only: input face -> canonical face.
    holes : list of (m, 2) float
        Polygon only: the canonical holes, clockwise, in canonical order.
    hole_map : list of int
        Input hole ``k`` -> its canonical index.
    hole_index_maps : list of list of int or None
        For input hole ``k``, input vertex -> vertex of canonical hole ``hole_map[k]``.
    """

    kind: str
    vertices: np.ndarray
    faces: np.ndarray | None
    quantum: float
    changes: list[dict[str, Any]] = field(default_factory=list)
    index_map: list[int | None] = field(default_factory=list)
    checks: list[dict[str, Any]] = field(default_factory=list)
    holes_ignored: int = 0
    face_map: list[int | None] = field(default_factory=list)
    holes: list[np.ndarray] = field(default_factory=list)
    hole_map: list[int] = field(default_factory=list)
    hole_index_maps: list[list[int | None]] = field(default_factory=list)

    @property
    def id(self) -> str:
        return object_id(self)


def _finite(arr: np.ndarray, what: str) -> None:
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        raise GeometryError(
            "non_finite_coordinate", f"{what} {int(bad[0])} has a non-finite coordinate", {"vertex": int(bad[0])}
        )
    huge = np.flatnonzero((np.abs(arr) > MAX_ABS_COORD).any(axis=1))
    if huge.size:
        raise GeometryError(
            "coordinate_out_of_range",
            f"{what} {int(huge[0])} has a coordinate beyond +-{MAX_ABS_COORD:g} (squared distances would overflow)",
            {"vertex": int(huge[0]), "max_abs": MAX_ABS_COORD},
        )


def quantum_for(vertices: np.ndarray, kind: str) -> float:
    """The grid step for vertices ``(n, d)``: a power of two near ``diag / 2**GRID_BITS[kind]``."""
    span = vertices.max(axis=0) - vertices.min(axis=0)
    big = float(np.abs(span).max())
    if big == 0:
        raise GeometryError("zero_area", "all vertices coincide")
    diag = big * float(np.sqrt(((span / big) ** 2).sum()))  # scaled: no overflow or underflow
    if diag < MIN_SIZE:
        raise GeometryError(
            "object_too_small",
            f"the object spans {diag:.3g} units; the smallest allowed is {MIN_SIZE:g}",
            {"size": diag, "min": MIN_SIZE},
        )
    return math.ldexp(1.0, math.ceil(math.log2(diag)) - GRID_BITS[kind])


def _snap(arr: np.ndarray, q: float, float32: bool = False) -> np.ndarray:
    """Round to the grid of step ``q``, optionally after rounding to float32 (STL's precision)."""
    if float32:
        arr = arr.astype(np.float32).astype(np.float64)
    return np.round(arr / q) * q


def _as_points(coords: Any, dim: int) -> np.ndarray:
    try:
        arr = np.asarray(coords, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise GeometryError("bad_coordinates", f"coordinates are not numbers: {exc}") from None
    if arr.ndim != 2 or arr.shape[1] != dim:
        raise GeometryError("bad_coordinates", f"expected (n, {dim}) coordinates, got an array of shape {arr.shape}")
    _finite(arr, "vertex")
    return arr


def canonical_polygon(
    coords: Any, holes: Sequence[Any] = (), changes: list[dict[str, Any]] | None = None
) -> CanonicalObject:
    """Canonicalise a polygon with its holes.

    Parameters
    ----------
    coords : (n, 2) float
        The outer ring, any orientation, closed or not.
    holes : sequence of (m, 2) float
        Interior rings, any orientation, closed or not, in any order.
    changes : list of dict, optional
        Changes made before (e.g. by a file reader), kept first.

    Returns
    -------
    CanonicalObject

    Raises
    ------
    GeometryError
        The outer ring's defects (``too_few_vertices``, ``self_intersection``, ...);
        a hole's own defects with ``hole`` in the location; ``invalid_hole`` when the
        holes cross the outer ring or each other.
    """
    from solver.polygon import normalize_polygon

    arr = _as_points(coords, 2)
    if arr.shape[0] < 3:
        raise GeometryError("too_few_vertices", f"a polygon needs at least 3 vertices, got {arr.shape[0]}")
    q = quantum_for(arr, "polygon")
    snapped = _snap(arr, q)
    poly, report = normalize_polygon(snapped)
    v, order = _smallest_first(poly.vertices)
    new_index = {int(old): new for new, old in enumerate(order)}
    index_map = [None if i is None else new_index[i] for i in report.index_map]
    all_changes = list(changes or []) + list(report.changes)
    if order[0]:
        all_changes.append({"kind": "start_vertex_rotated", "new_start_was": int(order[0])})
    rings = [_canonical_hole(h, k, q, all_changes) for k, h in enumerate(holes)]
    rank = sorted(range(len(rings)), key=lambda k: np.rint(rings[k][0] / q).astype(np.int64).ravel().tolist())
    hole_map = [0] * len(rings)
    for new, k in enumerate(rank):
        hole_map[k] = new
    if hole_map != sorted(hole_map):
        all_changes.append({"kind": "holes_reordered", "hole_map": hole_map})
    checks = [
        {"name": "finite", "passed": True, "detail": None},
        {"name": "simple", "passed": True, "detail": "no self-intersection"},
        {"name": "positive_area", "passed": True, "detail": f"area {poly.shape.area:.6g}"},
    ]
    if rings:
        whole = shapely.Polygon(v, [r[0] for r in rings])
        if not whole.is_valid:
            raise GeometryError(
                "invalid_hole",
                f"the polygon with its holes is not valid: {explain_validity(whole)}",
                {"holes": len(rings)},
            )
        checks.append({"name": "holes_valid", "passed": True, "detail": f"{len(rings)} hole(s), area {whole.area:.6g}"})
    return CanonicalObject(
        "polygon",
        v,
        None,
        q,
        all_changes,
        index_map,
        checks,
        holes=[rings[k][0] for k in rank],
        hole_map=hole_map,
        hole_index_maps=[r[1] for r in rings],
    )


def _smallest_first(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ring ``v`` ``(n, 2)`` rotated to start at its lexicographically smallest vertex, and the old index of each."""
    start = int(np.lexsort((v[:, 1], v[:, 0]))[0])
    order = (np.arange(v.shape[0]) + start) % v.shape[0]
    return v[order], order


def _canonical_hole(
    coords: Any, k: int, q: float, changes: list[dict[str, Any]]
) -> tuple[np.ndarray, list[int | None]]:
    """Hole ``k`` on the grid ``q``: normalised, clockwise, smallest vertex first; and its input -> canonical map.

    Appends the hole's changes to ``changes`` (each with ``hole: k``). Its defects are the
    outer ring's codes, located at the hole.
    """
    from solver.polygon import normalize_polygon

    try:
        arr = _as_points(coords, 2)
        if arr.shape[0] < 3:
            raise GeometryError("too_few_vertices", f"a polygon needs at least 3 vertices, got {arr.shape[0]}")
        ccw, report = normalize_polygon(_snap(arr, q))
    except GeometryError as exc:
        raise GeometryError(exc.code, f"hole {k}: {exc.message}", {"hole": k, **(exc.location or {})}) from None
    m = ccw.n
    v, order = _smallest_first(ccw.vertices[::-1])
    position = {int(old): new for new, old in enumerate(order)}
    index_map = [None if j is None else position[m - 1 - j] for j in report.index_map]
    # normalize_polygon made the ring counter-clockwise; a hole ends clockwise, so a hole
    # given clockwise kept its direction and one given counter-clockwise was reversed.
    reversed_ = not any(c["kind"] == "orientation_reversed" for c in report.changes)
    changes.extend({**c, "hole": k} for c in report.changes if c["kind"] != "orientation_reversed")
    if reversed_:
        changes.append({"kind": "orientation_reversed", "hole": k})
    if order[0]:
        changes.append({"kind": "start_vertex_rotated", "new_start_was": int(order[0]), "hole": k})
    return v, index_map


def canonical_mesh(vertices: Any, faces: Any) -> CanonicalObject:
    """Canonicalise a closed triangle mesh (refusing one that is not a volume).

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int

    Raises
    ------
    GeometryError
        ``bad_faces``, ``bad_face_index``, or the library's mesh defects
        (:func:`solver.spatial.mesh.validate_mesh`: ``not_watertight``,
        ``non_manifold_edge``, ``inconsistent_winding``, ``non_positive_volume``,
        ``cavity``, ``degenerate_face``), with the same locations.
    """
    import trimesh

    from solver.spatial.mesh import validate_mesh
    from solver.tolerance import TOL

    v = _as_points(vertices, 3)
    try:
        f = np.asarray(faces, dtype=np.int64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise GeometryError("bad_faces", f"faces are not integers: {exc}") from None
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] == 0:
        raise GeometryError("bad_faces", f"expected triangles as an (m, 3) array, got shape {f.shape}")
    bad = np.flatnonzero((f < 0).any(axis=1) | (f >= v.shape[0]).any(axis=1))
    if bad.size:
        raise GeometryError(
            "bad_face_index",
            f"face {int(bad[0])} refers to a vertex that does not exist ({v.shape[0]} vertices)",
            {"face": int(bad[0])},
        )
    n_in, m_in = v.shape[0], f.shape[0]
    # Merge before snapping: snapping first could split the two noisy copies
    # of one vertex into neighbouring grid cells and open the mesh.
    mesh = trimesh.Trimesh(v, f, process=False, validate=False)
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    # The library's repairs (solver.spatial.mesh, repair=True), with its tolerance.
    mesh.update_faces(mesh.nondegenerate_faces(height=TOL.length(mesh.scale)))
    mesh.update_faces(mesh.unique_faces())
    mesh.remove_unreferenced_vertices()
    if len(mesh.faces) == 0:
        raise GeometryError("empty_mesh", f"all {m_in} triangles are degenerate or repeated: no surface is left")
    changes: list[dict[str, Any]] = []
    if len(mesh.vertices) != n_in:
        changes.append({"kind": "vertices_merged", "before": n_in, "after": len(mesh.vertices)})
    if len(mesh.faces) != m_in:
        changes.append({"kind": "faces_removed", "before": m_in, "after": len(mesh.faces)})
    winding_was = bool(mesh.is_winding_consistent)
    trimesh.repair.fix_winding(mesh)
    if mesh.is_watertight and mesh.volume < 0:
        mesh.invert()
        changes.append({"kind": "orientation_reversed"})
    if not winding_was:
        changes.append({"kind": "winding_fixed"})
    # The library's own checks, so that a mesh is refused with the same code by the
    # library, the CLI and the API (not_watertight, non_manifold_edge, cavity, ...).
    validate_mesh(mesh)
    q = quantum_for(np.asarray(mesh.vertices), "mesh")
    mesh = trimesh.Trimesh(
        _snap(np.asarray(mesh.vertices), q, float32=True), np.asarray(mesh.faces), process=False, validate=False
    )
    if len(mesh.nondegenerate_faces()) != len(mesh.faces):
        raise GeometryError(
            "mesh_degenerate", f"triangles collapse on the hashing grid (step {q:g}): the mesh has features below it"
        )
    order = np.lexsort(mesh.vertices.T[::-1])
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    cv = np.asarray(mesh.vertices)[order]
    cf = rank[np.asarray(mesh.faces)]
    roll = np.argmin(cf, axis=1)
    idx = (np.arange(3)[None, :] + roll[:, None]) % 3
    cf = np.take_along_axis(cf, idx, axis=1)
    cf = cf[np.lexsort(cf.T[::-1])]
    checks = [
        {"name": "finite", "passed": True, "detail": None},
        {"name": "watertight", "passed": True, "detail": None},
        {"name": "winding_consistent", "passed": True, "detail": None if winding_was else "fixed"},
        {"name": "volume", "passed": True, "detail": f"volume {float(mesh.volume):.6g}"},
    ]
    numbering = mesh_numbering(v, f, cv, cf, q)
    return CanonicalObject(
        "mesh", cv, cf.astype(np.int64), q, changes, numbering.index_map(), checks, face_map=numbering.face_map()
    )


def mesh_numbering(
    vertices: Any, faces: Any, canonical_vertices: np.ndarray, canonical_faces: np.ndarray, quantum: float
) -> Any:
    """The :class:`solver.numbering.MeshNumbering` from an input mesh to its canonical form.

    A vertex moves by at most half a grid step per coordinate, plus float32 rounding
    (``2**-24`` of its magnitude) and trimesh's merging digits (``1e-8``): twice that
    bounds how far a kept vertex lies from its canonical copy.
    """
    from solver.numbering import MeshNumbering

    v = np.asarray(vertices, dtype=np.float64)
    snap = 2.0 * (quantum + float(np.abs(v).max()) * 2.0**-24 + 1e-8)
    return MeshNumbering.by_position(v, faces, canonical_vertices, canonical_faces, snap)


def object_id(obj: CanonicalObject) -> str:
    """The content hash id of a canonical object (see the module docstring)."""
    exponent = round(math.log2(obj.quantum))
    grid = np.rint(obj.vertices / obj.quantum).astype("<i8")
    h = hashlib.sha256()
    h.update(f"caging-object|{OBJECT_SCHEMA}|{SOLVER_VERSION}|{obj.kind}|".encode())
    h.update(np.int64(exponent).astype("<i8").tobytes())
    h.update(np.int64(grid.shape[0]).astype("<i8").tobytes())
    h.update(grid.tobytes())
    if obj.faces is not None:
        h.update(np.asarray(obj.faces, dtype="<i8").tobytes())
    if obj.holes:
        # Only after the outer ring: an object without holes hashes the bytes it always did.
        h.update(b"holes|")
        h.update(np.int64(len(obj.holes)).astype("<i8").tobytes())
        for ring in obj.holes:
            hole_grid = np.rint(np.asarray(ring) / obj.quantum).astype("<i8")
            h.update(np.int64(hole_grid.shape[0]).astype("<i8").tobytes())
            h.update(hole_grid.tobytes())
    return "ob_" + h.hexdigest()[:40]
