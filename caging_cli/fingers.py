"""``caging cage2d --at`` (fingers anywhere) and ``caging cage2d --radius`` (disc fingers).

Kept apart from :mod:`caging_cli.planar` so that the boundary-grasp command
stays as it is; ``cli.register`` adds the options and hands such requests here.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from solver.drawing.files import write_fingers
from solver.errors import GraspError

from .main import parse_floats, positive_float

__all__ = ["add_options", "wants_fingers", "run_fingers"]


def add_options(p: argparse.ArgumentParser) -> None:
    """The options of the two new modes on the ``cage2d`` parser."""
    p.add_argument(
        "--at", help="two finger points x1,y1,x2,y2 anywhere outside the object (disc centres with --radius)"
    )
    p.add_argument(
        "--radius",
        type=positive_float,
        default=None,
        help="disc fingers of this radius; with --grasp the points are contacts on the boundary",
    )
    p.add_argument(
        "--tolerance",
        type=positive_float,
        default=None,
        help="with --radius: width of the certified escape interval (default 1e-6 of the diameter)",
    )


def wants_fingers(args: argparse.Namespace) -> bool:
    """Whether the request is for one of the new modes."""
    return getattr(args, "at", None) is not None or getattr(args, "radius", None) is not None


def _fmt(p: Any) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"


def _print_placement(res: dict[str, Any], ends: str = "closes onto") -> None:
    for note in res["notes"]:
        print(f"note: {note}")
    print(f"opening {res['opening']:.6g}: {'caged' if res['caged'] else 'not caged'}")
    if res["first_contact"] is not None:
        fc = res["first_contact"]
        print(f"first contact: finger {fc['finger']} at {_fmt(fc['point'])} after {fc['travel']:.6g}")
    g = res["immobilizing_grasp"]
    if g is not None:
        print(f"{ends}: {_fmt(g['finger1']['point'])} / {_fmt(g['finger2']['point'])}, opening {g['opening']:.6g}")
    print(f"escape opening: {res['escape_opening']:.6g}")


def _print_stretch_placement(res: dict[str, Any]) -> None:
    _print_placement(res, "opens onto")
    print(f"(stretching: caged while the opening stays above {res['escape_opening']:.6g})")


def _print_discs(res: dict[str, Any]) -> None:
    for note in res["notes"]:
        print(f"note: {note}")
    verdict = {True: "caged", False: "not caged", None: "undecided"}[res["caged"]]
    print(
        f"disc radius {res['finger_radius']:.6g}, centre distance {res['opening']:.6g} "
        f"(gap {res['gap']:.6g}): {verdict}"
    )
    g = res["immobilizing_grasp"]
    if g is not None:
        print(
            f"closes onto centres {_fmt(g['finger1']['centre'])} / {_fmt(g['finger2']['centre'])}, "
            f"centre distance {g['opening']:.6g} (gap {g['gap']:.6g})"
        )
    print(
        f"escape opening in [{res['escape_opening']:.9g}, {res['escape_opening_upper']:.9g}] "
        f"(gap [{res['escape_gap']:.9g}, {res['escape_gap_upper']:.9g}]), width {res['interval_width']:.2g}"
    )
    st = res["stats"]
    print(f"{st['rounds']} refinement round(s), {st['vertices_outer']} outer vertices, {st['elapsed_s'] * 1e3:.1f} ms")


def _placement_polygon(args: argparse.Namespace, hole: int | None, points: dict[str, Any]) -> tuple[Any, Any]:
    """The polygon of ``--at``: the outer ring, or hole K's boundary with ``--hole K`` (both points in it)."""
    from solver.planar.holes import boundary_polygon, hole_containing
    from solver.readers2d import read_rings

    outer, holes = read_rings(args.file, part=args.part)
    poly, report, _ = boundary_polygon(outer, holes, hole)
    for name, p in points.items():
        inside = hole_containing(holes, p, poly.eps)
        if hole is None and inside is not None:
            raise GraspError(
                "finger_in_hole",
                f"{name} at {list(p)} is inside hole {inside}: add --hole {inside} when both fingers are in it",
            )
        if hole is not None and hole_containing([holes[hole]], p, poly.eps) is None:
            raise GraspError("finger_outside_hole", f"{name} at {list(p)} is not inside hole {hole}")
    return poly, report


def run_fingers(args: argparse.Namespace) -> int:
    """Answer ``cage2d --at`` / ``--radius`` and print it."""
    from solver.planar.discs import cage_discs, centre_from_contact
    from solver.planar.placement import cage_placement
    from solver.readers2d import read_polygon

    if args.at is not None and (args.grasp is not None or args.s is not None or args.features is not None):
        raise GraspError("bad_grasp", "give either --at or one of --grasp, --s, --features")
    hole = getattr(args, "hole", None)
    if hole is not None and args.radius is not None:
        raise GraspError("finger_in_hole", "--hole with --radius: disc fingers inside a hole are not supported yet")
    if args.radius is None and getattr(args, "stretch", False):
        from solver.planar.stretch_placement import cage_stretch_placement

        x1, y1, x2, y2 = parse_floats(args.at, 4, "--at")
        poly, report = _placement_polygon(args, None, {"finger1": (x1, y1), "finger2": (x2, y2)})
        res = cage_stretch_placement(poly, (x1, y1), (x2, y2), report=report)
        printer = _print_stretch_placement
    elif args.radius is None:
        x1, y1, x2, y2 = parse_floats(args.at, 4, "--at")
        poly, report = _placement_polygon(args, hole, {"finger1": (x1, y1), "finger2": (x2, y2)})
        res = cage_placement(poly, (x1, y1), (x2, y2), report=report).to_dict()
        printer = _print_placement
    else:
        poly, report = read_polygon(args.file, part=args.part)
        if args.at is not None:
            x1, y1, x2, y2 = parse_floats(args.at, 4, "--at")
            c1, c2 = (x1, y1), (x2, y2)
        elif args.grasp is not None:
            x1, y1, x2, y2 = parse_floats(args.grasp, 4, "--grasp")
            c1 = tuple(centre_from_contact(poly, (x1, y1), args.radius))
            c2 = tuple(centre_from_contact(poly, (x2, y2), args.radius))
        else:
            raise GraspError("bad_grasp", "with --radius give the disc centres (--at) or contact points (--grasp)")
        res = cage_discs(poly, args.radius, c1, c2, tolerance=args.tolerance).to_dict()
        printer = _print_discs
    write_fingers(args, poly, res)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        printer(res)
    return 0
