"""SVG of a grasp plan: the outline, the ranked grasps, and the best grasp's capture regions.

Finger 1's capture region is drawn light blue, finger 2's light green (thesis Fig. 2.14);
every planned grasp is a green finger pair, the first-ranked one larger.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .plane2d import _COLORS, _document, _Panel, _panels

__all__ = ["render_plan2d"]

_REGION_COLORS = ("#9ecae1", "#a1d99b")


def _rings(geojson: dict[str, Any]) -> list[np.ndarray]:
    polys = (
        geojson.get("coordinates", [])
        if geojson.get("type") == "MultiPolygon"
        else ([geojson.get("coordinates", [])] if geojson.get("type") == "Polygon" else [])
    )
    if geojson.get("type") == "GeometryCollection":
        return [r for g in geojson.get("geometries", []) for r in _rings(g)]
    return [np.asarray(poly[0], dtype=float) for poly in polys if poly and len(poly[0]) >= 3]


def _region(p: _Panel, ring: np.ndarray, color: str, label: str) -> None:
    pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in (p.xy(v) for v in ring))
    p.parts.append(
        f'<polygon points="{pts}" fill="{color}" fill-opacity="0.7" stroke="{color}"><title>{label}</title></polygon>'
    )


def render_plan2d(
    vertices: Sequence[Sequence[float]], result: dict[str, Any], holes: Sequence[Sequence[Sequence[float]]] = ()
) -> str:
    """SVG of a ``Plan2DResult`` dict over its polygon ``vertices`` ``(n, 2)`` with its ``holes`` (drawn white)."""
    v = np.asarray(vertices, dtype=float)
    grasps = result.get("grasps", [])
    best = grasps[0] if grasps else None
    regions = best["caging_sets"][0]["capture_regions"] if best and best["caging_sets"] else None
    marks: list[Sequence[float]] = []
    if best:
        marks = [best["grasp"]["finger1"]["point"], best["grasp"]["finger2"]["point"]]
        if regions:
            for k in ("finger1", "finger2"):
                for ring in _rings(regions[k]["geojson"]):
                    marks += ring.tolist()

    def draw(p: _Panel) -> None:
        if regions:
            for k, color in zip(("finger1", "finger2"), _REGION_COLORS):
                for ring in _rings(regions[k]["geojson"]):
                    _region(p, ring, color, f"{k} capture region, area {regions[k]['area']:.4g}")
        for e in reversed(grasps):
            g = e["grasp"]
            p.fingers(
                g["finger1"]["point"],
                g["finger2"]["point"],
                _COLORS["grasp"],
                f"rank {e['rank']}: opening window [{e['opening_window'][0]:.6g}, {e['opening_window'][1]:.6g}), "
                f"eps survived {e['eps_survived']:.3g}",
                scale=1.2 if e is best else 0.7,
            )

    panels = _panels(v, marks, draw, holes)
    lines = [(f"{len(grasps)} caging grasps ranked by {result.get('score', 'robustness')}", "#000")]
    if best:
        w = best["opening_window"]
        lines.append((f"rank 1: open within [{w[0]:.6g}, {w[1]:.6g}), survives eps {best['eps_survived']:.3g}", "#333"))
    if regions:
        lines.append(("blue / green: capture regions of finger 1 / finger 2 (opening below the set's limit)", "#333"))
    return _document(panels, lines)
