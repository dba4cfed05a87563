"""Random inline clouds and mesh options for ``plan2d`` never get a 5xx: a plan, or a 4xx problem naming its code."""

from __future__ import annotations

import asyncio

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from solver.errors import CODES
from solver.spatial.synthetic import dimpled_slab

from .conftest import A, Api

pytestmark = pytest.mark.anyio

coord = st.one_of(
    st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False),
    st.integers(min_value=-3, max_value=3),
    st.sampled_from([0.0, 1e-300, -1e-300, 1e99]),
)
point = st.one_of(st.lists(coord, min_size=2, max_size=2), st.lists(coord, min_size=3, max_size=3),
                  st.lists(coord, min_size=0, max_size=4))
plane = st.one_of(st.sampled_from(["best_fit", "xy", "stable_pose"]), st.tuples(coord, coord, coord))
cloud = st.fixed_dictionaries(
    {"points": st.lists(point, min_size=0, max_size=40)},
    optional={
        "plane": plane,
        "noise": st.floats(min_value=0, max_value=10),
        "ratio": st.floats(min_value=0, max_value=1),
        "holes": st.booleans(),
        "cells": st.integers(min_value=8, max_value=64),
        "density": st.floats(min_value=1e-6, max_value=10),
        "feature": st.floats(min_value=1e-6, max_value=10),
    },
)
mesh_options = st.fixed_dictionaries(
    {"outline": st.sampled_from(["section", "silhouette"])},
    optional={"height": st.floats(min_value=-2, max_value=2), "plane": plane, "tolerance": st.floats(0, 1)},
)


def _fuzz(api: Api, loop: asyncio.AbstractEventLoop, strategy: st.SearchStrategy, make_body, examples: int) -> list:
    seen: list[tuple[int, str | None]] = []

    @settings(max_examples=examples, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
    @given(strategy)
    def check(value: dict) -> None:
        async def go() -> tuple[int, str | None]:
            r = await api.client.post("/v1/jobs", json=make_body(value), headers=A)
            if r.status_code in (200, 202):
                job = (await api.client.get(f"{r.headers['location']}?wait=120", headers=A)).json()
                assert job["status"] in ("succeeded", "failed"), job
                if job["status"] == "failed":
                    assert job["problem"]["status"] < 500 and job["problem"]["code"] in CODES, job["problem"]
                    return 422, job["problem"]["code"]
                return 200, None
            assert r.status_code in (413, 422), (r.status_code, r.text)
            code = r.json()["code"]
            assert code in CODES, code
            return r.status_code, code

        seen.append(asyncio.run_coroutine_threadsafe(go(), loop).result(300))

    check()
    return seen


async def test_random_inline_clouds_never_5xx(api: Api) -> None:
    loop = asyncio.get_running_loop()
    seen = await loop.run_in_executor(
        None, _fuzz, api, loop, cloud, lambda c: {"kind": "plan2d", "cloud": c, "top": 1}, 40
    )
    assert any(status == 200 for status, _ in seen) and any(status == 422 for status, _ in seen)


async def test_random_mesh_outline_options_never_5xx(api: Api) -> None:
    slab = dimpled_slab(6.0, 1.0, 0.3, 1.0)
    obj = {"type": "mesh", "vertices": slab.vertices.tolist(), "faces": slab.faces.tolist()}
    loop = asyncio.get_running_loop()
    seen = await loop.run_in_executor(
        None, _fuzz, api, loop, mesh_options, lambda m: {"kind": "plan2d", "object": obj, "mesh": m, "top": 1}, 15
    )
    assert any(status == 200 for status, _ in seen)
