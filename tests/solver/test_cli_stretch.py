"""``caging cage2d --stretch`` and ``caging grasps2d --stretch``."""

from __future__ import annotations

import json
import math

from caging_cli.main import main

CUP = "[[0,0],[6,0],[6,2],[4,2],[5,1],[1,1],[2,2],[0,2]]"
"""cup45 of tests/solver/planar/shapes_stretch.py: fingers in the bottom corners, escape sqrt 10."""


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cage2d_stretch_json_gives_the_escape_opening(capsys):
    code, out, _ = run(capsys, "cage2d", CUP, "--grasp", "1,1,5,1", "--stretch", "--json")
    assert code == 0
    res = json.loads(out)
    assert res["grasp_caged"] and res["caged"]
    assert math.isclose(res["escape_opening"], math.sqrt(10.0))
    assert [c["kind"] for c in res["caging_sets"]] == ["maximal"]
    assert math.isclose(res["caging_sets"][0]["min_opening"], math.sqrt(10.0))


def test_cage2d_stretch_text_says_opening_above(capsys):
    code, out, _ = run(capsys, "cage2d", CUP, "--grasp", "1,1,5,1", "--stretch")
    assert code == 0
    assert "opening > 3.16228" in out and "escape opening: 3.16228" in out


def test_squeezing_the_same_grasp_is_not_a_cage(capsys):
    code, out, _ = run(capsys, "cage2d", CUP, "--grasp", "1,1,5,1", "--json")
    assert code == 0 and not json.loads(out)["grasp_caged"]


def test_grasps2d_stretch_lists_the_grasp_once(capsys):
    code, out, _ = run(capsys, "grasps2d", CUP, "--stretch", "--json")
    assert code == 0
    grasps = json.loads(out)["grasps"]
    assert len(grasps) == 1 and grasps[0]["critical"] == "maximum"
    assert math.isclose(grasps[0]["escape_opening"], math.sqrt(10.0))


def test_stretch_writes_its_drawing(capsys, tmp_path):
    svg = tmp_path / "x.svg"
    code, _, _ = run(capsys, "cage2d", CUP, "--grasp", "1,1,5,1", "--stretch", "--svg", str(svg))
    assert code == 0 and "stretching grasp, opening 4" in svg.read_text()


def test_stretch_from_fingers_anywhere(capsys, tmp_path):
    """Pushed apart from inside the cup the fingers open onto its bottom corners (escape sqrt 10)."""
    code, out, _ = run(capsys, "cage2d", CUP, "--at", "1.1,1.05,4.9,1.05", "--stretch", "--json")
    assert code == 0
    res = json.loads(out)
    assert res["caged"] and math.isclose(res["escape_opening"], math.sqrt(10.0))
    assert math.isclose(res["immobilizing_grasp"]["opening"], 4.0)
    svg = tmp_path / "at.svg"
    code, out, _ = run(capsys, "cage2d", CUP, "--at", "1.1,1.05,4.9,1.05", "--stretch", "--svg", str(svg))
    assert code == 0 and "opens onto" in out and "the stretch ends at" in svg.read_text()


def test_stretch_refuses_holes_rings_and_discs(capsys):
    for extra in (["--radius", "0.1"], ["--hole", "0"], ["--ring", "0"]):
        code, _, err = run(capsys, "cage2d", CUP, "--at", "1,1.5,5,1.5", "--stretch", *extra)
        assert code == 2 and "stretch_unsupported" in err, extra
