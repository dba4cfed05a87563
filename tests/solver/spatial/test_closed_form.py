"""A hand-derived case: a slab with two opposing conical dimples.

Slab thickness T with a cone of depth h cut into each face, coaxial. The
fingers at the two apexes are at distance ``T - 2 h``; each apex is a pit
whose walls rise away from the other finger, so both medial regions are
empty: an immobilizing (vertex-vertex) grasp. Escaping means climbing out:
both fingers climbing the same generator keep the distance
``T - 2 h (1 - r / R)`` (below T), and on the flat faces every opposing pair
is at least T apart; they escape by sliding to the slab's rim at opening T
(the faces are parallel: a plateau), where one finger slips around the edge.
Any escape must at some moment take a finger out of its dimple with the
other still on its own face side, and then the distance is at least T. So
``sigma_0 = T - 2 h`` and ``sigma_esc = T``, under any rigid motion.
"""

import numpy as np
import pytest

from solver.spatial.cage import cage3d
from solver.spatial.mesh import load_mesh
from solver.spatial.synthetic import dimpled_slab

from .conftest import random_rigid

T, DEPTH, RADIUS, SIZE = 1.0, 0.3, 1.0, 6.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_dimpled_slab_matches_closed_form(seed):
    m = random_rigid(seed)
    body = dimpled_slab(SIZE, T, DEPTH, RADIUS)
    body.apply_transform(m)
    mesh, _ = load_mesh(body)
    top = m[:3, :3] @ [0.05, -0.03, T / 2 - DEPTH + 0.01] + m[:3, 3]
    bottom = m[:3, :3] @ [-0.02, 0.04, -T / 2 + DEPTH - 0.01] + m[:3, 3]
    res = cage3d(mesh, {"finger1": {"point": top}, "finger2": {"point": bottom}, "snap_tolerance": 0.05})
    assert res.caged and res.squeezed
    g = res.immobilizing_grasp
    assert g["node_type"] == "VV"
    assert g["opening"] == pytest.approx(T - 2 * DEPTH, rel=1e-9)
    apex = m[:3, :3] @ [0, 0, T / 2 - DEPTH] + m[:3, 3]
    assert min(np.linalg.norm(np.subtract(g[f]["point"], apex)) for f in ("finger1", "finger2")) < 1e-9
    assert res.escape_opening == pytest.approx(T, rel=1e-9)
    assert res.caging_sets[-1]["kind"] == "maximal"


def test_scaling_scales_the_closed_form():
    k = 2.5
    body = dimpled_slab(SIZE * k, T * k, DEPTH * k, RADIUS * k)
    mesh, _ = load_mesh(body)
    res = cage3d(mesh, {"finger1": {"point": (0, 0, k * (T / 2 - DEPTH))},
                        "finger2": {"point": (0, 0, -k * (T / 2 - DEPTH))}})
    assert res.immobilizing_grasp["opening"] == pytest.approx(k * (T - 2 * DEPTH), rel=1e-9)
    assert res.escape_opening == pytest.approx(k * T, rel=1e-9)
