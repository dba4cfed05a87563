"""The compiled merge-tree walk (solver.planar.kernels) against the Python walk, on a rough outline."""

import numpy as np
import pytest

import solver.planar.mergetree as mergetree
from bench.shapes import star_polygon
from solver.jit import jit_enabled
from solver.planar import build_merge_tree
from solver.planar.listing import immobilizing_grasps
from solver.polygon import normalize_polygon

pytestmark = pytest.mark.skipif(not jit_enabled(), reason="numba missing or CAGING_JIT=0: nothing compiled to compare")


@pytest.fixture(scope="module")
def rough():
    """A 300-vertex 7-lobe star with 1 % radial noise: hundreds of grasps, deep walks."""
    poly = normalize_polygon(star_polygon(300, seed=3, roughness=0.01 * 300 / (2 * np.pi)))[0]
    return poly, build_merge_tree(poly)


def test_compiled_walks_are_the_python_walks(rough, monkeypatch: pytest.MonkeyPatch) -> None:
    from solver.planar.kernels import walk_many

    poly, tree = rough
    heads = tree.immobilizing_nodes().tolist()
    leaves = [tree._leaf_of(h) for h in heads]
    python = [tree._walk_python(h, leaf) for h, leaf in zip(heads, leaves)]
    assert any(len(sets) > 1 for sets, _ in python) and any(esc is not None for _, esc in python)
    t = tree._t
    start, levels, saddles, subtrees, esc = walk_many(
        np.asarray(heads, dtype=np.int64), np.asarray(leaves, dtype=np.int64),
        np.array([tree.space.value(h) for h in heads]), float(tree.space.eps), t.parent.astype(np.int64),
        t.level.astype(float), t.left.astype(np.int64), t.right.astype(np.int64),
        np.asarray(tree._sub_min, dtype=float), np.asarray(tree._escape, dtype=bool), t.saddle.astype(np.int64))
    rows = list(zip(levels.tolist(), saddles.tolist(), subtrees.tolist()))
    compiled = [(rows[start[i]:start[i + 1]], None if np.isnan(e) else e) for i, e in enumerate(esc.tolist())]
    assert compiled == python
    monkeypatch.setattr(mergetree, "COMPILED_WALK_MIN", 0)
    assert tree._puncture_levels(heads, leaves) == [([s[0] for s in sets], e) for sets, e in python]


def test_listing_is_the_same_either_way(rough, monkeypatch: pytest.MonkeyPatch) -> None:
    poly, tree = rough
    monkeypatch.setattr(mergetree, "COMPILED_WALK_MIN", 0)
    compiled = immobilizing_grasps(poly, tree)
    monkeypatch.setenv("CAGING_JIT", "0")
    assert compiled == immobilizing_grasps(poly, tree)
    assert len(compiled) > 50
