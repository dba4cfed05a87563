"""The ``caging`` command line: planar subcommands (solver/planar/cli.py)."""

from __future__ import annotations

import json

import pytest

from tests.datafiles import DATA_2D
from schemas.cage2d import Cage2DResult, CriticalGrasp2D
from caging_cli.main import main

DATA = DATA_2D
U_SHAPE = json.dumps([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cage2d_json_has_the_documented_shape(capsys):
    code, out, _ = run(capsys, "cage2d", U_SHAPE, "--grasp", "1.5,1,1.5,0", "--json")
    assert code == 0
    res = Cage2DResult.model_validate(json.loads(out))
    assert res.caged and res.squeezed
    assert res.escape_opening == pytest.approx(2 ** 0.5)
    assert [c.kind for c in res.caging_sets] == ["maximal"]
    assert res.trace[0].role == "start" and res.trace[-1].role == "escape"
    assert res.stats.nodes_explored == len(res.trace)


def test_cage2d_by_s_and_by_features_agree(capsys):
    _, a, _ = run(capsys, "cage2d", U_SHAPE, "--s", "9,2", "--json")
    _, b, _ = run(capsys, "cage2d", U_SHAPE, "--features", "vertex:4,edge:0", "--json")
    ja, jb = json.loads(a), json.loads(b)
    assert ja["escape_opening"] == pytest.approx(jb["escape_opening"])
    assert ja["immobilizing_grasp"]["opening"] == pytest.approx(1.0)


def test_grasps2d_lists_immobilizing_grasps_with_escapes(capsys):
    code, out, _ = run(capsys, "grasps2d", U_SHAPE, "--json")
    assert code == 0
    grasps = [CriticalGrasp2D.model_validate(g) for g in json.loads(out)["grasps"]]
    # The slot's bottom against the outer bottom: one degenerate grasp on parallel edges.
    assert len(grasps) == 1 and len(grasps[0].plateau) == 1
    assert grasps[0].escape_opening == pytest.approx(2 ** 0.5)


def test_grasps2d_all_critical_text(capsys):
    code, out, _ = run(capsys, "grasps2d", U_SHAPE, "--all-critical")
    assert code == 0 and "saddle" in out and "maximum" in out


def test_dxf_file_and_text_output(capsys):
    code, out, _ = run(capsys, "grasps2d", str(DATA / "wrench.dxf"))
    assert code == 0 and "immobilizing grasps" in out


@pytest.mark.parametrize(
    "argv, code",
    [
        (("cage2d", U_SHAPE, "--grasp", "10,10,1.5,0"), "grasp_off_boundary"),
        (("cage2d", U_SHAPE, "--grasp", "1,2,3"), "bad_grasp"),
        (("cage2d", U_SHAPE), "bad_grasp"),
        (("cage2d", U_SHAPE, "--features", "vertex:99,edge:0"), "bad_feature_index"),
        (("cage2d", "[[0,0],[2,2],[2,0],[0,2]]", "--s", "0,1"), "self_intersection"),
    ],
)
def test_errors_exit_2_with_the_code(capsys, argv, code):
    rc, out, err = run(capsys, *argv, "--json")
    assert rc == 2
    assert json.loads(out)["error"]["code"] == code
    rc, out, err = run(capsys, *argv)
    assert rc == 2 and f"[{code}]" in err


def test_demo_runs(capsys):
    code, out, _ = run(capsys, "demo")
    assert code == 0 and "escape opening" in out
