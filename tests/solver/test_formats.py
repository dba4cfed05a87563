"""Telling a file's format: extensions first, then the content, never a guess that parses."""

from __future__ import annotations

import json

import pytest

from solver.errors import GeometryError
from solver.formats import format_from_name, resolve_format, sniff_format
from solver.readers2d import read_polygon
from tests.datafiles import DATA_2D, DATA_3D, DATA_BAD

SQUARE = [[0, 0], [2, 0], [2, 2], [0, 2]]
GEOJSON = {"type": "Polygon", "coordinates": [[*SQUARE, SQUARE[0]]]}
WKT = "POLYGON ((0 0, 2 0, 2 2, 0 2, 0 0))"


@pytest.mark.parametrize(
    "name, fmt",
    [("a.geojson", "geojson"), ("A.GEOJSON", "geojson"), ("a.json", "json"), ("a.wkt", "wkt"), ("a.DXF", "dxf"),
     ("a.svg", "svg"), ("a.STL", "stl"), ("a.obj", "obj"), ("a.ply", "ply"), ("a.txt", None), ("noext", None), ("", None)],
)
def test_format_from_name(name: str, fmt: str | None) -> None:
    assert format_from_name(name) == fmt


def test_every_real_file_is_recognised_by_its_content_alone() -> None:
    files = [*DATA_2D.iterdir(), *DATA_3D.iterdir(), *DATA_BAD.iterdir()]
    assert len(files) >= 15
    for path in files:
        assert sniff_format(path.read_bytes()) == format_from_name(path.name), path.name


def test_text_formats_are_sniffed_and_junk_is_not() -> None:
    assert sniff_format(json.dumps(GEOJSON).encode()) == "geojson"
    assert sniff_format(b"\xef\xbb\xbf  " + json.dumps(SQUARE).encode()) == "json"
    assert sniff_format(WKT.lower().encode()) == "wkt"
    assert sniff_format(b"SRID=4326;POLYGON((0 0,1 0,0 1,0 0))") == "wkt"
    for junk in (b"", b"hello world", b"\x00" * 10, b"POLYGONAL", b"<html></html>", b"solid and nothing else"):
        assert sniff_format(junk) is None, junk


def test_declared_format_wins_over_name_and_content() -> None:
    assert resolve_format("a.dxf", WKT.encode(), "WKT") == "wkt"
    assert resolve_format("a.wkt", json.dumps(GEOJSON).encode()) == "wkt"
    assert resolve_format("a.bin", json.dumps(GEOJSON).encode()) == "geojson"


@pytest.mark.parametrize("suffix", [".geojson", ".json", ".wkt", ".txt", ""])
def test_outline_files_of_every_text_format_give_the_same_polygon(tmp_path, suffix: str) -> None:
    expected = read_polygon(json.dumps(SQUARE))[0].vertices
    contents = {".geojson": json.dumps(GEOJSON), ".json": json.dumps(SQUARE), ".wkt": WKT}
    for text in contents.values() if suffix in (".txt", "") else [contents[suffix]]:
        path = tmp_path / f"outline{suffix}"
        path.write_text(text)
        assert (read_polygon(str(path))[0].vertices == expected).all()


def test_a_dxf_without_entities_is_a_clear_refusal(tmp_path) -> None:
    path = tmp_path / "empty.dxf"
    path.write_text("  0\nSECTION\n  2\nENTITIES\n  0\nENDSEC\n  0\nEOF\n")
    with pytest.raises(GeometryError) as err:
        read_polygon(str(path))
    assert err.value.code == "no_closed_outline"


@pytest.mark.parametrize(
    "content, code",
    [(b"\x00\x01 junk", "unsupported_format"), (b"[[0, 0], [1, 0]", "bad_json"), (b'{"type": "Point"}', "bad_geojson"),
     (b"POLYGON ((0 0, 1 0", "bad_wkt"), (b"\xff\xfe[[0,0]]", "unsupported_format")],
)
def test_unreadable_outline_files_are_refused_with_a_code(tmp_path, content: bytes, code: str) -> None:
    path = tmp_path / "outline"
    path.write_bytes(content)
    with pytest.raises(GeometryError) as err:
        read_polygon(str(path))
    assert err.value.code == code


def test_a_mesh_given_to_the_outline_reader_names_the_right_command(tmp_path) -> None:
    with pytest.raises(GeometryError) as err:
        read_polygon(str(DATA_3D / "7_8ths_cube.stl"))
    assert err.value.code == "unsupported_format" and "cage3d" in str(err.value)


def test_cli_reads_a_geojson_file_and_refuses_an_empty_dxf_in_one_line(tmp_path, capsys) -> None:
    from caging_cli.main import main

    comb = [[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
    part = tmp_path / "part.geojson"
    part.write_text(json.dumps({"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[*comb, comb[0]]]}}))
    assert main(["grasps2d", str(part), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)
    empty = tmp_path / "empty.dxf"
    empty.write_text("  0\nSECTION\n  2\nENTITIES\n  0\nENDSEC\n  0\nEOF\n")
    assert main(["cage2d", str(empty), "--s", "0,1"]) == 2
    captured = capsys.readouterr()
    assert "no_closed_outline" in captured.err and "Traceback" not in captured.err + captured.out
    assert len(captured.err.strip().splitlines()) == 1
