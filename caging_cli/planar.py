"""``caging grasps2d``, ``caging cage2d`` and ``caging demo``."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from solver.drawing.files import add_drawing_options, write_planar
from solver.errors import GraspError

from . import fingers as cli_fingers
from .main import add_numbering_option, parse_floats, positive_float, read_numbered_polygon, start_verdict

__all__ = ["register"]

DEMO_FILE = Path(__file__).resolve().parents[1] / "examples" / "wrench.dxf"


def _grasp_from_args(args: argparse.Namespace) -> dict[str, Any]:
    given = [name for name in ("grasp", "s", "features") if getattr(args, name) is not None]
    if len(given) != 1:
        raise GraspError("bad_grasp", "give exactly one of --grasp x1,y1,x2,y2, --s s1,s2 or --features")
    if args.grasp is not None:
        x1, y1, x2, y2 = parse_floats(args.grasp, 4, "--grasp")
        spec: dict[str, Any] = {"finger1": {"point": (x1, y1)}, "finger2": {"point": (x2, y2)}}
    elif args.s is not None:
        s1, s2 = parse_floats(args.s, 2, "--s")
        spec = {"finger1": {"s": s1}, "finger2": {"s": s2}}
    else:
        fingers = []
        for part in args.features.split(","):
            kind, _, idx = part.partition(":")
            if kind not in ("vertex", "edge") or not idx.isdigit():
                raise GraspError("bad_grasp", f"--features takes vertex:I or edge:J twice, got {part!r}")
            fingers.append({kind: int(idx)})
        if len(fingers) != 2:
            raise GraspError("bad_grasp", "--features takes two features, e.g. vertex:3,edge:10")
        spec = {"finger1": fingers[0], "finger2": fingers[1]}
    if args.snap is not None:
        spec["snap_tolerance"] = args.snap
    return spec


def _fmt_point(p: Any) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"


def print_answer_head(res: dict[str, Any], grasp_name: str, not_caged: str) -> dict[str, Any] | None:
    """Print the notes, the start and the grasp a squeeze (or stretch) ends at; the grasp, or None when uncaged."""
    for note in res["notes"]:
        print(f"note: {note}")
    s = res["start"]
    print(
        f"start: finger 1 {_fmt_point(s['finger1']['point'])}, finger 2 {_fmt_point(s['finger2']['point'])}, "
        f"opening {s['opening']:.6g}"
    )
    g = res["immobilizing_grasp"]
    if not res.get("grasp_caged", True) or g is None:
        print(f"not caged: {not_caged}")
        return None
    print(
        f"{grasp_name}: finger 1 {_fmt_point(g['finger1']['point'])}, finger 2 "
        f"{_fmt_point(g['finger2']['point'])}, opening {g['opening']:.6g}"
    )
    return g


def print_caging_set(c: dict[str, Any], limit: str, grasps: str | None) -> None:
    """One caging set's line: its kind, ``limit`` (the opening inequality), puncture and grasp count."""
    p = c["puncture"]
    count = f", {len(c['grasps'])} {grasps}(s)" if grasps is not None else ""
    print(
        f"{c['kind']:>12} caging set: opening {limit}, puncture at "
        f"{_fmt_point(p['finger1']['point'])} / {_fmt_point(p['finger2']['point'])}{count}"
    )


def _print_cage(res: dict[str, Any]) -> None:
    if print_answer_head(res, "immobilizing grasp", "squeezing from this placement lets the fingers meet") is None:
        return
    for c in res["caging_sets"]:
        print_caging_set(c, f"< {c['max_opening']:.6g}", "immobilizing grasp")
    print(f"escape opening: {res['escape_opening']:.6g}")
    print(start_verdict(res))
    st = res["stats"]
    print(f"nodes explored: {st['nodes_explored']}, tunnel edges: {st['tunnel_edges']}, {st['elapsed_s'] * 1e3:.2f} ms")


