"""The ``caging`` command line.

Each solver family registers its own subcommands from its ``cli`` module, so
that this file stays a thin dispatcher.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Callable, Sequence

from .errors import CagingError, GraspError

__all__ = ["main", "build_parser", "parse_floats", "start_verdict"]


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


def start_verdict(res: dict[str, Any]) -> str:
    """The text line saying whether a ``cage2d``/``cage3d`` result's start is caged at its own opening."""
    opening = res["start"]["opening"]
    if res["caged"]:
        return f"start caged: its opening {opening:.6g} is below the escape opening {res['caged_below']:.6g}"
    return (f"start NOT caged at its own opening {opening:.6g}: it closes into the cage once the opening is "
            f"below {res['caged_below']:.6g}")


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every family's subcommands."""
    from service import cli as service_cli  # light: the service itself loads only when `serve` runs

    from .planar import cli as planar_cli
    from .robust3 import cli as robust3_cli
    from .spatial import cli as spatial_cli

    parser = argparse.ArgumentParser(prog="caging", description="Exact caging of polygons and polyhedra.")
    sub = parser.add_subparsers(dest="command", required=True)
    for register in (planar_cli.register, robust3_cli.register, spatial_cli.register, service_cli.register):
        register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``caging`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.handler
    try:
        return handler(args)
    except CagingError as exc:
        if getattr(args, "json", False):
            print(json.dumps({"error": exc.to_dict()}, indent=2))
        else:
            print(f"error [{exc.code}]: {exc.message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
