"""The base models every API model derives from."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

__all__ = ["Model", "FiniteModel"]


class Model(BaseModel):
    """An API model: unknown fields are refused (a misspelt option is a 422, never ignored)."""

    model_config = ConfigDict(extra="forbid")


class FiniteModel(Model):
    """An API model whose numbers are all finite: no NaN or infinity in a request or a result."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
