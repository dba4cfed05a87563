"""Is the start placement on a mesh caged at its own opening? (issue 16, item 1)

The dimpled slab's escape opening is its thickness T (closed form, see
``test_closed_form.py``), so a placement with one finger in each dimple is
caged exactly when its opening is below T: B(P) = max(|P|, T).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from solver.spatial.cage import cage3d
from solver.spatial.contact import ContactSpace3D
from solver.spatial.mesh import load_mesh
from solver.spatial.synthetic import dimpled_slab

T, DEPTH, RIM = 1.0, 0.3, 1.0


def _on_cone(rng: np.random.Generator, sign: int) -> np.ndarray:
    """A random point inside one triangle of the top (sign +1) or bottom (-1) dimple (8 segments)."""
    k = rng.integers(8)
    ang = 2 * np.pi * np.array([k, k + 1]) / 8
    apex = np.array([0.0, 0.0, sign * (T / 2 - DEPTH)])
    rim = np.c_[RIM * np.cos(ang), RIM * np.sin(ang), np.full(2, sign * T / 2)]
    a, b = rng.dirichlet([1.0, 1.0, 1.0])[:2] * 0.96 + 0.01
    return apex + a * (rim[0] - apex) + b * (rim[1] - apex)


@pytest.mark.parametrize("seed", [0, 1])
def test_dimple_placements_are_caged_iff_below_the_thickness(seed):
    mesh, _ = load_mesh(dimpled_slab(6.0, T, DEPTH, RIM))
    rot = trimesh.transformations.random_rotation_matrix(rand=np.random.default_rng(seed).random(3))
    moved = mesh.copy()
    moved.apply_transform(rot)
    space = ContactSpace3D(moved)
    rng = np.random.default_rng(seed)
    seen = {True: 0, False: 0}
    for _ in range(14):
        p, q = _on_cone(rng, 1), _on_cone(rng, -1)
        opening = float(np.linalg.norm(p - q))
        if abs(opening - T) < 1e-6:
            continue
        p, q = (rot[:3, :3] @ x + rot[:3, 3] for x in (p, q))
        res = cage3d(moved, {"finger1": {"point": p}, "finger2": {"point": q}}, space=space, trace=False)
        assert res.start["opening"] == pytest.approx(opening, abs=1e-9)
        assert res.grasp_caged and res.escape_opening == pytest.approx(T, abs=1e-9)
        assert res.caged == (opening < T), (opening, res.notes)
        assert res.caged_below == pytest.approx(T, abs=1e-9)
        seen[res.caged] += 1
    assert seen[True] and seen[False], seen


def test_issue_16_angle_block_start_above_the_escape_opening(angle_block):
    """The issue's placement: start 0.14837, squeezed onto 0.08453, escape 0.11570: not caged at the start."""
    grasp = {"finger1": {"point": (-0.34040001332759856, 0.07309999670833349, -0.40308345908597626)},
             "finger2": {"point": (-0.24959510627368608, 0.18560496252738787, -0.43642796332315126)}}
    res = cage3d(angle_block, grasp, trace=False)
    assert res.start["opening"] == pytest.approx(0.14837, abs=1e-5)
    assert res.immobilizing_grasp["opening"] == pytest.approx(0.08453, abs=1e-5)
    assert res.escape_opening == pytest.approx(0.11570, abs=1e-5)
    assert res.grasp_caged and not res.caged
    assert res.caged_below == pytest.approx(res.escape_opening)


def test_every_caged_surface_placement_is_below_its_escape_opening(angle_block):
    rng = np.random.default_rng(7)
    points, _ = trimesh.sample.sample_surface(angle_block, 60, seed=7)
    space = ContactSpace3D(angle_block)
    verdicts = set()
    for _ in range(25):
        i, j = rng.choice(len(points), 2, replace=False)
        res = cage3d(angle_block, {"finger1": {"point": points[i]}, "finger2": {"point": points[j]}},
                     space=space, trace=False, max_nodes=3000)
        opening = res.start["opening"]
        if res.caged:
            assert res.grasp_caged and opening < res.escape_opening - space.eps
        elif res.grasp_caged:
            assert opening >= res.escape_opening - space.eps
        verdicts.add((res.caged, res.grasp_caged))
    assert (False, True) in verdicts or (True, True) in verdicts
