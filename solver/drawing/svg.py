"""A minimal SVG writer shared by the drawings (numbers rounded, text escaped)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from html import escape

import numpy as np

__all__ = ["SvgDoc", "fmt", "path_d", "mask_outlines", "side_by_side", "PALETTE"]

PALETTE = {
    "start": "#1f77b4",
    "grasp": "#2ca02c",
    "immobilizing": "#2ca02c",
    "puncture": "#ff7f0e",
    "escape": "#d62728",
    "explored": "#9e9e9e",
    "tunnel": "#9467bd",
    "object": "#d9d9d9",
    "f1": "#d62728",
    "f2": "#2ca02c",
    "f3": "#1f77b4",
}
"""Colours by role, the same in every drawing and in the viewer."""


def fmt(x: float) -> str:
    """A coordinate with two decimals (SVG user units are pixels)."""
    return f"{float(x):.2f}"


def path_d(points: np.ndarray, closed: bool = True) -> str:
    """SVG path data of a poly-line.

    Parameters
    ----------
    points : (m, 2) float
        Pixel coordinates.
    closed : bool
        Close the path (``Z``).
    """
    pts = np.asarray(points, dtype=float)
    if len(pts) == 0:
        return ""
    body = "L".join(f"{x:.2f},{y:.2f}" for x, y in pts)
    return f"M{body}{'Z' if closed else ''}"


class SvgDoc:
    """An SVG document assembled from element strings.

    Parameters
    ----------
    width, height : float
        Size in pixels (also the view box).
    title : str
        The document's accessible title.
    """

    def __init__(self, width: float, height: float, title: str):
        self.width, self.height = float(width), float(height)
        self.title = title
        self.parts: list[str] = []

    def add(self, element: str) -> None:
        self.parts.append(element)

    def text(
        self,
        x: float,
        y: float,
        s: str,
        size: float = 12,
        color: str = "#000",
        anchor: str = "start",
        rotate: float | None = None,
    ) -> None:
        transform = f' transform="rotate({rotate:.1f} {fmt(x)} {fmt(y)})"' if rotate is not None else ""
        self.parts.append(
            f'<text x="{fmt(x)}" y="{fmt(y)}" font-family="sans-serif" font-size="{size:g}" fill="{color}" '
            f'text-anchor="{anchor}"{transform} xml:space="preserve">{escape(s)}</text>'
        )

    def lines(self, x: float, y: float, rows: Iterable[tuple[str, str]], size: float = 12, step: float = 16) -> float:
        """Write ``(text, colour)`` rows downward from ``y``; returns the next free ``y``."""
        for s, color in rows:
            self.text(x, y, s, size=size, color=color)
            y += step
        return y

    def group(self, title: str, elements: Sequence[str]) -> None:
        """A group with a hover title (a tooltip in browsers, a name for screen readers)."""
        self.parts.append(f"<g><title>{escape(title)}</title>{''.join(elements)}</g>")

    def render(self) -> str:
        return (
            f'<svg xmlns="http://www.w3.org/2000/svg" width="{self.width:.0f}" height="{self.height:.0f}" '
            f'viewBox="0 0 {fmt(self.width)} {fmt(self.height)}" role="img">'
            f"<title>{escape(self.title)}</title>"
            f'<rect width="100%" height="100%" fill="white"/>' + "".join(self.parts) + "</svg>"
        )


def mask_outlines(mask: np.ndarray) -> list[np.ndarray]:
    """Closed outlines of the ``True`` cells of a 2D mask, in cell coordinates.

    Parameters
    ----------
    mask : (m, k) bool

    Returns
    -------
    list of (q, 2) float
        ``(row, col)`` positions, cell ``(r, c)`` centred at ``(r, c)``; the
        outlines of a mask are nested, not crossing, so an ``evenodd`` fill
        of them all shades the cells (holes included).
    """
    from skimage.measure import find_contours

    padded = np.pad(np.asarray(mask, dtype=float), 1, mode="constant")
    return [c - 1.0 for c in find_contours(padded, 0.5)]


def side_by_side(documents: Sequence[str], gap: float = 16.0) -> str:
    """One SVG document holding several, left to right (each keeps its own coordinates).

    Parameters
    ----------
    documents : sequence of str
        Documents made by :meth:`SvgDoc.render`.
    """
    import re

    parts, x, height = [], 0.0, 0.0
    for doc in documents:
        m = re.match(r'<svg [^>]*width="([0-9.]+)" height="([0-9.]+)"', doc)
        if m is None:
            raise ValueError("not a document made by SvgDoc")
        w, h = float(m.group(1)), float(m.group(2))
        parts.append(doc.replace("<svg ", f'<svg x="{fmt(x)}" y="0" ', 1))
        x += w + gap
        height = max(height, h)
    width = x - gap
    return (
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
        f'viewBox="0 0 {fmt(width)} {fmt(height)}">' + "".join(parts) + "</svg>"
    )
