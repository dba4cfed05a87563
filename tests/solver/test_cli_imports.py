"""The command line loads only what a command needs (``caging --help`` took 1.5 s when every
solver family was imported up front; an 8-vertex ``cage2d`` 1.8 s).

Checked by what is imported, not by timing: a fresh interpreter runs the command and reports
which heavy libraries ended up in ``sys.modules``.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("numpy", "scipy", "shapely", "trimesh", "networkx", "fastapi", "pydantic", "dask", "sqlalchemy", "schemas")

PROBE = """
import contextlib, io, json, sys
from caging_cli.main import main
argv = json.loads(sys.argv[1])
with contextlib.redirect_stdout(io.StringIO()):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
heavy = json.loads(sys.argv[2])
print(json.dumps({"code": code, "loaded": [m for m in heavy if m in sys.modules]}))
"""


def _loaded(argv: list[str]) -> dict:
    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps(argv), json.dumps(HEAVY)],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.parametrize("argv", [["--help"], ["cage2d", "--help"], ["cage3d", "--help"], ["robust3", "--help"], ["serve", "--help"]])
def test_help_imports_no_numerical_or_web_library(argv: list[str]) -> None:
    result = _loaded(argv)
    assert result["code"] == 0 and result["loaded"] == []


def test_a_small_cage2d_loads_neither_the_merge_tree_nor_the_3d_or_web_stack(tmp_path) -> None:
    src = tmp_path / "u.json"
    src.write_text(json.dumps([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]))
    result = _loaded(["cage2d", str(src), "--s", "0.5,5.5", "--json"])
    assert result["code"] == 0
    assert set(result["loaded"]) <= {"numpy", "shapely"}, result["loaded"]
