"""Shared meshes for the spatial tests (built once per session)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from solver.spatial.mesh import load_mesh
from solver.spatial.synthetic import dimpled_slab

DATA = "/work/shared/data"


def random_rigid(seed: int) -> np.ndarray:
    """A seeded random rotation with a translation, (4, 4) float."""
    rng = np.random.default_rng(seed)
    m = trimesh.transformations.random_rotation_matrix(rng.random(3))
    m[:3, 3] = rng.normal(size=3) * 3.0
    return m


@pytest.fixture(scope="session")
def slab():
    """The dimpled slab of the closed-form test, untransformed."""
    return dimpled_slab(6.0, 1.0, 0.3, 1.0)


@pytest.fixture(scope="session")
def angle_block():
    mesh, _ = load_mesh(f"{DATA}/3d/angle_block.STL")
    return mesh
