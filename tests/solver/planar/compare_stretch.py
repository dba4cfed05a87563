"""Print the stretching agreement table of docs/stretch.md: solver against the 4D grid.

Run::

    python -m tests.solver.planar.compare_stretch
"""

from __future__ import annotations

from solver.polygon import normalize_polygon
from solver.planar.stretch import cage2d_stretch

from .reference_stretch import stretch_escape
from .shapes_stretch import STRETCH_SHAPES

H = 0.25


def main() -> None:
    print("| shape | grasp opening | solver | grid (lower, level) | solver - level | bound | thesis graph |")
    print("|---|---|---|---|---|---|---|")
    for shape in STRETCH_SHAPES:
        poly, _ = normalize_polygon(shape.vertices)
        res = cage2d_stretch(poly, shape.grasp())
        thesis = cage2d_stretch(poly, shape.grasp(), edges="thesis")
        ref = stretch_escape(shape.vertices, shape.finger1, shape.finger2, H)
        print(
            f"| {shape.name} | {res.immobilizing_grasp['opening']:.6g} | {res.escape_opening:.6g} | "
            f"{ref.lower:.6g}, {ref.upper:.6g} | {res.escape_opening - ref.upper:+.4f} | {ref.bound:.3g} | "
            f"{thesis.escape_opening:.6g} |"
        )


if __name__ == "__main__":
    main()
