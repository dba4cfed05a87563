"""Hypothesis strategies for planar polygons (shared by the property and metamorphic tests)."""

from __future__ import annotations

import math

import numpy as np
import shapely
from hypothesis import assume
from hypothesis import strategies as st
from shapely.ops import unary_union

__all__ = ["star_polygons", "orthogonal_polygons"]


@st.composite
def star_polygons(draw) -> np.ndarray:
    """Star-shaped polygons (always simple), with concavities wherever radii dip."""
    n = draw(st.integers(3, 22))
    gaps = np.array(draw(st.lists(st.floats(0.05, 1.0), min_size=n, max_size=n)))
    # Sorted by angle round the centre, the ring is simple iff every angular gap is below pi.
    assume(gaps.max() < 0.45 * gaps.sum())
    angles = np.cumsum(gaps) / gaps.sum() * 2 * math.pi
    radii = np.array(draw(st.lists(st.floats(0.15, 1.0), min_size=n, max_size=n)))
    scale = 10.0 ** draw(st.integers(-2, 3))
    centre = np.array(draw(st.tuples(st.floats(-100, 100), st.floats(-100, 100))))
    return centre + scale * np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


@st.composite
def orthogonal_polygons(draw) -> np.ndarray:
    """Outer rings of unions of unit cells: parallel edges, ties and slots everywhere."""
    cells = draw(st.sets(st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=1, max_size=22))
    union = unary_union([shapely.box(i, j, i + 1, j + 1) for i, j in cells])
    assume(union.geom_type == "Polygon")
    return np.asarray(union.exterior.coords)[:-1]
