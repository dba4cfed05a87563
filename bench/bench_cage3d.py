"""Benchmark of the 3D two-finger solver (issue 4).

For the meshes in ``tests/data/3d``, spools of the test polygons and a
synthetic mesh of 45,056 faces (angle_block with every triangle split in
four, three times: the same solid, so the same answer) it prints, per mesh:
the lazy query from one immobilizing grasp (a cold contact space:
placement, squeeze, search, interpretation; best of three; the mesh's
features, built once per mesh like loading it, are the "prep" column, and
its tunnel table, built once per mesh where a query uses it by default, the
"table" column), nodes explored against the
nodes of the whole graph (counted without building it), polychora evaluated
against all ``F**2``, the query's peak Python memory (tracemalloc), and side
by side the baseline that builds the whole graph first (all polychora, CSR
adjacency, tunnel edges of every local minimum both ways) and then runs the same
search, in a fresh process, with its time and peak resident memory. Every baseline answer is checked
against the lazy one.

Run::

    python -m bench.bench_cage3d            # everything (several minutes on 2 cores)
    python -m bench.bench_cage3d --quick    # data meshes up to 1,600 faces and two spools
    python -m bench.bench_cage3d --spools   # the spool comparison: 2D vs 3D escape openings
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import platform
import resource
import time
import tracemalloc

import numpy as np

from solver.search import best_first, interpret
from solver.spatial.cage import cage3d
from solver.spatial.contact import ContactSpace3D
from solver.spatial.full import FullGraph3D
from solver.spatial.graph import CagingGraph3D
from solver.spatial.grasp import place_grasp, squeeze
from solver.spatial.grasps import count_nodes, immobilizing_grasps
from solver.spatial.mesh import load_mesh
from solver.spatial.synthetic import spool
from solver.spatial.tunnels import build_tunnel_table, wants_table
from tests.datafiles import DATA_3D

DATA = DATA_3D
BASELINE_MAX_FACES = 800
COUNT_MAX_FACES = 9000
SPOOLS = {
    "spool_u": [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)],
    "spool_comb": [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)],
}


def _grasp(mesh, space):
    """One immobilizing grasp that the query will start from (found once, outside the timing)."""
    c = mesh.centroid
    points = [mesh.vertices[pick(mesh.vertices[:, k])] for k in range(3) for pick in (np.argmin, np.argmax)]
    for ray in np.vstack([np.eye(3), np.array([[1, 1, 1], [1, -1, 1], [-1, 1, 1], [1, 1, -1]]) / np.sqrt(3)]):
        hits, _, _ = mesh.ray.intersects_location([c - 2 * space.feat.scale * ray], [ray])
        points.extend(hits)
    best = None
    for p in points:
        for g in immobilizing_grasps(space, near=p, radius=0.04 * space.feat.scale)["grasps"][:6]:
            res = cage3d(mesh, _spec(g), space=space, trace=False)
            if best is None or (res.caged and not best[1]):
                best = (g, res.caged)
            if res.caged:
                return g
    return best[0] if best else None


def _spec(g):
    return {"finger1": {"point": g["finger1"]["point"]}, "finger2": {"point": g["finger2"]["point"]}}


def _baseline_job(vertices: np.ndarray, faces: np.ndarray, grasp: dict) -> tuple[float, float, float | None, int]:
    """In a fresh process: build the whole graph, search it; (seconds, peak MB above start, sigma_esc, nodes)."""
    import trimesh

    mesh = trimesh.Trimesh(vertices, faces, process=False)
    before = _rss_mb()
    t0 = time.perf_counter()
    sp = ContactSpace3D(mesh)
    full = FullGraph3D(sp)
    lazy = CagingGraph3D(ContactSpace3D(mesh, sp.feat))
    node, _ = squeeze(lazy, place_grasp(lazy.space, _spec(grasp)))
    closed = best_first(full, node)
    esc = interpret(closed, full, sp.eps).escape_opening
    return time.perf_counter() - t0, _rss_mb() - before, esc, full.n_nodes


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _row(name, mesh, grasp, baseline: bool, count: bool):
    t0 = time.perf_counter()
    feat = ContactSpace3D(mesh).feat
    prep_s = time.perf_counter() - t0
    table, table_s = None, None
    if wants_table(len(mesh.faces), None):
        t0 = time.perf_counter()
        table = build_tunnel_table(ContactSpace3D(mesh, feat))
        table_s = time.perf_counter() - t0
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        res = cage3d(mesh, _spec(grasp), space=ContactSpace3D(mesh, feat), trace=False, tunnel_table=table)
        times.append(time.perf_counter() - t0)
    tracemalloc.start()
    cage3d(mesh, _spec(grasp), space=ContactSpace3D(mesh, feat), trace=False, tunnel_table=table)
    lazy_peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    F = len(mesh.faces)
    row = {
        "mesh": name, "faces": F, "caged": res.caged, "prep_s": prep_s, "table_s": table_s,
        "tunnels": res.stats["tunnels"],
        "sigma0": res.immobilizing_grasp["opening"] if res.immobilizing_grasp else float("nan"),
        "esc": res.escape_opening, "lazy_s": min(times), "explored": res.stats["nodes_explored"],
        "total": count_nodes(ContactSpace3D(mesh, feat)) if count else None,
        "poly": res.stats["polychora_evaluated"], "lazy_mb": lazy_peak, "base_s": None, "base_mb": None, "agree": None,
    }
    if baseline:
        with cf.ProcessPoolExecutor(max_workers=1) as pool:
            secs, mb, esc, n = pool.submit(_baseline_job, np.asarray(mesh.vertices), np.asarray(mesh.faces),
                                           grasp).result()
        row.update(base_s=secs, base_mb=mb, total=n)
        mine = res.escape_opening
        row["agree"] = (esc is None and mine is None) or (
            esc is not None and mine is not None and abs(esc - mine) <= 1e-12 * max(1.0, esc))
    return row


def spool_table() -> None:
    """The spool comparison: 2D escape openings of the test polygons against their spools' 3D ones."""
    from solver.planar import cage2d
    from solver.planar import immobilizing_grasps as grasps2d
    from solver.polygon import normalize_polygon
    from tests.solver.spatial.shapes import SPOOL_POLYGONS

    print("| polygon | vertices | spool faces | grasp opening | 2D σ_esc | 3D σ_esc | abs. difference "
          "| 3D nodes | 3D s |")
    print("|" + "---|" * 9)
    for name, ring in SPOOL_POLYGONS.items():
        poly, _ = normalize_polygon(ring)
        mesh, _ = load_mesh(spool(np.asarray(ring, dtype=float)))
        space = ContactSpace3D(mesh)
        for g in grasps2d(poly):
            p1, p2 = g["finger1"]["point"], g["finger2"]["point"]
            r2 = cage2d(poly, {"finger1": {"point": p1}, "finger2": {"point": p2}})
            t0 = time.perf_counter()
            r3 = cage3d(mesh, {"finger1": {"point": (*p1, 0.5)}, "finger2": {"point": (*p2, 0.5)}},
                        space=ContactSpace3D(mesh, space.feat), trace=False)
            dt = time.perf_counter() - t0
            diff = abs(r3.escape_opening - r2.escape_opening)
            print(f"| {name} | {len(ring)} | {len(mesh.faces)} | {g['opening']:.6g} | {r2.escape_opening:.15g} "
                  f"| {r3.escape_opening:.15g} | {diff:.1e} | {r3.stats['nodes_explored']} | {dt:.3f} |", flush=True)


