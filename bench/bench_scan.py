"""Benchmark of the scan-to-plan pipeline (issue 11): a 100,000-point cloud to a full grasp plan.

The cloud is sampled from the surface of a repository mesh (``tests/data/3d``, the
octagonal pocket by default) with Gaussian noise of 0.1 % of its size, written as XYZ text,
and then, stage by stage as ``caging plan`` runs them: read the text, project onto the best-fit
plane (``--plane`` to change), concave hull, holes, the measured gaps and bounded simplification (the outline and its
eps), normalisation, the merge tree, the plan (capture regions and the eps bisection of the
top 5 grasps, the eps band) and the SVG drawing. Target: at most 2 s for all stages.

Run::

    python -m bench.bench_scan                       # octagonal pocket, 100,000 points
    python -m bench.bench_scan --mesh fandisk.obj --points 20000
"""

from __future__ import annotations

import argparse
import platform
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

from solver.drawing.plan2d import render_plan2d
from solver.planar import build_merge_tree
from solver.plan.ranking import plan2d
from solver.polygon import normalize_polygon
from solver.scan.clouds import cloud_from_file
from solver.scan.outline import outline_from_points
from solver.spatial.mesh import load_mesh
from tests.datafiles import DATA_3D


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh", default="octagonal_pocket.stl")
    ap.add_argument("--points", type=int, default=100_000)
    ap.add_argument("--noise", type=float, default=1e-3, help="noise sigma, relative to the mesh size")
    ap.add_argument("--plane", default="best_fit")
    args = ap.parse_args()

    mesh, _ = load_mesh(DATA_3D / args.mesh)
    size = float(np.ptp(mesh.vertices, axis=0).max())
    pts, _ = trimesh.sample.sample_surface(mesh, args.points, seed=1)
    pts = pts + np.random.default_rng(1).normal(0.0, args.noise * size, pts.shape)
    rows: list[tuple[str, float, str]] = []
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "cloud.xyz"
        np.savetxt(path, pts, fmt="%.7g")
        t = time.perf_counter()
        cloud = cloud_from_file(path)
        rows.append(("read XYZ text", time.perf_counter() - t, f"{len(cloud)} points"))
    plane = args.plane if args.plane in ("best_fit", "xy", "stable_pose") else [float(v) for v in args.plane.split(",")]
    t = time.perf_counter()
    outline = outline_from_points(cloud, plane=plane, noise=3 * args.noise * size)
    rows.append(("outline: project, hull, holes, gaps, simplify", time.perf_counter() - t,
                 f"{len(outline.vertices)} vertices, eps {outline.eps:.4g} ({outline.eps_kind})"))
    t = time.perf_counter()
    poly, _ = normalize_polygon(outline.vertices, holes=len(outline.holes))
    rows.append(("normalise", time.perf_counter() - t, f"{poly.n} vertices"))
    t = time.perf_counter()
    tree = build_merge_tree(poly)
    rows.append(("merge tree", time.perf_counter() - t, f"{tree.nodes_total} nodes"))
    t = time.perf_counter()
    plan = plan2d(poly, eps=outline.eps, tree=tree)
    best = plan["grasps"][0] if plan["grasps"] else None
    rows.append(("plan (regions, eps bisection, band)", time.perf_counter() - t,
                 f"{len(plan['grasps'])} grasps" + (f", best survives eps {best['eps_survived']:.3g}" if best else "")))
    t = time.perf_counter()
    svg = render_plan2d(poly.vertices, plan)
    rows.append(("SVG drawing", time.perf_counter() - t, f"{len(svg) // 1024} KiB"))

    print(f"scan to plan: {args.mesh}, {args.points} points, noise {args.noise:g} x size ({size:.4g})")
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print(f"{'stage':<46} {'seconds':>8}  detail")
    for name, dt, detail in rows:
        print(f"{name:<46} {dt:>8.3f}  {detail}")
    print(f"{'total':<46} {sum(r[1] for r in rows):>8.3f}  (target <= 2 s)")


if __name__ == "__main__":
    main()
