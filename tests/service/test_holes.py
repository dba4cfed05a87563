"""Objects with holes over the HTTP API: registration keeps them, jobs put both fingers inside one.

What each answer is checked against, independently of the service:

* canonical holes: by the coordinates the client sent (every input vertex of a hole must
  land on a vertex of its canonical ring at the same place), and by the published hash
  recipe written out here (``service.hashing`` docstring);
* answers in a hole: the library on the hole's boundary (``solver.planar.holes``) and the
  4D free-space grid of the whole object with its holes (``tests/solver/planar/reference.py``),
  on the shapes of ``tests/solver/planar/test_holes.py``;
* feature references in a hole, ``numbering: input``: the canonical reference is found by
  coordinates in ``GET /v1/objects/{id}``, as ``test_numbering.py`` does for the outer ring.
"""

from __future__ import annotations

import asyncio
import hashlib
import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from service.cache import key
from service.hashing import OBJECT_SCHEMA, canonical_polygon
from service.jobs import job_id_for
from service.kinds_planar import check_cage2d, merge_tree_key, planar_polygon
from solver import SOLVER_VERSION
from solver.errors import GeometryError
from solver.planar.cage import cage2d
from solver.planar.holes import hole_polygon
from solver.planar.mergetree import build_merge_tree
from tests.solver.planar import reference as ref
from tests.solver.planar.test_holes import FRAME, MUSHROOM, SMALL, TWO_MUSHROOMS, mushroom_holes

from .conftest import A, Api
from .shapes import WRENCH

pytestmark = pytest.mark.anyio

TALL = [(-1, -1), (7, -1), (7, 7.5), (-1, 7.5)]  # the frame of the two-hole cases of test_holes.py
MUSHROOM_GRASP = {"finger1": {"point": [2.5, 1.0]}, "finger2": {"point": [3.5, 1.0]}}


def _closed(ring) -> list[list[float]]:
    ring = [list(map(float, p)) for p in ring]
    return [*ring, ring[0]]


def _geojson(outer, holes) -> dict:
    return {"type": "geojson", "geojson": {"type": "Polygon", "coordinates": [_closed(outer)] + [_closed(h) for h in holes]}}


async def _register(api: Api, body: dict) -> dict:
    r = await api.client.post("/v1/objects", json=body, headers=A)
    assert r.status_code in (200, 201), r.text
    return r.json()


async def _job(api: Api, body: dict) -> dict:
    r = await api.client.post("/v1/jobs", json=body, headers=A)
    assert r.status_code in (200, 202), r.text
    r = await api.client.get(f"{r.headers['location']}?wait=120", headers=A)
    job = r.json()
    assert job["status"] == "succeeded", job
    return job


def _problem(r, status: int, code: str) -> dict:
    assert r.status_code == status, r.text
    assert r.headers["content-type"].startswith("application/problem+json")
    body = r.json()
    assert body["code"] == code and body["type"].endswith("/" + code) and body["status"] == status, body
    return body


def _signed_area(ring) -> float:
    v = np.asarray(ring, float)
    return 0.5 * float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))


def _published_id(outer, holes, q: float) -> str:
    """The object id by the recipe of the ``service.hashing`` docstring, written out from it."""

    def grid(ring) -> bytes:
        g = np.rint(np.asarray(ring, float) / q).astype("<i8")
        return np.int64(g.shape[0]).astype("<i8").tobytes() + g.tobytes()

    h = hashlib.sha256(f"caging-object|{OBJECT_SCHEMA}|{SOLVER_VERSION}|polygon|".encode())
    h.update(np.int64(round(math.log2(q))).astype("<i8").tobytes())
    h.update(grid(outer))
    if holes:
        h.update(b"holes|" + np.int64(len(holes)).astype("<i8").tobytes())
        for ring in holes:
            h.update(grid(ring))
    return "ob_" + h.hexdigest()[:40]


# Registration ------------------------------------------------------------------


