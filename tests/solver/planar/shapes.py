"""Small polygons with deep concavities and thick walls, each with a target grasp.

Every shape is octilinear with integer or half-integer vertices (so it lies on
the reference grids of step 1/4 and 1/8, see ``reference.is_grid_aligned``)
except ``star6`` and ``convex_hexagon``, which exercise the reference's
general bound. Walls and gaps are at least 1 unit wide (4 grid steps in CI).

Where the escape opening could be derived by hand it is given as
``closed_form`` with the derivation in ``derivation``: an explicit escape path
gives the upper bound, and the argument for the lower bound names the corner
that one finger must pass while the other is confined. The reference and the
solver are compared with these values and with each other.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import hypot, sqrt
from typing import Any

import numpy as np
import shapely
from shapely.ops import unary_union

__all__ = ["Shape", "SHAPES", "LADDER", "by_name", "random_polyomino", "random_star"]


@dataclass(frozen=True)
class Shape:
    """A test polygon with a target grasp.

    Attributes
    ----------
    name : str
    vertices : tuple of (float, float)
        Outer ring, counter-clockwise, no closing repeat.
    finger1, finger2 : (float, float)
        Target grasp: two points on the boundary.
    derivation : str
        What the shape exercises and, where known, why the escape opening is
        what ``closed_form`` says.
    closed_form : float or None
        Escape opening sigma_esc derived by hand.
    caged : bool
        The grasp is a squeezing cage (sigma_esc above its own opening).
    needs_tunnel : bool
        Contact space alone (no tunnel curves) gives a wrong, larger answer.
    contact_only : float or None
        The bottleneck within contact space only (what a solver without tunnel
        edges finds), derived by hand, when ``needs_tunnel``.
    """

    name: str
    vertices: tuple[tuple[float, float], ...]
    finger1: tuple[float, float]
    finger2: tuple[float, float]
    derivation: str
    closed_form: float | None = None
    caged: bool = True
    needs_tunnel: bool = False
    contact_only: float | None = None

    @property
    def opening(self) -> float:
        """Finger distance at the target grasp."""
        return hypot(self.finger1[0] - self.finger2[0], self.finger1[1] - self.finger2[1])

    def grasp(self) -> dict[str, Any]:
        """The target grasp in the solver's request form (two finger points)."""
        return {"finger1": {"point": list(self.finger1)}, "finger2": {"point": list(self.finger2)}}


def _foot(p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    """Foot of the perpendicular from p on the line through a and b."""
    ex, ey = b[0] - a[0], b[1] - a[1]
    t = ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey)
    return (a[0] + t * ex, a[1] + t * ey)


COMB_E = Shape(
    name="comb_e",
    vertices=((0, 0), (8, 0), (8, 2), (2, 2), (2, 4), (8, 4), (8, 6), (2, 6), (2, 8), (8, 8), (8, 10), (0, 10)),
    finger1=(2, 2),
    finger2=(0, 2),
    derivation=(
        "E / comb: back bar x in [0,2], three teeth of thickness 2 to x = 8. Finger 1 in the lower slot at "
        "its concave corner (2,2), finger 2 on the outer back at (0,2): opening 2 across the back bar "
        "(end of a parallel-edge plateau). Finger 2 must pass the corner (0,0) while finger 1 is in the "
        "slot, whose nearest point to (0,0) is (2,2): sigma_esc = 2 sqrt 2, after which the fingers "
        "straddle the bottom tooth (opening 2) and slide off its tip."
    ),
    closed_form=2 * sqrt(2),
)

C_LIPS = Shape(
    name="c_lips",
    vertices=(
        (0, 0), (9, 0), (9, 3), (7, 3), (7, 1.5), (3, 1.5), (3, 6.5),
        (7, 6.5), (7, 5), (9, 5), (9, 8), (0, 8),
    ),
    finger1=(3, 1.5),
    finger2=(3, 0),
    derivation=(
        "C with inward lips: back wall 3 thick, jaws 1.5 thick, mouth 2 high between lips. The grasp "
        "pinches the lower jaw (opening 1.5). Leaving over the back costs |(3,1.5)-(0,0)| = 3.354; "
        "leaving over the lip costs |(7,1.5)-(9,0)| = 2.5 (finger 1 in the inner corner at the lip, "
        "finger 2 round the outer corner), after which both fingers meet on the mouth's floor: "
        "sigma_esc = 2.5."
    ),
    closed_form=2.5,
)

