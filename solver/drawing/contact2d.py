"""Contact space of a polygon and two fingers: the torus ``(s1, s2)`` (thesis Figs. 2.10, 2.17).

The square ``[0, L) x [0, L)`` (``L`` the perimeter, finger 1 along x, finger
2 along y, both in arc length from vertex 0 counter-clockwise; opposite sides
are the same) carries:

* contours of ``d(s1, s2) = |p(s1) - p(s2)|`` (grey; the escape opening and
  the caging-set limits in colour);
* each caging set shaded by its level, darkest for the initial set. A
  caging set at level ``sigma`` is the connected part of ``{d < sigma}``
  that holds the immobilizing grasp, joined across tunnel edges whose ends
  are both below ``sigma`` (a retraction is a path in free space along
  which the opening never rises). Which rectangles ``R_ab`` the set meets
  is decided exactly (see :func:`caging_set_rectangles`); the shading is
  **sampled**: the grid cells of those rectangles whose centre has
  ``d < sigma``, so a set thinner than a cell shows only by its marker,
  and when the sets are small a second panel zooms onto them;
* the closed list's nodes coloured by role (when the answer has a trace);
* tunnel edges (straight dashed chords from a local minimum to the node its
  retraction reaches: a tunnel is a path in free space, not in contact
  space, so the chord only says which nodes it joins);
* the start, grasp, punctures and escape point;
* axes in arc length with a tick at every vertex.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from skimage.measure import find_contours

from ..polygon import Polygon
from .svg import PALETTE, SvgDoc, fmt, mask_outlines, path_d

__all__ = ["distance_grid", "edge_of", "caging_set_rectangles", "tunnel_chords", "zoom_window", "contact_space_svg"]

TUNNEL_TABLE_MAX_VERTICES = 1000
"""Above this neither the per-object table of tunnel edges nor the distance field
(both O(n^2)) is built for a drawing: no tunnel edges, no shaded caging sets."""

_SET_FILLS = ("#08519c", "#3182bd", "#6baed6", "#9ecae1", "#c6dbef")
"""Caging-set shades from the initial (darkest) to the maximal set."""


def distance_grid(
    poly: Polygon, window: tuple[float, float, float, float], resolution: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``d`` at the cell centres of a ``resolution x resolution`` grid over a window of contact space.

    Parameters
    ----------
    poly : Polygon
    window : (s1_lo, s2_lo, span, span)
        Lower corner and side lengths in arc length (the whole torus: ``(0, 0, L, L)``).
    resolution : int

    Returns
    -------
    s1, s2 : (resolution,) float
        Arc-length parameters of the cell centres.
    d : (resolution, resolution) float
        ``d[i, j] = |p(s1[i]) - p(s2[j])|``.
    """
    a1, a2, w1, w2 = window
    t = (np.arange(resolution) + 0.5) / resolution
    s1, s2 = a1 + t * w1, a2 + t * w2
    p, q = poly.point_at(s1), poly.point_at(s2)
    d = np.hypot(p[:, None, 0] - q[None, :, 0], p[:, None, 1] - q[None, :, 1])
    return s1, s2, d


def edge_of(poly: Polygon, s: ArrayLike) -> np.ndarray:
    """Edge index of each arc-length parameter (taken modulo the perimeter)."""
    t = np.mod(np.asarray(s, dtype=float), poly.perimeter)
    return np.clip(np.searchsorted(poly.arc, t, side="right") - 1, 0, poly.n - 1)


