"""``caging cage3d`` and ``caging grasps3d``: two fingers around a mesh."""

from __future__ import annotations

import argparse
import json
from typing import Any

from solver.drawing.files import add_drawing_options, write_mesh
from solver.errors import GraspError

from .main import parse_floats, positive_float, start_verdict

__all__ = ["register"]


def _p(p: Any) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g})"


def _print_cage(res: dict[str, Any]) -> None:
    for note in res["notes"]:
        print(f"note: {note}")
    s = res["start"]
    print(
        f"start: finger 1 {_p(s['finger1']['point'])}, finger 2 {_p(s['finger2']['point'])}, opening {s['opening']:.6g}"
    )
    g = res["immobilizing_grasp"]
    if g is None:
        print("not caged: squeezing from this placement lets the fingers meet")
        return
    print(
        f"immobilizing grasp ({g['node_type']}): finger 1 {_p(g['finger1']['point'])}, "
        f"finger 2 {_p(g['finger2']['point'])}, opening {g['opening']:.6g}"
    )
    for c in res["caging_sets"]:
        p = c["puncture"]
        print(
            f"{c['kind']:>12} caging set: opening < {c['max_opening']:.6g}, puncture at "
            f"{_p(p['finger1']['point'])} / {_p(p['finger2']['point'])} ({p['critical']['type']}), "
            f"{len(c['grasps'])} immobilizing grasp(s)"
        )
    if res["escape_opening"] is not None:
        print(f"escape opening: {res['escape_opening']:.6g}" + ("" if res["grasp_caged"] else " (not caged)"))
    if res["grasp_caged"]:
        print(start_verdict(res))
    st = res["stats"]
    print(
        f"nodes explored: {st['nodes_explored']}, polychora: {st['polychora_evaluated']}, "
        f"tunnel edges: {st['tunnel_edges']} ({st['tunnels']}), {st['elapsed_s'] * 1e3:.1f} ms"
    )


def _cmd_cage3d(args: argparse.Namespace) -> int:
    from solver.spatial.api import solve
    from solver.spatial.table_cache import cached_table

    x1, y1, z1, x2, y2, z2 = parse_floats(args.grasp, 6, "--grasp")
    grasp: dict[str, Any] = {"finger1": {"point": (x1, y1, z1)}, "finger2": {"point": (x2, y2, z2)}}
    if args.snap is not None:
        grasp["snap_tolerance"] = args.snap
    res = solve(
        {
            "mesh": args.mesh,
            "grasp": grasp,
            "repair": args.repair,
            "options": {"tunnels": not args.no_tunnels, "trace": args.json, "complete_tunnels": args.tunnel_table},
        },
        table_source=cached_table,
        table_option="--tunnel-table",
    )
    if args.svg or args.glb:
        from solver.spatial.mesh import load_mesh

        write_mesh(args, load_mesh(args.mesh, repair=args.repair)[0], res)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        _print_cage(res)
    return 0


def _cmd_grasps3d(args: argparse.Namespace) -> int:
    from solver.spatial.api import solve
    from solver.spatial.table_cache import cached_table

    request: dict[str, Any] = {
        "mesh": args.mesh,
        "operation": "grasps",
        "repair": args.repair,
        "escapes": not args.no_escapes,
        "caging_only": args.caging,
        "options": {"complete_tunnels": args.tunnel_table},
    }
    if args.radius is not None and args.near is None:
        raise GraspError("bad_grasp", "--radius needs --near")
    if args.near is not None:
        request["near"] = parse_floats(args.near, 3, "--near")
        request["radius"] = args.radius
    res = solve(request, table_source=cached_table, table_option="--tunnel-table")
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    for note in res["notes"]:
        print(f"note: {note}")
    for g in res["grasps"]:
        esc = g["escape_opening"]
        verdict = "" if g["caged"] is None else ("  caged" if g["caged"] else "  not caged")
        print(
            f"{g['opening']:.6g}  {g['node_type']}  {_p(g['finger1']['point'])}  {_p(g['finger2']['point'])}"
            + (f"  escape {esc:.6g}" if esc is not None else "")
            + verdict
            + (f"  (plateau of {g['plateau_size']})" if g["plateau_size"] > 1 else "")
        )
    what = "caging immobilizing grasp(s)" if args.caging else "immobilizing grasp(s)"
    print(f"{len(res['grasps'])} {what}, {res['stats']['elapsed_s']:.2f} s")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``cage3d`` and ``grasps3d`` subcommands."""
    p = sub.add_parser("cage3d", help="two-finger caging sets of a closed triangle mesh around a grasp")
    p.add_argument("mesh", help="STL, OBJ, PLY or OFF file")
    p.add_argument("--grasp", required=True, help="x1,y1,z1,x2,y2,z2: the two finger points (snapped to the surface)")
    p.add_argument(
        "--snap", type=positive_float, default=None, help="largest snapping distance (default 0.1%% of the size)"
    )
    p.add_argument("--repair", action="store_true", help="merge vertices, fix winding and inversion, and report it")
    p.add_argument("--no-tunnels", action="store_true", help="ignore tunnel edges (to show they matter)")
    table = p.add_mutually_exclusive_group()
    table.add_argument(
        "--tunnel-table",
        dest="tunnel_table",
        action="store_const",
        const=True,
        default=None,
        help="build the mesh's tunnel table (all tunnel edges, crossable both ways) whatever its "
        "size (default: up to 10,000 faces)",
    )
    table.add_argument(
        "--forward-tunnels",
        dest="tunnel_table",
        action="store_const",
        const=False,
        help="generate tunnel edges only from the nodes the search expands (no table)",
    )
    p.add_argument("--json", action="store_true", help="print the Cage3DResult JSON (with the closed-list trace)")
    add_drawing_options(p, glb=True)
    p.set_defaults(handler=_cmd_cage3d)
    q = sub.add_parser("grasps3d", help="immobilizing two-finger grasps of a mesh (all, or near a point)")
    q.add_argument("mesh")
    q.add_argument("--near", default=None, help="x,y,z: only grasps with a finger near this point")
    q.add_argument("--radius", type=positive_float, default=None, help="with --near (default 5%% of the size)")
    q.add_argument("--caging", action="store_true", help="only the grasps that are squeezing cages")
    q.add_argument(
        "--no-escapes",
        action="store_true",
        help="skip each grasp's escape search (faster; no escape opening, no caged verdict)",
    )
    q.add_argument(
        "--tunnel-table",
        dest="tunnel_table",
        action="store_const",
        const=True,
        default=None,
        help="use the mesh's tunnel table for the escape searches whatever its size",
    )
    q.add_argument("--repair", action="store_true")
    q.add_argument("--json", action="store_true")
    q.set_defaults(handler=_cmd_grasps3d)