BOTTLE = Shape(
    name="bottle_handle",
    vertices=(
        (0, 0), (8, 0), (8, 3.5), (11, 3.5), (11, 2), (12, 2), (12, 4.5), (7, 4.5), (7, 1), (1, 1),
        (1, 9), (7, 9), (7, 5.5), (12, 5.5), (12, 8), (11, 8), (11, 6.5), (8, 6.5), (8, 10), (0, 10),
    ),
    finger1=(11, 6.5),
    finger2=(11, 3.5),
    derivation=(
        "Handle-like feature (thesis Fig. 2.9/2.10): a bottle with an 8 x 8 chamber, a neck with a channel "
        "1 wide and walls 1 thick, and flanges at the neck's end. The grasp pinches the whole neck at the "
        "flanges' inner corners (opening 3). Over the flanges: finger 1 round (12,8) while finger 2 waits "
        "in the corner (11,3.5), |.| = sqrt(21.25) = 4.610; then both fingers slide down the end faces "
        "to the channel's mouth corners (12,5.5) and (12,4.5), a non-feasible local minimum of d (opening "
        "1) where in free space finger 1 moves straight to finger 2: sigma_esc = 4.610. Along the "
        "boundary only, the fingers must go through the channel and round the chamber (or over the "
        "body): 7.5 = |(1,9)-(7,4.5)|, the answer without tunnel curves."
    ),
    closed_form=sqrt(21.25),
    needs_tunnel=True,
    contact_only=7.5,
)

DUMBBELL = Shape(
    name="dumbbell_parallel",
    vertices=((0, 0), (3, 0), (3, 2), (7, 2), (7, 0), (10, 0), (10, 6), (7, 6), (7, 4), (3, 4), (3, 6), (0, 6)),
    finger1=(5, 4),
    finger2=(5, 2),
    derivation=(
        "Parallel opposing edges: a bar 2 thick between two 3 x 6 heads; the grasp is the middle of the "
        "degenerate edge-edge plateau (opening 2). A finger below the bar must pass a head's outer corner "
        "(0,0) or (10,0) while the other is above the bar, nearest at (3,4) or (7,4): sigma_esc = 5."
    ),
    closed_form=5.0,
)

PLUS = Shape(
    name="plus_ties",
    vertices=((4, 0), (6, 0), (6, 4), (10, 4), (10, 6), (6, 6), (6, 10), (4, 10), (4, 6), (0, 6), (0, 4), (4, 4)),
    finger1=(4, 4),
    finger2=(6, 6),
    derivation=(
        "Symmetric shape with ties (4-fold): a plus with arms 2 wide and 4 long; the grasp is the pair of "
        "opposite inner corners (opening 2 sqrt 2). Finger 2 must leave its quadrant round an arm tip, "
        "e.g. (6,10), while finger 1 waits at (4,4): sqrt 40, the same by four symmetric routes."
    ),
    closed_form=sqrt(40.0),
)

CONVEX_HEXAGON = Shape(
    name="convex_hexagon",
    vertices=((0, 0), (5, -1), (8, 2), (7, 6), (3, 8), (-1, 4)),
    finger1=(0, 0),
    finger2=_foot((0, 0), (7, 6), (3, 8)),
    derivation=(
        "A convex polygon has no squeezing cage: translating the chord between the fingers towards the "
        "side where chord length decreases (it is concave along the normal) reaches a point or an edge "
        "without opening the fingers, so sigma_esc equals the grasp's own opening. The grasp is the "
        "vertex (0,0) with its perpendicular foot (3.8,7.6) on the edge (7,6)-(3,8)."
    ),
    closed_form=None,
    caged=False,
)

U_CHAMFER = Shape(
    name="u_chamfer",
    vertices=((1, 0), (7, 0), (8, 1), (8, 8), (6, 8), (6, 3), (2, 3), (2, 8), (0, 8), (0, 1)),
    finger1=(2, 3),
    finger2=(2, 0),
    derivation=(
        "U with 45-degree chamfered outer corners: walls 2 thick, bottom 3 thick; the grasp pinches the "
        "bottom at the inner corner (opening 3). Finger 2 must pass the chamfer's end (1,0) while finger "
        "1 waits at (2,3): sqrt 10; beyond it the distance falls along the chamfer: sigma_esc = sqrt 10."
    ),
    closed_form=sqrt(10.0),
)

S_ZIGZAG = Shape(
    name="s_zigzag",
    vertices=((0, 0), (8, 0), (8, 6), (2, 6), (2, 8), (8, 8), (8, 10), (0, 10), (0, 4), (6, 4), (6, 2), (0, 2)),
    finger1=(4, 4),
    finger2=(4, 6),
    derivation=(
        "S / zigzag with bars 2 thick and slots 2 wide opening to alternate sides; the grasp pinches the "
        "middle bar between the two slots (opening 2, middle of a plateau). Reference only."
    ),
)


