"""The JSON api and the ``caging robust3`` command."""

import json

import pytest

from schemas.robust3 import Robust3Result
from caging_cli.main import main
from solver.errors import CagingError, GeometryError, GraspError
from service.kinds_robust3 import solve_json as solve
from tests.datafiles import WRENCH

from .polygons import HEXAGON, TRIANGLE, TWO_TRIADS


def test_solve_validates_and_answers():
    out = solve(
        {
            "polygon": TRIANGLE.tolist(),
            "triads": [[0, 1, 2]],
            "shapes": [[2.5, 2.5, 2.5], [3.5, 3.5, 3.5], [1.0, 1.0, 1.0], [1.0, 1.0, 5.0]],
            "grid": {"resolution": 16, "surface": True},
            "placement": {"samples": 60},
        }
    )
    Robust3Result.model_validate(out)
    assert [q["verdict"] for q in out["queries"]] == ["caging", "escape", "infeasible", "invalid"]
    esc = out["queries"][1]["decided_by"]
    assert esc["reason"] == "external_transition"
    assert len(esc["grasp"]["fingers"]) == 3
    cage = out["queries"][0]
    assert all(t["slack"] < 0 for t in cage["transitions"])
    assert cage["decided_by"]["closest"]["grasp"]["kind"] in {"two_finger", "three_finger", "ray"}
    h = out["h"]
    assert h["samples_inside"] > 0 and h["volume"] > 0
    assert h["ball"]["radius"] > 0 and len(h["surface"]["faces"]) > 0
    assert out["placement"]["in_h"] is True
    assert all(f["area"] > 0 for f in out["placement"]["fingers"])
    json.dumps(out)


def test_solve_two_finger_check_matches_the_altitude():
    # Finger 2 at the apex (2, 3) and finger 1 at the foot (2, 0): the two-finger
    # equilibrium of Section 4.5.2 is sigma3 = 3 for the transition across b_2.
    below = solve({"polygon": TRIANGLE.tolist(), "triads": [[0, 1, 2]], "shapes": [[2.9, 2.9, 2.9]], "grid": None})
    above = solve({"polygon": TRIANGLE.tolist(), "triads": [[0, 1, 2]], "shapes": [[3.1, 3.1, 3.1]], "grid": None})
    assert below["queries"][0]["verdict"] == "caging"
    assert above["queries"][0]["verdict"] == "escape"


def test_solve_grow_improves_or_keeps():
    out = solve({"polygon": HEXAGON.tolist(), "triads": [list(TWO_TRIADS[0])], "grid": None, "grow": {"resolution": 12, "max_triads": 3}})
    hist = out["grow"]["history"]
    assert hist[0]["triads"] == [list(TWO_TRIADS[0])]
    keys = [(h["ball_radius"], h["volume"]) for h in hist]
    assert keys == sorted(keys)


def test_errors_are_clear():
    with pytest.raises(GeometryError) as err:
        solve({"polygon": [[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]], "triads": [[0, 1, 2]]})
    assert err.value.code == "not_convex" and err.value.location["vertex"] == 3
    with pytest.raises(GraspError) as err:
        solve({"polygon": TRIANGLE.tolist(), "triads": [[0, 1, 7]]})
    assert err.value.code == "bad_triad"
    with pytest.raises(CagingError) as err:
        solve({"polygon": TRIANGLE.tolist(), "triads": [[0, 1]]})
    assert err.value.code == "bad_request" and "triads" in err.value.location["field"]
    with pytest.raises(CagingError) as err:
        solve({"polygon": [[0, 0], [1, 0], [float("nan"), 1]], "triads": [[0, 1, 2]]})


def test_cli_text_and_json(capsys, tmp_path):
    src = tmp_path / "tri.json"
    src.write_text(json.dumps(TRIANGLE.tolist()))
    assert main(["robust3", str(src), "--triad", "0,1,2", "--shape", "2.5,2.5,2.5", "--resolution", "12"]) == 0
    text = capsys.readouterr().out
    assert "caging" in text and "most robust shape" in text
    assert main(["robust3", str(src), "--triad", "0,1,2", "--shape", "3.5,3.5,3.5", "--resolution", "0", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["queries"][0]["verdict"] == "escape"


def test_cli_refuses_non_convex_and_bad_arguments(capsys, tmp_path):
    src = tmp_path / "l.json"
    src.write_text(json.dumps([[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]]))
    assert main(["robust3", str(src), "--triad", "0,1,2"]) == 2
    assert "not_convex" in capsys.readouterr().err
    assert main(["robust3", str(src), "--triad", "0,1"]) == 2
    assert "bad_triad" in capsys.readouterr().err


def test_cli_on_real_data_refuses_the_non_convex_wrench(capsys):
    assert main(["robust3", str(WRENCH), "--triad", "0,1,2", "--json"]) == 2
    err = json.loads(capsys.readouterr().out)["error"]
    assert err["code"] == "not_convex" and "vertex" in err["location"]


def test_convex_hull_of_real_data_needs_a_union():
    """The wrench's hull: 37 tiny arc edges and five long ones (real data, tests/data)."""
    import numpy as np
    import shapely
    import trimesh

    from solver.polygon import normalize_polygon
    from solver.robust3.geometry import convex_geometry

    outline = trimesh.load(str(WRENCH)).polygons_full[0]
    hull = np.asarray(shapely.convex_hull(outline).exterior.coords)[:-1]
    geom = convex_geometry(normalize_polygon(hull)[0])
    assert geom.n == 42
    vertices = geom.vertices.tolist()
    # One triad: f1 on the long bottom edge, f2 on one arc edge, f3 on the long top edge.
    single = solve({"polygon": vertices, "triads": [[41, 18, 37]], "grid": {"resolution": 24}})
    assert single["h"]["samples_inside"] == 0
    # f2 anywhere along the arc: the union cages a range of hands.
    union = solve({"polygon": vertices, "triads": [[41, k, 37] for k in range(37)], "grid": {"resolution": 24}})
    h = union["h"]
    assert h["samples_inside"] > 0 and not h["touches_bounds"]
    assert union["union"]["pruned"] == []


def test_solve_grow_from_ranked_triads():
    out = solve(
        {"polygon": TRIANGLE.tolist(), "triads": [[0, 1, 2]], "grid": None, "grow": {"start": "ranked", "resolution": 12, "top": 1}}
    )
    assert out["grow"]["best"]["triads"][0] in ([0, 1, 2], [1, 2, 0], [2, 0, 1])
    assert out["grow"]["best"]["volume"] > 0


def test_two_finger_checks_are_the_altitudes():
    out = solve({"polygon": TRIANGLE.tolist(), "triads": [[0, 1, 2]], "shapes": [[2.5, 2.5, 2.5]], "grid": None})
    rows = out["queries"][0]["transitions"]
    # finger 2 at the apex (2, 3) crossing b_2: finger 1 (region 0, the base) is 3 away at the foot
    row = next(r for r in rows if r["transition"]["finger"] == 2 and r["transition"]["bounding_line"] == 2)
    check = next(c for c in row["two_finger_checks"] if c["finger"] == 1)
    assert check["sigma_star"] == pytest.approx(3.0)
    assert check["distance"] == 2.5 and check["reaches"] is False
    assert row["grasp"]["kind"] == "two_finger"