async def test_geojson_with_two_holes_keeps_them_canonical(api: Api) -> None:
    obj = await _register(api, _geojson(TALL, [MUSHROOM, SMALL]))
    rep, geo = obj["report"], obj["geometry"]
    assert rep["holes"] == 2 and rep["holes_ignored"] == 0 and len(geo["holes"]) == 2
    assert sorted(rep["hole_map"]) == [0, 1]
    for k, given_ring in enumerate([MUSHROOM, SMALL]):
        ring = np.asarray(geo["holes"][rep["hole_map"][k]])
        assert _signed_area(ring) < 0  # clockwise: the object to the left of each edge
        assert tuple(ring[0]) == min(map(tuple, ring))  # starts at its smallest vertex
        assert shapely.Polygon(ring).equals(shapely.Polygon(given_ring))
        # Every input vertex of the hole lands on the canonical vertex at the same place.
        for i, j in enumerate(rep["hole_index_maps"][k][: len(given_ring)]):
            assert np.allclose(ring[j], given_ring[i])
    # The holes come sorted by their coordinates (the small one starts further left).
    assert [h[0] for h in geo["holes"]] == sorted(h[0] for h in geo["holes"])
    assert any(c["kind"] == "holes_reordered" for c in rep["changes"])
    assert any(c["name"] == "holes_valid" and c["passed"] for c in rep["checks"])
    # Read back as registered.
    got = (await api.client.get(f"/v1/objects/{obj['id']}", headers=A)).json()
    assert got["geometry"]["holes"] == geo["holes"]


async def test_one_id_whatever_the_hole_order_start_or_direction(api: Api) -> None:
    base = await _register(api, _geojson(TALL, [MUSHROOM, SMALL]))
    variants = [
        _geojson(TALL[::-1], [SMALL, MUSHROOM]),
        _geojson(TALL[2:] + TALL[:2], [MUSHROOM[5:] + MUSHROOM[:5], SMALL[::-1]]),
        {"type": "polygon", "vertices": TALL, "holes": [SMALL[1:] + SMALL[:1], MUSHROOM[::-1]]},
        {"type": "polygon", "vertices": _closed(TALL), "holes": [_closed(MUSHROOM[::-1]), SMALL]},
    ]
    for body in variants:
        assert (await _register(api, body))["id"] == base["id"], body
    wkt = shapely.Polygon(TALL, [SMALL[::-1], MUSHROOM]).wkt.encode()
    r = await api.client.post("/v1/objects", files={"file": ("part.wkt", wkt)}, headers=A)
    assert r.status_code in (200, 201), r.text
    assert r.json()["id"] == base["id"] and r.json()["report"]["holes"] == 2


async def test_holes_never_collide_with_the_outer_ring_and_old_ids_stay(api: Api) -> None:
    both = await _register(api, _geojson(TALL, [MUSHROOM, SMALL]))
    one = await _register(api, _geojson(TALL, [MUSHROOM]))
    none = await _register(api, {"type": "polygon", "vertices": TALL})
    assert len({both["id"], one["id"], none["id"]}) == 3
    assert none["report"]["holes"] == 0 and none["geometry"]["holes"] == []
    q = both["report"]["quantum"]
    # The published recipe: a hole-less polygon hashes exactly the bytes it did before holes were kept.
    assert none["id"] == _published_id(none["geometry"]["vertices"], [], q)
    assert both["id"] == _published_id(both["geometry"]["vertices"], both["geometry"]["holes"], q)


async def test_the_published_example_with_a_hole_is_the_mushroom(api: Api) -> None:
    schema = (await api.client.get("/openapi.json")).json()
    examples = schema["paths"]["/v1/objects"]["post"]["requestBody"]["content"]["application/json"]["examples"]
    obj = await _register(api, examples["polygon_with_hole"]["value"])
    assert obj["id"] == canonical_polygon(FRAME, [MUSHROOM]).id and obj["report"]["holes"] == 1