def _star(points: int, outer: float, inner: float, turn: float, centre: tuple[float, float]) -> tuple:
    from math import cos, pi, sin

    out = []
    for k in range(2 * points):
        r = outer if k % 2 == 0 else inner
        a = turn + pi * k / points
        out.append((centre[0] + r * cos(a), centre[1] + r * sin(a)))
    return tuple(out)


_STAR = _star(6, 5.0, 2.5, 0.3, (5.0, 5.0))

STAR6 = Shape(
    name="star6",
    vertices=_STAR,
    finger1=_STAR[1],
    finger2=_STAR[7],
    derivation=(
        "Six-pointed star (outer radius 5, inner 2.5, turned 0.3 rad; free wedges of 107.6 degrees at the "
        "inner vertices, tips of 47.6 degrees), not on the grid: the grasp is a pair of opposite inner "
        "vertices (opening 5). Reference only, with the general bound."
    ),
)

SHAPES: tuple[Shape, ...] = (COMB_E, C_LIPS, BOTTLE, DUMBBELL, PLUS, CONVEX_HEXAGON, U_CHAMFER, S_ZIGZAG, STAR6)

LADDER = Shape(
    name="ladder_of_waists",
    vertices=(
        (0, 0), (2, 0), (2, 5.5), (3.5, 5.5), (3.5, 4.5), (5.5, 4.5), (5.5, 5), (7, 5), (7, 3.5), (9, 3.5),
        (9, 4.5), (10.5, 4.5), (10.5, 0), (12.5, 0), (12.5, 12), (10.5, 12), (10.5, 7.5), (9, 7.5), (9, 8.5),
        (7, 8.5), (7, 7), (5.5, 7), (5.5, 7.5), (3.5, 7.5), (3.5, 6.5), (2, 6.5), (2, 12), (0, 12),
    ),
    finger1=(3.5, 6.5),
    finger2=(3.5, 5.5),
    derivation=(
        "Intermediate caging sets: a bar between two 2 x 12 heads, alternating waists (1, 2, 3 thick) and "
        "thicker sections (3 and 5 thick), all on the half-unit grid. From the thinnest waist, next to the "
        "left head, the fingers reach further immobilizing grasps (the waists and the diagonal pairs of "
        "inner corners across each section) at successively larger openings before escaping over the left "
        "head, |(2,6.5)-(0,0)| = 6.80. Checked level by level with the free-space reference on a coarser "
        "grid (its 4D grid is larger than the other shapes')."
    ),
    closed_form=sqrt(4 + 6.5**2),
)


def by_name(name: str) -> Shape:
    """The shape called ``name``."""
    for shape in (*SHAPES, LADDER):
        if shape.name == name:
            return shape
    raise KeyError(name)


def random_polyomino(seed: int, size: int = 7, cells: int = 26) -> np.ndarray | None:
    """Outer ring of a random union of unit cells grown from the centre (seeded).

    Unit cells are 4 grid steps of the CI reference, and all vertices and
    vertex-edge feet are integer points, so the tight bound applies. Returns
    None when two cells touch only at a corner (not a simple polygon).

    Returns
    -------
    (n, 2) float or None
    """
    rng = np.random.default_rng(seed)
    occupied = [(size // 2, size // 2)]
    while len(occupied) < cells:
        i, j = occupied[int(rng.integers(len(occupied)))]
        di, dj = ((1, 0), (-1, 0), (0, 1), (0, -1))[int(rng.integers(4))]
        if 0 <= i + di < size and 0 <= j + dj < size and (i + di, j + dj) not in occupied:
            occupied.append((i + di, j + dj))
    union = unary_union([shapely.box(i, j, i + 1, j + 1) for i, j in occupied])
    if union.geom_type != "Polygon":
        return None
    return np.asarray(union.exterior.coords)[:-1]


def random_star(seed: int) -> np.ndarray:
    """A random star-shaped polygon with 5 to 9 vertices and deep concavities (seeded).

    Returns
    -------
    (n, 2) float
    """
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 10))
    angles = np.cumsum(rng.uniform(0.6, 1.0, n))
    angles = angles / angles[-1] * 2 * np.pi
    radii = rng.uniform(1.5, 5.0, n)
    return np.column_stack([5 + radii * np.cos(angles), 5 + radii * np.sin(angles)])
