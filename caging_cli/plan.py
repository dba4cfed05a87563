"""``caging plan FILE``: from an outline, a point cloud or a mesh to a ranked grasp plan."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .main import parse_floats, positive_float

__all__ = ["register"]

_CLOUD_SUFFIXES = (".xyz", ".csv", ".txt", ".npy")


def _plane(text: str) -> Any:
    return text if text in ("best_fit", "stable_pose", "xy") else parse_floats(text, 3, "--plane")


def _outline(args: argparse.Namespace) -> tuple[Any, dict[str, Any] | None]:
    """The polygon to plan on and the outline's description (None for an outline file)."""
    from solver.polygon import normalize_polygon

    suffix = Path(args.file).suffix.lower()
    if suffix in _CLOUD_SUFFIXES or args.cloud:
        from solver.scan.clouds import cloud_from_file
        from solver.scan.outline import outline_from_points

        out = outline_from_points(
            cloud_from_file(args.file),
            plane=_plane(args.plane or "best_fit"),
            noise=args.noise,
            tolerance=args.tolerance,
            holes=not args.no_holes,
            density=args.density,
            feature=args.feature,
        )
    elif args.section is not None or args.silhouette:
        from solver.scan.outline import mesh_frame, mesh_section, mesh_silhouette
        from solver.spatial.mesh import load_mesh

        mesh, _ = load_mesh(args.file, repair=args.repair)
        frame = mesh_frame(mesh, _plane(args.plane or "xy"))
        out = (
            mesh_silhouette(mesh, frame, args.tolerance)
            if args.silhouette
            else mesh_section(mesh, frame, args.section, args.tolerance)
        )
    else:
        from solver.readers2d import read_polygon

        poly, _ = read_polygon(args.file, part=args.part)
        return poly, None
    poly, _ = normalize_polygon(out.vertices, holes=len(out.holes))
    return poly, out.to_dict()


def _cmd_plan(args: argparse.Namespace) -> int:
    from solver.formats import MESH_FORMATS, format_from_name

    if format_from_name(args.file) in MESH_FORMATS and not args.cloud and args.section is None and not args.silhouette:
        return _plan3d(args)
    from solver.plan.ranking import plan2d

    poly, outline = _outline(args)
    eps = args.eps if args.eps is not None else (outline["eps"] if outline else 0.0)
    res = plan2d(poly, eps=eps, top=args.top, samples=args.samples)
    res["outline"] = outline
    if args.svg:
        from solver.drawing.plan2d import render_plan2d

        Path(args.svg).write_text(render_plan2d(poly.vertices, res))
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    if outline:
        print(
            f"outline: {len(outline['vertices'])} vertices by {outline['method']}, eps {outline['eps']:.4g} "
            f"({outline['eps_kind']}), {len(outline['holes'])} hole(s) kept (the planar solver uses the outer ring)"
        )
    print(f"{len(res['grasps'])} caging grasps, ranked by {res['score']}")
    for e in res["grasps"]:
        g, w = e["grasp"], e["opening_window"]
        band = e["band"]
        extra = (
            ""
            if band is None
            else (
                f"  eps {band['eps']:.3g}: guaranteed below {band['escape_lower']:.6g}"
                if band["guaranteed"]
                else f"  eps {band['eps']:.3g}: NOT guaranteed"
            )
        )
        print(
            f"{e['rank']:>3}  fingers ({g['finger1']['point'][0]:.6g}, {g['finger1']['point'][1]:.6g}) "
            f"({g['finger2']['point'][0]:.6g}, {g['finger2']['point'][1]:.6g})  open within [{w[0]:.6g}, {w[1]:.6g})"
            f"  survives eps {e['eps_survived']:.3g}  capture area {e['capture_area']:.4g}{extra}"
        )
        check = e["caging_sets"][0].get("check") if e["caging_sets"] else None
        if check:
            coverage = "none found" if check["coverage"] is None else f"{check['coverage']:.1%}"
            print(
                f"       capture regions (sampled): {check['inside_ok']}/{check['inside_total']} placements in them caged "
                f"onto the grasp; they hold {coverage} of {check['caging_in_window']} caging placements sampled nearby"
            )
    return 0


