"""Every drawing of a job's answer, by job kind and view.

``GET /v1/jobs/{id}/render.svg?view=...`` looks the job's kind up in
:data:`SVG_VIEWS` (the first view is the default; a kind not listed there
offers the drawing it registered, ``JobKind.render``, as ``default``) and
``GET /v1/jobs/{id}/render.glb`` in :data:`GLB_VIEWS`. The drawings
themselves are in :mod:`solver.drawing` (the CLI makes the same files); this
module only turns a stored object and result into their arguments.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .kinds import get_kind

__all__ = ["SVG_VIEWS", "GLB_VIEWS", "svg_views"]

Renderer = Callable[[dict[str, Any], dict[str, Any], dict[str, Any]], Any]
"""``render(geometry, request, result)``: the object's canonical geometry, the canonical request, the result."""


def _mesh(geometry: dict[str, Any]) -> Any:
    import trimesh

    return trimesh.Trimesh(geometry["vertices"], geometry["faces"], process=False)


def _own(kind: str) -> Renderer:
    """The drawing a kind registered itself (``JobKind.render``)."""

    def render(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> Any:
        own = get_kind(kind).render
        assert own is not None
        return own(geometry, request, result)

    return render


def _contact_cage2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.contact2d import contact_space_svg

    from .kinds_planar import planar_polygon

    return contact_space_svg(planar_polygon(geometry, request.get("hole")), result)


def _contact_grasps2d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.contact2d import contact_space_svg

    from .kinds_planar import planar_polygon

    return contact_space_svg(planar_polygon(geometry, request.get("hole")), {"grasps": result.get("grasps", [])})


def _projection_cage3d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.mesh3d import cage3d_svg

    return cage3d_svg(_mesh(geometry), result)


def _glb_cage3d(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> bytes:
    from solver.drawing.mesh3d import cage3d_glb

    return cage3d_glb(_mesh(geometry), result)


def _regions_robust3(geometry: dict[str, Any], request: dict[str, Any], result: dict[str, Any]) -> str:
    from solver.drawing.robust3 import robust3_svg

    return robust3_svg(result)


SVG_VIEWS: dict[str, dict[str, Renderer]] = {
    "cage2d": {"plane": _own("cage2d"), "contact_space": _contact_cage2d},
    "grasps2d": {"plane": _own("grasps2d"), "contact_space": _contact_grasps2d},
    "cage3d": {"projection": _projection_cage3d},
    "robust3": {"regions": _regions_robust3},
}
"""SVG drawings by job kind; the first view of each kind is the default."""

GLB_VIEWS: dict[str, Renderer] = {"cage3d": _glb_cage3d}
"""Binary glTF scenes by job kind."""


def svg_views(kind: str) -> dict[str, Renderer]:
    """The SVG views of a job kind: those listed here, else its own drawing as ``default`` (or none)."""
    if kind in SVG_VIEWS:
        return SVG_VIEWS[kind]
    own = get_kind(kind).render
    return {} if own is None else {"default": own}
