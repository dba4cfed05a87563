"""A per-user on-disk cache of meshes' tunnel tables, for the command line.

The service keeps each mesh's tunnel table in its cache under
``tunnels3d/<solver version>/<object id>``; the CLI keeps it the same way
under ``$XDG_CACHE_HOME/caging/tunnels3d/<solver version>/<mesh digest>.npz``
(``~/.cache`` when ``XDG_CACHE_HOME`` is unset), so the second ``caging
cage3d`` on a mesh skips the table's pair scan. The digest hashes the
validated mesh the solver works on (vertices as little-endian float64, faces
as int64): the table's node keys number that mesh's features, so any change
to the mesh (or ``--repair``) is another entry. Files are plain ``.npz``
arrays, never unpickled; a file that does not load is a miss and is
rewritten. Writes go to a temporary file and are renamed into place, so
concurrent calls never read half a file.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np
import trimesh

from .. import SOLVER_VERSION
from .contact import ContactSpace3D
from .tunnels import TunnelTable, table_for

__all__ = ["cache_root", "mesh_digest", "table_path", "cached_table"]


def cache_root() -> Path:
    """``$XDG_CACHE_HOME/caging`` (default ``~/.cache/caging``)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "caging"


def mesh_digest(mesh: trimesh.Trimesh) -> str:
    """``"mh_"`` and 40 hex digits of sha256 over the mesh's vertices and faces."""
    h = hashlib.sha256(f"caging-mesh|{SOLVER_VERSION}|".encode())
    v = np.ascontiguousarray(mesh.vertices, dtype="<f8")
    f = np.ascontiguousarray(mesh.faces, dtype="<i8")
    h.update(np.array(v.shape, dtype="<i8").tobytes())
    h.update(v.tobytes())
    h.update(f.tobytes())
    return "mh_" + h.hexdigest()[:40]


def table_path(mesh: trimesh.Trimesh) -> Path:
    """Where the table of ``mesh`` is kept (keyed like the service's ``tunnels3d`` entries)."""
    return cache_root() / "tunnels3d" / SOLVER_VERSION / f"{mesh_digest(mesh)}.npz"


def _load(path: Path) -> TunnelTable | None:
    try:
        with np.load(path, allow_pickle=False) as npz:
            return TunnelTable.from_arrays({k: npz[k] for k in npz.files})
    except (OSError, ValueError, KeyError):
        return None


def _save(path: Path, table: TunnelTable) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".npz")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **table.to_arrays())  # type: ignore[arg-type]  # numpy's stub checks **arrays against allow_pickle too
            os.replace(tmp, path)
        finally:
            Path(tmp).unlink(missing_ok=True)
    except OSError:
        return  # a read-only or full cache costs the next call a rebuild, never this answer


def cached_table(space: ContactSpace3D) -> TunnelTable:
    """The tunnel table of the space's mesh: from the user's cache, or built and stored there.

    The table is also kept on ``space`` (as :func:`solver.spatial.tunnels.table_for` does).
    """
    if space.tunnel_table is not None:
        return space.tunnel_table
    path = table_path(space.mesh)
    table = _load(path) if path.exists() else None
    if table is not None:
        space.tunnel_table = table
        return table
    table = table_for(space)
    _save(path, table)
    return table
