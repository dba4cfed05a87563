"""SVG drawings of planar answers, for a person to check a result at a glance.

The polygon is filled grey; the start placement is blue, the immobilizing
grasp it closes onto green, each caging set's puncture grasp orange (labelled
with its opening limit), the escape point red. The y axis points up.
"""

from __future__ import annotations

from html import escape
from typing import Any, Iterable, Sequence

import numpy as np

__all__ = ["render_cage2d", "render_grasps2d"]

_COLORS = {"start": "#1f77b4", "grasp": "#2ca02c", "puncture": "#ff7f0e", "escape": "#d62728"}


class _Canvas:
    """Maps object coordinates to a fixed-width SVG with y up."""

    def __init__(self, vertices: np.ndarray, width: float = 640.0, legend_h: float = 70.0):
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-300))
        self.pad = 0.06 * span
        self.lo, self.hi = lo - self.pad, hi + self.pad
        self.k = width / float(self.hi[0] - self.lo[0])
        self.w = width
        self.h = float(self.hi[1] - self.lo[1]) * self.k
        self.legend_h = legend_h
        self.unit = span / 120.0
        self.parts: list[str] = []

    def xy(self, p: Sequence[float]) -> tuple[float, float]:
        return (float(p[0]) - self.lo[0]) * self.k, (self.hi[1] - float(p[1])) * self.k

    def polygon(self, vertices: np.ndarray) -> None:
        pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in (self.xy(v) for v in vertices))
        self.parts.append(f'<polygon points="{pts}" fill="#d9d9d9" stroke="#333" stroke-width="1.2"/>')

    def fingers(self, p1: Sequence[float], p2: Sequence[float], color: str, label: str, dash: bool = False) -> None:
        (x1, y1), (x2, y2) = self.xy(p1), self.xy(p2)
        style = ' stroke-dasharray="5,3"' if dash else ""
        r = max(3.0, self.unit * self.k)
        self.parts.append(
            f'<g><title>{escape(label)}</title><line x1="{x1:.2f}" y1="{y1:.2f}" x2="{x2:.2f}" y2="{y2:.2f}" '
            f'stroke="{color}" stroke-width="1.5"{style}/>'
            f'<circle cx="{x1:.2f}" cy="{y1:.2f}" r="{r:.2f}" fill="{color}"/>'
            f'<circle cx="{x2:.2f}" cy="{y2:.2f}" r="{r:.2f}" fill="none" stroke="{color}" stroke-width="1.5"/></g>'
        )

    def cross(self, p: Sequence[float], color: str, label: str) -> None:
        x, y = self.xy(p)
        r = max(5.0, 2 * self.unit * self.k)
        self.parts.append(
            f'<g><title>{escape(label)}</title><path d="M{x - r:.2f},{y - r:.2f}L{x + r:.2f},{y + r:.2f}'
            f'M{x - r:.2f},{y + r:.2f}L{x + r:.2f},{y - r:.2f}" stroke="{color}" stroke-width="2.5"/></g>'
        )

    def text(self, x: float, y: float, s: str, color: str = "#000") -> None:
        self.parts.append(f'<text x="{x:.1f}" y="{y:.1f}" font-family="sans-serif" font-size="12" fill="{color}">{escape(s)}</text>')

    def svg(self, lines: Iterable[tuple[str, str]]) -> str:
        y = self.h + 18
        for s, color in lines:
            self.text(8, y, s, color)
            y += 16
        total_h = max(self.h + self.legend_h, y)
        return (
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.w:.0f}" height="{total_h:.0f}" '
            f'viewBox="0 0 {self.w:.2f} {total_h:.2f}"><rect width="100%" height="100%" fill="white"/>'
            + "".join(self.parts)
            + "</svg>"
        )


def render_cage2d(vertices: Sequence[Sequence[float]], result: dict[str, Any]) -> str:
    """SVG of a ``Cage2DResult`` dict over its polygon ``vertices`` ``(n, 2)``."""
    v = np.asarray(vertices, dtype=float)
    c = _Canvas(v)
    c.polygon(v)
    lines: list[tuple[str, str]] = []
    for cs in result.get("caging_sets", []):
        p = cs["puncture"]
        c.fingers(p["finger1"]["point"], p["finger2"]["point"], _COLORS["puncture"], f"{cs['kind']} puncture, opening {cs['max_opening']:.6g}", dash=True)
    grasp = result.get("immobilizing_grasp")
    if grasp:
        c.fingers(grasp["finger1"]["point"], grasp["finger2"]["point"], _COLORS["grasp"], f"immobilizing grasp, opening {grasp['opening']:.6g}")
    start = result.get("start")
    if start:
        c.fingers(start["finger1"]["point"], start["finger2"]["point"], _COLORS["start"], "start placement", dash=True)
    esc = result.get("escape_point")
    if esc:
        c.cross(esc["finger1"]["point"], _COLORS["escape"], "escape point")
    sigma = result.get("escape_opening")
    head = f"caged: {result.get('caged')}   escape opening: {'none' if sigma is None else f'{sigma:.6g}'}"
    lines.append((head, "#000"))
    lines.append(("blue: start (filled = finger 1)   green: immobilizing grasp", "#333"))
    sets = ", ".join(f"{cs['kind']} < {cs['max_opening']:.4g}" for cs in result.get("caging_sets", []))
    lines.append((f"orange dashed: punctures ({sets or 'none'})   red x: escape point", "#333"))
    return c.svg(lines)


def render_grasps2d(vertices: Sequence[Sequence[float]], result: dict[str, Any]) -> str:
    """SVG of a ``Grasps2DResult`` dict: every immobilizing grasp with its escape opening."""
    v = np.asarray(vertices, dtype=float)
    c = _Canvas(v)
    c.polygon(v)
    for i, g in enumerate(result.get("grasps", [])):
        esc = g.get("escape_opening")
        c.fingers(g["finger1"]["point"], g["finger2"]["point"], _COLORS["grasp"],
                  f"grasp {i}: opening {g['opening']:.6g}, escape {esc if esc is None else f'{esc:.6g}'}")
    n = len(result.get("grasps", []))
    return c.svg([(f"{n} immobilizing grasps (green; hover for escape openings)", "#000")])
