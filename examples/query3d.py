"""Two fingers around a mesh: is this grasp of a CAD part caged, and up to which opening?

    python examples/query3d.py [mesh.stl]

``solver.spatial.api.solve`` takes the same JSON-shaped request as the service's job kind
``cage3d`` (a mesh file or its vertices and faces, and a grasp) and returns a dict shaped like
the API's ``Cage3DResult``.
"""

from __future__ import annotations

import sys
from pathlib import Path

from solver.spatial.api import solve

ROOT = Path(__file__).resolve().parents[1]
MESH = ROOT / "tests" / "data" / "3d" / "angle_block.STL"
# Two fingers on the part's surface (points are snapped onto it within a small tolerance).
GRASP = {"finger1": {"point": [-0.3345, 0.079, -1.03073]}, "finger2": {"point": [-0.0769381, 0.206178, -1.03073]}}


def main(mesh: str = str(MESH)) -> None:
    res = solve({"mesh": mesh, "grasp": GRASP})
    g = res["immobilizing_grasp"]
    print(f"start opening {res['start']['opening']:.6g}, squeezed onto a grasp of opening {g['opening']:.6g}")
    print(f"caged: {res['caged']} (escape opening {res['escape_opening']:.6g})")
    # The caging sets nest: each holds the part for every opening below its limit.
    for cage in res["caging_sets"]:
        print(f"  {cage['kind']} caging set below {cage['max_opening']:.6g}")
    st = res["stats"]
    print(f"explored {st['nodes_explored']} nodes, tunnels {st['tunnels']}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