def _print_stretch(res: dict[str, Any]) -> None:
    not_caged = "opening the fingers from this placement lets them carry the object off"
    if print_answer_head(res, "stretching grasp", not_caged) is None:
        return
    for c in res["caging_sets"]:
        print_caging_set(c, f"> {c['min_opening']:.6g}", "stretching grasp")
    print(f"escape opening: {res['escape_opening']:.6g}")
    verdict = "caged" if res["caged"] else "NOT caged at its own opening"
    print(f"start {verdict} (stretching: caged while the opening stays above {res['caged_above']:.6g})")


def _refuse_stretch(args: argparse.Namespace) -> None:
    if any(getattr(args, k, None) is not None for k in ("hole", "ring", "radius")):
        raise GraspError(
            "stretch_unsupported", "--stretch takes a boundary grasp or --at points only (no --hole, --ring, --radius)"
        )


def _note_hole(args: argparse.Namespace, res: dict[str, Any]) -> None:
    if getattr(args, "hole", None) is not None:
        from solver.planar.holes import HOLE_NOTE

        res["notes"].append(HOLE_NOTE.format(k=args.hole))


def _cmd_cage2d(args: argparse.Namespace) -> int:
    from solver.planar.cage import cage2d

    if args.stretch:
        _refuse_stretch(args)
    if getattr(args, "ring", None) is not None:
        from .ring import run_cage

        return run_cage(args)
    if cli_fingers.wants_fingers(args):
        return cli_fingers.run_fingers(args)

    poly, report, numbering = read_numbered_polygon(args)
    spec = _grasp_from_args(args)
    if numbering is not None:
        for k, finger in enumerate(("finger1", "finger2"), start=1):
            spec[finger] = numbering.finger(spec[finger], f"finger {k}")
    if args.stretch:
        from solver.planar.stretch import cage2d_stretch

        res = cage2d_stretch(poly, spec, report=report, trace=True).to_dict()
        if args.svg:
            from solver.drawing.stretch2d import render_stretch2d

            Path(args.svg).write_text(render_stretch2d(poly.vertices, res))
        if args.json:
            print(json.dumps(res, indent=2))
        else:
            _print_stretch(res)
        return 0
    res = cage2d(poly, spec, report=report, trace=True).to_dict()
    _note_hole(args, res)
    write_planar(args, poly, res)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        _print_cage(res)
    return 0


def _cmd_grasps2d(args: argparse.Namespace) -> int:
    from solver.planar.listing import critical_points, immobilizing_grasps
    from solver.planar.mergetree import build_merge_tree

    if args.stretch:
        return _stretch_grasps(args)
    if getattr(args, "ring", None) is not None:
        from .ring import run_grasps

        return run_grasps(args)
    poly, _, _ = read_numbered_polygon(args)
    tree = build_merge_tree(poly)
    grasps = critical_points(poly, tree) if args.all_critical else immobilizing_grasps(poly, tree)
    write_planar(args, poly, {"grasps": grasps})
    if args.json:
        print(
            json.dumps(
                {
                    "grasps": grasps,
                    "stats": {
                        "nodes_explored": 0,
                        "nodes_total": tree.nodes_total,
                        "tunnel_edges": 0,
                        "elapsed_s": tree.elapsed_s,
                        "method": "merge_tree",
                    },
                },
                indent=2,
            )
        )
        return 0
    print(
        f"{len(grasps)} {'critical points' if args.all_critical else 'immobilizing grasps'} "
        f"(merge tree over {tree.nodes_total} nodes in {tree.elapsed_s:.3f} s)"
    )
    for g in grasps:
        esc = g.get("escape_opening")
        extra = f"  escape {esc:.6g}" if esc is not None else ""
        print(
            f"{g['critical']:>8} {g['node_type']}  {_fmt_point(g['finger1']['point'])} "
            f"{_fmt_point(g['finger2']['point'])}  opening {g['opening']:.6g}{extra}"
        )
    return 0


