"""Where the real geometry the tests read lives: ``tests/data`` (provenance in its README)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["DATA", "DATA_2D", "DATA_3D", "DATA_BAD", "WRENCH"]

DATA = Path(__file__).resolve().parent / "data"
"""The folder of real files: ``2d/`` outlines, ``3d/`` closed meshes, ``bad/`` refusals."""

DATA_2D = DATA / "2d"
DATA_3D = DATA / "3d"
DATA_BAD = DATA / "bad"
WRENCH = DATA_2D / "wrench.dxf"
