"""The answer of a two-finger caging query, shared by the planar and spatial solvers."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

__all__ = ["CageAnswer"]


@dataclass
class CageAnswer:
    """Fields common to ``schemas.cage2d.Cage2DResult`` and ``schemas.cage3d.Cage3DResult``.

    Each solver subclasses it with the report of its object (``polygon`` or
    ``mesh``) and ``notes``.
    """

    caged: bool
    start: dict[str, Any]
    squeezed: bool
    immobilizing_grasp: dict[str, Any] | None
    escape_opening: float | None
    escape_point: dict[str, Any] | None
    caging_sets: list[dict[str, Any]]
    trace: list[dict[str, Any]]
    stats: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready result (a deep copy)."""
        return asdict(self)
