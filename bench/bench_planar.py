"""Benchmark of the planar two-finger solver (issue 2).

For random star-shaped polygons with concavities and the real outlines in
``tests/data/2d`` it prints, per polygon: the per-object table of local
minima and tunnel edges, the lazy query (median over a sample of immobilizing
grasps) with nodes explored against the whole graph, the merge tree's build
time and peak memory, and side by side the thesis's literal algorithm (whole
graph with complete rectangles built first), with the ratio. Every baseline
answer is checked against the lazy search's.

Run::

    python -m bench.bench_planar               # n = 50 .. 20000 and the real outlines
    python -m bench.bench_planar --quick       # n = 50, 200 only

Each merge tree is built in a fresh process so that its peak resident memory
can be read from the operating system.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import platform
import resource
import statistics
import time

import numpy as np

from bench.shapes import star_polygon
from tests.datafiles import DATA_2D

DATA = DATA_2D
MERGE_TREE_MAX_N = 5000
BASELINE_MAX_N = 1000
SEARCH_CAP = 400_000


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _tree_job(vertices: np.ndarray) -> tuple[float, float, int, int]:
    """In a fresh process: build the merge tree; return (seconds, peak MB above start, nodes, grasps)."""
    from solver.planar import build_merge_tree
    from solver.polygon import Polygon

    poly = Polygon(vertices)
    before = _rss_mb()
    t0 = time.perf_counter()
    tree = build_merge_tree(poly)
    elapsed = time.perf_counter() - t0
    return elapsed, _rss_mb() - before, tree.nodes_total, len(tree.immobilizing_grasps())


def _load(name: str):
    from solver.readers2d import read_polygon

    if name.startswith("star-"):
        n = int(name.split("-")[1])
        from solver.polygon import normalize_polygon

        return normalize_polygon(star_polygon(n, seed=n))[0]
    return read_polygon(str(DATA / name))[0]


def run(names: list[str], queries: int) -> list[dict]:
    from bench.baseline_planar import FullGraph
    from solver.planar import cage2d
    from solver.planar.contact import ContactSpace
    from solver.planar.graph import CagingGraph2D
    from solver.planar.minima import build_minima_table
    from solver.search import best_first

    rows = []
    for name in names:
        poly = _load(name)
        n = poly.n
        space = ContactSpace(poly)
        t0 = time.perf_counter()
        table = build_minima_table(poly, space)
        t_table = time.perf_counter() - t0
        rng = np.random.default_rng(n)
        cands = table.candidates
        count = min(queries if n <= 1000 else max(3, queries // 3), cands.size)
        picks = cands[rng.choice(cands.size, size=count, replace=False)] if cands.size else []
        times, explored, escapes, starts, capped = [], [], [], [], 0
        for node in picks:
            # A query whose flood exceeds the cap is counted, not run: on a finer
            # outline of the same shape a caging set holds ~n^2 nodes.
            if not best_first(CagingGraph2D(ContactSpace(poly), table), int(node), max_nodes=SEARCH_CAP).escaped:
                capped += 1
                continue
            s1, s2 = space.params(int(node))
            spec = {"finger1": {"s": s1}, "finger2": {"s": s2}}
            t0 = time.perf_counter()
            res = cage2d(poly, spec, table=table, space=ContactSpace(poly), trace=False)
            times.append(time.perf_counter() - t0)
            if res.caged:
                explored.append(res.stats["nodes_explored"])
                escapes.append(res.escape_opening)
                starts.append(int(node) if not res.squeezed else None)
        row = {"name": name, "n": n, "table_s": t_table, "query_ms": 1e3 * statistics.median(times) if times else None,
               "explored": int(statistics.median(explored)) if explored else None,
               "capped": f"{capped}/{len(picks)}"}
        if n <= MERGE_TREE_MAX_N:
            with cf.ProcessPoolExecutor(max_workers=1) as pool:
                row["tree_s"], row["tree_mb"], row["nodes_total"], row["grasps"] = pool.submit(_tree_job, poly.vertices).result()
        if n <= BASELINE_MAX_N and explored:
            t0 = time.perf_counter()
            full = FullGraph(poly, table)
            build = time.perf_counter() - t0
            btimes = []
            for node, esc in zip(starts, escapes):
                if node is None:
                    continue
                t0 = time.perf_counter()
                value, _ = full.escape_opening(node)
                btimes.append(time.perf_counter() - t0)
                if abs(value - esc) > poly.eps:
                    raise AssertionError(f"{name}: baseline escape {value} != lazy {esc}")
            row["base_build_s"] = build
            row["base_query_ms"] = 1e3 * statistics.median(btimes) if btimes else None
            row["base_edges"] = full.edges
        rows.append(row)
        print_row(row)
    return rows


HEADER = (f"{'polygon':>12} {'n':>6} {'table s':>8} {'query ms':>9} {'explored':>9} {'capped':>7} {'nodes':>10} "
          f"{'tree s':>8} {'tree MB':>8} {'grasps':>7} {'base s':>8} {'base ms':>9} {'ratio':>7}")


def _f(x, fmt: str) -> str:
    return format(x, fmt) if x is not None else "-"


def print_row(r: dict) -> None:
    base_total = (r["base_build_s"] * 1e3 + (r["base_query_ms"] or 0.0)) if r.get("base_build_s") is not None else None
    ratio = base_total / r["query_ms"] if base_total is not None and r["query_ms"] else None
    print(f"{r['name']:>12} {r['n']:>6} {_f(r['table_s'], '8.3f')} {_f(r['query_ms'], '9.2f')} "
          f"{_f(r['explored'], '9d')} {r['capped']:>7} {_f(r.get('nodes_total'), '10d')} {_f(r.get('tree_s'), '8.2f')} "
          f"{_f(r.get('tree_mb'), '8.0f')} {_f(r.get('grasps'), '7d')} {_f(r.get('base_build_s'), '8.2f')} "
          f"{_f(r.get('base_query_ms'), '9.2f')} {_f(ratio, '7.0f')}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--queries", type=int, default=15, help="lazy queries per polygon (a third of them above n = 1000)")
    args = ap.parse_args()
    sizes = [50, 200] if args.quick else [50, 200, 1000, 5000, 20000]
    names = [f"star-{n}" for n in sizes] + ([] if args.quick else ["wrench.dxf", "LM2.dxf"])
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print("columns: table = per-object minima/tunnel table; query = lazy search (median); explored = nodes closed "
          "(median); capped = sampled grasps whose flood passes SEARCH_CAP nodes (not timed); nodes = whole graph; tree = merge tree build and peak RSS; base = thesis-literal whole graph "
          "(build s, query ms); ratio = (base build + query) / lazy query")
    print(HEADER)
    run(names, args.queries)


if __name__ == "__main__":
    main()