def _fmt(v, spec):
    return "—" if v is None else format(v, spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--spools", action="store_true", help="print the spool comparison table only")
    args = ap.parse_args()
    if args.spools:
        spool_table()
        return
    cases = []
    for path in sorted(DATA.iterdir()):
        mesh, _ = load_mesh(path)
        if args.quick and len(mesh.faces) > 1600:
            continue
        cases.append((path.name, mesh))
    for name, poly in SPOOLS.items():
        cases.append((name, load_mesh(spool(np.asarray(poly, dtype=float)))[0]))
    if not args.quick:
        block = load_mesh(DATA / "angle_block.STL")[0]
        cases.append(("angle_block_subdivided_x3", load_mesh(block.subdivide().subdivide().subdivide())[0]))
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    head = ("| mesh | faces | prep s | table s | tunnels | caged | σ0 | σ_esc | query s | nodes explored / total "
            "| polychora / F² | query MB | baseline s | baseline MB | same answer |")
    print(head)
    print("|" + "---|" * 15)
    chosen = {}
    for name, mesh in cases:
        space = ContactSpace3D(mesh)
        if name.endswith("_subdivided_x3"):
            g = chosen[name.removesuffix("_subdivided_x3") + ".STL"]  # the original's grasp
        else:
            g = _grasp(mesh, space)
            chosen[name] = g
        if g is None:
            print(f"| {name} | {len(mesh.faces)} | no immobilizing grasp found near the probes |" + " |" * 12)
            continue
        F = len(mesh.faces)
        r = _row(name, mesh, g, baseline=F <= BASELINE_MAX_FACES, count=F <= COUNT_MAX_FACES)
        tot = f"{r['explored']} / {_fmt(r['total'], 'd')}"
        if r["total"]:
            tot += f" ({100 * r['explored'] / r['total']:.3f} %)"
        print(f"| {name} | {F} | {r['prep_s']:.2f} | {_fmt(r['table_s'], '.2f')} | {r['tunnels']} | {r['caged']} "
              f"| {r['sigma0']:.6g} | {_fmt(r['esc'], '.6g')} "
              f"| {r['lazy_s']:.3f} | {tot} | {r['poly']} / {F * F} | {r['lazy_mb']:.1f} | {_fmt(r['base_s'], '.2f')} "
              f"| {_fmt(r['base_mb'], '.0f')} | {_fmt(r['agree'], '')} |", flush=True)


if __name__ == "__main__":
    main()
