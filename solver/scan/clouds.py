"""Read point clouds: PLY (trimesh), XYZ/CSV text, NumPy ``.npy``, and inline arrays.

Every reader returns a ``(n, 3)`` float array (a 2D cloud gets ``z = 0``) of finite
points and refuses anything else with a stable code of `solver.errors.CODES`, so a
malformed upload is a clear 4xx / one-line CLI error and never a traceback.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import GeometryError

__all__ = ["CLOUD_FORMATS", "MAX_POINTS", "points_from_array", "read_cloud", "cloud_from_file"]

CLOUD_FORMATS = ("ply", "xyz", "csv", "txt", "npy")
"""Point-cloud formats read by :func:`read_cloud`."""

MAX_POINTS = 5_000_000
"""Largest cloud read (about 120 MB of float64); a bigger one is refused, not swapped."""

MAX_COORD = 1e100
"""Largest coordinate magnitude (squared distances of larger ones overflow), as for polygons."""

_MIN_POINTS = 3


def points_from_array(values: Any, name: str = "the points") -> np.ndarray:
    """Validate an array-like of points.

    Parameters
    ----------
    values : array-like, (n, 2) or (n, 3)
    name : str
        How errors name the data.

    Returns
    -------
    (n, 3) float
        2D points get ``z = 0``.

    Raises
    ------
    GeometryError
        ``bad_coordinates`` (not an (n, 2) or (n, 3) array of numbers),
        ``non_finite_coordinate`` (location: the point index), ``too_few_points``,
        ``vertex_limit`` (more than :data:`MAX_POINTS`), ``coordinate_out_of_range`` (beyond
        :data:`MAX_COORD`).
    """
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise GeometryError("bad_coordinates", f"{name}: not an array of numbers") from None
    if arr.ndim != 2 or arr.shape[1] not in (2, 3):
        raise GeometryError("bad_coordinates", f"{name}: expected (n, 2) or (n, 3) points, got shape {arr.shape}")
    if arr.shape[0] > MAX_POINTS:
        raise GeometryError(
            "vertex_limit", f"{name}: {arr.shape[0]} points, more than {MAX_POINTS}", {"points": int(arr.shape[0])}
        )
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise GeometryError("non_finite_coordinate", f"{name}: point {k} is not finite", {"point": k})
    big = np.abs(arr).max(axis=1) > MAX_COORD if arr.size else np.zeros(0, dtype=bool)
    if big.any():
        k = int(np.flatnonzero(big)[0])
        raise GeometryError("coordinate_out_of_range", f"{name}: point {k} is beyond +-{MAX_COORD:g}", {"point": k})
    if arr.shape[1] == 2:
        arr = np.column_stack([arr, np.zeros(arr.shape[0])])
    if _distinct_below_three(arr):
        raise GeometryError("too_few_points", f"{name}: fewer than {_MIN_POINTS} distinct points")
    return np.ascontiguousarray(arr)


def _distinct_below_three(arr: np.ndarray) -> bool:
    """Whether ``(n, 3)`` points hold fewer than 3 distinct ones (two O(n) passes, no sort)."""
    rest = arr
    for _ in range(2):
        if len(rest) == 0:
            return True
        rest = rest[(rest != rest[0]).any(axis=1)]
    return len(rest) == 0


def _from_ply(data: bytes, name: str) -> np.ndarray:
    import trimesh

    try:
        loaded = trimesh.load(io.BytesIO(data), file_type="ply", process=False)
        vertices = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    except Exception as exc:  # trimesh raises many types for malformed PLY headers and bodies
        raise GeometryError("unreadable_file", f"cannot read {name} as PLY: {exc}") from None
    return points_from_array(vertices, name)


def _from_text(data: bytes, name: str) -> np.ndarray:
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise GeometryError("unreadable_file", f"{name} is not UTF-8 text (byte {exc.start})") from None
    text = text.replace(",", " ").replace(";", " ")
    lines = [ln for ln in (raw.split("#", 1)[0].strip() for raw in text.splitlines()[:2]) if ln]
    header = 0
    if lines:
        try:
            [float(v) for v in lines[0].split()]
        except ValueError:
            header = 1  # a CSV header line
    if len(lines) <= header:
        raise GeometryError("too_few_points", f"{name} holds no points")
    try:
        # numpy's C parser reads the whole text; the per-line pass below only runs to name a bad line.
        arr = np.loadtxt(io.StringIO(text), dtype=np.float64, ndmin=2, skiprows=header, max_rows=MAX_POINTS + 1)
    except ValueError:
        arr = None
    if arr is not None:
        return points_from_array(arr, name)
    for k, raw in enumerate(text.splitlines()[header:]):
        fields = raw.split("#", 1)[0].split()
        if not fields:
            continue
        try:
            [float(v) for v in fields]
        except ValueError:
            raise GeometryError(
                "bad_coordinates", f"{name}: line {k + 1 + header} is not numbers", {"line": k + 1 + header}
            ) from None
        if len(fields) not in (2, 3):
            raise GeometryError(
                "bad_coordinates",
                f"{name}: line {k + 1 + header} has {len(fields)} numbers, not 2 or 3",
                {"line": k + 1 + header},
            )
    raise GeometryError("bad_coordinates", f"{name}: lines with different numbers of values")


def _from_npy(data: bytes, name: str) -> np.ndarray:
    try:
        arr = np.load(io.BytesIO(data), allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:  # pickled object arrays are refused, never loaded
        raise GeometryError("unreadable_file", f"cannot read {name} as .npy: {exc}") from None
    if not isinstance(arr, np.ndarray) or arr.dtype.kind not in "iuf":
        raise GeometryError("bad_coordinates", f"{name}: a .npy of numbers is needed")
    return points_from_array(arr, name)


def read_cloud(data: bytes, fmt: str, name: str = "the data") -> np.ndarray:
    """Points from a file's content.

    Parameters
    ----------
    data : bytes
    fmt : str
        One of :data:`CLOUD_FORMATS` (``xyz``, ``csv`` and ``txt`` are the same reader:
        two or three numbers a line, separated by spaces, commas or semicolons,
        ``#`` comments, one optional header line).
    name : str
        How errors name the file.

    Returns
    -------
    (n, 3) float
    """
    fmt = fmt.lower().lstrip(".")
    if fmt == "ply":
        return _from_ply(data, name)
    if fmt == "npy":
        return _from_npy(data, name)
    if fmt in ("xyz", "csv", "txt"):
        return _from_text(data, name)
    raise GeometryError(
        "unsupported_format",
        f"{name}: {fmt!r} is not a point-cloud format ({', '.join(CLOUD_FORMATS)})",
        {"formats": list(CLOUD_FORMATS)},
    )


def cloud_from_file(path: str | Path) -> np.ndarray:
    """Points from a file named by its extension (see :func:`read_cloud`)."""
    from ..readers2d import file_bytes

    path = Path(path)
    return read_cloud(file_bytes(path), path.suffix or "xyz", path.name)