async def test_bad_holes_are_refused_where_they_are(api: Api) -> None:
    crossing = [(5, 5), (9, 5), (9, 6), (5, 6)]
    body = _problem(await api.client.post("/v1/objects", json=_geojson(FRAME, [crossing]), headers=A), 422, "invalid_hole")
    assert "not valid" in body["detail"]
    overlapping = [[(0.5, 0.5), (2, 0.5), (2, 2), (0.5, 2)], [(1, 1), (3, 1), (3, 3), (1, 3)]]
    _problem(await api.client.post("/v1/objects", json=_geojson(FRAME, overlapping), headers=A), 422, "invalid_hole")
    r = await api.client.post("/v1/objects", json=_geojson(FRAME, [MUSHROOM, [(1, 1), (2, 2)]]), headers=A)
    assert _problem(r, 422, "too_few_vertices")["location"]["hole"] == 1
    bowtie = [(1, 1), (3, 3), (3, 1), (1, 3)]
    body = _problem(await api.client.post("/v1/objects", json=_geojson(FRAME, [MUSHROOM, bowtie]), headers=A), 422, "self_intersection")
    assert body["location"]["hole"] == 1
    r = await api.client.post(
        "/v1/objects",
        content=b'{"type": "polygon", "vertices": [[0,0],[9,0],[9,9],[0,9]], "holes": [[[1,1],[2,1],[NaN,2]]]}',
        headers=A | {"content-type": "application/json"},
    )
    assert _problem(r, 422, "non_finite_coordinate")["location"] == {"hole": 0, "vertex": 2}
    for geojson in ({"type": "Polygon", "coordinates": [_closed(FRAME), 7]}, {"type": "Feature", "geometry": [1]}):
        _problem(await api.client.post("/v1/objects", json={"type": "geojson", "geojson": geojson}, headers=A), 422, "bad_geojson")


async def test_the_wrench_dxf_keeps_its_slot_and_answers_in_it(api: Api) -> None:
    from pathlib import Path

    r = await api.client.post("/v1/objects", files={"file": ("wrench.dxf", Path(WRENCH).read_bytes())}, headers=A)
    assert r.status_code in (200, 201), r.text
    obj = r.json()
    assert obj["report"]["holes"] == 1
    grasps = await api.client.get(f"/v1/objects/{obj['id']}/grasps?hole=0", headers=A)
    if grasps.status_code == 202:
        grasps = await api.client.get(f"{grasps.headers['location']}?wait=120", headers=A)
        grasps = grasps.json()["result"]
    else:
        assert grasps.status_code == 200, grasps.text
        grasps = grasps.json()
    # test_holes.py: the slot holds no grasp (the grid confirms fingers across it pinch).
    assert grasps["grasps"] == []


# Jobs in a hole -----------------------------------------------------------------


async def test_cage2d_in_a_hole_is_the_librarys_answer_and_the_grids(api: Api) -> None:
    obj = await _register(api, _geojson(FRAME, [MUSHROOM]))
    job = await _job(api, {"kind": "cage2d", "object_id": obj["id"], "hole": 0, "grasp": MUSHROOM_GRASP})
    res = job["result"]
    assert job["request"]["hole"] == 0
    lib = cage2d(hole_polygon(FRAME, [MUSHROOM], 0)[0], MUSHROOM_GRASP_LIB).to_dict()
    assert res["caged"] and res["escape_opening"] == pytest.approx(lib["escape_opening"], abs=1e-9)
    assert [c["max_opening"] for c in res["caging_sets"]] == pytest.approx([c["max_opening"] for c in lib["caging_sets"]])
    assert res["escape_opening"] == pytest.approx(5**0.5, abs=1e-9)  # by hand, test_holes.py
    grid = ref.free_space_escape(FRAME, (2.5, 1.0), (3.5, 1.0), 0.25, holes=[MUSHROOM])
    assert -1e-9 <= grid.value - res["escape_opening"] <= grid.bound + 1e-9
    assert any("inside hole 0" in n for n in res["notes"])
    # Positions and arc lengths are on the hole's ring: every finger point lies on it.
    ring = shapely.LinearRing(obj["geometry"]["holes"][0])
    for g in [res["start"], res["immobilizing_grasp"]] + [c["puncture"] for c in res["caging_sets"]]:
        for f in ("finger1", "finger2"):
            assert ring.distance(shapely.Point(g[f]["point"])) < 1e-9
    # The outer ring (a square: convex) is another question with another job and answer.
    outside = await api.client.post(
        "/v1/jobs",
        json={"kind": "cage2d", "object_id": obj["id"], "grasp": {"finger1": {"point": [-1, 3]}, "finger2": {"point": [7, 3]}}},
        headers=A,
    )
    assert outside.status_code in (200, 202) and outside.json()["id"] != job["id"]
    outside = await _job(api, {"kind": "cage2d", "object_id": obj["id"], "grasp": {"finger1": {"point": [-1, 3]}, "finger2": {"point": [7, 3]}}})
    assert not outside["result"]["caged"] and "hole" not in outside["request"]
    assert any("1 hole(s)" in n for n in outside["result"]["notes"])
    # A request without hole keeps the job id it had before holes existed (no hole key hashed).
    assert outside["id"] == job_id_for("alice", outside["request"])
    cache = api.services.cache
    assert cache.get(merge_tree_key(obj["id"], 0)) is not None and cache.get(merge_tree_key(obj["id"])) is not None
    assert merge_tree_key(obj["id"], 0) == key("mergetree", SOLVER_VERSION, "hole0", obj["id"])


