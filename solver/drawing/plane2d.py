"""SVG drawings of planar answers, for a person to check a result at a glance.

The polygon is filled grey; the start placement is blue, the immobilizing
grasp it closes onto green, each caging set's puncture grasp orange (hover
for its opening limit), the escape point red. The y axis points up. When the
grasp is small against the object, a second panel zooms onto it.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from typing import Any

import numpy as np

__all__ = ["render_cage2d", "render_grasps2d"]

_COLORS = {"start": "#1f77b4", "grasp": "#2ca02c", "puncture": "#ff7f0e", "escape": "#d62728", "hole": "#9467bd"}
_WIDTH = 640.0
_ZOOM_BELOW = 0.15
"""Add a zoom panel when the drawn grasps span less than this fraction of the object."""


class _Panel:
    """Maps a window of object coordinates onto a ``_WIDTH``-wide strip with y up."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray, top: float, clip_id: str):
        self.lo, self.hi = lo, hi
        self.k = _WIDTH / float(hi[0] - lo[0])
        self.top = top
        self.h = float(hi[1] - lo[1]) * self.k
        self.r = 4.0
        self.clip_id = clip_id
        self.parts: list[str] = []

    def xy(self, p: Sequence[float]) -> tuple[float, float]:
        return (float(p[0]) - self.lo[0]) * self.k, self.top + (self.hi[1] - float(p[1])) * self.k

    def polygon(self, vertices: np.ndarray, holes: Sequence[np.ndarray] = (), hole: int | None = None) -> None:
        """The object grey, its holes white (even-odd fill); hole ``hole``, where the fingers are, outlined."""
        if not len(holes):
            pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in (self.xy(v) for v in vertices))
            self.parts.append(f'<polygon points="{pts}" fill="#d9d9d9" stroke="#333" stroke-width="1.2"/>')
            return
        d = "".join(self._ring_path(r) for r in [vertices, *holes])
        self.parts.append(f'<path d="{d}" fill="#d9d9d9" fill-rule="evenodd" stroke="#333" stroke-width="1.2"/>')
        if hole is not None and 0 <= hole < len(holes):
            self.parts.append(
                f'<g><title>hole {hole}: the fingers are inside it</title><path d="{self._ring_path(holes[hole])}" '
                f'fill="none" stroke="{_COLORS["hole"]}" stroke-width="2.5" stroke-dasharray="6,3"/></g>'
            )

    def _ring_path(self, ring: np.ndarray) -> str:
        pts = [self.xy(v) for v in np.asarray(ring, dtype=float)]
        return "M" + "L".join(f"{x:.2f},{y:.2f}" for x, y in pts) + "Z"

    def fingers(
        self, p1: Sequence[float], p2: Sequence[float], color: str, label: str, dash: bool = False, scale: float = 1.0
    ) -> None:
        (x1, y1), (x2, y2) = self.xy(p1), self.xy(p2)
        style = ' stroke-dasharray="5,3"' if dash else ""
        r = self.r * scale
        self.parts.append(
            f'<g><title>{escape(label)}</title><line x1="{x1:.2f}" y1="{y1:.2f}" x2="{x2:.2f}" y2="{y2:.2f}" '
            f'stroke="{color}" stroke-width="1.5"{style}/>'
            f'<circle cx="{x1:.2f}" cy="{y1:.2f}" r="{r:.2f}" fill="{color}"/>'
            f'<circle cx="{x2:.2f}" cy="{y2:.2f}" r="{r:.2f}" fill="none" stroke="{color}" stroke-width="1.5"/></g>'
        )

    def puncture(self, g: dict[str, Any], label: str) -> None:
        """A caging set's puncture (a ``Grasp2D`` dict), orange, dashed."""
        self.fingers(g["finger1"]["point"], g["finger2"]["point"], _COLORS["puncture"], label, dash=True)

    def start(self, g: dict[str, Any]) -> None:
        """The start placement (a ``Grasp2D`` dict), blue, larger dots."""
        self.fingers(g["finger1"]["point"], g["finger2"]["point"], _COLORS["start"], "start placement", scale=1.4)

    def grasp(self, g: dict[str, Any]) -> None:
        """The immobilizing grasp a squeeze ends at (a ``Grasp2D`` dict), green."""
        self.fingers(
            g["finger1"]["point"],
            g["finger2"]["point"],
            _COLORS["grasp"],
            f"immobilizing grasp, opening {g['opening']:.6g}",
            scale=0.8,
        )

    def cross(self, p: Sequence[float], color: str, label: str) -> None:
        x, y = self.xy(p)
        r = 6.0
        self.parts.append(
            f'<g><title>{escape(label)}</title><path d="M{x - r:.2f},{y - r:.2f}L{x + r:.2f},{y + r:.2f}'
            f'M{x - r:.2f},{y + r:.2f}L{x + r:.2f},{y - r:.2f}" stroke="{color}" stroke-width="2.5"/></g>'
        )

    def svg(self) -> str:
        return (
            f'<clipPath id="{self.clip_id}"><rect x="0" y="{self.top:.2f}" width="{_WIDTH:.2f}" height="{self.h:.2f}"/></clipPath>'
            f'<g clip-path="url(#{self.clip_id})">' + "".join(self.parts) + "</g>"
            f'<rect x="0.5" y="{self.top + 0.5:.2f}" width="{_WIDTH - 1:.2f}" height="{self.h - 1:.2f}" fill="none" stroke="#bbb"/>'
        )


def _grasp_marks(*grasps: dict[str, Any] | None) -> list[Sequence[float]]:
    """Both finger points of every given ``Grasp2D`` dict (None skipped): what the zoom panel must show."""
    return [g[f]["point"] for g in grasps if g for f in ("finger1", "finger2")]


