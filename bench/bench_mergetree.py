"""Benchmark of the 2D merge tree build (issue 13): compiled kernels against the NumPy/Python build.

For random stars (``bench.shapes.star_polygon``, the shapes of ``bench_planar``) and a rough
outline like a scan (``bench_rough.outline``) it builds the merge tree in a fresh process per
row, so that the peak resident memory can be read from the operating system, and prints:
the compiled build's time and peak memory above the process's start, the time of loading the
kernels from numba's disk cache in that process (paid once per process, not per tree), and
the reference build (``CAGING_JIT=0``) side by side where it finishes in reasonable time.
``--check`` fails unless both builds give the same arrays (every array of ``to_arrays``).

Run::

    python -m bench.bench_mergetree                     # n = 1000, 2000, 5000, 10000
    python -m bench.bench_mergetree --n 1000 5000 --check
    python -m bench.bench_mergetree --n 20000            # about 12 GB: see docs/performance.md
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import platform
import resource
import time

import numpy as np

from bench.bench_rough import outline
from bench.shapes import star_polygon

REFERENCE_MAX_N = 5000
"""Largest n the reference build runs at (about 25 s and 2.3 GB at n = 5000)."""


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _vertices(shape: str, n: int) -> np.ndarray:
    return outline(n) if shape == "rough" else star_polygon(n)


def _build(shape: str, n: int, jit: bool, keep: bool) -> dict:
    """In a fresh process: load the kernels (compiled rows), then build once; times, memory, arrays."""
    if not jit:
        os.environ["CAGING_JIT"] = "0"
    import solver.planar.mergetree as mergetree
    from solver.planar import build_merge_tree
    from solver.polygon import Polygon

    load_s = None
    if jit:
        t0 = time.perf_counter()
        saved = mergetree.COMPILED_BUILD_MIN
        mergetree.COMPILED_BUILD_MIN = 0
        build_merge_tree(Polygon(star_polygon(12)))
        mergetree.COMPILED_BUILD_MIN = saved
        load_s = time.perf_counter() - t0
    poly = Polygon(_vertices(shape, n))
    before = _rss_mb()
    t0 = time.perf_counter()
    tree = build_merge_tree(poly)
    elapsed = time.perf_counter() - t0
    out = {
        "s": elapsed,
        "mb": _rss_mb() - before,
        "load_s": load_s,
        "leaves": int(tree._t.leaf_min.size),
        "grasps": int(tree._t.immobilizing.size),
    }
    if keep:
        out["arrays"] = tree.to_arrays()
    return out


def _fresh(shape: str, n: int, jit: bool, keep: bool) -> dict:
    with cf.ProcessPoolExecutor(max_workers=1) as pool:
        return pool.submit(_build, shape, n, jit, keep).result()


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(a[k].dtype == b[k].dtype and np.array_equal(a[k], b[k]) for k in a)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, nargs="+", default=[1000, 2000, 5000, 10000])
    ap.add_argument("--shape", choices=["star", "rough"], nargs="+", default=["star", "rough"])
    ap.add_argument("--check", action="store_true", help="fail unless both builds give the same arrays")
    ap.add_argument("--reference-max-n", type=int, default=REFERENCE_MAX_N)
    args = ap.parse_args(argv)
    print(f"# {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(
        f"{'shape':<6} {'n':>6} {'leaves':>9} {'grasps':>8} {'build s':>8} {'peak MB':>8} {'load s':>7} "
        f"{'ref s':>8} {'ref MB':>8} {'ratio':>6} {'same':>5}"
    )
    failed = False
    for shape in args.shape:
        for n in args.n:
            ref = None
            run_ref = n <= args.reference_max_n
            got = _fresh(shape, n, True, args.check and run_ref)
            if run_ref:
                ref = _fresh(shape, n, False, args.check)
            same = "-"
            if args.check and ref is not None:
                ok = _same(got.pop("arrays"), ref.pop("arrays"))
                same = "yes" if ok else "NO"
                failed |= not ok
            ref_s = f"{ref['s']:8.2f}" if ref else f"{'-':>8}"
            ref_mb = f"{ref['mb']:8.0f}" if ref else f"{'-':>8}"
            ratio = f"{ref['s'] / got['s']:6.1f}" if ref else f"{'-':>6}"
            print(
                f"{shape:<6} {n:>6} {got['leaves']:>9} {got['grasps']:>8} {got['s']:8.2f} {got['mb']:8.0f} "
                f"{got['load_s']:7.2f} {ref_s} {ref_mb} {ratio} {same:>5}",
                flush=True,
            )
    print(
        "build = compiled build_merge_tree (kernels already loaded); peak MB = peak resident memory above the "
        "process's start; load = loading the kernels from numba's disk cache (once per process); ref = the same "
        "build with CAGING_JIT=0 in another fresh process; same = every array of to_arrays equal (--check)"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
