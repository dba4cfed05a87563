"""Print the reference-vs-solver table for the shapes of ``shapes.py``.

Run from the repository root::

    python -m tests.solver.planar.compare            # grid step 1/4, as in CI
    python -m tests.solver.planar.compare --h 0.1667 # the slow tests' step
"""

from __future__ import annotations

import argparse

from solver.planar import cage2d
from solver.polygon import normalize_polygon

from .reference import contact_space_escape, free_space_escape
from .shapes import SHAPES

__all__ = ["rows", "main"]


def rows(h: float, ds: float) -> list[dict]:
    """One dict per shape: solver and reference escape openings, bound, verdict."""
    out = []
    for shape in SHAPES:
        poly, _ = normalize_polygon(shape.vertices)
        res = cage2d(poly, shape.grasp()).to_dict()
        no_tunnels = cage2d(poly, shape.grasp(), tunnels=False).to_dict()
        ref = free_space_escape(shape.vertices, shape.finger1, shape.finger2, h)
        contact = contact_space_escape(shape.vertices, shape.finger1, shape.finger2, ds)
        sigma = res["escape_opening"]
        if sigma is None:
            # Not caged: the reference must say it escapes at its own opening.
            agree = ref.value <= shape.opening + ref.bound
        else:
            agree = ref.value - ref.bound <= sigma <= ref.value + 1e-9
        out.append(
            {
                "shape": shape.name,
                "opening": shape.opening,
                "caged": res["caged"],
                "solver": sigma,
                "reference": ref.value,
                "bound": ref.bound,
                "aligned": ref.aligned,
                "agree": agree,
                "no_tunnels": no_tunnels["escape_opening"],
                "contact_ref": contact,
            }
        )
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--h", type=float, default=0.25, help="free-space grid step")
    parser.add_argument("--ds", type=float, default=0.05, help="contact-space arc-length step")
    args = parser.parse_args(argv)

    def f(x):
        return "-" if x is None else f"{x:.4f}"

    print(
        "| shape | sigma_0 | solver sigma_esc | reference | bound (ref - bound <= sigma <= ref) | grid | agree "
        "| solver, no tunnels | contact-space ref |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows(args.h, args.ds):
        print(
            f"| {r['shape']} | {f(r['opening'])} | {f(r['solver'])}{'' if r['caged'] else ' (not caged)'} | "
            f"{f(r['reference'])} | {r['bound']:.3f} | {'on grid' if r['aligned'] else 'general'} | "
            f"{'yes' if r['agree'] else 'NO'} | {f(r['no_tunnels'])} | {f(r['contact_ref'])} |"
        )


if __name__ == "__main__":
    main()
