"""Project 3D points onto a plane: a given normal, the best-fitting plane, or a stable resting pose.

The projection drops the component along the plane's unit normal ``n``: a point
``p`` maps to ``((p - o) . u, (p - o) . v)`` for an orthonormal frame ``(u, v, n)``
with origin ``o``. Distances within the plane are preserved exactly, so an error
bound on the outline in plane coordinates is one in object units.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import GeometryError

__all__ = ["Frame", "frame_from_normal", "best_fit_frame", "stable_pose_frame", "choose_frame"]


@dataclass(frozen=True)
class Frame:
    """An orthonormal plane frame.

    Attributes
    ----------
    origin : (3,) float
    u, v, normal : (3,) float
        Orthonormal, right-handed (``u x v = normal``).
    method : str
        ``normal``, ``best_fit`` or ``stable_pose``.
    """

    origin: np.ndarray
    u: np.ndarray
    v: np.ndarray
    normal: np.ndarray
    method: str

    def project(self, points: np.ndarray) -> np.ndarray:
        """Plane coordinates ``(n, 2)`` of points ``(n, 3)``."""
        d = np.asarray(points, dtype=np.float64) - self.origin
        return np.column_stack([d @ self.u, d @ self.v])

    def height(self, points: np.ndarray) -> np.ndarray:
        """Signed distance ``(n,)`` of points ``(n, 3)`` along the normal."""
        return (np.asarray(points, dtype=np.float64) - self.origin) @ self.normal

    def lift(self, xy: np.ndarray, h: float = 0.0) -> np.ndarray:
        """Points ``(n, 3)`` of plane coordinates ``(n, 2)`` at height ``h``."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return self.origin + xy[:, :1] * self.u + xy[:, 1:] * self.v + h * self.normal

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready frame."""
        return {
            "origin": self.origin.tolist(),
            "u": self.u.tolist(),
            "v": self.v.tolist(),
            "normal": self.normal.tolist(),
            "method": self.method,
        }


def frame_from_normal(
    normal: Sequence[float], origin: Sequence[float] = (0.0, 0.0, 0.0), method: str = "normal"
) -> Frame:
    """The frame of the plane through ``origin`` with normal ``normal``.

    ``u`` is the world axis least aligned with the normal, made orthogonal to it, so
    that the normal ``(0, 0, 1)`` gives plane coordinates ``(x, y)``.

    Raises
    ------
    GeometryError
        ``bad_plane`` for a zero or non-finite normal or origin.
    """
    try:
        n = np.asarray(normal, dtype=np.float64).reshape(3)
        o = np.asarray(origin, dtype=np.float64).reshape(3)
    except (TypeError, ValueError):
        raise GeometryError("bad_plane", "a plane needs a normal [x, y, z] and an origin [x, y, z]") from None
    length = float(np.linalg.norm(n))
    if not (np.isfinite(n).all() and np.isfinite(o).all()) or length == 0.0 or not np.isfinite(length):
        raise GeometryError("bad_plane", f"the plane normal {n.tolist()} is zero or not finite")
    n = n / length
    axis = np.eye(3)[int(np.argmin(np.abs(n)))] if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = axis - (axis @ n) * n
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    return Frame(o, u, v, n, method)


def best_fit_frame(points: np.ndarray) -> Frame:
    """The least-squares plane of the points (normal: the smallest principal axis).

    Parameters
    ----------
    points : (n, 3) float
    """
    pts = np.asarray(points, dtype=np.float64)
    centre = pts.mean(axis=0)
    _, _, vt = np.linalg.svd(pts - centre, full_matrices=False)
    normal = vt[-1]
    if normal[int(np.argmax(np.abs(normal)))] < 0:  # a reproducible sign
        normal = -normal
    return frame_from_normal(normal, centre, "best_fit")


def stable_pose_frame(points: np.ndarray, pose: int = 0) -> Frame:
    """The table plane of the ``pose``-th most probable resting pose of the points' convex hull.

    trimesh's ``compute_stable_poses`` drops the hull from random orientations
    (a fixed seed, so the answer is reproducible); the normal is the table's, so
    the projection is the view from above the resting object.

    Raises
    ------
    GeometryError
        ``bad_plane`` when the points span no volume or ``pose`` does not exist.
    """
    import trimesh

    pts = np.asarray(points, dtype=np.float64)
    try:
        hull = trimesh.PointCloud(pts).convex_hull
        transforms, probs = trimesh.poses.compute_stable_poses(hull, n_samples=8, threshold=0.0)
    except Exception as exc:  # qhull raises for flat or degenerate clouds
        raise GeometryError("bad_plane", f"no stable pose: the points span no volume ({exc})") from None
    if not 0 <= pose < len(transforms):
        raise GeometryError(
            "bad_plane", f"pose {pose} does not exist ({len(transforms)} stable poses)", {"poses": len(transforms)}
        )
    t = np.asarray(transforms[int(np.argsort(-np.asarray(probs), kind="stable")[pose])])
    # The pose maps the object onto z >= 0; in object coordinates the table's normal is R^T e_z.
    normal = t[:3, :3].T @ np.array([0.0, 0.0, 1.0])
    return frame_from_normal(normal, pts.mean(axis=0), "stable_pose")


def choose_frame(points: np.ndarray, plane: str | Sequence[float] = "best_fit", pose: int = 0) -> Frame:
    """A frame by name: ``"best_fit"``, ``"stable_pose"``, ``"xy"`` or a normal ``[x, y, z]``."""
    if isinstance(plane, str):
        if plane == "best_fit":
            return best_fit_frame(points)
        if plane == "stable_pose":
            return stable_pose_frame(points, pose)
        if plane == "xy":
            return frame_from_normal((0.0, 0.0, 1.0))
        raise GeometryError("bad_plane", f"unknown plane {plane!r}: best_fit, stable_pose, xy or a normal x,y,z")
    return frame_from_normal(plane)
