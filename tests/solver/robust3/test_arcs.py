"""The arc-intersection kernel against dense sampling of the circle."""

import numpy as np

from solver.robust3.arcs import intersect_arcs


def test_matches_dense_sampling_and_witnesses_are_valid():
    rng = np.random.default_rng(0)
    m, k = 1000, 6
    A, B = rng.normal(size=(m, k)), rng.normal(size=(m, k))
    D = rng.normal(size=(m, k)) * 0.8
    ok, w, settled = intersect_arcs(A, B, D)
    assert settled.all()
    x = np.linspace(0, 2 * np.pi, 8000, endpoint=False)
    vals = A[:, :, None] * np.cos(x) + B[:, :, None] * np.sin(x) - D[:, :, None]
    best = vals.min(axis=1).max(axis=1)  # best slack over the samples
    clear = np.abs(best) > 1e-2
    assert (ok[clear] == (best[clear] > 0)).all()
    assert 0.05 < ok.mean() < 0.95
    wv = A * np.cos(w)[:, None] + B * np.sin(w)[:, None] - D
    assert (wv[ok] >= -1e-8 * np.hypot(A, B)[ok]).all()


def test_full_and_empty_circles():
    A = np.array([[0.0, 1.0], [1.0, 1.0], [0.0, 0.0]])
    B = np.zeros((3, 2))
    D = np.array([[-1.0, -2.0], [2.0, 0.0], [-1.0, -1.0]])
    ok, _, _ = intersect_arcs(A, B, D)
    assert ok.tolist() == [True, False, True]


def test_quick_mode_leaves_hard_cases_open():
    rng = np.random.default_rng(1)
    A, B = rng.normal(size=(2000, 8)), rng.normal(size=(2000, 8))
    D = rng.normal(size=(2000, 8)) * 0.5
    exact, _, _ = intersect_arcs(A, B, D)
    quick, _, settled = intersect_arcs(A, B, D, quick=True)
    assert (quick[settled] == exact[settled]).all()
    assert (~quick[~settled]).all()
    assert (~settled).any()
