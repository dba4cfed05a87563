"""Benchmark of fingers anywhere and disc fingers (issue 10).

Per polygon (the wrench, LM2 and a random star of 1000 vertices): the merge
tree's build time; a fingers-anywhere query answered by the lazy search and
by a merge-tree lookup (median over placements made by pulling the most caged
immobilizing grasps' fingers apart); and disc fingers of two radii (0.5 % and
2 % of the diameter) from the same grasps: time, refinement rounds, polygon
sizes and the certified interval's width, against the point query. Next to
each search row the same query from cached trees (``disc_trees``): the first
query including the state's build (the first placement of a radius builds it,
later ones refine the state the previous left), then the median of repeated
lookups on the state returned; per radius the state's npz size and the time to
load it (decode and ``from_arrays``, what a cache hit costs before the lookup).
Then the interval width against the number of refinement rounds for one
placement.

Run::

    python -m bench.bench_fingers            # wrench, LM2, star-1000
    python -m bench.bench_fingers --quick    # wrench and star-200 only
"""

from __future__ import annotations

import argparse
import io
import math
import platform
import statistics
import time

import numpy as np
import shapely

from bench.shapes import star_polygon
from solver.planar import build_merge_tree
from solver.planar.disc_trees import DiscTrees, cage_discs_cached
from solver.planar.discs import cage_discs
from solver.planar.placement import cage_placement
from solver.polygon import normalize_polygon
from solver.readers2d import read_polygon
from tests.datafiles import DATA_2D


