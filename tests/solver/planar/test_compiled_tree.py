"""The compiled merge-tree build (solver.planar.kernels) against the NumPy/Python build.

Both builds must give the same arrays bit for bit (``==``, same dtypes): the basins, the
rectangle minima, the minima table, the join tree and its leaf order, the strict minima kept,
so every answer read from the tree is the same too. The shapes cover tunnel edges (the
``needs_tunnel`` test shapes), parallel edges with tied minima (the octilinear shapes), real
outlines and rough random stars, whose basins and ties differ in every way the Boruvka
forest and the run filter of ``kernels.cross_edges`` could get wrong.
"""

from __future__ import annotations

import numpy as np
import pytest

import solver.planar.mergetree as mergetree
from bench.shapes import star_polygon
from solver.jit import jit_enabled
from solver.planar import build_merge_tree
from solver.planar.listing import immobilizing_grasps
from solver.polygon import Polygon, normalize_polygon
from solver.readers2d import read_polygon
from tests.datafiles import DATA_2D

from .shapes import LADDER, SHAPES, random_polyomino

pytestmark = pytest.mark.skipif(not jit_enabled(), reason="numba missing or CAGING_JIT=0: nothing compiled to compare")


def _polygons() -> list[tuple[str, Polygon]]:
    out = [(s.name, normalize_polygon(s.vertices)[0]) for s in (*SHAPES, LADDER)]
    out.append(("wrench", read_polygon(DATA_2D / "wrench.dxf")[0]))
    out.append(("LM2", read_polygon(DATA_2D / "LM2.dxf")[0]))
    for seed in range(3):
        rough = star_polygon(150 + 50 * seed, seed=seed, roughness=0.01 * 150 / (2 * np.pi))
        out.append((f"rough-star-{seed}", normalize_polygon(rough)[0]))
        out.append((f"star-{seed}", normalize_polygon(star_polygon(120, seed=10 + seed))[0]))
    for seed in range(4):
        cells = random_polyomino(seed)
        if cells is not None:
            out.append((f"polyomino-{seed}", normalize_polygon(cells)[0]))
    return out


POLYGONS = _polygons()


def _build(poly: Polygon, compiled: bool, monkeypatch: pytest.MonkeyPatch) -> mergetree.MergeTree:
    with monkeypatch.context() as m:
        if compiled:
            m.setattr(mergetree, "COMPILED_BUILD_MIN", 0)
        else:
            m.setenv("CAGING_JIT", "0")
        tree = build_merge_tree(poly)
        # Derive the per-node arrays inside the context too, by the same path.
        assert tree._sub_min_a.size == tree._t.parent.size
        return tree


@pytest.mark.parametrize("name, poly", POLYGONS, ids=[name for name, _ in POLYGONS])
def test_compiled_build_gives_the_same_arrays(name: str, poly: Polygon, monkeypatch: pytest.MonkeyPatch) -> None:
    reference = _build(poly, False, monkeypatch)
    compiled = _build(poly, True, monkeypatch)
    ref, got = reference.to_arrays(), compiled.to_arrays()
    assert ref.keys() == got.keys()
    for key in ref:
        assert got[key].dtype == ref[key].dtype, key
        assert np.array_equal(got[key], ref[key]), key
    assert np.array_equal(compiled._sub_min_a, reference._sub_min_a)
    assert np.array_equal(compiled._escape_a, reference._escape_a)


def test_the_shapes_exercise_tunnels_and_joins() -> None:
    """The comparison above is only as good as its shapes: some must have tunnel edges and deep trees."""
    with_tunnels = 0
    for _, poly in POLYGONS:
        tree = build_merge_tree(poly)
        with_tunnels += tree.table.tunnel_src.size > 0
    assert with_tunnels >= 5
    assert max(build_merge_tree(p)._t.parent.size for _, p in POLYGONS) > 10_000


def test_answers_read_from_either_tree_are_equal(monkeypatch: pytest.MonkeyPatch) -> None:
    """Queries and the listing, walked compiled on the compiled tree and in Python on the reference."""
    poly = normalize_polygon(star_polygon(200, seed=5, roughness=0.01 * 200 / (2 * np.pi)))[0]
    compiled = _build(poly, True, monkeypatch)
    monkeypatch.setenv("CAGING_JIT", "0")
    reference = build_merge_tree(poly)
    python_listing = immobilizing_grasps(poly, reference)
    grasps = [{k: {"s": g[k]["s"]} for k in ("finger1", "finger2")} for g in python_listing[:40]]
    python_answers = [reference.query(g, extent=False).to_dict() for g in grasps]
    monkeypatch.delenv("CAGING_JIT")
    monkeypatch.setattr(mergetree, "COMPILED_BUILD_MIN", 0)
    assert immobilizing_grasps(poly, compiled) == python_listing
    answers = [compiled.query(g, extent=False).to_dict() for g in grasps]
    for a, b in zip(answers, python_answers):
        a["stats"].pop("elapsed_s"), b["stats"].pop("elapsed_s")
    assert answers == python_answers
    assert any(a["caging_sets"] for a in answers)


def test_cached_arrays_of_a_compiled_tree_load_into_a_python_tree(monkeypatch: pytest.MonkeyPatch) -> None:
    poly = normalize_polygon(star_polygon(150, seed=2))[0]
    compiled = _build(poly, True, monkeypatch)
    monkeypatch.setenv("CAGING_JIT", "0")
    loaded = mergetree.MergeTree.from_arrays(poly, compiled.to_arrays())
    assert np.array_equal(loaded._sub_min_a, compiled._sub_min_a)
    assert loaded._t.immobilizing.tolist() == compiled._t.immobilizing.tolist()
