"""Three fingers around a convex part: which hand shapes keep it caged, and the most robust one.

    python examples/three_fingers.py

A hand shape is the three distances between the fingers (sigma1 = |f2 - f3|, ...). A triad
puts finger 1, 2, 3 beside edges i, j, k of the (normalised, counter-clockwise) polygon. The
request is validated by the API's own model, ``schemas.robust3.Robust3Request``, and solved by
``solver.robust3.api.solve``; ``service.kinds_robust3.solve_json`` does both for a JSON dict.
"""

from __future__ import annotations

from schemas.robust3 import GridSpec, Robust3Request
from solver.robust3.api import solve

# A triangle, fingers one beside each edge, two hand shapes to classify, and H sampled on 24^3.
request = Robust3Request(
    polygon=[(0, 0), (4, 0), (2, 3)],
    triads=[(0, 1, 2)],
    shapes=[(2.5, 2.5, 2.5), (3.5, 3.5, 3.5)],
    grid=GridSpec(resolution=24),
)


def main() -> None:
    res = solve(request)
    for q in res["queries"]:
        print(f"shape {tuple(q['shape'])}: {q['verdict']}")
    h = res["h"]
    ball = h["ball"]
    # The centre of the largest ball inside H is the most robust hand shape; its radius is how
    # far the shape may drift (Euclidean) while the part stays caged.
    print(
        f"H: volume {h['volume']:.4g}; most robust shape {tuple(round(x, 3) for x in ball['centre'])}, "
        f"radius {ball['radius']:.3g}"
    )


if __name__ == "__main__":
    main()
