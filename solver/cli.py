"""The ``caging`` command line.

Each solver family registers its own subcommands from its ``cli`` module, so
that this file stays a thin dispatcher.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Callable, Sequence

from .errors import CagingError, GraspError
from .progress_bar import progress_bar

__all__ = ["main", "build_parser", "parse_floats"]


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
        with progress_bar(args.command, quiet=bool(getattr(args, "json", False))):
            return handler(args)
    except CagingError as exc:
        if getattr(args, "json", False):
            print(json.dumps({"error": exc.to_dict()}, indent=2))
        else:
            print(f"error [{exc.code}]: {exc.message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