def _plan3d(args: argparse.Namespace) -> int:
    """Meshes: the caging 3D grasps (the ``grasps3d`` listing), widest margin first."""
    from solver.spatial.api import solve
    from solver.spatial.table_cache import cached_table

    res = solve(
        {
            "mesh": args.file,
            "operation": "grasps",
            "repair": args.repair,
            "escapes": True,
            "caging_only": True,
            "options": {"complete_tunnels": None},
        },
        table_source=cached_table,
        table_option="--tunnel-table",
    )
    res["grasps"].sort(key=lambda g: -(g["escape_opening"] - g["opening"]) if g["escape_opening"] is not None else 0.0)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"{len(res['grasps'])} caging 3D grasps, widest escape margin first")
    for k, g in enumerate(res["grasps"]):
        p1, p2 = g["finger1"]["point"], g["finger2"]["point"]
        print(
            f"{k + 1:>3}  ({p1[0]:.6g}, {p1[1]:.6g}, {p1[2]:.6g}) ({p2[0]:.6g}, {p2[1]:.6g}, {p2[2]:.6g})  "
            f"open within [{g['opening']:.6g}, {g['escape_opening']:.6g})"
        )
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``caging plan``."""
    p = sub.add_parser("plan", help="a ranked grasp plan from an outline, a point cloud or a mesh")
    p.add_argument(
        "file",
        help="outline (DXF/SVG/JSON/GeoJSON/WKT), cloud (.xyz/.csv/.txt/.npy, or .ply with --cloud) "
        "or mesh (STL/OBJ/PLY: 3D grasps, or --section/--silhouette for a 2D plan)",
    )
    p.add_argument("--part", type=int, default=None, help="which outline of a drawing with several")
    p.add_argument("--cloud", action="store_true", help="read the file as a point cloud (e.g. a .ply of points)")
    p.add_argument(
        "--plane",
        default=None,
        help="projection: best_fit (clouds' default), stable_pose, xy (meshes' default) or a normal x,y,z",
    )
    p.add_argument(
        "--section",
        type=float,
        default=None,
        help="mesh: plan on the cross-section at this height above its lowest point",
    )
    p.add_argument("--silhouette", action="store_true", help="mesh: plan on its silhouette along the plane normal")
    p.add_argument("--noise", type=float, default=0.0, help="cloud: the scanner's point error delta")
    p.add_argument(
        "--density",
        type=positive_float,
        default=None,
        help="cloud: stated sampling density r (every point of the true outline within r of a sample)",
    )
    p.add_argument(
        "--feature",
        type=positive_float,
        default=None,
        help="cloud: stated feature size rho (no slot narrower than 2 rho); with --density eps is conditional",
    )
    p.add_argument("--no-holes", action="store_true", help="cloud: outline without holes")
    p.add_argument(
        "--tolerance",
        type=positive_float,
        default=None,
        help="outline simplification tolerance (default 0.1%% of its size)",
    )
    p.add_argument(
        "--eps",
        type=float,
        default=None,
        help="boundary error to plan for (default: the outline's eps; 0 for an outline file)",
    )
    p.add_argument(
        "--top", type=int, default=5, help="grasps (by margin) that get the eps bisection and capture regions"
    )
    p.add_argument("--samples", type=int, default=0, help="sampling check of each detailed grasp's capture regions")
    p.add_argument("--repair", action="store_true", help="mesh: repair what trimesh can")
    p.add_argument("--json", action="store_true", help="print the Plan2DResult JSON")
    p.add_argument("--svg", metavar="FILE", default=None, help="also write the plan's drawing (SVG)")
    p.set_defaults(handler=_cmd_plan)
