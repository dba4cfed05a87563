"""Benchmark of robust three-finger caging (issue 5); prints tables.

    python -m bench.bench_robust3 [--resolution 64] [--repeat 3]

1. ``H`` of the eight-triad union of the nonagon example (Figs. 4.14-4.15
   rebuilt) on a ``resolution**3`` grid: the grid over ``H``'s bounding box
   alone, and the default sampling (coarse pass, seeds, refinement around
   caging shapes, the fine grid and its check); then the default on the thin
   ``H`` of a regular 40-gon's triad (0, 13, 26).
2. Per-shape query time: one shape at a time (``O(k)`` in the union's
   external transitions), amortised over the grid, and the full query with
   its per-transition diagnostics, compiled and on the reference path
   (``CAGING_JIT=0``) side by side; the two answers must be identical.
3. Triads surviving pruning (edge normals positively spanning the plane) for
   random convex polygons of 4 to 40 edges.

Times are wall-clock (best of ``--repeat``) and CPU (process time) on this
machine; the machine is shared, so the CPU column is the steadier one.
"""

from __future__ import annotations

import argparse
import itertools
import os
import time

import numpy as np
import shapely

from solver.jit import jit_enabled
from solver.polygon import normalize_polygon
from solver.robust3.geometry import convex_geometry
from solver.robust3.query import query_shape
from solver.robust3.search import spanning_triads
from solver.robust3.shape_space import sample_h
from solver.robust3.union import CAGING, RobustUnion


def nonagon() -> np.ndarray:
    """The nonagon of the eight-triad example (same as the tests')."""
    deg = np.radians([-100, -70, -20, 20, 50, 95, 140, 170, 220])
    h = np.array([1.0, 1.05, 1.2, 1.0, 1.1, 1.25, 1.0, 1.05, 1.3])
    N = np.column_stack([np.cos(deg), np.sin(deg)])
    return np.array([np.linalg.solve(np.array([N[i - 1], N[i]]), [h[i - 1], h[i]]) for i in range(len(h))])


def _timed(fn, repeat):
    best_wall, best_cpu, out = np.inf, np.inf, None
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        out = fn()
        best_wall = min(best_wall, time.perf_counter() - w)
        best_cpu = min(best_cpu, time.process_time() - c)
    return best_wall, best_cpu, out


def random_convex(n: int, seed: int) -> np.ndarray:
    """A convex polygon with exactly ``n`` vertices (points on a jittered ellipse)."""
    rng = np.random.default_rng(seed)
    ang = np.sort(np.linspace(0, 2 * np.pi, n, endpoint=False) + rng.uniform(-0.3, 0.3, n) * np.pi / n)
    pts = np.column_stack([1.4 * np.cos(ang), np.sin(ang)])
    hull = np.asarray(shapely.MultiPoint(pts).convex_hull.exterior.coords)[:-1]
    return hull


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolution", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    g = args.resolution

    geom = convex_geometry(normalize_polygon(nonagon())[0])
    union = RobustUnion.of(geom, itertools.product((0, 1), (3, 4), (6, 7)))
    probe = sample_h(union, 24)
    bounds = np.array([[a[0], a[-1]] for a in probe.axes])
    print(f"## 1. H of the 8-triad union ({len(union.external)} external, {len(union.internal)} internal transitions)\n")
    print("| what | grid | wall s | CPU s | samples in H | volume |")
    print("|---|---|---|---|---|---|")
    w, c, grid = _timed(lambda: sample_h(union, g, bounds), args.repeat)
    print(f"| grid over H's bounding box | {g}^3 | {w:.3f} | {c:.3f} | {int(grid.inside.sum())} | {grid.volume:.5g} |")
    w2, c2, grid2 = _timed(lambda: sample_h(union, g), args.repeat)
    print(f"| default: search + fine grid + check | 24^3 + {g}^3 | {w2:.3f} | {c2:.3f} | {int(grid2.inside.sum())} | {grid2.volume:.5g} |")
    a = 2 * np.pi * np.arange(40) / 40
    forty = RobustUnion(convex_geometry(normalize_polygon(np.column_stack([2 * np.cos(a), 2 * np.sin(a)]))[0]), [(0, 13, 26)])
    w5, c5, grid5 = _timed(lambda: sample_h(forty, g), args.repeat)
    flag = "may be incomplete" if grid5.coverage.missed else "complete by the check"
    print(f"| 40-gon, triad (0, 13, 26), default ({flag}) | 24^3 + {g}^3 | {w5:.3f} | {c5:.3f} | {int(grid5.inside.sum())} | {grid5.volume:.5g} |")

    print("\n## 2. Per-shape query time\n")
    rng = np.random.default_rng(0)
    lo, hi = bounds[:, 0], bounds[:, 1]
    shapes = lo + rng.uniform(size=(300, 3)) * (hi - lo)
    single = lambda: [union.classify(s[None, :]) for s in shapes]  # noqa: E731
    w3, c3, _ = _timed(single, args.repeat)
    inside = shapes[union.classify(shapes).verdict == CAGING][:10]
    if len(inside):
        query_shape(union, inside[0])  # loads (or compiles) the kernels outside the timing
    w4, c4, fast = _timed(lambda: [query_shape(union, s) for s in inside], args.repeat)
    os.environ["CAGING_JIT"] = "0"
    w6, c6, ref = _timed(lambda: [query_shape(union, s) for s in inside], 1)
    del os.environ["CAGING_JIT"]
    if fast != ref:
        raise AssertionError("compiled full query differs from the reference path")
    print("| query | per shape (wall) | per shape (CPU) |")
    print("|---|---|---|")
    print(f"| verdict, one shape per call | {1e6 * w3 / len(shapes):.0f} us | {1e6 * c3 / len(shapes):.0f} us |")
    print(f"| verdict, vectorised over the {g}^3 grid | {1e6 * w / g**3:.2f} us | {1e6 * c / g**3:.2f} us |")
    if len(inside):
        print(f"| full query of a caging shape (slack of all {len(union.external)} external transitions), "
              f"{'compiled' if jit_enabled() else 'reference (no numba)'} | {1e3 * w4 / len(inside):.1f} ms | {1e3 * c4 / len(inside):.1f} ms |")
        print(f"| the same, reference path (CAGING_JIT=0; answers checked identical) "
              f"| {1e3 * w6 / len(inside):.1f} ms | {1e3 * c6 / len(inside):.1f} ms |")

    print("\n## 3. Triads surviving pruning\n")
    print("| edges | ordered triads n^3 | distinct regions n(n-1)(n-2) | spanning (kept) | kept share of n^3 | prune time |")
    print("|---|---|---|---|---|---|")
    for n in (4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40):
        gm = convex_geometry(normalize_polygon(random_convex(n, n))[0])
        t0 = time.perf_counter()
        kept = spanning_triads(gm)
        dt = time.perf_counter() - t0
        m = gm.n
        print(f"| {m} | {m**3} | {m * (m - 1) * (m - 2)} | {len(kept)} | {len(kept) / m**3:.1%} | {dt * 1e3:.0f} ms |")


if __name__ == "__main__":
    main()
