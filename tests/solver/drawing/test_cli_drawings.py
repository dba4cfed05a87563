"""``--svg`` and ``--glb`` of the CLI write the drawings next to the usual answer."""

from __future__ import annotations

import io
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import trimesh

from caging_cli.main import main
from tests.datafiles import DATA_3D, WRENCH

NS = "{http://www.w3.org/2000/svg}"


def test_cage2d_svg_holds_plane_and_contact_space(tmp_path: Path, capsys) -> None:
    out = tmp_path / "cage.svg"
    assert main(["cage2d", str(WRENCH), "--grasp", "4.27,4.80,4.24,5.08", "--svg", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    root = ET.fromstring(out.read_text())
    inner = root.findall(f"{NS}svg")
    assert len(inner) == 2
    titles = [t.text or "" for t in root.iter(f"{NS}title")]
    assert "contact space of the polygon and two fingers" in titles
    assert sum("caging set: opening below" in t for t in titles) == len(res["caging_sets"])


def test_grasps2d_svg(tmp_path: Path) -> None:
    out = tmp_path / "grasps.svg"
    assert main(["grasps2d", str(WRENCH), "--svg", str(out)]) == 0
    assert ET.fromstring(out.read_text()) is not None


def test_cage2d_svg_in_a_hole_draws_the_holes(tmp_path: Path, capsys) -> None:
    from tests.solver.planar.test_holes import FRAME, MUSHROOM

    part = tmp_path / "part.geojson"
    rings = [[*map(list, r), list(r[0])] for r in (FRAME, MUSHROOM)]
    part.write_text(json.dumps({"type": "Polygon", "coordinates": rings}))
    out = tmp_path / "cage.svg"
    assert main(["cage2d", str(part), "--hole", "0", "--grasp", "2.5,1,3.5,1", "--svg", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["caged"]
    text = out.read_text()
    root = ET.fromstring(text)
    shaded = [e for e in root.iter(f"{NS}path") if e.get("fill") == "#d9d9d9"]  # the object, grey
    assert shaded and all(e.get("d", "").count("M") == 2 for e in shaded)  # the frame and its hole, one shape
    assert "hole 0: the fingers are inside it" in [t.text for t in root.iter(f"{NS}title")]
    assert main(["grasps2d", str(part), "--svg", str(out)]) == 0
    assert "1 hole(s); the fingers are outside" in out.read_text()


def test_cage3d_svg_and_glb(tmp_path: Path) -> None:
    svg, glb = tmp_path / "m.svg", tmp_path / "m.glb"
    assert main(["cage3d", str(DATA_3D / "angle_block.STL"), "--grasp=-0.3345,0.079,-1.03073,-0.0769381,0.206178,-1.03073",
                 "--svg", str(svg), "--glb", str(glb)]) == 0
    assert ET.fromstring(svg.read_text()) is not None
    scene = trimesh.load(io.BytesIO(glb.read_bytes()), file_type="glb")
    assert {"object", "grasp_finger1", "grasp_finger2"} <= set(scene.geometry)


def test_robust3_svg(tmp_path: Path) -> None:
    out = tmp_path / "r3.svg"
    assert main(["robust3", "[[0,0],[4,0],[2,3]]", "--triad", "0,1,2", "--resolution", "12", "--svg", str(out)]) == 0
    assert "bounding line b2" in out.read_text()


def test_cage2d_svg_with_discs_and_free_fingers(tmp_path: Path) -> None:
    u = json.dumps([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]])
    discs, free = tmp_path / "discs.svg", tmp_path / "free.svg"
    assert main(["cage2d", u, "--radius", "0.1", "--grasp", "1.5,1,1.5,0", "--svg", str(discs)]) == 0
    titles = [t.text or "" for t in ET.fromstring(discs.read_text()).iter(f"{NS}title")]
    assert "object grown by the disc radius" in titles
    assert main(["cage2d", u, "--at", "1.5,2,1.5,-0.5", "--svg", str(free)]) == 0
    titles = [t.text or "" for t in ET.fromstring(free.read_text()).iter(f"{NS}title")]
    assert any(t.startswith("start, opening") for t in titles)
