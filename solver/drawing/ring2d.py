"""SVG of a grasp with finger 1 in a hole and finger 2 outside (``cage2d --ring``).

The object is grey with its hole white; the start placement is blue, the immobilizing
grasp green, each caging set's puncture orange (hover for its opening limit), and the
grasp where the object can first turn round and round red, dashed. The filled dot is
finger 1 (in the hole).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .plane2d import _COLORS, _document, _grasp_marks, _Panel, _panels

__all__ = ["render_ring"]


def render_ring(outer: Sequence[Sequence[float]], hole: Sequence[Sequence[float]], result: dict[str, Any]) -> str:
    """SVG of a ``cage2d --ring`` result over the outer ring ``(n, 2)`` and the hole ``(m, 2)``."""
    v = np.asarray(outer, dtype=float)
    hv = np.asarray(hole, dtype=float)
    sets = result.get("caging_sets", [])
    grasp, start, rot = result.get("immobilizing_grasp"), result.get("start"), result.get("rotation_grasp")
    marks = _grasp_marks(start, grasp, rot, *(cs["puncture"] for cs in sets))

    def draw(p: _Panel) -> None:
        pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in (p.xy(q) for q in hv))
        p.parts.append(f'<polygon points="{pts}" fill="white" stroke="#333" stroke-width="1.2"/>')
        for cs in sets[:-1] if rot else sets:
            p.puncture(cs["puncture"], f"{cs['kind']} caging set: opening below {cs['max_opening']:.6g}")
        if rot:
            p.fingers(
                rot["finger1"]["point"],
                rot["finger2"]["point"],
                _COLORS["escape"],
                f"the object turns round from opening {result['rotation_opening']:.6g}",
                dash=True,
            )
        if start:
            p.start(start)
        if grasp:
            p.grasp(grasp)

    panels = _panels(v, marks, draw)
    sigma = result.get("rotation_opening")
    limits = ", ".join(f"{cs['kind']} < {cs['max_opening']:.4g}" for cs in sets) or "none"
    lines = [
        (
            f"caged: {result.get('caged')}    rotation opening: {'none' if sigma is None else f'{sigma:.6g}'}    "
            f"caging sets: {limits}",
            "#000",
        ),
        ("blue: start placement (filled dot = finger 1, in the hole)    green: immobilizing grasp", "#333"),
        ("orange dashed: punctures (hover for openings)    red dashed: where the object first turns round", "#333"),
    ]
    if len(panels) > 1:
        lines.append(("lower panel: zoom onto the grasp", "#333"))
    return _document(panels, lines)
