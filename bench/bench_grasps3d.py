"""What the escape openings cost a 3D grasp listing.

``python -m bench.bench_grasps3d [names...]`` prints, per mesh of
``tests/data/3d``: faces, grasps listed, how many cage, the escape searches
run (grasps answered by another's search need none), the nodes they closed,
and the listing's time without and with escapes (tunnel table included in
the second, built once per mesh).
"""

from __future__ import annotations

import sys
import time

from solver.spatial.contact import ContactSpace3D
from solver.spatial.listing import list_grasps
from solver.spatial.mesh import load_mesh
from tests.datafiles import DATA_3D

DEFAULT = ("7_8ths_cube.stl", "angle_block.STL", "idler_riser.STL")


def row(name: str) -> str:
    mesh, _ = load_mesh(DATA_3D / name)
    t0 = time.perf_counter()
    plain = list_grasps(ContactSpace3D(mesh), escapes=False)
    t1 = time.perf_counter()
    full = list_grasps(ContactSpace3D(mesh))
    t2 = time.perf_counter()
    st = full["stats"]
    caging = sum(1 for g in full["grasps"] if g["caged"])
    assert len(plain["grasps"]) == len(full["grasps"])
    return (f"| {name} | {len(mesh.faces)} | {len(full['grasps'])} | {caging} | {st['searches']} | "
            f"{st['nodes_explored']} | {t1 - t0:.2f} | {t2 - t1:.2f} |")


def main(names: list[str]) -> None:
    print("| mesh | faces | grasps | caging | searches | nodes explored | list s | list + escapes s |")
    print("|---|---|---|---|---|---|---|---|")
    for name in names or DEFAULT:
        print(row(name), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