def _stretch_grasps(args: argparse.Namespace) -> int:
    import time

    from solver.planar.stretch import stretching_grasps

    _refuse_stretch(args)
    poly, _, _ = read_numbered_polygon(args)
    t0 = time.perf_counter()
    grasps = stretching_grasps(poly)
    elapsed = time.perf_counter() - t0
    if args.json:
        stats = {"nodes_explored": 0, "tunnel_edges": 0, "elapsed_s": elapsed, "method": "search"}
        print(json.dumps({"grasps": grasps, "stats": stats}, indent=2))
        return 0
    print(f"{len(grasps)} stretching immobilizing grasps ({elapsed:.3f} s)")
    for g in grasps:
        print(
            f" maximum VV  {_fmt_point(g['finger1']['point'])} {_fmt_point(g['finger2']['point'])}  "
            f"opening {g['opening']:.6g}  escape {g['escape_opening']:.6g}"
        )
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from solver.planar.cage import cage2d
    from solver.planar.mergetree import build_merge_tree
    from solver.readers2d import read_polygon

    poly, report = read_polygon(str(DEMO_FILE))
    print(
        f"wrench outline: {poly.n} vertices after normalisation ({len(report.changes)} change(s), "
        f"{report.holes_ignored} hole(s) ignored)"
    )
    tree = build_merge_tree(poly)
    grasps = tree.immobilizing_grasps()
    print(f"{len(grasps)} immobilizing grasps, merge tree over {tree.nodes_total} nodes in {tree.elapsed_s:.2f} s")
    best = max((g for g in grasps if g["escape_opening"] is not None), key=lambda g: g["escape_opening"] - g["opening"])
    spec = {"finger1": {"s": best["finger1"]["s"]}, "finger2": {"s": best["finger2"]["s"]}}
    print("the grasp with the widest margin before escape:")
    _print_cage(cage2d(poly, spec, report=report).to_dict())
    return 0


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="DXF/SVG outline, .json vertex list or GeoJSON, .wkt, or inline WKT/JSON")
    p.add_argument(
        "--part", type=int, default=None, help="which outline of a drawing with several (by decreasing area)"
    )
    p.add_argument("--json", action="store_true", help="print JSON (the API's result shape)")
    p.add_argument(
        "--hole",
        type=int,
        default=None,
        metavar="K",
        help="both fingers inside hole K of the outline (0 = the first interior ring; a drawing's by "
        "decreasing area): contact space is that hole's boundary",
    )
    p.add_argument(
        "--ring",
        type=int,
        default=None,
        metavar="K",
        help="finger 1 inside hole K, finger 2 outside the object: caging sets until the object can turn "
        "round and round (--grasp x1,y1,x2,y2 with the first point on the hole; --at x1,y1,x2,y2 anywhere, "
        "the first point in the hole)",
    )


def register(sub: argparse._SubParsersAction) -> None:
    """Add the planar subcommands to the ``caging`` parser."""
    p = sub.add_parser("cage2d", help="caging sets of a polygon around a two-finger grasp")
    _common(p)
    p.add_argument("--grasp", help="finger points x1,y1,x2,y2 (snapped onto the boundary)")
    p.add_argument("--s", help="arc-length parameters s1,s2")
    p.add_argument("--features", help="feature references, e.g. vertex:3,edge:10")
    add_numbering_option(p)
    p.add_argument(
        "--snap", type=positive_float, default=None, help="largest snapping distance for --grasp (object units)"
    )
    add_drawing_options(p)
    cli_fingers.add_options(p)
    p.add_argument("--stretch", action="store_true", help="stretching cage: the fingers push apart (thesis 2.11)")
    p.set_defaults(handler=_cmd_cage2d)

    p = sub.add_parser("grasps2d", help="all immobilizing grasps of a polygon, with escape openings")
    _common(p)
    p.add_argument("--all-critical", action="store_true", help="list every critical point (minima, saddles, maxima)")
    p.add_argument("--stretch", action="store_true", help="list the stretching immobilizing grasps instead")
    add_drawing_options(p)
    p.set_defaults(handler=_cmd_grasps2d)

    p = sub.add_parser("demo", help="solve the bundled wrench outline and print its cages")
    p.set_defaults(handler=_cmd_demo, json=False)
