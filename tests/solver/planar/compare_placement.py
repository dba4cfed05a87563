"""Print the fingers-anywhere reference table (the placements ``test_placement.py`` checks).

Run from the repository root::

    python -m tests.solver.planar.compare_placement
"""

from __future__ import annotations

from solver.planar.placement import cage_placement

from .reference import free_space_placement
from .shapes import SHAPES
from .test_placement import H, _chosen, _poly

__all__ = ["main"]


def main() -> None:
    """One row per placement: opening, solver B(P), grid window, verdicts."""
    print(f"grid step {H}")
    print(f"{'shape':<18} {'|P|':>7} {'B(P)':>7} {'grid':>7} {'bound':>6} {'caged':>6} {'grid says':>9} {'joins':>6} ok")
    for shape in SHAPES:
        poly = _poly(shape.vertices)
        for p1, p2 in _chosen(shape):
            res = cage_placement(poly, p1, p2)
            g = res.immobilizing_grasp
            grasps = [(g["finger1"]["point"], g["finger2"]["point"])] if res.caged else []
            ref = free_space_placement(shape.vertices, p1, p2, H, grasps)
            ok = ref.value - ref.bound - 1e-9 <= res.escape_opening <= ref.value + 1e-9
            ok = ok and (ref.caged is None or ref.caged is res.caged) and all(j is not False for j in ref.joins)
            verdict = {True: "caged", False: "free", None: "unsure"}[ref.caged]
            joins = "-" if not ref.joins or ref.joins[0] is None else str(ref.joins[0])
            print(f"{shape.name:<18} {res.opening:7.3f} {res.escape_opening:7.3f} {ref.value:7.3f} {ref.bound:6.3f} "
                  f"{res.caged!s:>6} {verdict:>9} {joins:>6} {'yes' if ok else 'NO'}")


if __name__ == "__main__":
    main()
