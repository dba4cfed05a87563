"""SVG drawings of the fingers-anywhere and disc-finger answers (``placement2d``, ``discs2d``).

Same conventions as :mod:`solver.drawing.plane2d`: the polygon grey, the start
blue, the grasp the squeeze ends at green, y up. Fingers anywhere add the first
contact (orange) and the contact placement the squeeze starts from. Disc fingers
draw each disc at its true radius, and the object grown by the radius, the set the
disc centres may not enter, faintly behind the object.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from typing import Any

import numpy as np

from .plane2d import _COLORS, _document, _grasp_marks, _Panel, _panels

__all__ = ["render_discs2d", "render_placement2d"]


def _fmt(x: float | None) -> str:
    return "none" if x is None else f"{x:.6g}"


def _disc(
    p: _Panel,
    centre: Sequence[float],
    r: float,
    color: str,
    label: str,
    dash: bool = False,
) -> None:
    x, y = p.xy(centre)
    style = ' stroke-dasharray="4,3"' if dash else ""
    p.parts.append(
        f'<g><title>{escape(label)}</title><circle cx="{x:.2f}" cy="{y:.2f}" r="{r * p.k:.2f}" '
        f'fill="{color}" fill-opacity="0.15" stroke="{color}" stroke-width="1.5"{style}/>'
        f'<circle cx="{x:.2f}" cy="{y:.2f}" r="2" fill="{color}"/></g>'
    )


def _grown(p: _Panel, vertices: np.ndarray, r: float) -> None:
    import shapely

    grown = shapely.Polygon(vertices).buffer(r, quad_segs=32)
    rings = [grown.exterior, *grown.interiors]
    d = "".join("M" + "L".join(f"{x:.2f},{y:.2f}" for x, y in (p.xy(c) for c in ring.coords)) + "Z" for ring in rings)
    p.parts.append(
        f'<path d="{d}" fill="#eeeeee" fill-rule="evenodd" stroke="#aaa" stroke-width="0.8" '
        f'stroke-dasharray="3,3"><title>object grown by the disc radius</title></path>'
    )


def render_placement2d(
    vertices: Sequence[Sequence[float]],
    result: dict[str, Any],
    holes: Sequence[Sequence[Sequence[float]]] = (),
    hole: int | None = None,
    stretch: bool = False,
) -> str:
    """SVG of a ``Placement2DResult`` dict over its polygon ``vertices`` ``(n, 2)`` with its ``holes`` (drawn white).

    ``hole``: the hole holding both fingers, outlined (see :meth:`._Panel.polygon`). ``stretch``: the
    answer of :func:`solver.planar.stretch_placement.cage_stretch_placement` (the fingers push apart).
    """
    v = np.asarray(vertices, dtype=float)
    start = result["start"]
    contact, grasp, first = (result.get(k) for k in ("contact", "immobilizing_grasp", "first_contact"))
    marks: list[Sequence[float]] = [start["finger1"], start["finger2"], *_grasp_marks(contact, grasp)]

    def draw(p: _Panel) -> None:
        if contact:
            p.fingers(
                contact["finger1"]["point"],
                contact["finger2"]["point"],
                _COLORS["puncture"],
                f"first contacts, opening {contact['opening']:.6g}",
                dash=True,
            )
        p.fingers(
            start["finger1"],
            start["finger2"],
            _COLORS["start"],
            f"start, opening {result['opening']:.6g}",
            scale=1.4,
        )
        if grasp:
            p.grasp(grasp)
        if first:
            p.cross(
                first["point"],
                _COLORS["puncture"],
                f"finger {first['finger']} touches first",
            )

    panels = _panels(v, marks, draw, holes, hole)
    lines = [
        (
            (
                f"caged: {result.get('caged')}    opening: {result['opening']:.6g}    "
                f"escape opening: {_fmt(result.get('escape_opening'))}"
            ),
            "#000",
        ),
        (
            "blue: start (filled dot = finger 1)    orange dashed: first contacts    orange x: first touch",
            "#333",
        ),
        (f"green: the immobilizing grasp the {'stretch' if stretch else 'squeeze'} ends at", "#333"),
    ]
    return _document(panels, lines)


def render_discs2d(
    vertices: Sequence[Sequence[float]], result: dict[str, Any], holes: Sequence[Sequence[Sequence[float]]] = ()
) -> str:
    """SVG of a ``Discs2DResult`` dict over its polygon ``vertices`` ``(n, 2)`` with its ``holes`` (drawn white)."""
    v = np.asarray(vertices, dtype=float)
    r = float(result["finger_radius"])
    start, grasp, first = (
        result["start"],
        result.get("immobilizing_grasp"),
        result.get("first_contact"),
    )
    marks: list[Sequence[float]] = []
    for c in [start["finger1"], start["finger2"]] + (
        [grasp["finger1"]["centre"], grasp["finger2"]["centre"]] if grasp else []
    ):
        marks += [(c[0] - r, c[1] - r), (c[0] + r, c[1] + r)]

    def draw(p: _Panel) -> None:
        # The grown object goes behind the object already drawn.
        drawn, p.parts = p.parts, []
        _grown(p, v, r)
        p.parts += drawn
        for k in ("finger1", "finger2"):
            _disc(p, start[k], r, _COLORS["start"], f"start disc {k[-1]}")
        if grasp:
            for k in ("finger1", "finger2"):
                _disc(
                    p,
                    grasp[k]["centre"],
                    r,
                    _COLORS["grasp"],
                    f"grasp disc {k[-1]}, centre distance {grasp['opening']:.6g}",
                )
            p.fingers(
                grasp["finger1"]["centre"],
                grasp["finger2"]["centre"],
                _COLORS["grasp"],
                "grasp centres",
                scale=0.5,
            )
        if first:
            for c in first["contacts"]:
                p.cross(c, _COLORS["puncture"], f"disc {first['finger']} touches first")

    panels = _panels(v, marks, draw, holes)
    verdict = {
        True: "caged",
        False: "not caged",
        None: "undecided (opening inside the interval)",
    }[result.get("caged")]
    lines = [
        (
            f"{verdict}    radius {r:.6g}    centre distance {result['opening']:.6g} (gap {result['gap']:.6g})",
            "#000",
        ),
        (
            f"escape opening in [{result['escape_opening']:.9g}, {result['escape_opening_upper']:.9g}] (centre distance)",
            "#000",
        ),
        (
            "blue: start discs    green: the grasp the squeeze ends at    orange x: first touch",
            "#333",
        ),
        (
            "grey dashed: the object grown by the radius (disc centres stay outside it)",
            "#333",
        ),
    ]
    return _document(panels, lines)
