"""Benchmark of stretching cages (issue 10) against squeezing on the same shapes.

Per polygon (the wrench, LM2, a random star of 1000 vertices, and cup45 and the random C shape
C138 of the tests, which do have stretching grasps): the per-object tables (local maxima with
their tunnel edges for stretching; local minima with theirs for squeezing), the listing of every
immobilizing grasp with its escape opening (one search per stretching grasp; the merge tree for
squeezing), and the median query time over a sample of placements at vertex pairs, each solved
both ways on one contact space whose two tables are built before the clock starts. The search column counts the nodes a superlevel search closes from the sampled
pairs, whether or not the start is a grasp (it runs from the pair itself down to the escape),
so it shows the cost of the graph walk on shapes without stretching grasps too.

Run::

    python -m bench.bench_stretch            # wrench, LM2, star-1000, cup45, c138
    python -m bench.bench_stretch --quick    # star-200 instead of LM2 and star-1000
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from bench.shapes import star_polygon
from solver.planar.cage import cage2d
from solver.planar.contact import ContactSpace
from solver.planar.listing import immobilizing_grasps
from solver.planar.mergetree import build_merge_tree
from solver.planar.minima import build_minima_table
from solver.planar.stretch import StretchGraph, build_stretch_table, cage2d_stretch, stretching_grasps
from solver.polygon import Polygon, normalize_polygon
from solver.readers2d import read_polygon
from solver.search import best_first
from tests.datafiles import DATA_2D
from tests.solver.planar.shapes_stretch import C138, CUP45


def _timed(fn: Callable[[], Any]) -> tuple[Any, float]:
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def bench_polygon(name: str, poly: Polygon, count: int) -> None:
    rng = np.random.default_rng(0)
    stretch_table, t_stretch_table = _timed(lambda: build_stretch_table(poly))
    _, t_squeeze_table = _timed(lambda: build_minima_table(poly))
    stretch_list, t_stretch_list = _timed(lambda: stretching_grasps(poly))
    squeeze_list, t_squeeze_list = _timed(lambda: immobilizing_grasps(poly, build_merge_tree(poly)))
    pairs = rng.integers(0, poly.n, size=(count, 2))
    space = ContactSpace(poly)
    # Warm both per-object tables on the shared space, so the queries time the queries only.
    cage2d_stretch(poly, {"finger1": {"vertex": 0}, "finger2": {"vertex": 1}}, space=space, trace=False)
    cage2d(poly, {"finger1": {"vertex": 0}, "finger2": {"vertex": 1}}, space=space, trace=False)
    q_stretch, q_squeeze, explored, t_search = [], [], [], []
    for i, j in pairs.tolist():
        spec = {"finger1": {"vertex": i}, "finger2": {"vertex": j}}
        q_stretch.append(_timed(lambda spec=spec: cage2d_stretch(poly, spec, space=space, trace=False))[1])
        q_squeeze.append(_timed(lambda spec=spec: cage2d(poly, spec, space=space, trace=False))[1])
        graph = StretchGraph(space, stretch_table)
        closed, t = _timed(lambda graph=graph, start=i * poly.n + j: best_first(graph, start))
        explored.append(len(closed.nodes))
        t_search.append(t)
    print(
        f"{name:>10} {poly.n:6d} | {t_stretch_table:8.3f} {t_squeeze_table:8.3f} | "
        f"{len(stretch_list):5d} {t_stretch_list:8.3f} {len(squeeze_list):5d} {t_squeeze_list:8.3f} | "
        f"{statistics.median(q_stretch) * 1e3:8.2f} {statistics.median(q_squeeze) * 1e3:8.2f} | "
        f"{statistics.median(explored):8.0f} {statistics.median(t_search) * 1e3:8.2f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--count", type=int, default=20, help="sampled vertex pairs per polygon")
    args = parser.parse_args()
    print(f"python {platform.python_version()} on {platform.machine()}; load {os.getloadavg()[0]:.2f}")
    shapes = [("wrench", read_polygon(str(DATA_2D / "wrench.dxf"))[0])]
    if args.quick:
        shapes.append(("star-200", normalize_polygon(star_polygon(200, seed=1))[0]))
    else:
        shapes.append(("LM2", read_polygon(str(DATA_2D / "LM2.dxf"))[0]))
        shapes.append(("star-1000", normalize_polygon(star_polygon(1000, seed=1))[0]))
    shapes.append(("cup45", normalize_polygon(CUP45.vertices)[0]))
    shapes.append(("c138", normalize_polygon(C138.vertices)[0]))
    print(
        f"{'':>10} {'':>6} | {'table s':>17} | {'listing: grasps, s':>29} | {'query ms (median)':>17} | "
        f"{'search from pairs':>17}"
    )
    print(
        f"{'polygon':>10} {'n':>6} | {'stretch':>8} {'squeeze':>8} | {'str':>5} {'s':>8} {'sq':>5} {'s':>8} | "
        f"{'stretch':>8} {'squeeze':>8} | {'nodes':>8} {'ms':>8}"
    )
    for name, poly in shapes:
        bench_polygon(name, poly, args.count)


if __name__ == "__main__":
    main()
