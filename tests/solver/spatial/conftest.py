"""Shared meshes for the spatial tests (built once per session)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from solver.spatial.mesh import load_mesh
from tests.datafiles import DATA as DATA_ROOT
from solver.spatial.synthetic import dimpled_slab

DATA = str(DATA_ROOT)


def random_rigid(seed: int) -> np.ndarray:
    """A seeded random rotation with a translation, (4, 4) float."""
    rng = np.random.default_rng(seed)
    m = trimesh.transformations.random_rotation_matrix(rng.random(3))
    m[:3, 3] = rng.normal(size=3) * 3.0
    return m


def c_clamp() -> trimesh.Trimesh:
    """Two plates joined by a back wall, a cone on each plate's inner face, tip to tip across the gap.

    Fingers on the two tips are a false immobilizing grasp: a local minimum of d in contact
    space from which both fingers can close straight through the gap (tunnel edges).
    """

    def box(lo, hi):
        b = trimesh.creation.box(np.subtract(hi, lo))
        b.apply_translation(np.add(lo, hi) / 2)
        return b

    parts = [box((0, 0, 0), (4, 4, 1)), box((0, 0, 3), (4, 4, 4)), box((0, 0, 0), (1, 4, 4))]
    low = trimesh.creation.cone(0.5, 0.8, sections=8)
    low.apply_translation((2.5, 2, 1.0))
    high = trimesh.creation.cone(0.5, 0.8, sections=8)
    high.apply_transform(trimesh.transformations.rotation_matrix(np.pi, (1, 0, 0)))
    high.apply_translation((2.5, 2, 3.0))
    return trimesh.boolean.union(parts + [low, high], engine="manifold")


@pytest.fixture(scope="session")
def slab():
    """The dimpled slab of the closed-form test, untransformed."""
    return dimpled_slab(6.0, 1.0, 0.3, 1.0)


@pytest.fixture(scope="session")
def angle_block():
    mesh, _ = load_mesh(f"{DATA}/3d/angle_block.STL")
    return mesh
