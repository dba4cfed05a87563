"""A grasp plan: every caging immobilizing grasp of a polygon, ranked by robustness.

Score, in this order (lexicographic, larger first):

1. ``eps_survived``: the largest boundary error eps (bisection, `solver.plan.band`) for which
   the grasp, with its fingers pushed eps clear of the outline, stays caged for every object
   within eps (proven band); computed for the ``top`` grasps by margin, 0 for the rest;
2. ``margin``: the escape margin sigma_esc - sigma_0 (how far the opening may grow);
3. ``capture_area``: the smaller of the two capture-region areas of the initial caging set
   (how far off a finger may be placed and still close onto the grasp).

Each planned grasp carries its opening window ``[sigma_0, sigma_esc)`` (command an opening
inside it), its caging sets with capture regions, and, given the outline's own eps, the
band of that eps.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..polygon import Polygon
from .band import band_for_grasp, largest_eps_survived
from .capture import capture_regions, regions_json, verify_regions

__all__ = ["plan2d"]


def plan2d(
    poly: Polygon, *, eps: float = 0.0, top: int = 5, samples: int = 0, tree: Any = None, seed: int = 0
) -> dict[str, Any]:
    """The ranked grasp plan of a polygon.

    Parameters
    ----------
    poly : Polygon
    eps : float
        The outline's error bound (an `solver.scan.outline.Outline`'s eps, or the caller's
        tolerance); each grasp reports its band for this eps.
    top : int
        How many grasps (by margin) get the eps bisection and capture regions.
    samples : int
        Sampling check of the capture regions per grasp (0: none).
    tree : MergeTree, optional

    Returns
    -------
    dict
        ``Plan2DResult`` shape: ``grasps`` (ranked), ``eps``, ``score``, ``stats``.
    """
    from ..planar.mergetree import build_merge_tree

    t0 = time.perf_counter()
    tree = tree or build_merge_tree(poly)
    diameter = float(np.hypot(*np.ptp(poly.vertices, axis=0)))
    caging = [g for g in tree.immobilizing_grasps() if g.get("escape_opening") is not None]
    caging.sort(key=lambda g: -(g["escape_opening"] - g["opening"]))
    planned = []
    for rank, g in enumerate(caging):
        margin = float(g["escape_opening"] - g["opening"])
        entry: dict[str, Any] = {
            "grasp": g,
            "margin": margin,
            "opening_window": [float(g["opening"]), float(g["escape_opening"])],
            "eps_survived": 0.0,
            "eps_survived_monotone": None,
            "capture_area": 0.0,
            "caging_sets": [],
            "band": None,
        }
        if rank < top:
            res = tree.query({"finger1": {"s": g["finger1"]["s"]}, "finger2": {"s": g["finger2"]["s"]}}).to_dict()
            for k, c in enumerate(res["caging_sets"]):
                regions = capture_regions(poly, c)
                item = {
                    "kind": c["kind"],
                    "max_opening": c["max_opening"],
                    "extent": c["extent"],
                    "capture_regions": regions_json(regions),
                }
                if samples and k == 0:
                    item["check"] = verify_regions(poly, tree, c, regions, samples, seed)
                entry["caging_sets"].append(item)
            if entry["caging_sets"]:
                first = entry["caging_sets"][0]["capture_regions"]
                entry["capture_area"] = float(min(first["finger1"]["area"], first["finger2"]["area"]))
            survived, monotone = largest_eps_survived(poly, g, hi=max(margin, 1e-12 * diameter))
            entry["eps_survived"] = survived
            entry["eps_survived_monotone"] = monotone
            if eps > 0:
                entry["band"] = band_for_grasp(poly, g, eps).to_dict()
        planned.append(entry)
    planned.sort(key=lambda e: (-e["eps_survived"], -e["margin"], -e["capture_area"]))
    for k, e in enumerate(planned):
        e["rank"] = k + 1
    return {
        "grasps": planned,
        "eps": float(eps),
        "score": "eps_survived, then margin (escape opening - opening), then the smaller capture-region area",
        "stats": {
            "grasps": len(planned),
            "detailed": min(top, len(planned)),
            "nodes_total": tree.nodes_total,
            "elapsed_s": time.perf_counter() - t0,
            "method": "merge_tree",
        },
    }