def caging_set_rectangles(
    poly: Polygon,
    field: Any,
    level: float,
    grasp_s: tuple[float, float],
    links: list[tuple[tuple[float, float], tuple[float, float]]],
) -> np.ndarray:
    """The rectangles ``R_ab`` a caging set meets, from the connectivity of ``{d < level}``.

    ``d`` is convex on each rectangle, so ``{d < level}`` meets ``R_ab`` in a
    convex set (or not at all), and two rectangles sharing a side are joined
    inside it exactly when ``d`` is below ``level`` somewhere on that side. A
    tunnel edge joins the rectangles of its two ends. The caging set is the
    component of the rectangle holding the grasp.

    Parameters
    ----------
    poly : Polygon
    field : DistanceField
        :func:`solver.planar.fields.distance_field` of ``poly``.
    level : float
        The set's opening limit (strict: ties at the limit do not join).
    grasp_s : (s1, s2)
    links : list of ((s1, s2), (s1, s2))
        Tunnel edges whose two ends are below ``level``.

    Returns
    -------
    (n, n) bool
        ``[a, b]`` true when the set meets rectangle ``R_ab``; all false when
        the component holds an escape rectangle (it cannot, for a caging set).
    """
    n = poly.n
    below = level - poly.eps
    ids = np.arange(n * n).reshape(n, n)
    rows, cols = [], []
    side1 = field.side1 < below  # vertex k x edge b joins (k - 1, b) and (k, b)
    k, bb = np.nonzero(side1)
    rows.append(ids[(k - 1) % n, bb])
    cols.append(ids[k, bb])
    side2 = field.side2 < below  # edge a x vertex k joins (a, k - 1) and (a, k)
    aa, k = np.nonzero(side2)
    rows.append(ids[aa, (k - 1) % n])
    cols.append(ids[aa, k])
    for (s1a, s2a), (s1b, s2b) in links:
        rows.append(np.array([ids[edge_of(poly, s1a), edge_of(poly, s2a)]]))
        cols.append(np.array([ids[edge_of(poly, s1b), edge_of(poly, s2b)]]))
    r, c = np.concatenate(rows), np.concatenate(cols)
    graph = coo_matrix((np.ones(r.size), (r, c)), shape=(n * n, n * n))
    _, comp = connected_components(graph, directed=False)
    start = ids[edge_of(poly, grasp_s[0]), edge_of(poly, grasp_s[1])]
    inset = (comp == comp[start]).reshape(n, n) & (field.rect < below)
    if np.diagonal(inset).any():
        return np.zeros((n, n), dtype=bool)
    return inset


def tunnel_chords(poly: Polygon) -> list[tuple[tuple[float, float], tuple[float, float], float, float]] | None:
    """Every tunnel edge as ``((s1, s2) of its source, (s1, s2) of its end, d_source, d_end)``.

    None above :data:`TUNNEL_TABLE_MAX_VERTICES` vertices (the table is O(n^2)).
    """
    if poly.n > TUNNEL_TABLE_MAX_VERTICES:
        return None
    from ..planar.contact import ContactSpace
    from ..planar.minima import table_for

    space = ContactSpace(poly)
    table = table_for(space)
    out = []
    for src, dst in zip(table.tunnel_src.tolist(), table.tunnel_dst.tolist()):
        out.append((space.params(src), space.params(dst), space.value(src), space.value(dst)))
    return out


class _Panel:
    """One square plot of a window of contact space (s1 right, s2 up), ``size`` pixels at ``(left, top)``."""

    def __init__(
        self,
        poly: Polygon,
        window: tuple[float, float, float, float],
        left: float,
        top: float,
        size: float,
        resolution: int,
    ):
        self.poly, self.window = poly, window
        self.left, self.top, self.size, self.resolution = left, top, size, resolution
        self.wrap = window[2] >= poly.perimeter
        self.s1, self.s2, self.d = distance_grid(poly, window, resolution)

    def xy(self, s1: float, s2: float) -> tuple[float, float]:
        a1, a2, w1, w2 = self.window
        L = self.poly.perimeter
        u = ((s1 - a1) % L) / w1
        v = ((s2 - a2) % L) / w2
        return self.left + u * self.size, self.top + (1 - v) * self.size

    def inside(self, s1: float, s2: float) -> bool:
        a1, a2, w1, w2 = self.window
        L = self.poly.perimeter
        return self.wrap or (((s1 - a1) % L) <= w1 and ((s2 - a2) % L) <= w2)

    def grid_xy(self, rc: np.ndarray, offset: float) -> np.ndarray:
        """Pixel positions of (row, col) grid positions; ``offset`` cells were padded before row/col 0."""
        k = self.size / self.resolution
        return np.column_stack(
            [self.left + (rc[:, 0] - offset + 0.5) * k, self.top + self.size - (rc[:, 1] - offset + 0.5) * k]
        )

    def contours(self, level: float) -> list[np.ndarray]:
        field = np.pad(self.d, 1, mode="wrap") if self.wrap else np.pad(self.d, 1, mode="edge")
        return [self.grid_xy(c, 1.0) for c in find_contours(field, level)]

    def mask_paths(self, mask: np.ndarray) -> list[np.ndarray]:
        return [self.grid_xy(c, 0.0) for c in mask_outlines(mask)]

    def clip(self, doc: SvgDoc, name: str) -> str:
        doc.add(
            f'<clipPath id="{name}"><rect x="{fmt(self.left)}" y="{fmt(self.top)}" width="{fmt(self.size)}" height="{fmt(self.size)}"/></clipPath>'
        )
        return f'clip-path="url(#{name})"'


