"""The planar drawings, which live in :mod:`solver.drawing.plane2d` (the CLI draws them too)."""

from solver.drawing.plane2d import render_cage2d, render_grasps2d

__all__ = ["render_cage2d", "render_grasps2d"]