def _window(points: np.ndarray, pad: float, min_span: float) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) / 2
    half = max(float((hi - lo).max()) / 2 + pad, min_span / 2)
    return centre - half, centre + half


def _document(panels: list[_Panel], lines: list[tuple[str, str]]) -> str:
    y = panels[-1].top + panels[-1].h + 20
    text = []
    for s, color in lines:
        text.append(
            f'<text x="8" y="{y:.1f}" font-family="sans-serif" font-size="12" fill="{color}" xml:space="preserve">{escape(s)}</text>'
        )
        y += 16
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_WIDTH:.0f}" height="{y:.0f}" viewBox="0 0 {_WIDTH:.2f} {y:.2f}">'
        f'<rect width="100%" height="100%" fill="white"/>' + "".join(p.svg() for p in panels) + "".join(text) + "</svg>"
    )


def _panels(
    v: np.ndarray,
    marks: list[Sequence[float]],
    draw: Any,
    holes: Sequence[Sequence[Sequence[float]]] = (),
    hole: int | None = None,
) -> list[_Panel]:
    span = float((v.max(axis=0) - v.min(axis=0)).max())
    lo, hi = v.min(axis=0), v.max(axis=0)
    pad = 0.06 * span
    full = _Panel(np.array([lo[0] - pad, lo[1] - pad]), np.array([hi[0] + pad, hi[1] + pad]), 0.0, "full")
    panels = [full]
    if marks:
        pts = np.asarray(marks, dtype=float)
        extent = float((pts.max(axis=0) - pts.min(axis=0)).max())
        if extent < _ZOOM_BELOW * span:
            zlo, zhi = _window(pts, max(extent, span * 1e-3), span * 0.02)
            panels.append(_Panel(zlo, zhi, full.h + 8, "zoom"))
    rings = [np.asarray(h, dtype=float) for h in holes]
    for p in panels:
        p.polygon(v, rings, hole)
        draw(p)
    return panels


def _hole_lines(holes: Sequence[Any], hole: int | None) -> list[tuple[str, str]]:
    """The legend line about the object's holes (none for an object without holes)."""
    if hole is not None:
        return [(f"purple dashed: hole {hole}, both fingers inside it (escape: they meet in the hole)", "#333")]
    if len(holes):
        return [(f"white: the object's {len(holes)} hole(s); the fingers are outside the object", "#333")]
    return []


def render_cage2d(
    vertices: Sequence[Sequence[float]],
    result: dict[str, Any],
    holes: Sequence[Sequence[Sequence[float]]] = (),
    hole: int | None = None,
) -> str:
    """SVG of a ``Cage2DResult`` dict over its polygon.

    Parameters
    ----------
    vertices : (n, 2) float
        The object's outer ring.
    result : dict
    holes : sequence of (m, 2) float, optional
        The object's holes, drawn white.
    hole : int, optional
        The hole the fingers are inside (outlined), when the answer is about one.
    """
    v = np.asarray(vertices, dtype=float)
    sets = result.get("caging_sets", [])
    grasp, start, esc = result.get("immobilizing_grasp"), result.get("start"), result.get("escape_point")
    marks = _grasp_marks(start, grasp, *(cs["puncture"] for cs in sets))

    def draw(p: _Panel) -> None:
        for cs in sets:
            p.puncture(cs["puncture"], f"{cs['kind']} puncture, opening {cs['max_opening']:.6g}")
        if start:
            p.start(start)
        if grasp:
            p.grasp(grasp)
        if esc:
            p.cross(esc["finger1"]["point"], _COLORS["escape"], "escape point")

    panels = _panels(v, marks, draw, holes, hole)
    sigma = result.get("escape_opening")
    limits = ", ".join(f"{cs['kind']} < {cs['max_opening']:.4g}" for cs in sets) or "none"
    lines = [
        (
            f"caged: {result.get('caged')}    escape opening: {'none' if sigma is None else f'{sigma:.6g}'}    caging sets: {limits}",
            "#000",
        ),
        ("blue: start placement (filled dot = finger 1)    green: immobilizing grasp", "#333"),
        ("orange dashed: puncture grasps (hover for openings)    red x: escape point", "#333"),
    ]
    lines += _hole_lines(holes, hole)
    if len(panels) > 1:
        lines.append(("lower panel: zoom onto the grasp", "#333"))
    return _document(panels, lines)


def render_grasps2d(
    vertices: Sequence[Sequence[float]],
    result: dict[str, Any],
    holes: Sequence[Sequence[Sequence[float]]] = (),
    hole: int | None = None,
) -> str:
    """SVG of a ``Grasps2DResult`` dict: every immobilizing grasp with its escape opening.

    ``vertices`` ``(n, 2)``, ``holes`` and ``hole`` as for :func:`render_cage2d`.
    """
    v = np.asarray(vertices, dtype=float)
    grasps = result.get("grasps", [])

    def draw(p: _Panel) -> None:
        for i, g in enumerate(grasps):
            esc = g.get("escape_opening")
            p.fingers(
                g["finger1"]["point"],
                g["finger2"]["point"],
                _COLORS["grasp"],
                f"grasp {i}: opening {g['opening']:.6g}, escape {'none' if esc is None else f'{esc:.6g}'}",
                scale=0.8,
            )

    panels = _panels(v, [], draw, holes, hole)
    return _document(
        panels,
        [
            (f"{len(grasps)} immobilizing grasps (green; hover for openings and escape openings)", "#000"),
            *_hole_lines(holes, hole),
        ],
    )
