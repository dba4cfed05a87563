"""``caging cage2d --ring K`` and ``caging grasps2d --ring K``: finger 1 in hole K, finger 2 outside."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from solver.errors import GraspError

from .main import parse_floats
from .planar import print_answer_head, print_caging_set

__all__ = ["run_cage", "run_grasps"]


def _tree(args: argparse.Namespace) -> Any:
    from solver.planar.ring import build_ring_tree
    from solver.readers2d import read_rings

    if getattr(args, "hole", None) is not None:
        raise GraspError("bad_grasp", "give --hole K (both fingers in hole K) or --ring K (one in, one out), not both")
    if getattr(args, "radius", None) is not None:
        raise GraspError("bad_grasp", "--radius is not supported with --ring yet")
    if getattr(args, "svg", None) is not None and not hasattr(args, "grasp"):
        raise GraspError("bad_grasp", "--svg with --ring draws a cage2d answer; grasps2d --ring has no drawing yet")
    outer, holes = read_rings(args.file, part=args.part)
    return build_ring_tree(outer, holes, args.ring)


def _fmt(p: Any) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"


def run_cage(args: argparse.Namespace) -> int:
    """Caging sets of the grasp the fingers close onto, until the object can turn round."""
    from solver.planar.ring import ring_cage

    if getattr(args, "features", None) is not None:
        raise GraspError("bad_grasp", "--features is not supported with --ring yet: give --grasp or --s")
    tree = _tree(args)
    if getattr(args, "at", None) is not None:
        return _run_placement(args, tree)
    if (args.grasp is None) == (args.s is None):
        raise GraspError("bad_grasp", "give exactly one of --grasp x1,y1,x2,y2 (finger 1 in the hole) or --s s1,s2")
    if args.grasp is not None:
        x1, y1, x2, y2 = parse_floats(args.grasp, 4, "--grasp")
        spec: dict[str, Any] = {"finger1": {"point": (x1, y1)}, "finger2": {"point": (x2, y2)}}
    else:
        s1, s2 = parse_floats(args.s, 2, "--s")
        spec = {"finger1": {"s": s1}, "finger2": {"s": s2}}
    res = ring_cage(tree, spec, snap_tolerance=args.snap).to_dict()
    if args.svg is not None:
        from solver.drawing.ring2d import render_ring

        Path(args.svg).write_text(render_ring(tree.outer.vertices, tree.hole.vertices, res))
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    if print_answer_head(res, "immobilizing grasp", "closing reaches no immobilizing grasp") is None:
        return 0
    for c in res["caging_sets"]:
        print_caging_set(c, f"< {c['max_opening']:.6g}", None)
    print(f"rotation opening: {res['rotation_opening']:.6g} (the object can turn round and round from there)")
    print(f"start: {'caged' if res['caged'] else 'not caged'} at its own opening")
    return 0


def _run_placement(args: argparse.Namespace, tree: Any) -> int:
    """``--ring K --at x1,y1,x2,y2``: finger 1 anywhere in the hole, finger 2 anywhere outside."""
    from solver.planar.ring_placement import cage_ring_placement

    if args.grasp is not None or args.s is not None:
        raise GraspError("bad_grasp", "give either --at or one of --grasp, --s")
    if args.svg is not None:
        raise GraspError("bad_grasp", "--svg with --ring --at: no drawing of a ring placement yet")
    x1, y1, x2, y2 = parse_floats(args.at, 4, "--at")
    res = cage_ring_placement(tree, (x1, y1), (x2, y2))
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    for note in res["notes"]:
        print(f"note: {note}")
    print(f"opening {res['opening']:.6g}: {'caged' if res['caged'] else 'not caged'} (the object cannot turn round)")
    fc = res["first_contact"]
    print(
        f"first contact: finger {fc['finger']} at {_fmt(fc['point'])} on the {fc['ring']} ring after {fc['travel']:.6g}"
    )
    g = res["immobilizing_grasp"]
    if g is not None:
        print(f"closes onto: {_fmt(g['finger1']['point'])} / {_fmt(g['finger2']['point'])}, opening {g['opening']:.6g}")
    rot = res["rotation_opening"]
    print(
        "rotation opening: none" if rot is None else f"rotation opening: {rot:.6g} (the object turns round from there)"
    )
    return 0


def run_grasps(args: argparse.Namespace) -> int:
    """Every immobilizing grasp with finger 1 in the hole, with its rotation opening."""
    tree = _tree(args)
    grasps = tree.immobilizing_grasps()
    if args.json:
        stats = {
            "nodes_total": int((tree.value < float("inf")).sum()),
            "edges_total": tree.edges_total,
            "elapsed_s": tree.elapsed_s,
            "method": "ring_tree",
        }
        print(json.dumps({"grasps": grasps, "stats": stats}, indent=2))
        return 0
    print(f"{len(grasps)} immobilizing grasps, finger 1 in hole {args.ring} ({tree.elapsed_s:.3f} s)")
    for g in grasps:
        print(
            f"{g['critical']:>8} {g['node_type']}  {_fmt(g['finger1']['point'])} {_fmt(g['finger2']['point'])}  "
            f"opening {g['opening']:.6g}  rotation {g['rotation_opening']:.6g}"
        )
    return 0