def _placements(poly, tree, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The most caged grasps with both fingers pulled 0.2 % of the diameter apart along their line."""
    grasps = [g for g in tree.immobilizing_grasps() if g["escape_opening"] is not None]
    grasps.sort(key=lambda g: g["opening"] - g["escape_opening"])
    out = []
    for g in grasps[:count]:
        f1, f2 = np.asarray(g["finger1"]["point"]), np.asarray(g["finger2"]["point"])
        u = (f1 - f2) / np.hypot(*(f1 - f2))
        out.append((f1 + 2e-3 * poly.scale * u, f2 - 2e-3 * poly.scale * u))
    return out


def _disc_centres(poly, f: np.ndarray, u: np.ndarray, r: float) -> np.ndarray | None:
    body = poly.shape
    for dist in (1.5 * r, 2.5 * r, 4 * r, 8 * r):
        for turn in (0.0, 0.4, -0.4, 0.8, -0.8, 1.2, -1.2):
            c, s = math.cos(turn), math.sin(turn)
            w = np.array([c * u[0] - s * u[1], s * u[0] + c * u[1]])
            if shapely.distance(shapely.Point(f + dist * w), body) >= r:
                return f + dist * w
    return None


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def bench_polygon(name: str, poly, count: int) -> None:
    tree, t_tree = _timed(lambda: build_merge_tree(poly))
    placements = _placements(poly, tree, count)
    print(f"\n{name}: n = {poly.n}, merge tree {t_tree:.2f} s, {len(placements)} placement(s)")
    if not placements:
        return
    search, lookup = [], []
    for p1, p2 in placements:
        a, ta = _timed(lambda: cage_placement(poly, p1, p2))
        b, tb = _timed(lambda: cage_placement(poly, p1, p2, tree=tree))
        assert a.caged == b.caged and abs(a.escape_opening - b.escape_opening) <= 1e-9 * poly.scale
        search.append(ta)
        lookup.append(tb)
    print(f"  points anywhere: search median {statistics.median(search) * 1e3:8.1f} ms, "
          f"merge-tree lookup median {statistics.median(lookup) * 1e3:8.2f} ms")
    print(f"  {'r / diameter':>12} {'time s':>8} {'rounds':>6} {'n_in':>6} {'n_out':>6} {'width':>9} {'caged':>6} "
          f"{'point sigma':>11} {'disc lo':>9} | {'cached 1st s':>12} {'rounds':>6} {'lookup ms':>9} {'cached lo':>9}")
    for rel in (0.005, 0.02):
        r = rel * poly.scale
        state, t_state = _timed(lambda: DiscTrees.build(poly, r))
        print(f"  disc trees at r = {rel:.3f} of the diameter: built in {t_state:.2f} s "
              f"({state.approx.inner.n} / {state.approx.outer.n} vertices)")
        first_build = t_state
        for p1, p2 in placements[:2]:
            u = (p1 - p2) / np.hypot(*(p1 - p2))
            c1, c2 = _disc_centres(poly, p1, u, r), _disc_centres(poly, p2, -u, r)
            if c1 is None or c2 is None or np.hypot(*(c1 - c2)) < 2 * r:
                continue
            res, t = _timed(lambda: cage_discs(poly, r, c1, c2, max_rounds=8))
            point = cage_placement(poly, p1, p2, tree=tree).grasp_escape_opening
            st = res.stats
            (cached, state), t_first = _timed(lambda: cage_discs_cached(state, c1, c2, max_rounds=8))
            t_first += first_build
            first_build = 0.0
            again = [_timed(lambda: cage_discs_cached(state, c1, c2, max_rounds=8))[1] for _ in range(5)]
            print(f"  {rel:12.3f} {t:8.2f} {st['rounds']:6d} {st['vertices_inner']:6d} {st['vertices_outer']:6d} "
                  f"{res.interval_width:9.1e} {res.caged!s:>6} {point if point is not None else float('nan'):11.5g} "
                  f"{res.escape_opening:9.5g} | {t_first:12.2f} {cached.stats['rounds']:6d} "
                  f"{statistics.median(again) * 1e3:9.2f} {cached.escape_opening:9.5g}")
        buf = io.BytesIO()
        np.savez(buf, **state.to_arrays())
        data = buf.getvalue()

        def load(data=data, r=r):
            with np.load(io.BytesIO(data), allow_pickle=False) as npz:
                return DiscTrees.from_arrays(poly, r, {k: npz[k] for k in npz.files})

        _, t_load = _timed(load)
        print(f"  disc trees stored: {len(data) / 1e6:.1f} MB npz, load {t_load * 1e3:.0f} ms "
              f"({state.approx.inner.n} / {state.approx.outer.n} vertices)")


def width_against_rounds(name: str, poly, tree) -> None:
    placements = _placements(poly, tree, 1)
    if not placements:
        return
    p1, p2 = placements[0]
    r = 0.02 * poly.scale
    u = (p1 - p2) / np.hypot(*(p1 - p2))
    c1, c2 = _disc_centres(poly, p1, u, r), _disc_centres(poly, p2, -u, r)
    if c1 is None or c2 is None:
        return
    print(f"\n{name}, r = 2 % of the diameter: interval width against refinement rounds")
    print(f"  {'rounds':>6} {'max steps/circle':>16} {'width':>10} {'time s':>8}")
    for rounds in range(1, 8):
        res, t = _timed(lambda: cage_discs(poly, r, c1, c2, max_rounds=rounds, tolerance=1e-12 * poly.scale))
        print(f"  {rounds:6d} {res.stats['max_steps_per_circle']:16d} {res.interval_width:10.2e} {t:8.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--count", type=int, default=5, help="placements per polygon")
    args = parser.parse_args()
    print(f"python {platform.python_version()} on {platform.machine()}; timings on a shared machine")
    shapes = [("wrench.dxf", read_polygon(str(DATA_2D / "wrench.dxf"))[0])]
    if args.quick:
        shapes.append(("star-200", normalize_polygon(star_polygon(200, seed=1))[0]))
    else:
        shapes.append(("LM2.dxf", read_polygon(str(DATA_2D / "LM2.dxf"))[0]))
        shapes.append(("star-1000", normalize_polygon(star_polygon(1000, seed=1))[0]))
    for name, poly in shapes:
        bench_polygon(name, poly, args.count)
    name, poly = shapes[0]
    width_against_rounds(name, poly, build_merge_tree(poly))


if __name__ == "__main__":
    main()
