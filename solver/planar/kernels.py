"""Compiled loops of the merge tree, building and listing (numba; imported only when used).

Each kernel makes the same comparisons on the same doubles as the NumPy/Python reference it
replaces in :mod:`.mergetree`, so the arrays it returns are equal to the reference's (the
tests compare them with ``==``):

* :func:`field_minima`: ``fields.field_rows`` then ``minima.block_minima``, row by row (two
  rows of nodes held, only the rectangle minima kept);
* :func:`basin_labels`: ``_basins`` (the rectangles' pointer forest, labelled in the order
  of each basin's first rectangle, as SciPy's ``connected_components`` numbers them);
* :func:`cross_edges` and :func:`spanning_forest`: ``_cross_edges`` then
  ``_spanning_edges``: Boruvka's algorithm under the reference's total order
  (weight, basin pair, position), whose minimum spanning forest is unique, so it is the one
  the reference finds; no edge list of the n^2 sides is sorted;
* :func:`leaf_minima`: the basins' minima and escape flags; :func:`join_tree`: ``_kruskal``;
  :func:`leaf_order`: ``_leaf_order``;
  :func:`subtree_min_escape`: the loop of ``MergeTree._derive``; :func:`strict_minima`:
  ``MergeTree._keep_strict``;
* :func:`walk_many`: :meth:`.mergetree.MergeTree._walk` for many grasps at once.
"""

from __future__ import annotations

import numpy as np

from ..jit import njit

__all__ = [
    "basin_labels",
    "cross_edges",
    "field_minima",
    "join_tree",
    "leaf_minima",
    "leaf_order",
    "spanning_forest",
    "strict_minima",
    "subtree_min_escape",
    "walk_many",
]


