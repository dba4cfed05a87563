"""A hand-derived case with nothing parallel: a twisted double pyramid with a crater at each end.

The solid is the convex hull of a top lip (regular N-gon, circumradius R,
height z_r), an equator (M-gon, radius R_e, z = 0) and a bottom lip (N-gon
at -z_r), each lip's cap replaced by a pyramidal crater with its apex on the
axis at +-z_a (0 < z_a < z_r). The three polygons are twisted by different
angles and N, M are odd, so no two faces and no two edges are parallel.

Fingers at the two apexes: sigma_0 = 2 z_a (both craters are pits: an
immobilizing vertex-vertex grasp).

Escape, lower bound. The core between the craters separates the two free
regions inside the lips' prisms, so some finger must leave its prism first,
and it leaves through the prism's wall at or above its lip (below the lip
the wall is inside the solid). The other finger is then still in its own
prism, on the far side of the core: in its crater's pocket or beyond it. If
R**2 <= z_r**2 - z_a**2 the pocket's point nearest to any point on or above
the other lip is its apex (the vector to that point lies in the apex's
normal cone: its dot product with every crater generator is at most
R**2 - (z_r**2 - z_a**2) <= 0), and a lip point nearest to the axis is an
edge midpoint, at distance R cos(pi / N). So

    sigma_esc >= G = sqrt(R**2 cos(pi/N)**2 + (z_r + z_a)**2).

Upper bound, a path never above G: finger 2 stays at its apex; finger 1
moves in straight segments, each inside one face, so that the opening is
convex along each and at most its ends' maximum: apex -> midpoint of a lip
edge (2 z_a -> G) -> the equator vertex of the band triangle on that edge
(sqrt(R_e**2 + z_a**2)) -> a bottom-lip vertex of a band triangle at that
vertex (sqrt(R**2 + (z_r - z_a)**2)) -> the bottom apex (0: the fingers
meet). With R_e**2 + z_a**2 <= G**2 every end is at most G.

So sigma_esc = G, reached at a vertex-edge node (apex, lip edge).
"""

import numpy as np
import pytest

from solver.spatial.cage import cage3d
from solver.spatial.mesh import load_mesh
from solver.spatial.synthetic import crater_bipyramid

from .conftest import random_rigid

CASES = {
    # lip sides, equator sides, R, z_r, z_a, R_e, twists
    "heptagon": (7, 9, 1.0, 2.0, 1.0, 2.0, (0.0, 0.13, 0.37)),
    "pentagon": (5, 11, 0.8, 1.5, 0.6, 1.7, (0.0, 0.21, 0.47)),
}


def _closed_form(n, m, R, zr, za, Re, twists):
    G = np.sqrt((R * np.cos(np.pi / n)) ** 2 + (zr + za) ** 2)
    assert R**2 <= zr**2 - za**2 and Re**2 + za**2 <= G**2 and Re > R  # the derivation's conditions
    return 2 * za, G


def _nothing_parallel(mesh):
    n = mesh.face_normals
    cos = np.abs(n @ n.T)
    np.fill_diagonal(cos, 0)
    e = mesh.vertices[mesh.edges_unique[:, 1]] - mesh.vertices[mesh.edges_unique[:, 0]]
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    ecos = np.abs(e @ e.T)
    np.fill_diagonal(ecos, 0)
    return cos.max() < 1 - 1e-4 and ecos.max() < 1 - 1e-5


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_crater_bipyramid_matches_closed_form(name, seed):
    params = CASES[name]
    sigma0, G = _closed_form(*params)
    n, m, R, zr, za, Re, twists = params
    body = crater_bipyramid(n, m, R, zr, za, Re, twists)
    assert _nothing_parallel(body)
    rigid = random_rigid(seed)
    body.apply_transform(rigid)
    mesh, _ = load_mesh(body)
    up = rigid[:3, :3] @ [0.0, 0.0, 1.0]
    centre = rigid[:3, 3]
    # Placements on the crater walls, off the apexes: the grasp is found by squeezing.
    side = rigid[:3, :3] @ [0.1 * R, 0.05 * R, 0.0]
    p1 = centre + side + (za + 0.1 * (zr - za)) * up
    p2 = centre - side - (za + 0.1 * (zr - za)) * up
    res = cage3d(mesh, {"finger1": {"point": p1}, "finger2": {"point": p2}, "snap_tolerance": 0.2 * R})
    assert res.caged and res.squeezed
    g = res.immobilizing_grasp
    assert g["node_type"] == "VV" and g["opening"] == pytest.approx(sigma0, rel=1e-9)
    assert res.escape_opening == pytest.approx(G, rel=1e-9)
    assert res.caging_sets[-1]["puncture"]["node_type"] in ("VE", "EV")


def test_scaling_scales_the_crater_closed_form():
    k = 0.37
    n, m, R, zr, za, Re, twists = CASES["heptagon"]
    sigma0, G = _closed_form(n, m, R, zr, za, Re, twists)
    mesh, _ = load_mesh(crater_bipyramid(n, m, k * R, k * zr, k * za, k * Re, twists))
    res = cage3d(mesh, {"finger1": {"point": (0, 0, k * za)}, "finger2": {"point": (0, 0, -k * za)}})
    assert res.immobilizing_grasp["opening"] == pytest.approx(k * sigma0, rel=1e-9)
    assert res.escape_opening == pytest.approx(k * G, rel=1e-9)
