"""SVG drawing of a stretching answer (``Stretch2DResult``): the grasp and its caging sets.

As the squeezing drawing (:mod:`.plane2d`): the polygon grey, the start blue, the stretching
grasp green, each caging set's puncture orange dashed. The boundary stretches each finger may
occupy in the initial caging set (its ``extent``, intervals of s) are drawn thick along the
outline: finger 1 purple, finger 2 teal. The maximal set's stretches are drawn thin beneath.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .plane2d import _COLORS, _document, _grasp_marks, _Panel, _panels

__all__ = ["render_stretch2d", "boundary_polyline"]

_FINGER_COLORS = ("#9467bd", "#17becf")


def boundary_polyline(vertices: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Points ``(k, 2)`` of the boundary between arc lengths ``lo <= hi`` (within one turn).

    Parameters
    ----------
    vertices : (n, 2) float
        The normalised polygon (counter-clockwise, arc length from vertex 0).
    """
    nxt = np.roll(vertices, -1, axis=0)
    lengths = np.hypot(*(nxt - vertices).T)
    arc = np.concatenate([[0.0], np.cumsum(lengths)])

    def at(s: float) -> np.ndarray:
        i = int(np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(vertices) - 1))
        t = 0.0 if lengths[i] == 0 else (s - arc[i]) / lengths[i]
        return vertices[i] + t * (nxt[i] - vertices[i])

    inner = [vertices[i] for i in range(len(vertices)) if lo < arc[i] < hi]
    return np.array([at(lo), *inner, at(hi)])


def _stretches(p: _Panel, vertices: np.ndarray, extent: dict[str, Any] | None, width: float) -> None:
    if not extent:
        return
    for name, color in zip(("finger1", "finger2"), _FINGER_COLORS):
        for lo, hi in extent.get(name) or []:
            pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in (p.xy(q) for q in boundary_polyline(vertices, lo, hi)))
            p.parts.append(
                f'<polyline points="{pts}" fill="none" stroke="{color}" stroke-width="{width:.1f}" '
                f'stroke-opacity="0.8" stroke-linecap="round"/>'
            )


def render_stretch2d(vertices: Sequence[Sequence[float]], result: dict[str, Any]) -> str:
    """SVG of a ``Stretch2DResult`` dict over its normalised polygon ``vertices`` ``(n, 2)``."""
    v = np.asarray(vertices, dtype=float)
    sets = result.get("caging_sets") or []
    grasp, start = result.get("immobilizing_grasp"), result.get("start")
    marks = _grasp_marks(start, grasp, *(cs["puncture"] for cs in sets))

    def draw(p: _Panel) -> None:
        if sets:
            _stretches(p, v, sets[-1].get("extent"), 2.5)
            _stretches(p, v, sets[0].get("extent"), 6.0)
        for cs in sets:
            p.puncture(cs["puncture"], f"{cs['kind']} puncture, opening {cs['min_opening']:.6g}")
        if start:
            p.start(start)
        if grasp:
            p.fingers(
                grasp["finger1"]["point"],
                grasp["finger2"]["point"],
                _COLORS["grasp"],
                f"stretching grasp, opening {grasp['opening']:.6g}",
                scale=0.8,
            )

    panels = _panels(v, marks, draw)
    sigma = result.get("escape_opening")
    limits = ", ".join(f"{cs['kind']} > {cs['min_opening']:.4g}" for cs in sets) or "none"
    lines = [
        (
            f"stretching, caged: {result.get('caged')}    escape opening: "
            f"{'none' if sigma is None else f'{sigma:.6g}'}    caging sets: {limits}",
            "#000",
        ),
        ("blue: start placement (filled dot = finger 1)    green: stretching grasp", "#333"),
        ("orange dashed: puncture grasps (hover for openings)", "#333"),
        ("thick purple / teal: where finger 1 / finger 2 may be in the initial caging set (thin: maximal)", "#333"),
    ]
    if len(panels) > 1:
        lines.append(("lower panel: zoom onto the grasp", "#333"))
    return _document(panels, lines)
