"""Render docs/robust3_h.png: the eight-triad example of Figs. 4.14-4.15, rebuilt.

    python -m pip install -e '.[plot]' && python docs/robust3_figure.py

Left: the nonagon, its bounding lines, and the placement regions of f1
(red), f2 (green) and f3 (blue) for the most robust shape. Right: the
boundary of the shape-space caging region H (marching cubes on a 48^3 grid)
with the centre of its inscribed ball.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from solver.polygon import normalize_polygon  # noqa: E402
from solver.robust3.geometry import convex_geometry  # noqa: E402
from solver.robust3.placement import placement_regions  # noqa: E402
from solver.robust3.shape_space import inscribed_ball, sample_h, surface  # noqa: E402
from solver.robust3.union import RobustUnion  # noqa: E402

OUT = Path(__file__).with_name("robust3_h.png")


def nonagon() -> np.ndarray:
    deg = np.radians([-100, -70, -20, 20, 50, 95, 140, 170, 220])
    h = np.array([1.0, 1.05, 1.2, 1.0, 1.1, 1.25, 1.0, 1.05, 1.3])
    N = np.column_stack([np.cos(deg), np.sin(deg)])
    return np.array([np.linalg.solve(np.array([N[i - 1], N[i]]), [h[i - 1], h[i]]) for i in range(len(h))])


def main() -> None:
    geom = convex_geometry(normalize_polygon(nonagon())[0])
    union = RobustUnion.of(geom, itertools.product((0, 1), (3, 4), (6, 7)))
    grid = sample_h(union, 48)
    ball = inscribed_ball(union, grid)
    verts, faces = surface(grid)
    regions = placement_regions(union, ball.centre, samples=720)

    fig = plt.figure(figsize=(13, 6))
    ax = fig.add_subplot(1, 2, 1)
    v = geom.vertices
    ax.fill(*np.vstack([v, v[:1]]).T, color="0.85", edgecolor="k", lw=1.2)
    for i in range(geom.n):
        end = v[i] + 2.2 * geom.ray_dirs[i]
        ax.plot([v[i, 0], end[0]], [v[i, 1], end[1]], color="0.5", lw=0.8, ls="--")
        mid = 0.5 * (v[i] + v[(i + 1) % geom.n]) + 0.25 * geom.normals[i]
        ax.text(*mid, f"R{i}", ha="center", va="center", fontsize=8, color="0.3")
    for geom_c, colour, name in zip(regions, ("tab:red", "tab:green", "tab:blue"), ("f1", "f2", "f3")):
        for part in getattr(geom_c, "geoms", [geom_c]):
            if not part.is_empty:
                ax.fill(*part.exterior.xy, color=colour, alpha=0.6, lw=0)
        ax.plot([], [], color=colour, lw=6, label=f"{name} placements")
    ax.set_aspect("equal")
    ax.set_xlim(-2.6, 2.6)
    ax.set_ylim(-2.6, 2.6)
    s = ball.centre
    ax.set_title(f"union {{R0,R1}} x {{R3,R4}} x {{R6,R7}}; shape ({s[0]:.2f}, {s[1]:.2f}, {s[2]:.2f})", fontsize=10)
    ax.legend(loc="lower left", fontsize=8)

    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    mesh = Poly3DCollection(verts[faces], alpha=0.55, facecolor="tab:orange", edgecolor="0.35", linewidths=0.1)
    ax3.add_collection3d(mesh)
    ax3.scatter(*ball.centre, color="k", s=30, label=f"most robust shape, ball radius {ball.radius:.3f}")
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    ax3.set_xlim(lo[0], hi[0])
    ax3.set_ylim(lo[1], hi[1])
    ax3.set_zlim(lo[2], hi[2])
    ax3.set_xlabel("sigma1 = |f2 - f3|")
    ax3.set_ylabel("sigma2 = |f3 - f1|")
    ax3.set_zlabel("sigma3 = |f1 - f2|")
    ax3.set_title(f"shape-space caging region H ({int(grid.inside.sum())} of 48^3 samples, volume {grid.volume:.3f})", fontsize=10)
    ax3.legend(loc="upper left", fontsize=8)
    ax3.view_init(elev=22, azim=-60)
    fig.tight_layout()
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
