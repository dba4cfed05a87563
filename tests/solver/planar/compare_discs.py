"""Print the disc-finger reference table (the placements ``test_discs.py`` checks).

Run from the repository root::

    python -m tests.solver.planar.compare_discs
"""

from __future__ import annotations

from solver.planar.discs import cage_discs

from .reference import disc_free_space
from .test_discs import DISC_SHAPES, H, R, _candidates, _poly

__all__ = ["main"]


def main() -> None:
    """One row per placement: opening, certified interval, grid value and bound, verdicts."""
    print(f"disc radius {R}, grid step {H}")
    print(f"{'shape':<18} {'|P|':>7} {'lo':>9} {'hi - lo':>8} {'grid':>7} {'bound':>6} {'caged':>6} {'grid says':>9} ok")
    for shape in DISC_SHAPES:
        poly = _poly(shape.vertices)
        for c1, c2 in _candidates(shape, R, seed=len(shape.name)):
            res = cage_discs(poly, R, c1, c2)
            ref = disc_free_space(shape.vertices, R, c1, c2, H)
            ok = res.escape_opening <= ref.value + 1e-9 and res.escape_opening_upper >= ref.value - ref.bound - 1e-9
            ok = ok and res.converged and (ref.caged is None or ref.caged is res.caged)
            verdict = {True: "caged", False: "free", None: "unsure"}[ref.caged]
            print(f"{shape.name:<18} {res.opening:7.3f} {res.escape_opening:9.5f} {res.interval_width:8.1e} "
                  f"{ref.value:7.3f} {ref.bound:6.3f} {res.caged!s:>6} {verdict:>9} {'yes' if ok else 'NO'}")


if __name__ == "__main__":
    main()
