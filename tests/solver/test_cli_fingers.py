"""``caging cage2d --at`` (fingers anywhere) and ``--radius`` (disc fingers)."""

from __future__ import annotations

import json
import math

import pytest

from caging_cli.main import main

U_SHAPE = json.dumps([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_points_off_the_boundary(capsys):
    code, out, _ = run(capsys, "cage2d", U_SHAPE, "--at", "1.5,1.2,1.5,-0.1", "--json")
    assert code == 0
    res = json.loads(out)
    assert res["caged"] is True and res["escape_opening"] == pytest.approx(math.sqrt(2))
    assert res["first_contact"]["finger"] == 2
    code, out, _ = run(capsys, "cage2d", U_SHAPE, "--at", "1.5,2,1.5,-0.5")
    assert code == 0 and "not caged" in out


def test_disc_fingers_by_centres_and_by_contacts(capsys):
    exact = math.sqrt(2) * 1.1 + 0.1
    _, a, _ = run(capsys, "cage2d", U_SHAPE, "--radius", "0.1", "--at", "1.5,1.15,1.5,-0.1", "--json")
    _, b, _ = run(capsys, "cage2d", U_SHAPE, "--radius", "0.1", "--grasp", "1.5,1,1.5,0", "--json")
    for res in (json.loads(a), json.loads(b)):
        assert res["caged"] is True
        assert res["escape_opening"] - 1e-9 <= exact <= res["escape_opening_upper"] + 1e-9
        assert res["escape_gap"] == pytest.approx(res["escape_opening"] - 0.2)
    code, out, _ = run(capsys, "cage2d", U_SHAPE, "--radius", "0.1", "--at", "1.5,1.15,1.5,-0.1")
    assert code == 0 and "escape opening in [" in out


@pytest.mark.parametrize(
    "argv, code",
    [
        (["--at", "0.5,0.5,1.5,-0.1"], "finger_inside_object"),
        (["--at", "1,2"], "bad_grasp"),
        (["--at", "1.5,1.2,1.5,-0.1", "--grasp", "1.5,1,1.5,0"], "bad_grasp"),
        (["--radius", "0.1", "--grasp", "0,0,1.5,0"], "ambiguous_contact"),
        (["--radius", "0.1", "--s", "1,2"], "bad_grasp"),
    ],
)
def test_bad_requests_give_one_line_errors(capsys, argv, code):
    rc, out, err = run(capsys, "cage2d", U_SHAPE, *argv)
    assert rc != 0
    assert f"[{code}]" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
