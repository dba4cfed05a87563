"""Benchmark of a rough outline like a scan (issue 13): tunnel table, merge tree, listing of all grasps.

The outline is a 7-lobe star with 1 % radial noise (``bench.shapes.star_polygon`` with
``roughness = 0.01 n / (2 pi)``). Each stage runs in a fresh process, so that its peak resident
memory can be read from the operating system; ``--check`` also lists the grasps with
``CAGING_JIT=0`` (the Python walks) and fails unless both listings are identical.

Run::

    python -m bench.bench_rough                 # n = 2000
    python -m bench.bench_rough --n 700 --check
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import platform
import resource
import time

import numpy as np

from bench.shapes import star_polygon


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def outline(n: int, seed: int = 1) -> np.ndarray:
    """The rough outline's vertices (counter-clockwise)."""
    return star_polygon(n, seed=seed, roughness=0.01 * n / (2 * np.pi))


def _stages(n: int, jit: bool) -> dict:
    """In a fresh process: table, tree and listing times, peak MB above the start, the listing."""
    if not jit:
        os.environ["CAGING_JIT"] = "0"
    from solver.planar import build_merge_tree
    from solver.planar.contact import ContactSpace
    from solver.planar.listing import immobilizing_grasps
    from solver.planar.minima import build_minima_table
    from solver.polygon import normalize_polygon

    poly = normalize_polygon(outline(n))[0]
    before = _rss_mb()
    t0 = time.perf_counter()
    build_minima_table(poly, ContactSpace(poly))
    t_table = time.perf_counter() - t0
    t0 = time.perf_counter()
    tree = build_merge_tree(poly)
    t_tree = time.perf_counter() - t0
    mb_tree = _rss_mb() - before
    t0 = time.perf_counter()
    grasps = immobilizing_grasps(poly, tree)
    t_list = time.perf_counter() - t0
    return {"n": poly.n, "table_s": t_table, "tree_s": t_tree, "tree_mb": mb_tree, "list_s": t_list,
            "peak_mb": _rss_mb() - before, "grasps": grasps}


def _fresh(n: int, jit: bool) -> dict:
    with cf.ProcessPoolExecutor(max_workers=1) as pool:
        return pool.submit(_stages, n, jit).result()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--check", action="store_true", help="also list with CAGING_JIT=0 and compare")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print("| path | n | table s | tree s | tree MB | listing s | grasps | peak MB |")
    print("|---|---|---|---|---|---|---|---|")
    runs = [("compiled walks", True)] + ([("Python walks (CAGING_JIT=0)", False)] if args.check else [])
    results = []
    for label, jit in runs:
        r = _fresh(args.n, jit)
        results.append(r)
        print(f"| {label} | {r['n']} | {r['table_s']:.2f} | {r['tree_s']:.2f} | {r['tree_mb']:.0f} | {r['list_s']:.2f} "
              f"| {len(r['grasps'])} | {r['peak_mb']:.0f} |", flush=True)
    if args.check and results[0]["grasps"] != results[1]["grasps"]:
        raise AssertionError("the compiled listing differs from the Python one")
    if args.check:
        print("listings identical")


if __name__ == "__main__":
    main()
