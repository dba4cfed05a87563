"""Drawings of a two-finger cage of a mesh: binary glTF (for 3D viewers) and an SVG projection.

Markers, by role (the colours of :data:`.svg.PALETTE`): the immobilizing
grasp's fingers green, joined by a bar (finger 1 a sphere, finger 2 a
smaller sphere), each caging set's puncture grasp orange, the start
placement blue, the escape point red. Their sizes follow the mesh's
diagonal.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import trimesh
from trimesh.visual.material import PBRMaterial

from .svg import PALETTE, SvgDoc, fmt

__all__ = ["markers", "cage3d_glb", "cage3d_svg"]


def _rgba(hex_color: str, alpha: float = 1.0) -> list[float]:
    h = hex_color.lstrip("#")
    return [int(h[k : k + 2], 16) / 255.0 for k in (0, 2, 4)] + [alpha]


def markers(result: dict[str, Any]) -> Iterator[tuple[str, str, np.ndarray, np.ndarray | None, float]]:
    """Every marker of a ``Cage3DResult`` dict.

    Yields
    ------
    name : str
        Node name in the glTF scene (``grasp``, ``start``, ``puncture_0``, ``escape``).
    role : str
        Key of :data:`.svg.PALETTE`.
    p1 : (3,) float
        Finger 1 (or the escape point).
    p2 : (3,) float or None
        Finger 2 (None for the escape point).
    relative_size : float
        Marker size relative to the grasp's.
    """
    grasp = result.get("immobilizing_grasp")
    start = result.get("start")
    if start is not None:
        yield (
            "start",
            "start",
            np.asarray(start["finger1"]["point"], float),
            np.asarray(start["finger2"]["point"], float),
            1.3,
        )
    for k, cs in enumerate(result.get("caging_sets") or []):
        pu = cs["puncture"]
        yield (
            f"puncture_{k}",
            "puncture",
            np.asarray(pu["finger1"]["point"], float),
            np.asarray(pu["finger2"]["point"], float),
            0.9,
        )
    if grasp is not None:
        yield (
            "grasp",
            "grasp",
            np.asarray(grasp["finger1"]["point"], float),
            np.asarray(grasp["finger2"]["point"], float),
            1.0,
        )
    esc = result.get("escape_point")
    if esc is not None:
        yield "escape", "escape", np.asarray(esc["finger1"]["point"], float), None, 1.2


def _material(mesh: trimesh.Trimesh, color: str, alpha: float = 1.0) -> trimesh.Trimesh:
    mat = PBRMaterial(
        baseColorFactor=_rgba(color, alpha),
        metallicFactor=0.0,
        roughnessFactor=0.8,
        alphaMode="BLEND" if alpha < 1 else "OPAQUE",
        doubleSided=True,
    )
    mesh.visual = trimesh.visual.TextureVisuals(material=mat)
    return mesh


def cage3d_glb(mesh: trimesh.Trimesh, result: dict[str, Any]) -> bytes:
    """Binary glTF of the mesh and the answer's markers.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The object (the validated mesh the result refers to).
    result : dict
        ``Cage3DResult``.

    Returns
    -------
    bytes
        A ``.glb`` file; scene nodes are named ``object``, ``<marker>_finger1``,
        ``<marker>_finger2``, ``<marker>_bar`` (see :func:`markers`).
    """
    scale = float(np.linalg.norm(mesh.extents))
    radius = 0.015 * scale
    scene = trimesh.Scene()
    body = trimesh.Trimesh(np.asarray(mesh.vertices, float), np.asarray(mesh.faces), process=False)
    scene.add_geometry(_material(body, "#b8b8b8"), node_name="object", geom_name="object")
    for name, role, p1, p2, size in markers(result):
        r = radius * size
        color = PALETTE[role]
        ball = trimesh.creation.icosphere(subdivisions=2, radius=r)
        ball.apply_translation(p1)
        scene.add_geometry(_material(ball, color), node_name=f"{name}_finger1", geom_name=f"{name}_finger1")
        if p2 is None:
            continue
        ball2 = trimesh.creation.icosphere(subdivisions=2, radius=0.7 * r)
        ball2.apply_translation(p2)
        scene.add_geometry(_material(ball2, color), node_name=f"{name}_finger2", geom_name=f"{name}_finger2")
        if np.linalg.norm(p2 - p1) > 1e-6 * scale:
            bar = trimesh.creation.cylinder(radius=0.25 * r, segment=np.stack([p1, p2]), sections=12)
            scene.add_geometry(_material(bar, color, 0.8), node_name=f"{name}_bar", geom_name=f"{name}_bar")
    return scene.export(file_type="glb")


def _view(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Rows: screen x (right), screen y (up), toward the viewer."""
    a, e = math.radians(azimuth_deg), math.radians(elevation_deg)
    toward = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
    right = np.array([-math.sin(a), math.cos(a), 0.0])
    up = np.cross(toward, right)
    return np.stack([right, up, toward])


