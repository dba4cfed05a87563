"""Tunnel edges at false immobilizing grasps (Section 3.9.5).

A C-clamp: two plates joined by a back wall, with a cone on each plate's
inner face pointing into the gap, tip to tip. Fingers on the two tips are a
local minimum of d in contact space (the cones fall away from the other
finger), but nothing lies between them: they can close straight through the
gap and meet. Only the tunnel (retraction) edge knows that; without it the
search climbs the cones and reports a much larger escape opening.
"""

import numpy as np
import pytest

from solver.search import best_first, interpret
from solver.spatial.cage import cage3d
from solver.spatial.contact import ContactSpace3D
from solver.spatial.graph import CagingGraph3D
from solver.spatial.mesh import load_mesh

from .conftest import c_clamp

GAP_TIPS = ((2.5, 2.0, 1.8), (2.5, 2.0, 2.2))


@pytest.fixture(scope="module")
def clamp():
    mesh, _ = load_mesh(c_clamp())
    return mesh


def _tip_node(sp):
    X = sp.feat.vertices
    a, b = (int(np.argmin(np.linalg.norm(X - p, axis=1))) for p in GAP_TIPS)
    return sp.key(a, b)


def test_tips_are_a_false_immobilizing_grasp(clamp):
    sp = ContactSpace3D(clamp)
    g = CagingGraph3D(sp)
    c = g.classify(_tip_node(sp))
    assert c["type"] == "false_immobilizing"
    assert not c["m1_surface"] and not c["m2_surface"] and c["free1"] and c["free2"]
    assert g.is_local_min(_tip_node(sp)) and not g.is_immobilizing(_tip_node(sp))


def test_tunnel_edges_are_needed(clamp):
    sp = ContactSpace3D(clamp)
    node = _tip_node(sp)
    d0 = sp.value(node)
    with_t = CagingGraph3D(sp)
    closed = best_first(with_t, node)
    assert closed.escaped and interpret(closed, with_t, sp.eps).escape_opening == pytest.approx(d0)
    assert with_t.tunnel_edges >= 2
    without = CagingGraph3D(sp, tunnels=False)
    closed = best_first(without, node)
    assert interpret(closed, without, sp.eps).escape_opening > 4 * d0


def test_squeezing_from_the_tips_lets_the_fingers_meet(clamp):
    res = cage3d(clamp, {"finger1": {"point": GAP_TIPS[0]}, "finger2": {"point": GAP_TIPS[1]}})
    assert not res.caged and res.escape_point is not None and res.escape_point["opening"] == 0.0


def test_retraction_edges_never_raise_the_opening(clamp):
    sp = ContactSpace3D(clamp)
    g = CagingGraph3D(sp)
    rng = np.random.default_rng(0)
    F = sp.feat.n_faces
    keys, vals = sp.candidates(rng.integers(0, F, 200), rng.integers(0, F, 200))
    nodes = np.unique(keys[np.isfinite(vals) & (vals > sp.eps)]).tolist()
    built = 0
    for node in nodes:
        for target in g.tunnel_targets(node):
            assert sp.value(target) <= sp.value(node) + sp.eps
            built += 1
    assert built > 20


def test_tunnel_table_holds_every_false_minimum_and_its_reverse_edges(clamp):
    from solver.spatial.tunnels import TunnelTable, build_tunnel_table

    sp = ContactSpace3D(clamp)
    table = build_tunnel_table(sp)
    tip = _tip_node(sp)
    swapped = (tip % sp.nf) * sp.nf + tip // sp.nf
    assert {tip, swapped} <= set(table.sources.tolist())
    for s, t in zip(table.sources.tolist(), table.targets.tolist()):
        assert sp.value(t) <= sp.value(s) + sp.eps
    graph = CagingGraph3D(sp, reverse_tunnels=table.reverse())
    for s, t in list(zip(table.sources.tolist(), table.targets.tolist()))[:50]:
        assert s in graph.neighbours(t)
    again = TunnelTable.from_arrays(table.to_arrays())
    assert np.array_equal(again.sources, table.sources) and np.array_equal(again.targets, table.targets)


def test_the_table_is_the_default_and_changes_no_answer_where_forward_tunnels_suffice():
    from solver.spatial.synthetic import dimpled_slab

    mesh, _ = load_mesh(dimpled_slab(6.0, 1.0, 0.3, 1.0))
    grasp = {"finger1": {"point": (0, 0, 0.2)}, "finger2": {"point": (0, 0, -0.2)}}
    sp = ContactSpace3D(mesh)
    complete = cage3d(mesh, grasp, space=sp)
    assert complete.stats["tunnels"] == "complete" and sp.tunnel_table is not None
    forward = cage3d(mesh, grasp, complete_tunnels=False)
    assert forward.stats["tunnels"] == "forward"
    assert complete.escape_opening == pytest.approx(forward.escape_opening, rel=1e-12)
    assert cage3d(mesh, grasp, tunnels=False).stats["tunnels"] == "off"


def test_the_documented_automatic_limit_is_the_one_applied():
    from schemas.cage3d import Cage3DOptions
    from solver.spatial.tunnels import AUTO_TABLE_MAX_FACES, wants_table

    assert f"{AUTO_TABLE_MAX_FACES:,} faces" in Cage3DOptions.model_fields["complete_tunnels"].description
    from caging_cli.main import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    assert f"{AUTO_TABLE_MAX_FACES:,} faces" in " ".join(sub.choices["cage3d"].format_help().split())
    assert wants_table(AUTO_TABLE_MAX_FACES, None) and not wants_table(AUTO_TABLE_MAX_FACES + 1, None)
    assert wants_table(10**6, True) and not wants_table(10, False)
