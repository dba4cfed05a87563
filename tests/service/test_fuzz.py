"""Random polygons and grasps never get a 5xx: every answer is a result or a 4xx problem."""

from __future__ import annotations

import asyncio
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from .conftest import A, Api

pytestmark = pytest.mark.anyio

coord = st.one_of(
    st.floats(min_value=-100, max_value=100, allow_nan=False, allow_infinity=False),
    st.integers(min_value=-5, max_value=5),
)
ring = st.lists(st.tuples(coord, coord), min_size=3, max_size=14)
finger = st.one_of(
    st.fixed_dictionaries({"point": st.tuples(coord, coord)}),
    st.fixed_dictionaries({"s": st.floats(min_value=-50, max_value=50, allow_nan=False)}),
    st.fixed_dictionaries({"vertex": st.integers(min_value=0, max_value=20)}),
    st.fixed_dictionaries({"edge": st.integers(min_value=0, max_value=20)}),
)


def star(k: int, wobble: float) -> list[list[float]]:
    return [[(1 + wobble * (i % 2)) * math.cos(2 * math.pi * i / k), (1 + wobble * (i % 2)) * math.sin(2 * math.pi * i / k)] for i in range(k)]


async def test_random_rings_and_grasps_never_5xx(api: Api) -> None:
    loop_results: list[tuple[int, int]] = []

    @settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
    @given(verts=st.one_of(ring, st.builds(star, st.integers(5, 12), st.floats(0.1, 1.5))), f1=finger, f2=finger,
           snap=st.one_of(st.none(), st.floats(min_value=1e-6, max_value=10)))
    def check(verts: list, f1: dict, f2: dict, snap: float | None) -> None:
        grasp = {"finger1": f1, "finger2": f2}
        if snap is not None:
            grasp["snap_tolerance"] = snap
        body = {"object": {"type": "polygon", "vertices": [list(v) for v in verts]}, "grasp": grasp}

        async def go() -> tuple[int, int]:
            r1 = await api.client.post("/v1/objects", json=body["object"], headers=A)
            r2 = await api.client.post("/v1/cage2d", json=body, headers=A)
            return r1.status_code, r2.status_code

        codes = asyncio.run_coroutine_threadsafe(go(), loop).result(120)
        loop_results.append(codes)
        assert codes[0] in (200, 201, 422), codes
        assert codes[1] in (200, 202, 404, 422), codes

    loop = asyncio.get_running_loop()
    await asyncio.get_running_loop().run_in_executor(None, check)
    assert any(c[1] == 200 for c in loop_results)
