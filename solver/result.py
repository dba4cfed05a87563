"""The answer of a two-finger caging query, shared by the planar and spatial solvers.

Caged at its own opening
------------------------
A start placement ``P`` (fingers on the boundary, opening ``|P|``) is
squeezed along a path on which the opening never rises onto an immobilizing
grasp ``G`` whose escape opening is ``sigma_esc``. Every path from ``P``
starts at ``|P|``, and the squeeze path followed by ``G``'s best way out is
a path whose largest opening is ``max(|P|, sigma_esc)``; when ``|P| <
sigma_esc`` the squeeze path stays in ``G``'s caging set, so no path does
better. Hence the bottleneck from the start is ``B(P) = max(|P|,
sigma_esc)`` (docs/design.md#free-space-placements), and ``P`` is caged at its own opening
exactly when ``B(P) > |P|``, i.e. ``sigma_esc > |P|`` (beyond the
tolerance). A start at or above ``sigma_esc`` can escape at its own opening;
squeezing brings it into the cage once the opening falls below
``sigma_esc``, reported as ``caged_below``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

__all__ = ["CageAnswer", "judge_start"]


@dataclass
class CageAnswer:
    """Fields common to ``schemas.cage2d.Cage2DResult`` and ``schemas.cage3d.Cage3DResult``.

    Each solver subclasses it with the report of its object (``polygon`` or
    ``mesh``) and ``notes``.

    Attributes
    ----------
    caged : bool
        The start placement is caged at its own opening.
    grasp_caged : bool
        The immobilizing grasp the start squeezes onto has a squeezing cage
        (its escape opening lies above its own opening).
    caged_below : float or None
        The opening below which the squeeze from the start is inside the
        cage (the grasp's escape opening); None when the grasp is not caged.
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
    grasp_caged: bool = False
    caged_below: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready result (a deep copy)."""
        return asdict(self)


def judge_start(
    start_opening: float, grasp_caged: bool, escape_opening: float | None, eps: float
) -> tuple[bool, float | None, str | None]:
    """Whether the start is caged at its own opening (see the module docstring).

    Parameters
    ----------
    start_opening : float
        ``|P|``, the start placement's opening.
    grasp_caged : bool
        The grasp the start squeezes onto has a squeezing cage.
    escape_opening : float or None
        That grasp's sigma_esc.
    eps : float
        Absolute tolerance on openings (the object's).

    Returns
    -------
    caged : bool
        ``sigma_esc > |P| + eps``.
    caged_below : float or None
        sigma_esc when the grasp is caged.
    note : str or None
        An explanation when the grasp is caged but the start is not.
    """
    if not grasp_caged or escape_opening is None:
        return False, None, None
    if escape_opening > start_opening + eps:
        return True, float(escape_opening), None
    note = (
        f"the start's opening {start_opening:.6g} is not below the escape opening {escape_opening:.6g}: "
        f"the fingers can escape from the start; squeezing enters the cage once the opening falls below "
        f"{escape_opening:.6g}"
    )
    return False, float(escape_opening), note
