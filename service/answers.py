"""Answers straight from a cached merge tree, in the API process.

A merge tree already in the cache answers a ``cage2d`` query or the grasp
listing in milliseconds, so the synchronous endpoints use it directly instead
of a job round trip. Trees are kept in a small in-process LRU on top of the
shared cache; each lookup counts as a cache hit or miss (``where="api"``).
Answers themselves are deterministic functions of the object id and the
canonical request, so the last few thousand are kept too (``what="cage2d"``),
as the response bodies they are sent as, so that a repeated query is not encoded
again.
"""

from __future__ import annotations

import json
import threading
import time
from collections import OrderedDict
from typing import Any

from .cache import Cache, dumps_response
from .kinds import grasp_spec
from .kinds_planar import grasps_result, merge_tree_key, planar_polygon, tree_from_bytes, with_hole_notes
from .metrics import Metrics

__all__ = ["TreeAnswers"]


class TreeAnswers:
    """Merge-tree lookups for polygons whose tree is cached.

    Parameters
    ----------
    cache : Cache
    metrics : Metrics
    capacity : int
        Trees kept in memory.
    """

    def __init__(self, cache: Cache, metrics: Metrics, capacity: int, results: int = 4096):
        self.cache = cache
        self.metrics = metrics
        self.capacity = max(1, capacity)
        self.results_capacity = max(1, results)
        self._trees: OrderedDict[tuple[str, int | None], Any] = OrderedDict()
        self._results: OrderedDict[str, bytes] = OrderedDict()
        self._lock = threading.Lock()

    @staticmethod
    def _result_key(object_id: str, request: dict[str, Any]) -> str:
        return object_id + "\n" + json.dumps(request, sort_keys=True, separators=(",", ":"))

    def cached_cage2d(self, object_id: str, request: dict[str, Any]) -> bytes | None:
        """The response body of a cage2d answer computed before in this process (no I/O), or None."""
        key = self._result_key(object_id, request)
        with self._lock:
            result = self._results.get(key)
            if result is not None:
                self._results.move_to_end(key)
        if result is not None:
            self.metrics.cache.labels(what="cage2d", result="hit", where="api").inc()
        return result

    def forget(self, object_id: str) -> None:
        """Drop the tree and the answers of an object nobody holds any more."""
        prefix = object_id + "\n"
        with self._lock:
            for t in [t for t in self._trees if t[0] == object_id]:
                del self._trees[t]
            for k in [k for k in self._results if k.startswith(prefix)]:
                del self._results[k]

    def tree(self, object_id: str, geometry: dict[str, Any], hole: int | None = None) -> Any | None:
        """The merge tree of the object (or of its hole ``hole``) if cached (memory, then the shared cache), else None."""
        tkey = (object_id, hole)
        with self._lock:
            tree = self._trees.get(tkey)
            if tree is not None:
                self._trees.move_to_end(tkey)
        if tree is None:
            data = self.cache.get(merge_tree_key(object_id, hole))
            if data is not None:
                tree = tree_from_bytes(planar_polygon(geometry, hole), data)
            if tree is None:
                self.metrics.cache.labels(what="merge_tree", result="miss", where="api").inc()
                return None
            with self._lock:
                self._trees[tkey] = tree
                while len(self._trees) > self.capacity:
                    self._trees.popitem(last=False)
        self.metrics.cache.labels(what="merge_tree", result="hit", where="api").inc()
        return tree

    def cage2d(self, object_id: str, geometry: dict[str, Any], request: dict[str, Any]) -> bytes | None:
        """The response body of the cage2d result from the cached tree, or None when it is not cached or not
        applicable."""
        options = request.get("options") or {}
        if options.get("method") == "search" or not options.get("tunnels", True):
            return None
        hole = request.get("hole")
        tree = self.tree(object_id, geometry, hole)
        if tree is None:
            return None
        body = dumps_response(with_hole_notes(tree.query(grasp_spec(request["grasp"])).to_dict(), geometry, hole))
        key = self._result_key(object_id, request)
        with self._lock:
            self._results[key] = body
            while len(self._results) > self.results_capacity:
                self._results.popitem(last=False)
        return body

    def grasps(self, object_id: str, geometry: dict[str, Any], hole: int | None = None) -> dict[str, Any] | None:
        """The grasp listing (of the object, or inside its hole ``hole``) from the cached tree, or None."""
        t0 = time.perf_counter()
        tree = self.tree(object_id, geometry, hole)
        if tree is None:
            return None
        return grasps_result(tree, time.perf_counter() - t0)
