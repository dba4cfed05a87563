"""Drawing of a robust three-finger answer (thesis chapter 4, Figs. 4.3, 4.14, 4.15).

Left: the convex polygon, its bounding lines ``b_i`` (dashed rays from each
vertex along the exterior-angle bisector), the regions ``R_i`` labelled
beside their edges, and the placement regions of f1 (red), f2 (green) and f3
(blue) for the most robust shape (the centre of ``H``'s inscribed ball), or
for the shape the answer's ``placement`` names. Right: slices of ``H`` at
fixed ``sigma3`` (``sigma1`` across, ``sigma2`` up), re-sampled on a grid
over the answer's bounds and again over ``H``'s bounding box (sampled), with
the most robust shape marked.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..polygon import normalize_polygon
from .svg import PALETTE, SvgDoc, fmt, mask_outlines, path_d

__all__ = ["robust3_svg"]

SLICE_RESOLUTION = 32
"""Samples per axis when H is re-sampled for its slices."""


def _union(result: dict[str, Any]) -> Any:
    from ..robust3.geometry import convex_geometry
    from ..robust3.union import RobustUnion

    poly, _ = normalize_polygon(result["polygon"]["vertices"])
    return RobustUnion.of(convex_geometry(poly), [tuple(t) for t in result["union"]["triads"]])


def _finger_polygons(
    result: dict[str, Any], union: Any, shape: np.ndarray | None
) -> tuple[list[list[np.ndarray]], np.ndarray | None]:
    placement = result.get("placement")
    if placement:
        return [[np.asarray(r, float) for r in f["polygons"]] for f in placement["fingers"]], np.asarray(
            placement["shape"], float
        )
    if shape is None:
        return [[], [], []], None
    from ..robust3.placement import placement_regions

    out = []
    for geom in placement_regions(union, shape, samples=180):
        parts = [p for p in getattr(geom, "geoms", [geom]) if not p.is_empty]
        out.append([np.asarray(p.exterior.coords) for p in parts])
    return out, shape


def _polygon_panel(
    doc: SvgDoc, union: Any, fingers: list[list[np.ndarray]], left: float, top: float, size: float
) -> None:
    geom = union.geom
    v = geom.vertices
    pts = [v] + [r for f in fingers for r in f]
    allp = np.vstack(pts)
    centre = (allp.min(axis=0) + allp.max(axis=0)) / 2
    half = 0.55 * float((allp.max(axis=0) - allp.min(axis=0)).max())
    half = max(half, 1.3 * float(np.linalg.norm(v - v.mean(axis=0), axis=1).max()))
    k = size / (2 * half)

    def xy(p: np.ndarray) -> np.ndarray:
        p = np.atleast_2d(p)
        return np.column_stack(
            [left + size / 2 + (p[:, 0] - centre[0]) * k, top + size / 2 - (p[:, 1] - centre[1]) * k]
        )

    doc.add(
        f'<clipPath id="r3clip"><rect x="{fmt(left)}" y="{fmt(top)}" width="{fmt(size)}" height="{fmt(size)}"/></clipPath>'
    )
    body = [f'<path d="{path_d(xy(v))}" fill="{PALETTE["object"]}" stroke="#333" stroke-width="1.2"/>']
    for i in range(geom.n):
        end = v[i] + 2 * half * geom.ray_dirs[i]
        a, b = xy(v[i])[0], xy(end)[0]
        body.append(
            f'<line x1="{fmt(a[0])}" y1="{fmt(a[1])}" x2="{fmt(b[0])}" y2="{fmt(b[1])}" stroke="#888" stroke-dasharray="5,3"><title>bounding line b{i}</title></line>'
        )
    doc.add(f'<g clip-path="url(#r3clip)">{"".join(body)}</g>')
    for rings, name in zip(fingers, ("f1", "f2", "f3"), strict=True):
        d = "".join(path_d(xy(r)) for r in rings)
        if d:
            doc.group(
                f"placements of {name}",
                [
                    f'<path d="{d}" fill="{PALETTE[name]}" fill-opacity="0.55" stroke="{PALETTE[name]}" stroke-width="0.6" fill-rule="nonzero" clip-path="url(#r3clip)"/>'
                ],
            )
    diam = float(geom.polygon.scale)
    for i in range(geom.n):
        mid = 0.5 * (v[i] + v[(i + 1) % geom.n]) + 0.08 * diam * geom.normals[i]
        p = xy(mid)[0]
        doc.text(p[0], p[1] + 4, f"R{i}", size=10, color="#444", anchor="middle")
    for i in range(geom.n):
        p = xy(v[i])[0]
        doc.text(p[0] + 4, p[1] - 4, str(i), size=9, color="#777")
    doc.add(
        f'<rect x="{fmt(left + 0.5)}" y="{fmt(top + 0.5)}" width="{fmt(size - 1)}" height="{fmt(size - 1)}" fill="none" stroke="#bbb"/>'
    )


def _slices(
    doc: SvgDoc, union: Any, h: dict[str, Any], centre: np.ndarray | None, left: float, top: float, size: float
) -> str:
    from ..robust3.shape_space import sample_h

    grid = sample_h(union, SLICE_RESOLUTION, np.asarray(h["bounds"], float))
    if not grid.inside.any():
        doc.text(left + 8, top + 20, "H is empty on this grid", size=12, color="#a00")
        return "H empty"
    # Sample again over H's own bounding box (one step of margin) so that the slices show it large.
    idx = np.argwhere(grid.inside)
    lo_i, hi_i = np.maximum(idx.min(axis=0) - 1, 0), np.minimum(idx.max(axis=0) + 1, SLICE_RESOLUTION - 1)
    tight = np.array([[grid.axes[k, lo_i[k]], grid.axes[k, hi_i[k]]] for k in range(3)])
    grid = sample_h(union, SLICE_RESOLUTION, tight)
    inside = grid.inside
    z_idx = np.nonzero(inside.any(axis=(0, 1)))[0]
    picks = {int(z_idx[round(q * (len(z_idx) - 1))]) for q in (0.1, 0.5, 0.9)}
    if centre is not None:
        picks.add(int(np.argmin(np.abs(grid.axes[2] - centre[2]))))
    picks_sorted = sorted(picks)[:4]
    cols = 2
    cell = (size - 10) / cols
    ax0, ax1 = grid.axes[0], grid.axes[1]
    g = len(ax0)
    for n, iz in enumerate(picks_sorted):
        x0 = left + (n % cols) * (cell + 10)
        y0 = top + (n // cols) * (cell + 24)
        inner = cell - 34
        px0, py0 = x0 + 30, y0 + 4

        def to_xy(rc: np.ndarray, px0: float = px0, py0: float = py0, inner: float = inner) -> np.ndarray:
            return np.column_stack([px0 + (rc[:, 0] + 0.5) / g * inner, py0 + inner - (rc[:, 1] + 0.5) / g * inner])

        d = "".join(path_d(to_xy(o)) for o in mask_outlines(inside[:, :, iz]))
        doc.add(
            f'<rect x="{fmt(px0)}" y="{fmt(py0)}" width="{fmt(inner)}" height="{fmt(inner)}" fill="#fafafa" stroke="#999"/>'
        )
        doc.group(
            f"H at sigma3 = {grid.axes[2, iz]:.4g} (sampled)",
            [
                f'<path d="{d}" fill="#ff7f0e" fill-opacity="0.7" fill-rule="evenodd" stroke="#b35806" stroke-width="0.6"/>'
            ],
        )
        if centre is not None and iz == int(np.argmin(np.abs(grid.axes[2] - centre[2]))):
            cx = px0 + (centre[0] - ax0[0]) / (ax0[-1] - ax0[0] + ax0[1] - ax0[0]) * inner + 0.5 / g * inner
            cy = py0 + inner - ((centre[1] - ax1[0]) / (ax1[-1] - ax1[0] + ax1[1] - ax1[0]) * inner + 0.5 / g * inner)
            doc.group("most robust shape (ball centre)", [f'<circle cx="{fmt(cx)}" cy="{fmt(cy)}" r="4" fill="#000"/>'])
        doc.text(
            px0 + inner / 2,
            py0 + inner + 13,
            f"sigma3 = {grid.axes[2, iz]:.3g}; sigma1 {ax0[0]:.3g}..{ax0[-1]:.3g} across",
            size=9,
            anchor="middle",
        )
        doc.text(px0 - 6, py0 + inner / 2, f"sigma2 {ax1[0]:.3g}..{ax1[-1]:.3g}", size=9, anchor="middle", rotate=-90)
    return f"{len(picks_sorted)} slices of H at fixed sigma3, re-sampled on {SLICE_RESOLUTION}^3 over H's bounding box"


def robust3_svg(result: dict[str, Any], size: float = 440.0) -> str:
    """SVG of a ``Robust3Result`` dict: the polygon panel and slices of ``H``.

    Parameters
    ----------
    result : dict
        ``service.kinds_robust3.solve_json(...)`` output (or ``solver.robust3.api.solve``).
    size : float
        Pixel size of each of the two square panels.
    """
    union = _union(result)
    h = result.get("h")
    centre = None
    if h and h["ball"]["centre"] is not None:
        centre = np.asarray(h["ball"]["centre"], float)
    fingers, shape = _finger_polygons(result, union, centre)
    doc = SvgDoc(2 * size + 20, size + 84, "robust three-finger cage: regions, placements and slices of H")
    _polygon_panel(doc, union, fingers, 0, 0, size)
    rows = []
    triads = ", ".join("(" + ",".join(str(i) for i in t) + ")" for t in result["union"]["triads"])
    rows.append((f"union of triads {triads}", "#000"))
    if shape is not None:
        rows.append(
            (
                f"placements of f1 (red), f2 (green), f3 (blue) for shape ({shape[0]:.4g}, {shape[1]:.4g}, {shape[2]:.4g})",
                "#333",
            )
        )
    if h:
        note = _slices(doc, union, h, centre, size + 20, 0, size)
        rows.append(
            (
                f"right: {note}; H volume {h['volume']:.4g}, ball radius {h['ball']['radius']:.4g} (dot: ball centre)",
                "#333",
            )
        )
    else:
        doc.text(size + 28, 24, "no H in this answer (grid: null)", size=12, color="#a00")
    doc.lines(8, size + 22, rows, size=11)
    return doc.render()
