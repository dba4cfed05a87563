"""Benchmark of the 3D tunnel table with and without spatial pruning (issue 13).

For each mesh it builds the complete tunnel table twice in the same run,
each in a fresh process: the reference path (every pair of features
scanned, every retraction ray cast through the whole mesh) and the pruned
path (:mod:`solver.spatial.pruning`, rays cast only as far as the other
finger). It prints, per path, the wall-clock and CPU seconds of the pair
scan and of the ray casts, the candidates and tunnel edges, and the peak
resident memory of the process; with ``--check`` it fails unless the two
tables are identical (``==`` on the arrays). The machine's load average is
printed before and after, since the CPU columns are what to trust when
other jobs share the cores.

The meshes: the data meshes in ``tests/data/3d`` from 3,000 faces up, and
angle_block with every triangle split in four, twice (11,264 faces) and
three times (45,056 faces, the issue's size).

Run::

    python -m bench.bench_spatial_speed --check                    # reference up to 12,000 faces
    python -m bench.bench_spatial_speed --check --reference-max 50000   # the 45,056-face reference too (long)
    python -m bench.bench_spatial_speed --quick --check            # meshes up to 4,000 faces
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import platform
import resource
import time

import numpy as np

from solver.spatial.contact import ContactSpace3D
from solver.spatial.grasps import surface_minima
from solver.spatial.mesh import load_mesh
from solver.spatial.retraction import RayCaster, retraction_targets
from solver.spatial.tunnels import TunnelTable
from tests.datafiles import DATA_3D


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _mesh(name: str):
    if name.startswith("angle_block_x"):
        mesh = load_mesh(DATA_3D / "angle_block.STL")[0]
        for _ in range(int(name.removeprefix("angle_block_x"))):
            mesh = mesh.subdivide()
        return load_mesh(mesh)[0]
    return load_mesh(DATA_3D / name)[0]


def _table_job(name: str, reference: bool) -> dict:
    """In a fresh process: the table of one mesh by one path, timed by phase (the steps of build_tunnel_table)."""
    mesh = _mesh(name)
    space = ContactSpace3D(mesh)
    nf = space.nf
    w0, c0 = time.perf_counter(), _cpu()
    keys = np.asarray(surface_minima(space, prune=not reference), dtype=np.int64)
    w1, c1 = time.perf_counter(), _cpu()
    ordered = np.unique(np.r_[keys, (keys % nf) * nf + keys // nf])
    targets = retraction_targets(space, RayCaster(space.mesh, space.feat.scale), ordered, whole_rays=reference)
    w2, c2 = time.perf_counter(), _cpu()
    src = np.repeat(ordered, [len(t) for t in targets]).astype(np.int64)
    dst = np.fromiter((x for t in targets for x in t), dtype=np.int64, count=len(src))
    return {
        "faces": len(mesh.faces),
        "scan_s": w1 - w0,
        "scan_cpu": c1 - c0,
        "rays_s": w2 - w1,
        "rays_cpu": c2 - c1,
        "candidates": len(keys),
        "table": TunnelTable(src, dst).to_arrays(),
        "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def _run(name: str, reference: bool) -> dict:
    with cf.ProcessPoolExecutor(max_workers=1) as pool:
        return pool.submit(_table_job, name, reference).result()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="meshes up to 4,000 faces")
    ap.add_argument("--check", action="store_true", help="fail unless both paths give the same table")
    ap.add_argument("--reference-max", type=int, default=12000, help="largest mesh (faces) the reference runs on")
    ap.add_argument("--mesh", action="append", help="only these meshes (file names or angle_block_xN)")
    args = ap.parse_args()
    names = args.mesh or [
        "angle_block.STL",
        "octagonal_pocket.stl",
        "busted.STL",
        "torus.STL",
        "angle_block_x2",
        "angle_block_x3",
    ]
    if args.quick:
        names = [n for n in names if n in ("angle_block.STL", "octagonal_pocket.stl", "busted.STL")]
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"python {platform.python_version()}, load average before: {os.getloadavg()}"
    )
    print(
        "| mesh | faces | path | scan s (CPU s) | rays s (CPU s) | total s (CPU s) | candidates | tunnel edges "
        "| peak RSS MB | same table |"
    )
    print("|" + "---|" * 10)
    failed = False
    for name in names:
        new = _run(name, False)
        rows = [("pruned", new)]
        ref = _run(name, True) if new["faces"] <= args.reference_max else None
        if ref is not None:
            rows.insert(0, ("reference", ref))
        same = None
        if ref is not None:
            same = all(np.array_equal(new["table"][k], ref["table"][k]) for k in ("sources", "targets"))
            failed |= args.check and not same
        for path, r in rows:
            total, total_cpu = r["scan_s"] + r["rays_s"], r["scan_cpu"] + r["rays_cpu"]
            mark = "—" if same is None else ("yes" if same else "**NO**")
            print(
                f"| {name} | {r['faces']} | {path} | {r['scan_s']:.1f} ({r['scan_cpu']:.1f}) "
                f"| {r['rays_s']:.1f} ({r['rays_cpu']:.1f}) | {total:.1f} ({total_cpu:.1f}) | {r['candidates']} "
                f"| {len(r['table']['sources'])} | {r['rss_mb']:.0f} | {mark if path == 'pruned' else ''} |",
                flush=True,
            )
    print(f"load average after: {os.getloadavg()}")
    if failed:
        raise SystemExit("the pruned table differs from the reference")


if __name__ == "__main__":
    main()
