"""The JSON entry point and the ``caging cage3d`` / ``grasps3d`` commands."""

import json

import pytest

from schemas.cage3d import Cage3DResult, Grasps3DResult
from caging_cli.main import main
from solver.errors import CagingError, GraspError
from solver.spatial.api import solve

from .conftest import DATA

BLOCK = f"{DATA}/3d/angle_block.STL"


def _a_caged_grasp():
    listing = solve({"mesh": BLOCK, "operation": "grasps", "near": [-0.3, 0.08, -0.4], "radius": 0.1})
    Grasps3DResult.model_validate(listing)
    for g in listing["grasps"]:
        res = solve({"mesh": BLOCK, "grasp": {"finger1": {"point": g["finger1"]["point"]},
                                              "finger2": {"point": g["finger2"]["point"]}}})
        if res["caged"]:
            return g, res
    raise AssertionError("no caged grasp near the corner")


def test_solve_round_trips_through_json():
    g, res = _a_caged_grasp()
    again = json.loads(json.dumps(res))
    Cage3DResult.model_validate(again)
    assert again["immobilizing_grasp"]["opening"] == pytest.approx(g["opening"])
    assert again["trace"][0]["role"] == "start" and again["trace"][-1]["role"] == "escape"


def test_solve_by_feature_reference():
    g, res = _a_caged_grasp()
    spec = {k: {g[k]["feature"]["kind"]: g[k]["feature"]["index"]} for k in ("finger1", "finger2")}
    by_ref = solve({"mesh": BLOCK, "grasp": spec})
    assert by_ref["escape_opening"] == pytest.approx(res["escape_opening"])


def test_bad_requests():
    with pytest.raises(CagingError):
        solve({"grasp": {}})
    with pytest.raises(CagingError) as info:
        solve({"mesh": BLOCK, "operation": "fly"})
    assert info.value.code == "bad_request"
    with pytest.raises(GraspError) as info:
        solve({"mesh": BLOCK, "grasp": {"finger1": {"point": [5, 5, 5]}, "finger2": {"point": [0, 0, 0]}}})
    assert info.value.code == "off_surface" and info.value.location["finger"] == 1
    with pytest.raises(GraspError) as info:
        solve({"mesh": BLOCK, "grasp": {"finger1": {"vertex": 10**6}, "finger2": {"face": 0}}})
    assert info.value.code == "bad_feature_index"


def test_cli_cage3d(capsys):
    g, res = _a_caged_grasp()
    p1, p2 = g["finger1"]["point"], g["finger2"]["point"]
    arg = ",".join(f"{x:.17g}" for x in (*p1, *p2))
    assert main(["cage3d", BLOCK, f"--grasp={arg}", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["escape_opening"] == pytest.approx(res["escape_opening"])
    assert main(["cage3d", BLOCK, f"--grasp={arg}"]) == 0
    text = capsys.readouterr().out
    assert "escape opening" in text and "maximal caging set" in text


def test_cli_refuses_bad_mesh_with_code(capsys):
    assert main(["cage3d", f"{DATA}/bad/teapot.stl", "--grasp=0,0,0,1,1,1", "--json"]) == 2
    assert json.loads(capsys.readouterr().out)["error"]["code"] == "not_watertight"
    assert main(["cage3d", f"{DATA}/bad/soup.stl", "--grasp=0,0,0,1,1,1"]) == 2
    assert "not_watertight" in capsys.readouterr().err


def test_cli_grasps3d(capsys):
    assert main(["grasps3d", f"{DATA}/3d/7_8ths_cube.stl", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    Grasps3DResult.model_validate(out)
    assert out["grasps"] and all(g["opening"] > 0 for g in out["grasps"])
