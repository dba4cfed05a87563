"""Progress reports: the search's node counts, and the CLI bar (on a pseudo-terminal only)."""

from __future__ import annotations

import io
import os
import pty
import sys
import time

import pytest

from solver import progress
from solver.planar.cage import cage2d
from solver.progress_bar import progress_bar
from solver.readers2d import read_polygon
from tests.datafiles import WRENCH


def test_nothing_listens_by_default() -> None:
    assert progress.sink() is None
    progress.report(phase="x", nodes=3)  # a no-op, not an error


def test_search_reports_its_closed_nodes() -> None:
    poly, _ = read_polygon(str(WRENCH))
    seen: list[dict] = []
    with progress.reporting(lambda **kw: seen.append(kw)):
        res = cage2d(poly, {"finger1": {"point": (4.27, 4.80)}, "finger2": {"point": (4.24, 5.08)}}, trace=True).to_dict()
    assert seen[0] == {"phase": "search", "fraction": None, "nodes": 0}
    counts = [kw["nodes"] for kw in seen if kw["nodes"] is not None]
    assert counts == sorted(counts)
    # The last report is the whole closed list (the search may close one escape node beyond the trace).
    assert counts[-1] == res["stats"]["nodes_explored"] == len(res["trace"])
    assert progress.sink() is None  # the listener is gone after the block


def _on_pty(monkeypatch: pytest.MonkeyPatch) -> tuple[int, io.TextIOWrapper]:
    master, slave = pty.openpty()
    tty = os.fdopen(slave, "w", buffering=1)
    monkeypatch.setattr(sys, "stderr", tty)
    return master, tty


def _drain(master: int) -> str:
    os.set_blocking(master, False)
    out = b""
    while True:
        try:
            chunk = os.read(master, 65536)
        except (BlockingIOError, OSError):
            break
        if not chunk:
            break
        out += chunk
    return out.decode(errors="replace")


def test_bar_shows_phase_and_nodes_for_work_over_a_second(monkeypatch: pytest.MonkeyPatch) -> None:
    master, tty = _on_pty(monkeypatch)
    with progress_bar("grasps2d"):
        progress.report(phase="search", nodes=1536)
        time.sleep(1.6)
        progress.report(nodes=2048)
        time.sleep(0.3)
    tty.flush()
    text = _drain(master)
    os.close(master)
    assert "search" in text and "2,048 nodes" in text


@pytest.mark.parametrize("quiet", [True, False])
def test_no_bar_when_quiet_or_quick(monkeypatch: pytest.MonkeyPatch, quiet: bool) -> None:
    master, tty = _on_pty(monkeypatch)
    with progress_bar("cage2d", quiet=quiet):
        progress.report(phase="search", nodes=10)
        if quiet:
            time.sleep(1.3)
    tty.flush()
    text = _drain(master)
    os.close(master)
    assert text == ""


def test_output_redirected_to_a_file_stays_there(monkeypatch: pytest.MonkeyPatch) -> None:
    master, tty = _on_pty(monkeypatch)
    out = io.StringIO()
    monkeypatch.setattr(sys, "stdout", out)
    with progress_bar("grasps2d"):
        time.sleep(1.4)
        print("the answer")
    tty.flush()
    shown = _drain(master)
    os.close(master)
    assert out.getvalue() == "the answer\n" and "the answer" not in shown and "grasps2d" in shown


def test_no_bar_off_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    buf = io.StringIO()
    monkeypatch.setattr(sys, "stderr", buf)
    with progress_bar("cage2d"):
        time.sleep(1.2)
    assert buf.getvalue() == ""