def _nice_step(span: float, target: int) -> float:
    raw = span / max(target, 1)
    mag = 10 ** np.floor(np.log10(raw))
    for m in (1, 2, 2.5, 5, 10):
        if m * mag >= raw:
            return float(m * mag)
    return float(10 * mag)


def _axes(doc: SvgDoc, pn: _Panel, title: str) -> None:
    x0, y0, size = pn.left, pn.top, pn.size
    a1, a2, w1, w2 = pn.window
    L = pn.poly.perimeter
    doc.add(f'<rect x="{fmt(x0)}" y="{fmt(y0)}" width="{fmt(size)}" height="{fmt(size)}" fill="none" stroke="#333"/>')
    step = _nice_step(w1, 5)
    ticks = []
    for t in np.arange(np.ceil(a1 / step) * step, a1 + w1 * (1 + 1e-9), step):
        x = x0 + (t - a1) / w1 * size
        ticks.append(f"M{fmt(x)},{fmt(y0 + size)}v6")
        doc.text(x, y0 + size + 18, f"{t % L if pn.wrap and t < L else t:.4g}", size=10, anchor="middle")
    for t in np.arange(np.ceil(a2 / step) * step, a2 + w2 * (1 + 1e-9), step):
        y = y0 + size - (t - a2) / w2 * size
        ticks.append(f"M{fmt(x0)},{fmt(y)}h-6")
        doc.text(x0 - 8, y + 3, f"{t:.4g}", size=10, anchor="end")
    doc.add(f'<path d="{"".join(ticks)}" stroke="#333"/>')
    vt = []
    last_x = last_y = -1e9
    for i, a in enumerate(pn.poly.arc):
        u, v = ((a - a1) % L) / w1, ((a - a2) % L) / w2
        if u <= 1:
            x = x0 + u * size
            vt.append(f"M{fmt(x)},{fmt(y0)}v-4")
            if x - last_x > 14:
                doc.text(x, y0 - 7, str(i), size=8, color="#555", anchor="middle")
                last_x = x
        if v <= 1:
            y = y0 + size - v * size
            vt.append(f"M{fmt(x0 + size)},{fmt(y)}h4")
            if abs(y - last_y) > 10:
                doc.text(x0 + size + 7, y + 3, str(i), size=8, color="#555")
                last_y = y
    doc.add(f'<path d="{"".join(vt)}" stroke="#555"/>')
    doc.text(x0 + size / 2, y0 + size + 34, f"s1: finger 1 ({title}; vertex numbers on top)", size=11, anchor="middle")
    doc.text(x0 - 40, y0 + size / 2, "s2: finger 2 (vertex numbers right)", size=11, anchor="middle", rotate=-90)


