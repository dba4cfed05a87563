"""``--svg FILE`` and ``--glb FILE`` of the CLI: which drawings each command writes.

* ``cage2d``: the polygon drawing and the contact-space plot, side by side; with ``--at`` or
  ``--radius``, the fingers-anywhere or disc-finger drawing.
* ``grasps2d``: the polygon with every grasp and the grasps on the torus.
* ``cage3d``: the SVG projection; ``--glb``: the binary glTF scene.
* ``robust3``: regions, placement regions and slices of ``H``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

__all__ = ["add_drawing_options", "write_planar", "write_fingers", "write_mesh", "write_robust3"]


def add_drawing_options(parser: argparse.ArgumentParser, glb: bool = False) -> None:
    """Add ``--svg FILE`` (and ``--glb FILE``) to a subcommand."""
    parser.add_argument("--svg", metavar="FILE", default=None, help="also write a drawing of the answer (SVG)")
    if glb:
        parser.add_argument(
            "--glb", metavar="FILE", default=None, help="also write the answer as a 3D scene (binary glTF)"
        )


def write_planar(args: argparse.Namespace, poly: Any, result: dict[str, Any]) -> None:
    """Write ``--svg`` of a ``cage2d`` or ``grasps2d`` answer.

    ``poly`` is the polygon the answer is about: the normalised outer ring, or with ``--hole K``
    that hole's boundary. The plane drawing shows the whole outline with its holes (the file is
    read again for them) and outlines hole K; the contact-space plot is that of ``poly``.
    """
    if getattr(args, "svg", None) is None:
        return
    from ..readers2d import read_rings
    from .contact2d import contact_space_svg
    from .plane2d import render_cage2d, render_grasps2d
    from .svg import side_by_side

    hole = getattr(args, "hole", None)
    ring, holes = read_rings(args.file, part=getattr(args, "part", None))
    outline = poly.vertices if hole is None else ring
    if "grasps" in result:
        docs = [
            render_grasps2d(outline, result, holes, hole),
            contact_space_svg(poly, {"grasps": result["grasps"]}),
        ]
    else:
        docs = [render_cage2d(outline, result, holes, hole), contact_space_svg(poly, result)]
    Path(args.svg).write_text(side_by_side(docs))


def write_fingers(args: argparse.Namespace, poly: Any, result: dict[str, Any]) -> None:
    """Write ``--svg`` of a ``cage2d --at`` (fingers anywhere) or ``--radius`` (disc fingers) answer.

    As :func:`write_planar`: the whole outline with its holes, hole K outlined with ``--hole K``.
    """
    if getattr(args, "svg", None) is None:
        return
    from ..readers2d import read_rings
    from .fingers2d import render_discs2d, render_placement2d

    hole = getattr(args, "hole", None)
    ring, holes = read_rings(args.file, part=getattr(args, "part", None))
    outline = poly.vertices if hole is None else ring
    if "finger_radius" in result:
        svg = render_discs2d(outline, result, holes)
    else:
        svg = render_placement2d(outline, result, holes, hole, stretch=bool(getattr(args, "stretch", False)))
    Path(args.svg).write_text(svg)


def write_mesh(args: argparse.Namespace, mesh: Any, result: dict[str, Any]) -> None:
    """Write ``--svg`` and ``--glb`` of a ``cage3d`` answer."""
    from .mesh3d import cage3d_glb, cage3d_svg

    if getattr(args, "svg", None) is not None:
        Path(args.svg).write_text(cage3d_svg(mesh, result))
    if getattr(args, "glb", None) is not None:
        Path(args.glb).write_bytes(cage3d_glb(mesh, result))


def write_robust3(args: argparse.Namespace, result: dict[str, Any]) -> None:
    """Write ``--svg`` of a ``robust3`` answer."""
    if getattr(args, "svg", None) is None:
        return
    from .robust3 import robust3_svg

    Path(args.svg).write_text(robust3_svg(result))
