"""One finger in a hole, the other outside: build time of the ring tree and the listing.

``python -m bench.bench_ring`` (``--quick`` for the two small rows) prints, for a random
star-shaped outer ring (``bench/shapes.py``) with a smaller star-shaped hole round its
centre, the nodes and edges of the torus graph (hole x outer ring), the time to build the
join tree with turn counts, and the time to list every immobilizing grasp with its rotation
opening.
"""

from __future__ import annotations

import argparse
import time

import shapely

from solver.planar.ring import build_ring_tree

from .shapes import star_polygon

ROWS = [(50, 20), (200, 50), (1000, 100)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="only the two small rows")
    args = parser.parse_args()
    print("| outer n | hole m | nodes | edges | tunnels | build s | list s | grasps |")
    print("|---|---|---|---|---|---|---|---|")
    for n, m in ROWS[:2] if args.quick else ROWS:
        outer = star_polygon(n, seed=1)
        hole = 0.3 * star_polygon(m, seed=2, depth=0.2, lobes=3)
        if not shapely.Polygon(outer, [hole]).is_valid:
            raise RuntimeError("the hole crosses the outer ring; change the seeds")
        t0 = time.perf_counter()
        tree = build_ring_tree(outer, [hole], 0)
        built = time.perf_counter() - t0
        t0 = time.perf_counter()
        grasps = tree.immobilizing_grasps()
        listed = time.perf_counter() - t0
        nodes = int((tree.value < float("inf")).sum())
        print(
            f"| {n} | {m} | {nodes:,} | {tree.edges_total:,} | {tree.tunnel_src.size:,} | {built:.2f} | "
            f"{listed:.2f} | {len(grasps)} |"
        )


if __name__ == "__main__":
    main()