MUSHROOM_GRASP_LIB = {"finger1": {"point": (2.5, 1.0)}, "finger2": {"point": (3.5, 1.0)}}


async def test_sync_cage2d_in_a_hole_answers_like_the_job(api: Api) -> None:
    obj = await _register(api, _geojson(TALL, [SMALL, TWO_MUSHROOMS]))
    k = obj["report"]["hole_map"][1]  # the two mushrooms, wherever the canonical order put them
    poly, _ = hole_polygon(TALL, [SMALL, TWO_MUSHROOMS], 1)
    grasps = build_merge_tree(poly).immobilizing_grasps()
    g = max(grasps, key=lambda g: g["escape_opening"])
    grasp = {"finger1": {"point": list(g["finger1"]["point"])}, "finger2": {"point": list(g["finger2"]["point"])}}
    body = {"object_id": obj["id"], "hole": k, "grasp": grasp}
    first = await api.client.post("/v1/cage2d", json=body, headers=A)
    if first.status_code == 202:
        first = await api.client.get(f"{first.headers['location']}?wait=120", headers=A)
        res = first.json()["result"]
    else:
        assert first.status_code == 200, first.text
        res = first.json()
    again = await api.client.post("/v1/cage2d", json=body, headers=A)  # from the cached tree of that hole
    assert again.status_code == 200
    assert again.json()["escape_opening"] == pytest.approx(res["escape_opening"]) == pytest.approx(g["escape_opening"])
    assert again.json()["notes"] == res["notes"]
    grid = ref.free_space_escape(TALL, g["finger1"]["point"], g["finger2"]["point"], 0.25, holes=[SMALL, TWO_MUSHROOMS])
    assert -1e-9 <= grid.value - res["escape_opening"] <= grid.bound + 1e-9
    # Without the hole the same points are not on the boundary the request names.
    r = await api.client.post("/v1/cage2d", json={"object_id": obj["id"], "grasp": grasp}, headers=A)
    assert _problem(r, 422, "finger_in_hole")["location"]["hole"] == k
    # Nor is a point in the other hole on the ring of hole k.
    split = {"finger1": grasp["finger1"], "finger2": {"point": [3.0, 6.5]}}
    r = await api.client.post("/v1/cage2d", json={"object_id": obj["id"], "hole": k, "grasp": split}, headers=A)
    loc = _problem(r, 422, "finger_in_hole")["location"]
    assert loc["hole"] == 1 - k and loc["field"] == "grasp.finger2.point"


