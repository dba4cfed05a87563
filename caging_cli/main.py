"""The ``caging`` command line.

Each solver family registers its own subcommands from its module of this
package, so that this file stays a thin dispatcher.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable, Sequence
from typing import Any

from solver.errors import CagingError, GraspError
from solver.progress_bar import progress_bar

__all__ = [
    "main",
    "build_parser",
    "parse_floats",
    "positive_float",
    "join_negative_values",
    "start_verdict",
    "add_numbering_option",
    "read_numbered_polygon",
]


def parse_floats(text: str, count: int, what: str) -> list[float]:
    """Parse ``count`` comma-separated numbers of a command-line option.

    Raises
    ------
    GraspError
        ``bad_grasp`` naming the option when the text is not ``count`` numbers.
    """
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise GraspError("bad_grasp", f"{what} must be {count} comma-separated numbers, got {text!r}") from None
    if len(vals) != count:
        raise GraspError("bad_grasp", f"{what} must be {count} comma-separated numbers, got {len(vals)}")
    return vals


def positive_float(text: str) -> float:
    """An ``argparse`` type: a finite number above zero (``--snap``, ``--radius``)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text!r}")
    return value


_NEGATIVE_LIST = re.compile(
    r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?:,\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)*$"
)
"""A comma-separated list of numbers whose first is negative, e.g. ``-0.3,0.07,-0.4``."""


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """Rewrite ``--opt -1,2,3`` as ``--opt=-1,2,3``.

    argparse takes a token that starts with ``-`` for an option unless it is a
    single negative number, so a coordinate list that starts with a negative
    number needed the ``=`` form. No option of ``caging`` starts with a digit,
    so a token that is a list of numbers is always a value.
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok == "--":
            out.extend(argv[i:])
            break
        if tok.startswith("--") and "=" not in tok and i + 1 < len(argv) and _NEGATIVE_LIST.match(argv[i + 1]):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


def start_verdict(res: dict[str, Any]) -> str:
    """The text line saying whether a ``cage2d``/``cage3d`` result's start is caged at its own opening."""
    opening = res["start"]["opening"]
    if res["caged"]:
        return f"start caged: its opening {opening:.6g} is below the escape opening {res['caged_below']:.6g}"
    return (
        f"start NOT caged at its own opening {opening:.6g}: it closes into the cage once the opening is "
        f"below {res['caged_below']:.6g}"
    )


def add_numbering_option(p: argparse.ArgumentParser) -> None:
    """``--numbering``: whether feature references count the file's vertices or the normalised polygon's."""
    p.add_argument(
        "--numbering",
        choices=("file", "polygon"),
        default="file",
        help="what vertex and edge indices and arc lengths count: the outline as written in the file "
        "(default: its vertex order, start and direction) or the normalised polygon of the answer",
    )


def read_numbered_polygon(args: argparse.Namespace) -> tuple[Any, Any, Any]:
    """The polygon of ``args.file``, its report, and the translation of references (None for ``--numbering polygon``).

    With ``args.hole`` set, the polygon is that hole's boundary (:func:`solver.planar.holes.hole_polygon`) and
    the references count the hole's ring as the file writes it.
    """
    from solver.numbering import PolygonNumbering
    from solver.planar.holes import boundary_polygon
    from solver.readers2d import read_rings

    outer, holes = read_rings(args.file, part=args.part)
    poly, report, ring = boundary_polygon(outer, holes, getattr(args, "hole", None))
    numbering = (
        PolygonNumbering(ring, poly.vertices, report.index_map)
        if getattr(args, "numbering", "polygon") == "file"
        else None
    )
    return poly, report, numbering


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every family's subcommands."""
    from . import plan as plan_cli
    from . import planar as planar_cli
    from . import robust3 as robust3_cli
    from . import serve as service_cli
    from . import spatial as spatial_cli

    parser = argparse.ArgumentParser(prog="caging", description="Exact caging of polygons and polyhedra.")
    sub = parser.add_subparsers(dest="command", required=True)
    for register in (
        planar_cli.register,
        robust3_cli.register,
        spatial_cli.register,
        plan_cli.register,
        service_cli.register,
    ):
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``caging`` console script."""
    parser = build_parser()
    args = parser.parse_args(join_negative_values(sys.argv[1:] if argv is None else list(argv)))
    handler: Callable[[argparse.Namespace], int] = args.handler
    try:
        with progress_bar(args.command, quiet=bool(getattr(args, "json", False))):
            return handler(args)
    except CagingError as exc:
        if getattr(args, "json", False):
            print(json.dumps({"error": exc.to_dict()}, indent=2))
        else:
            print(f"error [{exc.code}]: {exc.message}", file=sys.stderr)
        return 2