def _panel(
    doc: SvgDoc,
    mesh: trimesh.Trimesh,
    result: dict[str, Any],
    rot: np.ndarray,
    left: float,
    top: float,
    size: float,
    label: str,
) -> None:
    v = np.asarray(mesh.vertices, float) @ rot.T
    lo, hi = v[:, :2].min(axis=0), v[:, :2].max(axis=0)
    k = 0.9 * size / max(float((hi - lo).max()), 1e-300)
    centre = (lo + hi) / 2

    def xy(p: np.ndarray) -> np.ndarray:
        q = (np.atleast_2d(p) @ rot.T)[:, :2]
        return np.column_stack(
            [left + size / 2 + (q[:, 0] - centre[0]) * k, top + size / 2 - (q[:, 1] - centre[1]) * k]
        )

    faces = np.asarray(mesh.faces)
    tri = v[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    facing = normal[:, 2] > 0  # a closed surface: the faces turned away are hidden
    length = np.linalg.norm(normal, axis=1)
    light = np.array([0.35, 0.45, 0.82])
    shade = np.where(length > 0, (normal @ light) / np.maximum(length, 1e-300), 0.0)
    order = np.argsort(tri[:, :, 2].mean(axis=1))
    pix = xy(np.asarray(mesh.vertices, float))
    parts = []
    for f in order[facing[order]]:
        g = int(110 + 120 * max(float(shade[f]), 0.0))
        a, b, c = pix[faces[f]]
        parts.append(
            f'<path d="M{a[0]:.1f},{a[1]:.1f}L{b[0]:.1f},{b[1]:.1f}L{c[0]:.1f},{c[1]:.1f}Z" fill="rgb({g},{g},{g})" stroke="rgb({g},{g},{g})" stroke-width="0.3"/>'
        )
    doc.add("".join(parts))
    for name, role, p1, p2, size_k in markers(result):
        color = PALETTE[role]
        a = xy(p1)[0]
        el = [
            f'<circle cx="{fmt(a[0])}" cy="{fmt(a[1])}" r="{4.5 * size_k:.1f}" fill="{color}" stroke="white" stroke-width="1"/>'
        ]
        if p2 is not None:
            b = xy(p2)[0]
            el.insert(
                0,
                f'<line x1="{fmt(a[0])}" y1="{fmt(a[1])}" x2="{fmt(b[0])}" y2="{fmt(b[1])}" stroke="{color}" stroke-width="2"/>',
            )
            el.append(
                f'<circle cx="{fmt(b[0])}" cy="{fmt(b[1])}" r="{3.2 * size_k:.1f}" fill="white" stroke="{color}" stroke-width="2"/>'
            )
        doc.group(name.replace("_", " "), el)
    doc.add(
        f'<rect x="{fmt(left + 0.5)}" y="{fmt(top + 0.5)}" width="{fmt(size - 1)}" height="{fmt(size - 1)}" fill="none" stroke="#bbb"/>'
    )
    doc.text(left + 6, top + 14, label, size=11, color="#555")


def cage3d_svg(mesh: trimesh.Trimesh, result: dict[str, Any], size: float = 400.0) -> str:
    """SVG of the mesh seen from two opposite sides, with the answer's markers drawn on top.

    Parameters
    ----------
    mesh : trimesh.Trimesh
    result : dict
        ``Cage3DResult``.
    size : float
        Pixel size of each (square) view.
    """
    doc = SvgDoc(2 * size + 10, size + 70, "two-finger cage of a mesh, two views")
    _panel(doc, mesh, result, _view(-60, 25), 0, 0, size, "view from azimuth -60, elevation 25 degrees")
    _panel(doc, mesh, result, _view(120, -25), size + 10, 0, size, "opposite side (azimuth 120, elevation -25)")
    sigma = result.get("escape_opening")
    grasp = result.get("immobilizing_grasp")
    limits = ", ".join(f"{cs['kind']} < {cs['max_opening']:.4g}" for cs in result.get("caging_sets") or []) or "none"
    opening = "none" if grasp is None else f"{grasp['opening']:.6g}"
    escape = "none" if sigma is None else f"{sigma:.6g}"
    doc.lines(
        8,
        size + 20,
        [
            (
                f"caged: {result.get('caged')}   grasp opening {opening}   escape opening {escape}   caging sets: {limits}",
                "#000",
            ),
            (
                "green: immobilizing grasp (filled = finger 1)   orange: punctures   blue: start   red: escape point",
                "#333",
            ),
            ("markers are drawn over the surface even where it hides them", "#333"),
        ],
        size=11,
    )
    return doc.render()