def _draw_panel(
    doc: SvgDoc, pn: _Panel, result: dict[str, Any], chords: list | None, field: Any, name: str, max_trace: int
) -> int:
    """Everything of one panel; returns how many caging sets could be shaded."""
    clip = pn.clip(doc, name)
    sets = result.get("caging_sets") or []
    grasp = result.get("immobilizing_grasp")
    d = pn.d
    shaded = 0
    if grasp is not None and field is not None:
        e1, e2 = edge_of(pn.poly, pn.s1), edge_of(pn.poly, pn.s2)
        # Largest (lightest) first, so that the smaller sets stay visible on top.
        for k in range(len(sets) - 1, -1, -1):
            level = float(sets[k]["max_opening"])
            links = [(a, b) for a, b, da, db in chords or [] if da < level and db < level]
            rects = caging_set_rectangles(pn.poly, field, level, (grasp["finger1"]["s"], grasp["finger2"]["s"]), links)
            region = (d < level) & rects[e1[:, None], e2[None, :]]
            if not region.any():
                continue
            shaded += 1
            paths = "".join(path_d(p) for p in pn.mask_paths(region))
            fill = _SET_FILLS[min(k, len(_SET_FILLS) - 1)]
            doc.group(
                f"{sets[k]['kind']} caging set: opening below {level:.6g} (sampled)",
                [f'<path d="{paths}" fill="{fill}" fill-opacity="0.55" fill-rule="evenodd" stroke="none"/>'],
            )
    lo, hi = float(d.min()), float(d.max())
    grey = []
    for level in np.linspace(lo, hi, 12)[1:-1]:
        grey += [path_d(p, closed=False) for p in pn.contours(level)]
    doc.add(f'<path d="{"".join(grey)}" fill="none" stroke="#b0b0b0" stroke-width="0.7" {clip}/>')
    sigma = result.get("escape_opening")
    for cs in sets:
        level = float(cs["max_opening"])
        color = PALETTE["escape"] if sigma is not None and level == sigma else PALETTE["puncture"]
        paths = "".join(path_d(p, closed=False) for p in pn.contours(level))
        doc.group(
            f"d = {level:.6g} ({cs['kind']} limit)",
            [f'<path d="{paths}" fill="none" stroke="{color}" stroke-width="1.2" {clip}/>'],
        )
    if pn.wrap:
        # The diagonal s1 = s2 is the escape set (both fingers at one point).
        doc.add(
            f'<path d="M{fmt(pn.left)},{fmt(pn.top + pn.size)}L{fmt(pn.left + pn.size)},{fmt(pn.top)}" stroke="{PALETTE["escape"]}" stroke-width="1" stroke-dasharray="2,3"/>'
        )
    if chords:
        segs = []
        for a, b, _, _ in chords:
            if pn.inside(*a) or pn.inside(*b):
                (xa, ya), (xb, yb) = pn.xy(*a), pn.xy(*b)
                segs.append(f"M{fmt(xa)},{fmt(ya)}L{fmt(xb)},{fmt(yb)}")
        if segs:
            doc.group(
                f"{len(segs)} tunnel edges",
                [
                    f'<path d="{"".join(segs)}" stroke="{PALETTE["tunnel"]}" stroke-width="0.8" stroke-dasharray="4,2" fill="none" {clip}/>'
                ],
            )
    dots: dict[str, list[str]] = {}
    for e in (result.get("trace") or [])[:max_trace]:
        if pn.inside(e["s1"], e["s2"]):
            x, y = pn.xy(e["s1"], e["s2"])
            dots.setdefault(e["role"], []).append(
                f'<circle cx="{fmt(x)}" cy="{fmt(y)}" r="{1.6 if e["role"] == "explored" else 3.2}"/>'
            )
    for role in ("explored", "start", "immobilizing", "puncture", "escape"):
        if role in dots:
            doc.group(
                f"closed list: {len(dots[role])} {role} node(s)",
                [f'<g fill="{PALETTE[role]}">{"".join(dots[role])}</g>'],
            )

    def marker(g: dict[str, Any], color: str, label: str, r: float) -> None:
        if pn.inside(g["finger1"]["s"], g["finger2"]["s"]):
            x, y = pn.xy(g["finger1"]["s"], g["finger2"]["s"])
            doc.group(
                label,
                [f'<circle cx="{fmt(x)}" cy="{fmt(y)}" r="{r}" fill="none" stroke="{color}" stroke-width="2.2"/>'],
            )

    for k, g in enumerate(result.get("grasps") or []):
        esc = g.get("escape_opening")
        marker(
            g,
            PALETTE["grasp"],
            f"grasp {k}: opening {g['opening']:.6g}, escape {'none' if esc is None else f'{esc:.6g}'}",
            4,
        )
    for cs in sets:
        marker(cs["puncture"], PALETTE["puncture"], f"{cs['kind']} puncture, opening {cs['max_opening']:.6g}", 6)
    if result.get("start"):
        marker(result["start"], PALETTE["start"], "start placement", 8)
    if grasp is not None:
        marker(grasp, PALETTE["grasp"], f"immobilizing grasp, opening {grasp['opening']:.6g}", 6)
    if result.get("escape_point"):
        marker(result["escape_point"], PALETTE["escape"], "escape point", 6)
    return shaded


