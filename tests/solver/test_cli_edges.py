"""Command-line edges (issue 16, item 12).

* ``--snap`` and ``--radius`` must be positive finite numbers.
* A comma-separated list starting with a negative number is a value without
  the ``=`` form (``--grasp -0.3,...``, ``--triad``, ``--shape``).
* The forward-tunnel note names the CLI flag in the CLI, the API field in the API.
* ``cage3d`` keeps each mesh's tunnel table in a per-user cache under
  ``$XDG_CACHE_HOME``, so the second call on a mesh does not rebuild it.
"""

from __future__ import annotations

import json

import pytest

import solver.spatial.cage as cage_module
import solver.spatial.tunnels as tunnels_module
from caging_cli.main import join_negative_values, main
from solver.spatial.api import solve
from tests.datafiles import DATA_3D

BLOCK = f"{DATA_3D}/angle_block.STL"
BLOCK_GRASP = [-0.3345, 0.079, -1.03073, -0.0769381, 0.206178, -1.03073]
U_SHIFTED = json.dumps([(x - 10, y - 10) for x, y in [(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]])


def _grasp_arg() -> str:
    return ",".join(str(x) for x in BLOCK_GRASP)


@pytest.mark.parametrize("argv", [
    ["cage2d", U_SHIFTED, "--grasp=-8.5,-9,-8.5,-10", "--snap=-1"],
    ["cage2d", U_SHIFTED, "--grasp=-8.5,-9,-8.5,-10", "--snap", "0"],
    ["cage2d", U_SHIFTED, "--grasp=-8.5,-9,-8.5,-10", "--snap=nan"],
    ["cage3d", BLOCK, f"--grasp={','.join(str(x) for x in BLOCK_GRASP)}", "--snap=-1"],
    ["grasps3d", BLOCK, "--near=0,0,0", "--radius=-1"],
    ["grasps3d", BLOCK, "--near=0,0,0", "--radius", "inf"],
    ["cage2d", U_SHIFTED, "--at", "-8.5,-9,-8.5,-10", "--radius", "-1"],
    ["cage2d", U_SHIFTED, "--at", "-8.5,-9,-8.5,-10", "--radius", "0.1", "--tolerance", "0"],
])
def test_non_positive_snap_and_radius_are_refused(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "--snap" in err or "--radius" in err or "--tolerance" in err
    assert "positive" in err


def test_negative_lists_are_values_without_the_equals_form():
    assert join_negative_values(["cage3d", "m.stl", "--grasp", "-1,2,-3.5e-2,4,5,6", "--json"]) == [
        "cage3d", "m.stl", "--grasp=-1,2,-3.5e-2,4,5,6", "--json"]
    assert join_negative_values(["robust3", "p", "--triad", "0,1,2", "--shape", "-1,2,2"]) == [
        "robust3", "p", "--triad", "0,1,2", "--shape=-1,2,2"]
    # Options stay options; after "--" nothing is rewritten.
    assert join_negative_values(["cage2d", "f", "--json", "--s", "1,2"]) == ["cage2d", "f", "--json", "--s", "1,2"]
    assert join_negative_values(["x", "--", "--grasp", "-1,2"]) == ["x", "--", "--grasp", "-1,2"]


def test_cage2d_and_cage3d_take_negative_lists_without_equals(capsys):
    assert main(["cage2d", U_SHIFTED, "--grasp", "-8.5,-9,-8.5,-10", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["escape_opening"] == pytest.approx(2 ** 0.5)
    assert main(["cage3d", BLOCK, "--grasp", _grasp_arg(), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["caged"]
    assert main(["robust3", "[[0,0],[4,0],[2,3]]", "--triad", "0,1,2", "--shape", "-2.5,2.5,2.5",
                 "--resolution", "0", "--json"]) in (0, 2)
    assert "expected one argument" not in capsys.readouterr().err


def test_forward_tunnel_note_names_the_flag_of_the_caller(monkeypatch, capsys):
    monkeypatch.setattr(tunnels_module, "AUTO_TABLE_MAX_FACES", 100)
    monkeypatch.setattr(cage_module, "AUTO_TABLE_MAX_FACES", 100)
    assert main(["cage3d", BLOCK, "--grasp", _grasp_arg(), "--json"]) == 0
    notes = json.loads(capsys.readouterr().out)["notes"]
    forward = [n for n in notes if "forward only" in n]
    assert forward and "--tunnel-table" in forward[0] and "complete_tunnels" not in forward[0]
    api = solve({"mesh": BLOCK, "grasp": {"finger1": {"point": BLOCK_GRASP[:3]},
                                          "finger2": {"point": BLOCK_GRASP[3:]}}})
    assert any("complete_tunnels=true" in n for n in api["notes"])


def test_cage3d_keeps_the_tunnel_table_in_the_user_cache(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert main(["cage3d", BLOCK, "--grasp", _grasp_arg(), "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    files = list((tmp_path / "caging" / "tunnels3d").rglob("mh_*.npz"))
    assert len(files) == 1

    def no_rebuild(space):
        raise AssertionError("the tunnel table was rebuilt although it is in the user cache")

    monkeypatch.setattr(tunnels_module, "build_tunnel_table", no_rebuild)
    assert main(["cage3d", BLOCK, "--grasp", _grasp_arg(), "--json"]) == 0
    second = json.loads(capsys.readouterr().out)
    assert second["escape_opening"] == first["escape_opening"]
    assert second["stats"]["tunnel_edges"] == first["stats"]["tunnel_edges"]
    # A damaged entry is a miss: rebuilt and rewritten, never an error.
    files[0].write_bytes(b"not an npz")
    monkeypatch.undo()
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert main(["cage3d", BLOCK, "--grasp", _grasp_arg(), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["escape_opening"] == first["escape_opening"]
    assert files[0].read_bytes()[:2] == b"PK"
