"""Laziness changes nothing: the whole graph built first gives the same closed lists."""

import numpy as np
import pytest

from solver.search import best_first, interpret
from solver.spatial.contact import ContactSpace3D
from solver.spatial.full import FullGraph3D
from solver.spatial.grasps import count_nodes
from solver.spatial.graph import CagingGraph3D
from solver.spatial.grasp import place_grasp, squeeze
from solver.spatial.mesh import load_mesh
from solver.spatial.synthetic import dimpled_slab, spool
from solver.spatial.tunnels import table_for

from .conftest import c_clamp
from .shapes import SPOOL_POLYGONS

STARTS = {
    "h_spool": (lambda: spool(np.asarray(SPOOL_POLYGONS["h_shape"], dtype=float)), ((1.5, 1.0, 0.5), (1.5, 2.0, 0.5))),
    "c_spool": (lambda: spool(np.asarray(SPOOL_POLYGONS["c_shape"], dtype=float)), None),
    "slab": (lambda: dimpled_slab(6.0, 1.0, 0.3, 1.0), ((0, 0, 0.2), (0, 0, -0.2))),
    "clamp": (c_clamp, None),
}


@pytest.mark.parametrize("complete", [True, False], ids=["tunnel_table", "forward_tunnels"])
@pytest.mark.parametrize("name", sorted(STARTS))
def test_lazy_and_full_graph_agree(name, complete):
    """The whole graph finds its tunnel sources as local minima of all its nodes, without the
    tunnel table's pair scan, and holds tunnel edges both ways."""
    build, grasp = STARTS[name]
    mesh, _ = load_mesh(build())
    space = ContactSpace3D(mesh)
    lazy = CagingGraph3D(space, reverse_tunnels=table_for(space).reverse() if complete else None)
    full = FullGraph3D(ContactSpace3D(mesh))
    assert full.n_nodes > 1000
    assert count_nodes(lazy.space) == full.n_nodes
    if grasp is None:
        # Every immobilizing node of the full graph with d > 0 that is a local minimum.
        starts = [int(k) for k in full.keys[full.local_min & (full.values > 1e-6)].tolist()
                  if lazy.is_immobilizing(int(k))][:8]
    else:
        node, _ = squeeze(lazy, place_grasp(lazy.space, {"finger1": {"point": grasp[0]},
                                                         "finger2": {"point": grasp[1]}}))
        starts = [node]
    assert starts
    for node in starts:
        a = best_first(lazy, node)
        b = best_first(full, node)
        ia, ib = interpret(a, lazy, lazy.space.eps), interpret(b, full, lazy.space.eps)
        assert ia.escape_opening == pytest.approx(ib.escape_opening, rel=1e-12)
        assert [p.level for p in ia.punctures] == pytest.approx([p.level for p in ib.punctures], rel=1e-12)
        assert len(a.nodes) < full.n_nodes