def zoom_window(poly: Polygon, result: dict[str, Any], below: float = 0.15) -> tuple[float, float, float, float] | None:
    """A square window around the caging sets when they are small against the torus, else None.

    From the largest set's ``extent`` (one interval per finger) grown by its own
    size on every side; None when there is no set, an extent has several
    intervals, or it spans more than ``below`` of the perimeter.
    """
    sets = result.get("caging_sets") or []
    if not sets or not sets[-1].get("extent"):
        return None
    ext = sets[-1]["extent"]
    if len(ext["finger1"]) != 1 or len(ext["finger2"]) != 1:
        return None
    (lo1, hi1), (lo2, hi2) = ext["finger1"][0], ext["finger2"][0]
    L = poly.perimeter
    span = max(hi1 - lo1, hi2 - lo2, L * 1e-4)
    if span > below * L:
        return None
    side = 3 * span
    c1, c2 = (lo1 + hi1) / 2, (lo2 + hi2) / 2
    return (c1 - side / 2, c2 - side / 2, side, side)


def contact_space_svg(poly: Polygon, result: dict[str, Any], resolution: int = 300, max_trace: int = 5000) -> str:
    """SVG of a ``Cage2DResult`` (or ``Grasps2DResult``) dict in contact space.

    Parameters
    ----------
    poly : Polygon
        The normalised polygon the result's arc lengths refer to.
    result : dict
        ``Cage2DResult`` (``solver.planar.cage2d(...).to_dict()`` or a job's
        result); a dict with ``grasps`` marks every listed grasp instead.
    resolution : int
        Grid cells per axis of each panel, for the contours and the sampled caging sets.
    max_trace : int
        Closed-list nodes drawn at most (the first ones, in closing order).

    Returns
    -------
    str
        An SVG document: the whole torus, and a zoom onto the caging sets when
        they are small (less than 15% of the perimeter across).
    """
    L = poly.perimeter
    size, left, top = 460.0, 64.0, 30.0
    chords = tunnel_chords(poly)
    field = None
    if poly.n <= TUNNEL_TABLE_MAX_VERTICES and result.get("caging_sets"):
        from ..planar.fields import distance_field

        field = distance_field(poly)
    zoom = zoom_window(poly, result)
    width = left + size + 40 + ((size + 110) if zoom else 0)
    doc = SvgDoc(width, top + size + 50, "contact space of the polygon and two fingers")
    full = _Panel(poly, (0.0, 0.0, L, L), left, top, size, resolution)
    shaded = _draw_panel(doc, full, result, chords, field, "cs_torus", max_trace)
    _axes(doc, full, "arc length, whole torus")
    if zoom:
        pz = _Panel(poly, zoom, left + size + 110, top, size, resolution)
        shaded = max(shaded, _draw_panel(doc, pz, result, chords, field, "cs_zoom", max_trace))
        _axes(doc, pz, "zoom onto the caging sets")
        (xa, ya), (xb, yb) = full.xy(zoom[0], zoom[1] + zoom[3]), full.xy(zoom[0] + zoom[2], zoom[1])
        doc.add(
            f'<rect x="{fmt(xa)}" y="{fmt(ya)}" width="{fmt(max(xb - xa, 2))}" height="{fmt(max(yb - ya, 2))}" fill="none" stroke="#000" stroke-width="1"><title>zoom window</title></rect>'
        )

    sets = result.get("caging_sets") or []
    sigma = result.get("escape_opening")
    rows = []
    if "grasps" in result:
        rows.append((f"{len(result['grasps'])} immobilizing grasps (green circles; hover for openings)", "#000"))
    else:
        limits = ", ".join(f"{cs['kind']} < {cs['max_opening']:.4g}" for cs in sets) or "none"
        rows.append((f"escape opening {'none' if sigma is None else f'{sigma:.6g}'}; caging sets: {limits}", "#000"))
        rows.append(
            (
                f"shaded: caging sets on a {resolution}x{resolution} grid per panel (sampled), darkest = initial; grey: contours of d",
                "#333",
            )
        )
    rows.append(
        (
            "circles: green grasp, orange punctures, blue start, red escape; dots: closed list; purple dashes: tunnel edges",
            "#333",
        )
    )
    if chords is None:
        rows.append((f"tunnel edges and caging sets not drawn: more than {TUNNEL_TABLE_MAX_VERTICES} vertices", "#a00"))
    if not result.get("trace") and "grasps" not in result:
        rows.append(("no closed list in this answer (a merge-tree lookup); the search method gives one", "#555"))
    if result.get("immobilizing_grasp") is not None and sets and not shaded:
        rows.append(("the caging sets are finer than the grid here: only their markers show", "#a00"))
    y = top + size + 54
    doc.height = y + 16 * len(rows)
    doc.lines(8, y, rows, size=11, step=16)
    return doc.render()