@njit
def walk_many(
    heads: np.ndarray,
    leaves: np.ndarray,
    d0: np.ndarray,
    eps: float,
    parent: np.ndarray,
    level: np.ndarray,
    left: np.ndarray,
    right: np.ndarray,
    sub_min: np.ndarray,
    escape: np.ndarray,
    saddle: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Punctures and escape opening of every grasp, walking from its leaf to the root.

    Parameters
    ----------
    heads, leaves : (g,) int64
        Grasp nodes and their tree leaves.
    d0 : (g,) float
        Their openings.
    eps : float
    parent, left, right, saddle : (t,) int64
    level, sub_min : (t,) float
    escape : (t,) bool

    Returns
    -------
    start : (g + 1,) int64
        Grasp ``i``'s punctures are rows ``start[i]:start[i + 1]`` of the next three.
    levels : (p,) float
    saddles, subtrees : (p,) int64
    esc : (g,) float
        Escape opening, ``nan`` where the walk reaches the root without escaping.
    """
    g = heads.shape[0]
    start = np.zeros(g + 1, dtype=np.int64)
    cap = max(16, 4 * g)
    levels = np.empty(cap)
    saddles = np.empty(cap, dtype=np.int64)
    subtrees = np.empty(cap, dtype=np.int64)
    esc = np.full(g, np.nan)
    n = 0
    for i in range(g):
        start[i] = n
        cur = leaves[i]
        base = n
        done = False
        for step in range(2 * parent.shape[0] + 1):
            if n + 1 >= cap:
                cap *= 2
                levels = np.concatenate((levels, np.empty(cap - levels.shape[0])))
                saddles = np.concatenate((saddles, np.empty(cap - saddles.shape[0], dtype=np.int64)))
                subtrees = np.concatenate((subtrees, np.empty(cap - subtrees.shape[0], dtype=np.int64)))
            if step == 0:
                # The node's own basin already goes lower: a puncture at its level.
                if sub_min[cur] < d0[i] - eps:
                    levels[n], saddles[n], subtrees[n] = d0[i], heads[i], cur
                    n += 1
                    if escape[cur]:
                        esc[i] = d0[i]
                        done = True
                if done:
                    break
                continue
            j = parent[cur]
            if j < 0:
                break
            other = right[j] if left[j] == cur else left[j]
            lv = level[j]
            if sub_min[other] < lv - eps and not (n > base and lv <= levels[n - 1] + eps):
                levels[n], saddles[n], subtrees[n] = lv, saddle[j], cur
                n += 1
            if escape[other]:
                esc[i] = levels[n - 1] if n > base else lv
                break
            cur = j
    start[g] = n
    return start, levels[:n], saddles[:n], subtrees[:n], esc


@njit
def _find(parent: np.ndarray, x: int) -> int:
    root = x
    while parent[root] != root:
        root = parent[root]
    while parent[x] != root:
        nxt = parent[x]
        parent[x] = root
        x = nxt
    return root


@njit
def basin_labels(rect_arg: np.ndarray) -> np.ndarray:
    """Basin of every rectangle: the weak components of the pointers across each minimum side.

    Parameters
    ----------
    rect_arg : (n, n) int8
        Side attaining each rectangle's minimum (``DistanceField.rect_arg``).

    Returns
    -------
    (n * n,) int32
        Components numbered in the order of their first rectangle (flat index ``a * n + b``).
    """
    n = rect_arg.shape[0]
    nn = n * n
    parent = np.arange(nn).astype(np.int32)
    for a in range(n):
        for b in range(n):
            code = rect_arg[a, b]
            ta, tb = a, b
            if code == 0:
                ta = (a - 1 + n) % n
            elif code == 1:
                ta = (a + 1) % n
            elif code == 2:
                tb = (b - 1 + n) % n
            else:
                tb = (b + 1) % n
            ra = _find(parent, a * n + b)
            rb = _find(parent, ta * n + tb)
            if ra != rb:
                parent[max(ra, rb)] = min(ra, rb)
    # Every root is the smallest rectangle of its basin, so relabelling in index order meets
    # a root before the rest of its basin; the forest array becomes the label array.
    for i in range(nn):
        parent[i] = _find(parent, i)
    count = 0
    for i in range(nn):
        root = parent[i]
        if root == i:
            parent[i] = count
            count += 1
        else:
            parent[i] = parent[root]
    return parent


@njit
def _field_row(
    v: np.ndarray, t: np.ndarray, length: np.ndarray, eps: float, i: int, vv: np.ndarray, ve: np.ndarray, ev: np.ndarray
) -> None:
    """Row ``i`` of ``fields._basics``: VV(i, j), VE(i, j) and EV(i, j) for every j, into (n,) arrays."""
    for j in range(v.shape[0]):
        dx = v[i, 0] - v[j, 0]
        dy = v[i, 1] - v[j, 1]
        vv[j] = np.hypot(dx, dy)
        along = dx * t[j, 0] + dy * t[j, 1]
        ve[j] = abs(dx * t[j, 1] - dy * t[j, 0]) if along > eps and along < length[j] - eps else np.inf
        along = -(dx * t[i, 0] + dy * t[i, 1])
        ev[j] = abs(dx * t[i, 1] - dy * t[i, 0]) if along > eps and along < length[i] - eps else np.inf


@njit
def _argmin3(a: float, b: float, c: float) -> tuple[float, int]:
    """``fields._argmin`` of three values: the minimum and the first index attaining it."""
    best, arg = a, 0
    if b < best:
        best, arg = b, 1
    if c < best:
        best, arg = c, 2
    return best, arg


@njit
def _rect_row(
    vv0: np.ndarray,
    ve0: np.ndarray,
    ev0: np.ndarray,
    vv1: np.ndarray,
    ve1: np.ndarray,
    rect: np.ndarray,
    rect_arg: np.ndarray,
) -> None:
    """Rectangle minima of a row from the nodes of that row (``*0``) and the next (``*1``)."""
    n = vv0.shape[0]
    for b in range(n):
        c = (b + 1) % n
        s1, _ = _argmin3(vv0[b], vv0[c], ve0[b])
        s1n, _ = _argmin3(vv1[b], vv1[c], ve1[b])
        s2, _ = _argmin3(vv0[b], vv1[b], ev0[b])
        s2n, _ = _argmin3(vv0[c], vv1[c], ev0[c])
        best, arg = s1, 0
        if s1n < best:
            best, arg = s1n, 1
        if s2 < best:
            best, arg = s2, 2
        if s2n < best:
            best, arg = s2n, 3
        rect[b] = best
        rect_arg[b] = arg


@njit
def field_minima(
    v: np.ndarray, t: np.ndarray, length: np.ndarray, eps: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Rectangle minima and local minima of ``d``, row by row (``fields.field_rows`` then ``minima.block_minima``).

    Parameters
    ----------
    v, t : (n, 2) float
        Vertices and unit edge tangents.
    length : (n,) float
        Edge lengths.
    eps : float

    Returns
    -------
    rect : (n, n) float
    rect_arg : (n, n) int8
    minima : (m,) int64
        Node ids of the local minima with ``d > eps`` (unsorted).
    nodes_total : int
        VV nodes plus the VE and EV nodes that exist.
    """
    n = v.shape[0]
    nn = n * n
    rect = np.empty((n, n))
    rect_arg = np.empty((n, n), dtype=np.int8)
    vv0, ve0, ev0 = np.empty(n), np.empty(n), np.empty(n)
    vv1, ve1, ev1 = np.empty(n), np.empty(n), np.empty(n)
    # Rectangle row n - 1 first: the minimum tests of row 0 look at it.
    _field_row(v, t, length, eps, n - 1, vv0, ve0, ev0)
    _field_row(v, t, length, eps, 0, vv1, ve1, ev1)
    _rect_row(vv0, ve0, ev0, vv1, ve1, rect[n - 1], rect_arg[n - 1])
    vv0[:], ve0[:], ev0[:] = vv1, ve1, ev1
    cap = 1024
    minima = np.empty(cap, dtype=np.int64)
    m = 0
    total = 0
    for i in range(n):
        if i < n - 1:
            _field_row(v, t, length, eps, i + 1, vv1, ve1, ev1)
            _rect_row(vv0, ve0, ev0, vv1, ve1, rect[i], rect_arg[i])
        up = rect[(i - 1 + n) % n]
        row = rect[i]
        for j in range(n):
            left = (j - 1 + n) % n
            r, r_up, r_left, r_diag = row[j], up[j], row[left], up[left]
            if m + 3 >= cap:
                cap *= 2
                grown = np.empty(cap, dtype=np.int64)
                grown[:m] = minima[:m]
                minima = grown
            total += 1
            if vv0[j] <= min(min(r, r_up), min(r_left, r_diag)) + eps and vv0[j] > eps:
                minima[m] = i * n + j
                m += 1
            if np.isfinite(ve0[j]):
                total += 1
                if ve0[j] <= min(r, r_up) + eps and ve0[j] > eps:
                    minima[m] = nn + i * n + j
                    m += 1
            if np.isfinite(ev0[j]):
                total += 1
                if ev0[j] <= min(r, r_left) + eps and ev0[j] > eps:
                    minima[m] = 2 * nn + i * n + j
                    m += 1
        vv0[:], ve0[:], ev0[:] = vv1, ve1, ev1
    return rect, rect_arg, minima[:m], total


@njit
def cross_edges(
    v: np.ndarray,
    t: np.ndarray,
    length: np.ndarray,
    eps: float,
    labels: np.ndarray,
    tunnel_lo: np.ndarray,
    tunnel_hi: np.ndarray,
    tunnel_w: np.ndarray,
    tunnel_src: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Edges between different basins (``mergetree._cross_edges``), less those another edge of the same pair beats.

    The sides are evaluated again row by row (storing the n^2 side minima would cost more
    than recomputing them). Edge id ``k * n + b`` is side1 ``[k, b]`` (rectangles
    ``(k - 1, b)`` and ``(k, b)``), ``n^2 + a * n + k`` side2 ``[a, k]`` (rectangles
    ``(a, k - 1)`` and ``(a, k)``), ``2 n^2 + t`` tunnel ``t``: the reference's positions.
    Consecutive sides along a basin boundary join the same two basins; of such a run only the
    first in the order (weight, id) is kept: a dropped edge is never in the spanning forest,
    the kept one joins the same pair before it. side1 runs along rows, side2 along columns.

    Parameters
    ----------
    v, t : (n, 2) float; length : (n,) float; eps : float
    labels : (n * n,) int32
        Basins.
    tunnel_lo, tunnel_hi : (u,) int64
        Basins of each tunnel edge's start and end; ``tunnel_w`` (u,) float its weight,
        ``tunnel_src`` (u,) int64 its start node.

    Returns
    -------
    lo, hi : (e,) int64
        Lower and higher basin.
    w : (e,) float
    ids : (e,) int64
    saddle : (e,) int64
        The node attaining the weight.
    """
    n = v.shape[0]
    nn = n * n
    cap = 1024
    lo_out = np.empty(cap, dtype=np.int64)
    hi_out = np.empty(cap, dtype=np.int64)
    w_out = np.empty(cap)
    id_out = np.empty(cap, dtype=np.int64)
    s_out = np.empty(cap, dtype=np.int64)
    col_lo = np.full(n, -1, dtype=np.int64)
    col_hi = np.full(n, -1, dtype=np.int64)
    col_at = np.full(n, -1, dtype=np.int64)
    vv0, ve0, ev0 = np.empty(n), np.empty(n), np.empty(n)
    vv1, ve1, ev1 = np.empty(n), np.empty(n), np.empty(n)
    _field_row(v, t, length, eps, 0, vv0, ve0, ev0)
    m = 0
    run_lo, run_hi, run_at = -1, -1, -1
    for i in range(n):
        _field_row(v, t, length, eps, (i + 1) % n, vv1, ve1, ev1)
        up = ((i - 1 + n) % n) * n
        for part in range(2):
            for b in range(n):
                c = (b + 1) % n
                if part == 0:
                    u, x = labels[up + b], labels[i * n + b]
                else:
                    u, x = labels[i * n + (b - 1 + n) % n], labels[i * n + b]
                if u == x:
                    continue
                lo, hi = min(u, x), max(u, x)
                if part == 0:
                    w, code = _argmin3(vv0[b], vv0[c], ve0[b])
                    e = i * n + b
                    node = i * n + b if code == 0 else (i * n + c if code == 1 else nn + i * n + b)
                    same = lo == run_lo and hi == run_hi
                    at = run_at
                else:
                    w, code = _argmin3(vv0[b], vv1[b], ev0[b])
                    e = nn + i * n + b
                    node = i * n + b if code == 0 else (((i + 1) % n) * n + b if code == 1 else 2 * nn + i * n + b)
                    same = lo == col_lo[b] and hi == col_hi[b]
                    at = col_at[b]
                if same:
                    if w < w_out[at] or (w == w_out[at] and e < id_out[at]):
                        w_out[at], id_out[at], s_out[at] = w, e, node
                    continue
                if m == cap:
                    cap *= 2
                    lo_out = _grow_int(lo_out, cap)
                    hi_out = _grow_int(hi_out, cap)
                    id_out = _grow_int(id_out, cap)
                    s_out = _grow_int(s_out, cap)
                    grown = np.empty(cap)
                    grown[:m] = w_out[:m]
                    w_out = grown
                lo_out[m], hi_out[m], w_out[m], id_out[m], s_out[m] = lo, hi, w, e, node
                if part == 0:
                    run_lo, run_hi, run_at = lo, hi, m
                else:
                    col_lo[b], col_hi[b], col_at[b] = lo, hi, m
                m += 1
        vv0[:], ve0[:], ev0[:] = vv1, ve1, ev1
    k = tunnel_lo.shape[0]
    total = m + k
    out = (
        _grow_int(lo_out[:m], total),
        _grow_int(hi_out[:m], total),
        np.empty(total),
        _grow_int(id_out[:m], total),
        _grow_int(s_out[:m], total),
    )
    out[2][:m] = w_out[:m]
    for q in range(k):
        if tunnel_lo[q] == tunnel_hi[q]:
            continue
        out[0][m] = min(tunnel_lo[q], tunnel_hi[q])
        out[1][m] = max(tunnel_lo[q], tunnel_hi[q])
        out[2][m] = tunnel_w[q]
        out[3][m] = 2 * nn + q
        out[4][m] = tunnel_src[q]
        m += 1
    return out[0][:m], out[1][:m], out[2][:m], out[3][:m], out[4][:m]


@njit
def _grow_int(a: np.ndarray, cap: int) -> np.ndarray:
    out = np.empty(cap, dtype=np.int64)
    out[: a.shape[0]] = a
    return out


@njit
def _before(w1: float, lo1: int, hi1: int, e1: int, w2: float, lo2: int, hi2: int, e2: int) -> bool:
    """Edge 1 comes before edge 2 in the order (weight, basin pair, id)."""
    if w1 != w2:
        return w1 < w2
    if lo1 != lo2:
        return lo1 < lo2
    if hi1 != hi2:
        return hi1 < hi2
    return e1 < e2


@njit
def spanning_forest(
    num_leaves: int, lo: np.ndarray, hi: np.ndarray, w: np.ndarray, ids: np.ndarray, saddle: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Minimum spanning forest of the basins under the order (weight, basin pair, id), by Boruvka.

    Parameters
    ----------
    lo, hi, w, ids, saddle : (e,)
        :func:`cross_edges`; overwritten (compacted round by round).

    Returns
    -------
    lo, hi, w, saddle : (f,)
        The forest's edges, unordered.
    """
    m = lo.shape[0]
    parent = np.arange(num_leaves)
    best = np.full(num_leaves, -1, dtype=np.int64)
    f_lo = np.empty(max(num_leaves - 1, 0), dtype=np.int64)
    f_hi = np.empty_like(f_lo)
    f_s = np.empty_like(f_lo)
    f_w = np.empty(f_lo.shape[0])
    f = 0
    while m > 0:
        kept = 0
        for i in range(m):
            ru, rv = _find(parent, lo[i]), _find(parent, hi[i])
            if ru == rv:
                continue
            lo[kept], hi[kept], w[kept], ids[kept], saddle[kept] = lo[i], hi[i], w[i], ids[i], saddle[i]
            for r in (ru, rv):
                c = best[r]
                if c < 0 or _before(w[kept], lo[kept], hi[kept], ids[kept], w[c], lo[c], hi[c], ids[c]):
                    best[r] = kept
            kept += 1
        m = kept
        # Every component's best edge of this round (the order is strict, so they make no cycle).
        joined = False
        for r in range(num_leaves):
            c = best[r]
            if c < 0:
                continue
            best[r] = -1
            ru, rv = _find(parent, lo[c]), _find(parent, hi[c])
            if ru != rv:
                parent[max(ru, rv)] = min(ru, rv)
                f_lo[f], f_hi[f], f_w[f], f_s[f] = lo[c], hi[c], w[c], saddle[c]
                f += 1
                joined = True
        if not joined:
            break
    return f_lo[:f], f_hi[:f], f_w[:f], f_s[:f]


@njit
def leaf_minima(labels: np.ndarray, rect: np.ndarray, num_leaves: int, eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Each basin's minimum and whether it holds an escape rectangle (``rect <= eps``).

    Parameters
    ----------
    labels : (n * n,) int32
    rect : (n * n,) float

    Returns
    -------
    leaf_min : (K,) float
    leaf_escape : (K,) bool
    """
    leaf_min = np.full(num_leaves, np.inf)
    leaf_escape = np.zeros(num_leaves, dtype=np.bool_)
    for i in range(labels.shape[0]):
        k = labels[i]
        if rect[i] < leaf_min[k]:
            leaf_min[k] = rect[i]
        if rect[i] <= eps:
            leaf_escape[k] = True
    return leaf_min, leaf_escape


@njit
def join_tree(
    num_leaves: int, leaf_min: np.ndarray, lo: np.ndarray, hi: np.ndarray, w: np.ndarray, s: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Join tree from edges sorted by weight, one tree node per union (``_kruskal``).

    Returns
    -------
    parent, level, saddle, left, right : (T,) int64, float, int64, int64, int64
    """
    cap = num_leaves + lo.shape[0]
    parent = np.full(cap, -1, dtype=np.int64)
    level = np.empty(cap)
    level[:num_leaves] = leaf_min
    saddle = np.full(cap, -1, dtype=np.int64)
    left = np.full(cap, -1, dtype=np.int64)
    right = np.full(cap, -1, dtype=np.int64)
    sets = np.arange(num_leaves)
    top = np.arange(num_leaves)
    j = num_leaves
    for e in range(lo.shape[0]):
        ra, rb = _find(sets, lo[e]), _find(sets, hi[e])
        if ra == rb:
            continue
        ta, tb = top[ra], top[rb]
        level[j] = w[e]
        saddle[j] = s[e]
        left[j] = ta
        right[j] = tb
        parent[ta] = j
        parent[tb] = j
        sets[rb] = ra
        top[ra] = j
        j += 1
    return parent[:j], level[:j], saddle[:j], left[:j], right[:j]


@njit
def leaf_order(
    num_leaves: int, parent: np.ndarray, left: np.ndarray, right: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Leaf positions with every subtree's leaves contiguous (``_leaf_order``).

    Returns
    -------
    leaf_lo, leaf_hi : (T,) int64
    leaf_pos : (K,) int64
    """
    total = parent.shape[0]
    size = np.zeros(total, dtype=np.int64)
    size[:num_leaves] = 1
    for j in range(num_leaves, total):
        size[j] = size[left[j]] + size[right[j]]
    lo = np.zeros(total, dtype=np.int64)
    offset = 0
    for j in range(total - 1, -1, -1):
        if parent[j] < 0:
            lo[j] = offset
            offset += size[j]
        if j >= num_leaves:
            lo[left[j]] = lo[j]
            lo[right[j]] = lo[j] + size[left[j]]
    return lo, lo + size, lo[:num_leaves].copy()


@njit
def subtree_min_escape(
    leaf_min: np.ndarray, leaf_escape: np.ndarray, left: np.ndarray, right: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Minimum and escape of every tree node's subtree (the loop of ``MergeTree._derive``).

    Returns
    -------
    sub_min : (T,) float
    escape : (T,) bool
    """
    k, total = leaf_min.shape[0], left.shape[0]
    sub_min = np.zeros(total)
    escape = np.zeros(total, dtype=np.bool_)
    sub_min[:k] = leaf_min
    escape[:k] = leaf_escape
    for j in range(k, total):
        sub_min[j] = min(sub_min[left[j]], sub_min[right[j]])
        escape[j] = escape[left[j]] or escape[right[j]]
    return sub_min, escape


@njit
def strict_minima(
    leaves: np.ndarray,
    d0: np.ndarray,
    eps: float,
    parent: np.ndarray,
    level: np.ndarray,
    left: np.ndarray,
    right: np.ndarray,
    sub_min: np.ndarray,
) -> np.ndarray:
    """Which minima no plateau at their own level joins to lower openings (``MergeTree._keep_strict``).

    Returns
    -------
    (g,) bool
    """
    keep = np.zeros(leaves.shape[0], dtype=np.bool_)
    for i in range(leaves.shape[0]):
        cur = leaves[i]
        if sub_min[cur] < d0[i] - eps:
            continue
        low = False
        while parent[cur] >= 0 and level[parent[cur]] <= d0[i] + eps:
            j = parent[cur]
            other = right[j] if left[j] == cur else left[j]
            if sub_min[other] < level[j] - eps:
                low = True
                break
            cur = j
        keep[i] = not low
    return keep
