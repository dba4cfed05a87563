"""``caging plan``: outlines, clouds and mesh sections to a ranked plan; errors are one line."""

from __future__ import annotations

import json

import numpy as np

from schemas.plan2d import Plan2DResult
from caging_cli.main import main
from tests.datafiles import DATA_3D

U_SHAPE = json.dumps([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_plan_of_an_outline_has_the_api_shape_and_a_drawing(capsys, tmp_path):
    svg = tmp_path / "plan.svg"
    code, out, _ = run(capsys, "plan", U_SHAPE, "--eps", "0.01", "--json", "--svg", str(svg))
    assert code == 0
    res = Plan2DResult.model_validate(json.loads(out))
    assert res.grasps[0].band.guaranteed and res.outline is None
    assert "capture region" in svg.read_text()


def test_plan_of_a_cloud_reports_the_outline_eps(capsys, tmp_path):
    rng = np.random.default_rng(2)
    t = rng.uniform(0, 1, 20_000)
    # A U-slot outline's boundary, densely sampled, with noise 0.002.
    u = np.array([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3), (0, 0)], float)
    seg = np.cumsum(np.r_[0, np.hypot(*np.diff(u, axis=0).T)])
    s = t * seg[-1]
    k = np.clip(np.searchsorted(seg, s) - 1, 0, len(u) - 2)
    pts = u[k] + ((s - seg[k]) / (seg[k + 1] - seg[k]))[:, None] * (u[k + 1] - u[k]) + rng.normal(0, 0.002, (len(s), 2))
    path = tmp_path / "u.xyz"
    np.savetxt(path, pts)
    code, out, _ = run(capsys, "plan", str(path), "--plane", "xy", "--noise", "0.01", "--json")
    assert code == 0
    res = Plan2DResult.model_validate(json.loads(out))
    assert res.outline is not None and res.outline.eps_kind == "estimate" and res.outline.eps >= 0.01
    assert res.eps == res.outline.eps
    assert any(abs(g.opening_window[0] - 1.0) < 0.05 for g in res.grasps)


def test_plan_of_a_mesh_section(capsys):
    code, out, _ = run(capsys, "plan", str(DATA_3D / "angle_block.STL"), "--section", "0.3")
    assert code == 0 and "by section" in out and "(proven)" in out


def test_plan_errors_are_one_line(capsys, tmp_path):
    path = tmp_path / "bad.xyz"
    path.write_text("1 2 3\nnan 2 3\n4 5 6\n")
    code, _, err = run(capsys, "plan", str(path))
    assert code == 2 and err.startswith("error [non_finite_coordinate]") and err.count("\n") == 1
    code, _, err = run(capsys, "plan", str(DATA_3D / "angle_block.STL"), "--section", "1000")
    assert code == 2 and err.startswith("error [empty_section]")


def test_plan_of_a_mesh_lists_its_caging_3d_grasps(capsys):
    code, out, _ = run(capsys, "plan", str(DATA_3D / "7_8ths_cube.stl"), "--json")
    assert code == 0
    res = json.loads(out)
    assert all(g["caged"] and g["escape_opening"] > g["opening"] for g in res["grasps"])


def test_plan_of_a_mesh_with_caging_3d_grasps_agrees_with_the_3d_solver(capsys, tmp_path):
    """A slab with a conical dimple in each face: the apex grasp (opening 0.4) cages up to 1.0.

    The closed form (apexes 2 x 0.2 apart; the fingers escape over the dimples' rims, which sit
    at thickness 1.0) and the 3D solver's own cage query at each listed grasp are the references.
    """
    from solver.spatial.api import solve
    from solver.spatial.synthetic import dimpled_slab

    path = tmp_path / "slab.stl"
    dimpled_slab(6.0, 1.0, 0.3, 1.0).export(path)
    code, out, _ = run(capsys, "plan", str(path), "--json")
    assert code == 0
    res = json.loads(out)
    assert res["grasps"], "the dimpled slab has a caging grasp"
    margins = [g["escape_opening"] - g["opening"] for g in res["grasps"]]
    assert margins == sorted(margins, reverse=True)
    apex = res["grasps"][0]
    assert abs(apex["opening"] - 0.4) < 1e-6 and abs(apex["escape_opening"] - 1.0) < 1e-6
    for g in res["grasps"]:
        alone = solve({"mesh": str(path), "grasp": {"finger1": {"point": g["finger1"]["point"]},
                                                    "finger2": {"point": g["finger2"]["point"]}}})
        assert alone["caged"] and abs(alone["escape_opening"] - g["escape_opening"]) < 1e-6
    code, text, _ = run(capsys, "plan", str(path))
    assert code == 0 and f"{len(res['grasps'])} caging 3D grasps" in text


def test_plan_of_a_ring_cloud_keeps_its_hole_unless_told(capsys, tmp_path):
    rng = np.random.default_rng(5)
    rad = np.sqrt(rng.uniform(0.25, 2.25, 20_000))
    a = rng.uniform(0, 2 * np.pi, 20_000)
    path = tmp_path / "ring.xyz"
    np.savetxt(path, np.column_stack([rad * np.cos(a), rad * np.sin(a)]))
    code, out, _ = run(capsys, "plan", str(path), "--plane", "xy", "--json", "--top", "0")
    assert code == 0 and len(json.loads(out)["outline"]["holes"]) == 1
    code, out, _ = run(capsys, "plan", str(path), "--plane", "xy", "--json", "--top", "0", "--no-holes")
    assert code == 0 and json.loads(out)["outline"]["holes"] == []
    code, out, _ = run(capsys, "plan", str(path), "--plane", "xy", "--json", "--top", "0",
                       "--density", "0.05", "--feature", "1.0")
    outline = json.loads(out)["outline"]
    # The density and feature size are the caller's statement; the label says eps rests on them.
    assert outline["eps_kind"] == "conditional" and len(outline["assumptions"]) == 3
