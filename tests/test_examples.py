"""Each script of ``examples/`` runs as a user would run it, and says what it promises.

The numbers checked are the solvers' own answers on the bundled files (the same values the
solver tests pin down), so an example that drifts from the library fails here.
"""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

from tests import datafiles

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _run(script: str, *args: str, cwd: Path = ROOT) -> str:
    proc = subprocess.run([sys.executable, str(EXAMPLES / script), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, f"{script} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def test_every_example_is_run_here() -> None:
    source = Path(__file__).read_text(encoding="utf-8")
    scripts = sorted(p.name for p in EXAMPLES.glob("*.py"))
    assert scripts and all(f'"{name}"' in source for name in scripts), scripts


def test_the_batch_writes_one_row_per_grasp(tmp_path: Path) -> None:
    parts = tmp_path / "parts"
    parts.mkdir()
    for src in (datafiles.DATA_2D / "wrench.dxf", datafiles.DATA_2D / "LM2.dxf"):
        (parts / src.name).write_bytes(src.read_bytes())
    (parts / "broken.dxf").write_text("not a drawing")
    out = tmp_path / "grasps.csv"
    proc = subprocess.run([sys.executable, str(EXAMPLES / "batch_grasps.py"), str(parts), str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "broken.dxf: skipped [" in proc.stderr
    rows = list(csv.DictReader(out.open(encoding="utf-8")))
    by_part = {name: [r for r in rows if r["part"] == name] for name in ("wrench.dxf", "LM2.dxf")}
    assert len(by_part["wrench.dxf"]) == 6 and len(by_part["LM2.dxf"]) == 654 and len(rows) == 660
    wrench = sorted(float(r["escape_opening"]) for r in by_part["wrench.dxf"])
    assert wrench[0] == pytest.approx(0.16726082, rel=1e-6)  # the cage2d answer of the curl session
    for r in rows:
        if r["escape_opening"]:
            assert float(r["caging_margin"]) == pytest.approx(float(r["escape_opening"]) - float(r["opening"]))


def test_the_3d_query() -> None:
    out = _run("query3d.py")
    assert "caged: True (escape opening 0.327608)" in out
    assert "maximal caging set below 0.327608" in out


def test_the_three_finger_query() -> None:
    out = _run("three_fingers.py")
    assert "shape (2.5, 2.5, 2.5): caging" in out and "shape (3.5, 3.5, 3.5): escape" in out
    assert "most robust shape (" in out


def test_the_client_session_against_a_live_service(tmp_path: Path) -> None:
    from tests.e2e.procs import Api

    env = {"CAGING_DATABASE_URL": f"sqlite:///{tmp_path / 'jobs.sqlite'}", "CAGING_CACHE_URL": str(tmp_path / "cache"),
           "CAGING_WORKERS": "1"}
    api = Api(env, tmp_path / "api.log").start()
    try:
        out = _run("client_session.py", api.url, cwd=tmp_path)
    finally:
        api.stop()
    assert "6 immobilizing grasps" in out
    assert "caged: True, opening 0.275057, escape opening 0.640753" in out
    assert "a bow tie: 422 self_intersection" in out
