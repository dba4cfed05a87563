"""``caging robust3 FILE --triad i,j,k [--shape s1,s2,s3] [--json]``."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from solver.drawing.files import add_drawing_options, write_robust3
from solver.errors import GraspError

from .main import add_numbering_option, read_numbered_polygon

__all__ = ["register"]


def _triple(text: str, conv: type, code: str, what: str) -> list:
    try:
        vals = [conv(x) for x in text.split(",")]
    except ValueError:
        raise GraspError(code, f"{what} takes three comma-separated numbers, got {text!r}") from None
    if len(vals) != 3:
        raise GraspError(code, f"{what} takes three comma-separated numbers, got {len(vals)}")
    if not all(math.isfinite(v) for v in vals):
        raise GraspError(code, f"{what} takes finite numbers, got {text!r}")
    return vals


def _print(res: dict[str, Any]) -> None:
    u = res["union"]
    print(f"polygon: {len(res['polygon']['vertices'])} vertices (normalised, counter-clockwise)")
    print(
        f"union: {len(u['triads'])} triad(s) {u['triads']}; {len(u['external'])} external and "
        f"{len(u['internal'])} internal transitions"
    )
    if u["pruned"]:
        print(f"pruned (normals do not span the plane, escape for every shape): {u['pruned']}")
    for q in res.get("queries", []):
        d = q["decided_by"] or {}
        line = f"shape {tuple(round(x, 6) for x in q['shape'])}: {q['verdict']}"
        if q["verdict"] == "escape" and "transition" in d:
            t = d["transition"]
            line += f" (finger {t['finger']} crosses b_{t['bounding_line']} into {tuple(t['to_triad'])})"
        if q["verdict"] == "caging" and d.get("closest"):
            c = d["closest"]
            t = c["transition"]
            line += (
                f" (closest escape: finger {t['finger']} across b_{t['bounding_line']}, slack "
                f"{c['slack']:.4g}, {c['grasp']['kind']} grasp)"
            )
        print(line)
    h = res.get("h")
    if h:
        print(
            f"H on {h['resolution']}^3: {h['samples_inside']} samples, volume {h['volume']:.6g}"
            + (" (touches the grid bounds)" if h["touches_bounds"] else "")
        )
        if h["ball"]["centre"] is not None:
            c = tuple(round(x, 6) for x in h["ball"]["centre"])
            print(
                f"most robust shape (ball centre): {c}, ball radius {h['ball']['radius']:.6g}; "
                f"each distance may drift by {h['cube']['radius']:.6g} (cube half-width)"
            )
        else:
            print("H is empty on this grid")
        if h["may_be_incomplete"]:
            s = h["search"]
            print(
                f"H may be incomplete: {s['missed']} of {s['caging']} caging shapes found by the search lie more "
                "than a cell from every caging sample (raise --resolution)"
            )
    print(f"{res['elapsed_s'] * 1e3:.1f} ms")


def _cmd(args: argparse.Namespace) -> int:
    from service.kinds_robust3 import solve_json as solve

    poly, _, numbering = read_numbered_polygon(args)
    triads = [_triple(t, int, "bad_triad", "--triad") for t in args.triad]
    if numbering is not None:
        triads = [
            [numbering.edge(e, f"--triad {t}", "bad_triad") for e in triad] for t, triad in zip(args.triad, triads)
        ]
    request: dict[str, Any] = {
        "polygon": poly.vertices.tolist(),
        "triads": triads,
        "shapes": [_triple(s, float, "bad_shape", "--shape") for s in args.shape or []],
        "grid": None if args.resolution == 0 else {"resolution": args.resolution},
    }
    res = solve(request)
    write_robust3(args, res)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        _print(res)
    return 0


def register(sub: Any) -> None:
    """Add ``caging robust3`` to the top-level subcommands."""
    p = sub.add_parser(
        "robust3",
        help="robust three-finger caging of a convex polygon",
        description=(
            "Robust three-finger caging (thesis chapter 4): classify hand shapes against a union of "
            "triads and sample its shape-space caging region H. Region i lies beside edge i of the outline "
            "as the file numbers it (--numbering polygon: of the normalised polygon); a triad i,j,k puts fingers 1, 2, 3 in regions i, j, k."
        ),
    )
    p.add_argument("file", help="polygon: DXF/SVG/JSON/WKT file, or WKT/GeoJSON/JSON vertex-list text")
    p.add_argument("--triad", action="append", required=True, metavar="I,J,K", help="a triad of the union (repeatable)")
    p.add_argument("--shape", action="append", metavar="S1,S2,S3", help="a hand shape to classify (repeatable)")
    p.add_argument("--resolution", type=int, default=32, help="grid samples per axis for H (0: skip H)")
    p.add_argument("--part", type=int, default=None, help="which outline of a multi-part drawing")
    add_numbering_option(p)
    p.add_argument("--json", action="store_true", help="print the full JSON result")
    add_drawing_options(p)
    p.set_defaults(handler=_cmd)
