"""Mesh input: load a closed triangle mesh, refuse defects, optionally repair.

A mesh is accepted when it is watertight (every edge has exactly two faces),
its winding is consistent, it has no degenerate faces and it encloses a
positive volume without inner cavities. A refusal is a
:class:`~solver.errors.GeometryError` whose ``code`` names the defect and
whose ``location`` says where it is (an edge, a face, a coordinate), so that
the client can find it. ``repair=True`` applies what trimesh can fix (merge
vertices, drop degenerate and duplicate faces, fix winding and inversion) and
reports each change; it never invents geometry (holes stay refused).

Examples
--------
>>> import trimesh
>>> box = trimesh.creation.box()
>>> mesh, report = load_mesh({"vertices": box.vertices, "faces": box.faces})
>>> len(mesh.faces), report.changes
(12, [])
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import trimesh

from ..errors import GeometryError
from ..tolerance import TOL

__all__ = ["MeshReport", "load_mesh", "validate_mesh"]

_FORMATS = ("stl", "obj", "ply", "off")


@dataclass
class MeshReport:
    """What loading changed and found.

    Attributes
    ----------
    changes : list of dict
        ``{"kind": ..., ...}`` per repair or normalisation step that changed
        the mesh (e.g. ``{"kind": "merged_vertices", "count": 36}``).
    bodies : int
        Connected closed shells.
    source_vertices, source_faces : int
        Counts as read, before any change.
    """

    changes: list[dict[str, Any]] = field(default_factory=list)
    bodies: int = 1
    source_vertices: int = 0
    source_faces: int = 0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "changes": list(self.changes),
            "bodies": self.bodies,
            "source_vertices": self.source_vertices,
            "source_faces": self.source_faces,
        }


def _from_arrays(vertices: Any, faces: Any) -> trimesh.Trimesh:
    try:
        v = np.asarray(vertices, dtype=float)
        f = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise GeometryError("bad_coordinates", f"vertices and faces must be numeric arrays: {exc}") from exc
    if v.ndim != 2 or v.shape[1] != 3:
        raise GeometryError("bad_coordinates", f"vertices must have shape (n, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise GeometryError("bad_faces", f"faces must have shape (m, 3), got {f.shape}")
    if not np.issubdtype(f.dtype, np.integer):
        if not np.all(np.isfinite(f)) or np.any(f != np.round(f)):
            raise GeometryError("bad_faces", "face indices must be integers")
        f = f.astype(np.int64)
    bad = np.argwhere(~np.isfinite(v))
    if len(bad):
        i = int(bad[0, 0])
        raise GeometryError("non_finite_coordinate", f"vertex {i} has a non-finite coordinate", {"vertex": i})
    if len(f) and (f.min() < 0 or f.max() >= len(v)):
        k = int(np.argwhere((f < 0) | (f >= len(v)))[0, 0])
        raise GeometryError(
            "bad_face_index", f"face {k} refers to a vertex that does not exist ({len(v)} vertices)", {"face": k}
        )
    return trimesh.Trimesh(vertices=v, faces=f, process=False)


def _from_file(source: str | os.PathLike, file_type: str | None) -> trimesh.Trimesh:
    path = os.fspath(source)
    ext = (file_type or os.path.splitext(path)[1].lstrip(".")).lower()
    if ext not in _FORMATS:
        raise GeometryError(
            "unsupported_format", f"{path}: unsupported mesh format {ext!r} (use {', '.join(_FORMATS)})"
        )
    if not os.path.exists(path):
        raise GeometryError("file_not_found", f"{path}: no such file")
    try:
        loaded = trimesh.load(path, file_type=ext, process=False, force="mesh")
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise GeometryError("unreadable_file", f"{path}: cannot read as {ext}: {exc}") from exc
    return _as_single(loaded, path)


def _from_bytes(data: bytes, file_type: str) -> trimesh.Trimesh:
    ext = file_type.lower().lstrip(".")
    if ext not in _FORMATS:
        raise GeometryError("unsupported_format", f"unsupported mesh format {ext!r} (use {', '.join(_FORMATS)})")
    try:
        loaded = trimesh.load(io.BytesIO(data), file_type=ext, process=False, force="mesh")
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise GeometryError("unreadable_file", f"cannot read the data as {ext}: {exc}") from exc
    return _as_single(loaded, "<data>")


def _as_single(loaded: Any, where: str) -> trimesh.Trimesh:
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise GeometryError("empty_mesh", f"{where}: no triangles found")
    # trimesh's readers check neither shapes nor indices (a vertex line missing a coordinate
    # gives (n, 2) vertices, a NaN read as a face index -2**31): the array checks decide.
    try:
        return _from_arrays(loaded.vertices, loaded.faces)
    except GeometryError as exc:
        raise GeometryError(exc.code, f"{where}: {exc.message}", exc.location) from None


def _point(mesh: trimesh.Trimesh, i: int) -> list[float]:
    return [float(x) for x in mesh.vertices[i]]


def _merge(mesh: trimesh.Trimesh, report: MeshReport) -> trimesh.Trimesh:
    """Merge coincident vertices (files such as STL store every corner apart)."""
    n = len(mesh.vertices)
    mesh = mesh.copy()
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    mesh.remove_unreferenced_vertices()
    if len(mesh.vertices) != n:
        report.changes.append({"kind": "merged_vertices", "count": n - len(mesh.vertices)})
    return mesh


def _repair(mesh: trimesh.Trimesh, report: MeshReport) -> trimesh.Trimesh:
    m = len(mesh.faces)
    keep = mesh.nondegenerate_faces(height=TOL.length(mesh.scale))
    if not keep.all():
        mesh.update_faces(keep)
        report.changes.append({"kind": "removed_degenerate_faces", "count": int(m - keep.sum())})
    m = len(mesh.faces)
    mesh.update_faces(mesh.unique_faces())
    if len(mesh.faces) != m:
        report.changes.append({"kind": "removed_duplicate_faces", "count": m - len(mesh.faces)})
    mesh.remove_unreferenced_vertices()
    before = mesh.faces.copy()
    trimesh.repair.fix_winding(mesh)
    flipped = int(
        np.any(np.sort(before, axis=1) == np.sort(mesh.faces, axis=1), axis=1).sum()
        - np.all(before == mesh.faces, axis=1).sum()
    )
    if flipped:
        report.changes.append({"kind": "fixed_winding", "faces_flipped": flipped})
    if mesh.is_watertight and mesh.volume < 0:
        mesh.invert()
        report.changes.append({"kind": "inverted", "reason": "the faces pointed inward (negative volume)"})
    return mesh


def validate_mesh(mesh: trimesh.Trimesh, where: str = "mesh") -> int:
    """Raise :class:`GeometryError` naming the first defect; return the body count.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        With coincident vertices already merged.
    where : str
        Prefix of the messages (a file name).

    Returns
    -------
    int
        Number of closed shells.
    """
    faces = mesh.faces
    tri = mesh.triangles
    area2 = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    longest = np.max(np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2), axis=1)
    # Twice the area over the longest side is the smallest height.
    degenerate = area2 <= TOL.length(mesh.scale) * np.maximum(longest, TOL.length(mesh.scale))
    if degenerate.any():
        k = int(np.argmax(degenerate))
        raise GeometryError(
            "degenerate_face",
            f"{where}: face {k} has zero area (its corners are collinear or coincide); "
            f"{int(degenerate.sum())} such face(s); repair=True removes them",
            {"face": k, "point": [float(x) for x in tri[k].mean(axis=0)], "count": int(degenerate.sum())},
        )
    edges = np.sort(mesh.edges, axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    if np.any(counts == 1):
        open_edges = uniq[counts == 1]
        a, b = (int(x) for x in open_edges[0])
        raise GeometryError(
            "not_watertight",
            f"{where}: the surface is not closed: {len(open_edges)} edge(s) belong to only one face, "
            f"e.g. the edge from vertex {a} {_point(mesh, a)} to vertex {b} {_point(mesh, b)}",
            {"edge": [a, b], "point": _point(mesh, a), "open_edges": len(open_edges)},
        )
    if np.any(counts > 2):
        bad = uniq[counts > 2]
        a, b = (int(x) for x in bad[0])
        raise GeometryError(
            "non_manifold_edge",
            f"{where}: {len(bad)} edge(s) are shared by more than two faces, "
            f"e.g. the edge from vertex {a} {_point(mesh, a)} to vertex {b} {_point(mesh, b)}",
            {"edge": [a, b], "point": _point(mesh, a), "count": len(bad)},
        )
    directed = mesh.edges
    _, dcounts = np.unique(directed, axis=0, return_counts=True)
    if np.any(dcounts > 1):
        dup, dc = np.unique(directed, axis=0, return_counts=True)
        a, b = (int(x) for x in dup[dc > 1][0])
        face = int(np.argmax(np.all(directed == [a, b], axis=1)) // 3)
        raise GeometryError(
            "inconsistent_winding",
            f"{where}: neighbouring faces are wound in opposite directions across the edge from vertex "
            f"{a} {_point(mesh, a)} to vertex {b} (face {face}); repair=True fixes the winding",
            {"edge": [a, b], "face": face, "point": _point(mesh, a)},
        )
    labels = trimesh.graph.connected_component_labels(mesh.face_adjacency, node_count=len(faces))
    bodies = int(labels.max()) + 1 if len(labels) else 0
    for body in range(bodies):
        sub = faces[labels == body]
        t = mesh.vertices[sub]
        vol = float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum()) / 6.0
        if vol <= 0:
            k = int(np.flatnonzero(labels == body)[0])
            if bodies == 1 or vol == 0:
                raise GeometryError(
                    "non_positive_volume",
                    f"{where}: the surface encloses volume {vol:.6g} <= 0 (faces point inward); repair=True inverts it",
                    {"face": k, "volume": vol},
                )
            raise GeometryError(
                "cavity",
                f"{where}: shell {body} (face {k}) is an inner cavity or an inverted body (volume {vol:.6g}); "
                "objects with cavities are not supported",
                {"face": k, "volume": vol},
            )
    return bodies


def load_mesh(
    source: str | os.PathLike | Mapping[str, Any] | trimesh.Trimesh | bytes,
    *,
    file_type: str | None = None,
    repair: bool = False,
) -> tuple[trimesh.Trimesh, MeshReport]:
    """Read and validate a closed triangle mesh.

    Parameters
    ----------
    source : path, bytes, mapping or trimesh.Trimesh
        A file (STL, OBJ, PLY, OFF), its bytes (give ``file_type``), a mapping
        ``{"vertices": (n, 3) float, "faces": (m, 3) int}``, or a mesh.
    file_type : str, optional
        Format of bytes, or to override a file's extension.
    repair : bool, optional
        Fix what trimesh can (degenerate and duplicate faces, winding,
        inversion) and report it; coincident vertices are always merged.

    Returns
    -------
    mesh : trimesh.Trimesh
        Validated, vertices merged, outward winding.
    report : MeshReport

    Raises
    ------
    GeometryError
        With a ``code`` naming the defect and a ``location``.
    """
    where = "mesh"
    if isinstance(source, trimesh.Trimesh):
        mesh = _from_arrays(source.vertices, source.faces)
    elif isinstance(source, Mapping):
        if "vertices" not in source or "faces" not in source:
            raise GeometryError("bad_coordinates", "a mesh mapping needs 'vertices' and 'faces'")
        mesh = _from_arrays(source["vertices"], source["faces"])
    elif isinstance(source, (bytes, bytearray)):
        if file_type is None:
            raise GeometryError("unsupported_format", "give file_type with mesh bytes")
        mesh = _from_bytes(bytes(source), file_type)
    else:
        where = os.path.basename(os.fspath(source))
        mesh = _from_file(source, file_type)
    if len(mesh.faces) == 0:
        raise GeometryError("empty_mesh", f"{where}: no triangles found")
    report = MeshReport(source_vertices=len(mesh.vertices), source_faces=len(mesh.faces))
    mesh = _merge(mesh, report)
    if repair:
        mesh = _repair(mesh, report)
    report.bodies = validate_mesh(mesh, where)
    return mesh, report
