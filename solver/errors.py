"""Exceptions for input the solver refuses.

Each error carries a stable machine-readable ``code`` and, where it applies, a
``location`` (a vertex index, a coordinate, a face index) so that the service
can turn it into an RFC 9457 problem body without parsing messages.
"""

from __future__ import annotations

from typing import Any

__all__ = ["CagingError", "GeometryError", "GraspError", "LimitError"]


class CagingError(ValueError):
    """Base class: a request the solver cannot answer, with a stable code.

    Parameters
    ----------
    code : str
        Stable identifier such as ``"self_intersection"``.
    message : str
        Human-readable explanation naming the problem.
    location : dict, optional
        Where the problem is, e.g. ``{"vertex": 3}`` or ``{"point": [x, y]}``.
    """

    def __init__(self, code: str, message: str, location: dict[str, Any] | None = None):
        super().__init__(message)
        self.code = code
        self.message = message
        self.location = location or {}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``{"code", "message", "location"}``."""
        return {"code": self.code, "message": self.message, "location": self.location}


class GeometryError(CagingError):
    """The object (polygon or mesh) is invalid for caging."""


class GraspError(CagingError):
    """The target grasp cannot be placed on the object."""


class LimitError(CagingError):
    """The request exceeds a configured size limit."""