async def test_grasps_listing_in_a_hole_is_cached_per_hole(api: Api) -> None:
    obj = await _register(api, _geojson(TALL, [SMALL, TWO_MUSHROOMS]))
    k = obj["report"]["hole_map"][1]
    job = await _job(api, {"kind": "grasps2d", "object_id": obj["id"], "hole": k})
    poly, _ = hole_polygon(TALL, [SMALL, TWO_MUSHROOMS], 1)
    lib = build_merge_tree(poly).immobilizing_grasps()
    listed = job["result"]["grasps"]
    assert sorted(g["escape_opening"] for g in listed) == pytest.approx(sorted(g["escape_opening"] for g in lib))
    assert len(listed) == 3  # test_holes.py's table: three grasps in the second hole
    r = await api.client.get(f"/v1/objects/{obj['id']}/grasps?hole={k}", headers=A)
    assert r.status_code == 200 and r.json()["grasps"] == listed
    other = await api.client.get(f"/v1/objects/{obj['id']}/grasps?hole={1 - k}", headers=A)
    if other.status_code == 202:
        other = await api.client.get(f"{other.headers['location']}?wait=120", headers=A)
        small = other.json()["result"]["grasps"]
    else:
        small = other.json()["grasps"]
    assert small == []  # a convex hole: nothing to squeeze
    assert job["id"] != (await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": obj["id"]}, headers=A)).json()["id"]


async def test_hole_features_in_input_numbering_ask_the_canonical_question(api: Api) -> None:
    # The mushroom hole written from another start vertex and counter-clockwise (canonical: clockwise), second.
    hole_in = MUSHROOM[4:] + MUSHROOM[:4]
    obj_body = _geojson(TALL, [SMALL, hole_in])
    ring = np.asarray(hole_in, float)
    n = len(ring)

    def input_edge(a, b) -> int:
        return next(i for i in range(n) if {tuple(ring[i]), tuple(ring[(i + 1) % n])} == {a, b})

    e1, e2 = input_edge((2.5, 0.0), (2.5, 2.0)), input_edge((3.5, 2.0), (3.5, 0.0))
    job_in = await _job(
        api,
        {"kind": "cage2d", "object": obj_body, "numbering": "input", "hole": 1,
         "grasp": {"finger1": {"edge": e1}, "finger2": {"edge": e2}}},
    )
    obj = (await api.client.get(f"/v1/objects/{job_in['object_id']}", headers=A)).json()
    # The canonical hole and edges, found by coordinates.
    k = next(j for j, h in enumerate(obj["geometry"]["holes"]) if shapely.Polygon(h).equals(shapely.Polygon(MUSHROOM)))
    canon = np.asarray(obj["geometry"]["holes"][k])
    m = len(canon)

    def canon_edge(a, b) -> int:
        return next(i for i in range(m) if {tuple(canon[i]), tuple(canon[(i + 1) % m])} == {a, b})

    assert job_in["request"]["hole"] == k
    assert job_in["request"]["grasp"]["finger1"]["edge"] == canon_edge((2.5, 0.0), (2.5, 2.0))
    assert job_in["request"]["grasp"]["finger2"]["edge"] == canon_edge((3.5, 2.0), (3.5, 0.0))
    job_canon = await _job(api, {"kind": "cage2d", "object_id": obj["id"], "hole": k, "grasp": job_in["request"]["grasp"]})
    assert job_canon["id"] == job_in["id"]
    assert job_in["result"]["escape_opening"] == pytest.approx(5**0.5, abs=1e-9)
    # An arc length along the input ring, from its vertex 0 in its direction, reaches the same point.
    s_mid = float(np.sum(np.hypot(*np.diff(ring[: e1 + 1], axis=0).T))) + 1.0  # 1 along input edge e1
    job_s = await _job(
        api,
        {"kind": "cage2d", "object": obj_body, "numbering": "input", "hole": 1,
         "grasp": {"finger1": {"s": s_mid}, "finger2": {"edge": e2}}},
    )
    p = np.asarray(job_s["result"]["start"]["finger1"]["point"])
    a, b = ring[e1], ring[(e1 + 1) % n]
    assert np.allclose(p, a + (b - a) / np.hypot(*(b - a)))
    r = await api.client.post(
        "/v1/jobs",
        json={"kind": "cage2d", "object": obj_body, "numbering": "input", "hole": 2, "grasp": MUSHROOM_GRASP},
        headers=A,
    )
    assert _problem(r, 422, "bad_hole")["location"]["field"] == "hole"


async def test_deleting_the_object_drops_the_trees_of_its_holes(api: Api) -> None:
    obj = await _register(api, _geojson([(-2, -2), (8, -2), (8, 8), (-2, 8)], [MUSHROOM]))
    await _job(api, {"kind": "grasps2d", "object_id": obj["id"], "hole": 0})
    await _job(api, {"kind": "grasps2d", "object_id": obj["id"]})
    cache = api.services.cache
    assert cache.get(merge_tree_key(obj["id"], 0)) is not None and cache.get(merge_tree_key(obj["id"])) is not None
    assert (await api.client.get(f"/v1/objects/{obj['id']}/grasps?hole=0", headers=A)).status_code == 200
    assert api.services.answers.tree(obj["id"], obj["geometry"], 0) is not None  # held in memory now
    assert (await api.client.delete(f"/v1/objects/{obj['id']}", headers=A)).status_code == 204
    assert cache.get(merge_tree_key(obj["id"], 0)) is None and cache.get(merge_tree_key(obj["id"])) is None
    assert api.services.answers.tree(obj["id"], obj["geometry"], 0) is None


# Errors ---------------------------------------------------------------------------


async def test_a_hole_the_object_lacks_is_bad_hole_everywhere(api: Api) -> None:
    obj = await _register(api, _geojson(FRAME, [MUSHROOM]))
    plain = await _register(api, {"type": "polygon", "vertices": FRAME})
    for oid, k in ((obj["id"], 1), (plain["id"], 0), (obj["id"], 10**8)):
        for url, body in (
            ("/v1/jobs", {"kind": "cage2d", "object_id": oid, "hole": k, "grasp": MUSHROOM_GRASP}),
            ("/v1/jobs", {"kind": "grasps2d", "object_id": oid, "hole": k}),
            ("/v1/cage2d", {"object_id": oid, "hole": k, "grasp": MUSHROOM_GRASP}),
        ):
            loc = _problem(await api.client.post(url, json=body, headers=A), 422, "bad_hole")["location"]
            assert loc["field"] == "hole" and loc["hole"] == k
        r = await api.client.get(f"/v1/objects/{oid}/grasps?hole={k}", headers=A)
        assert _problem(r, 422, "bad_hole")["location"]["field"] == "hole"
    for k in (-1, 10**9, "1", 1.5):
        r = await api.client.post("/v1/jobs", json={"kind": "grasps2d", "object_id": obj["id"], "hole": k}, headers=A)
        _problem(r, 422, "invalid_request")
    r = await api.client.post(
        "/v1/jobs",
        json={"kind": "cage2d", "object_id": obj["id"], "hole": 0, "grasp": {"finger1": {"vertex": 12}, "finger2": {"edge": 0}}},
        headers=A,
    )
    assert _problem(r, 422, "bad_feature_index")["location"]["count"] == len(MUSHROOM)


async def test_placements_in_a_hole_are_the_librarys_on_the_holes_boundary(api: Api) -> None:
    """placement2d with hole: K casts and squeezes in hole K (the library's answer, checked against the
    free-space grid in tests/solver/planar/test_placement_holes.py), draws the hole, and refuses a finger
    elsewhere."""
    from solver.planar.placement import cage_placement

    oid = (await _register(api, _geojson(FRAME, [MUSHROOM])))["id"]
    fingers = {"finger1": [2.2, 1.0], "finger2": [3.8, 1.0]}
    job = await _job(api, {"kind": "placement2d", "object_id": oid, "hole": 0, "fingers": fingers})
    got = job["result"]
    poly = planar_polygon((await api.client.get(f"/v1/objects/{oid}", headers=A)).json()["geometry"], 0)
    want = cage_placement(poly, fingers["finger1"], fingers["finger2"]).to_dict()
    assert got["caged"] is want["caged"] is True
    assert got["escape_opening"] == pytest.approx(want["escape_opening"], abs=1e-12)
    assert got["escape_opening"] == pytest.approx(math.sqrt(5), abs=1e-12)
    assert got["immobilizing_grasp"]["opening"] == pytest.approx(1.0)
    assert any("hole 0" in note for note in got["notes"])
    svg = await api.client.get(f"/v1/jobs/{job['id']}/render.svg", headers=A)
    assert svg.status_code == 200 and "hole 0: the fingers are inside it" in svg.text
    outside = {"kind": "placement2d", "object_id": oid, "hole": 0, "fingers": {"finger1": [2.2, 1.0], "finger2": [-2, 1]}}
    loc = _problem(await api.client.post("/v1/jobs", json=outside, headers=A), 422, "finger_outside_hole")["location"]
    assert loc == {"field": "fingers.finger2", "hole": 0}
    missing = {"kind": "placement2d", "object_id": oid, "hole": 1, "fingers": fingers}
    _problem(await api.client.post("/v1/jobs", json=missing, headers=A), 422, "bad_hole")


async def test_kinds_without_holes_refuse_them_with_finger_in_hole(api: Api) -> None:
    obj = await _register(api, _geojson(FRAME, [MUSHROOM]))
    oid = obj["id"]
    asked = [
        {"kind": "discs2d", "object_id": oid, "hole": 0, "finger_radius": 0.1, "centres": {"finger1": [2, 1], "finger2": [4, 1]}},
        {"kind": "plan2d", "object_id": oid, "hole": 0},
    ]
    for body in asked:
        loc = _problem(await api.client.post("/v1/jobs", json=body, headers=A), 422, "finger_in_hole")["location"]
        assert loc["field"] == "hole", body
    placed = [
        ({"kind": "placement2d", "fingers": {"finger1": [2, 1], "finger2": [-2, 1]}}, "fingers.finger1"),
        ({"kind": "discs2d", "finger_radius": 0.1, "centres": {"finger1": [-2, 1], "finger2": [1, 1]}}, "centres.finger2"),
        ({"kind": "discs2d", "finger_radius": 0.1, "contacts": {"finger1": [-1, 3], "finger2": [0, 3]}}, "contacts.finger2"),
        ({"kind": "cage2d", "grasp": {"finger1": {"point": [-1, 3]}, "finger2": {"point": [0, 3]}}}, "grasp.finger2.point"),
    ]
    for body, field in placed:
        r = await api.client.post("/v1/jobs", json=body | {"object_id": oid}, headers=A)
        loc = _problem(r, 422, "finger_in_hole")["location"]
        assert loc["field"] == field and loc["hole"] == 0, body
    # Outside the hole the same kinds answer as before.
    r = await api.client.post("/v1/jobs", json={"kind": "placement2d", "object_id": oid, "fingers": {"finger1": [-2, 1], "finger2": [8, 1]}}, headers=A)
    assert r.status_code in (200, 202), r.text


async def test_random_hole_requests_never_5xx(api: Api) -> None:
    oid = (await _register(api, _geojson(FRAME, [MUSHROOM])))["id"]
    coord = st.floats(min_value=-3, max_value=9, allow_nan=False)
    hole = st.one_of(st.none(), st.integers(-3, 3), st.integers(-(2**70), 2**70), st.just(10**8))
    ring = st.lists(st.tuples(coord, coord), min_size=0, max_size=6)
    seen: list[int] = []

    @settings(max_examples=30, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
    @given(kind=st.sampled_from(["cage2d", "grasps2d", "placement2d", "plan2d", "sync", "listing", "register"]),
           k=hole, p=st.tuples(coord, coord), holes=st.lists(ring, max_size=3))
    def check(kind: str, k, p, holes) -> None:
        grasp = {"finger1": {"point": list(p)}, "finger2": {"point": [3.5, 1.0]}}
        extra = {} if k is None else {"hole": k}

        async def go() -> int:
            if kind == "register":
                r = await api.client.post("/v1/objects", json={"type": "polygon", "vertices": FRAME, "holes": holes}, headers=A)
            elif kind == "listing":
                r = await api.client.get(f"/v1/objects/{oid}/grasps" + ("" if k is None else f"?hole={k}"), headers=A)
            elif kind == "sync":
                r = await api.client.post("/v1/cage2d", json={"object_id": oid, "grasp": grasp} | extra, headers=A)
            else:
                body = {"kind": kind, "object_id": oid} | extra
                if kind == "cage2d":
                    body["grasp"] = grasp
                if kind == "placement2d":
                    body["fingers"] = {"finger1": list(p), "finger2": [8.0, 1.0]}
                r = await api.client.post("/v1/jobs", json=body, headers=A)
            return r.status_code

        status = asyncio.run_coroutine_threadsafe(go(), loop).result(120)
        seen.append(status)
        assert status < 500, (kind, k, p, holes, status)

    loop = asyncio.get_running_loop()
    await loop.run_in_executor(None, check)
    assert 422 in seen and any(s in (200, 201, 202) for s in seen)


# Drawings -------------------------------------------------------------------------


async def test_drawings_show_the_holes_and_which_one(api: Api) -> None:
    obj = await _register(api, _geojson(TALL, [SMALL, TWO_MUSHROOMS]))
    k = obj["report"]["hole_map"][1]
    poly, _ = hole_polygon(TALL, [SMALL, TWO_MUSHROOMS], 1)
    g = build_merge_tree(poly).immobilizing_grasps()[0]
    grasp = {"finger1": {"point": list(g["finger1"]["point"])}, "finger2": {"point": list(g["finger2"]["point"])}}
    inside = await _job(api, {"kind": "cage2d", "object_id": obj["id"], "hole": k, "grasp": grasp})
    svg = (await api.client.get(f"/v1/jobs/{inside['id']}/render.svg", headers=A)).text
    assert 'fill-rule="evenodd"' in svg and f"hole {k}: the fingers are inside it" in svg
    assert svg.count('fill-rule="evenodd"') >= 1 and "purple dashed: hole" in svg
    r = await api.client.get(f"/v1/jobs/{inside['id']}/render.svg?view=contact_space", headers=A)
    assert r.status_code == 200 and r.text.startswith("<svg")
    listing = await _job(api, {"kind": "grasps2d", "object_id": obj["id"]})
    svg = (await api.client.get(f"/v1/jobs/{listing['id']}/render.svg", headers=A)).text
    assert "2 hole(s)" in svg and "the fingers are inside it" not in svg


def test_records_from_before_holes_were_kept_read_as_hole_less() -> None:
    geometry = {"vertices": canonical_polygon(FRAME).vertices.tolist(), "faces": None}  # no "holes" key
    assert planar_polygon(geometry).n == 4
    with pytest.raises(GeometryError) as err:
        check_cage2d(geometry, {"hole": 0, "grasp": {"finger1": {"vertex": 0}, "finger2": {"vertex": 2}}})
    assert err.value.code == "bad_hole" and err.value.location["field"] == "hole"


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(hole=mushroom_holes(), start=st.integers(0, 50), flip=st.booleans())
def test_a_canonical_holes_numbering_is_the_solvers(hole: np.ndarray, start: int, flip: bool) -> None:
    """Vertex i of geometry.holes[K] is vertex i of the polygon the solver runs on for hole K, whatever was sent."""
    lo, hi = hole.min(axis=0), hole.max(axis=0)
    m = float((hi - lo).max())
    outer = [(lo[0] - m, lo[1] - m), (hi[0] + m, lo[1] - m), (hi[0] + m, hi[1] + m), (lo[0] - m, hi[1] + m)]
    sent = np.roll(hole, start % len(hole), axis=0)
    canon = canonical_polygon(outer, [sent[::-1] if flip else sent])
    geometry = {"vertices": canon.vertices.tolist(), "holes": [h.tolist() for h in canon.holes]}
    poly = planar_polygon(geometry, 0)
    assert np.array_equal(poly.vertices, canon.holes[0])
    assert _signed_area(canon.holes[0]) < 0
    assert canon.id == canonical_polygon(outer[::-1], [hole]).id
    # The input map sends every vertex the hole kept to the canonical vertex at its place.
    for i, j in enumerate(canon.hole_index_maps[0]):
        if j is not None:
            assert np.allclose(canon.holes[0][j], (sent[::-1] if flip else sent)[i], atol=4 * canon.quantum)
