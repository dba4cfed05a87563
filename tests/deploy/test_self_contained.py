"""The repository stands alone: no path of a development machine, nothing read from beside it.

A clone in any folder, with nothing next to it, must pass its tests; so no tracked file may
name an absolute path of a particular machine (a home or work folder, a local package index)
or reach outside the repository (``../shared``), and no file may name a package-registry or
mirror host (pip, apt and debootstrap use the defaults the machine configures). Paths inside
an image (``/opt/venv``, ``/var/lib/caging``) and system locations every machine has are fine.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

MACHINE_PATHS = re.compile(
    r"(?<![\w.])(?:/work/|/root/|/home/\w|/Users/\w|/opt/(?:pypi|wheels)|/mnt/\w|[A-Z]:\\\\Users)"
    r"|\.\./shared\b"
)
"""Folders of a development machine (this one's and the usual others), and the sibling folder."""

HOSTS = re.compile(
    r"\b(?:pypi\.org|pythonhosted\.org|deb\.debian\.org|security\.debian\.org|registry\.npmjs\.org"
    r"|docker\.io|ghcr\.io|quay\.io|registry-1\.docker\.io|archive\.ubuntu\.com)\b"
)
"""Package registries and mirrors."""

SKIP_SUFFIXES = {".png", ".jpg", ".jpeg", ".gif", ".stl", ".obj", ".ply", ".dxf", ".npz", ".glb", ".ico", ".woff", ".woff2"}
"""Binary geometry and pictures; real CAD files can hold any bytes."""

SELF = Path(__file__).resolve()


def _tracked_files() -> list[Path]:
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True, timeout=60
        ).stdout.decode()
    except (OSError, subprocess.SubprocessError):
        pytest.skip("not a git checkout: the tracked files are unknown")
    return [ROOT / name for name in out.split("\0") if name]


def _text_files() -> list[Path]:
    files = []
    for path in _tracked_files():
        if path.suffix.lower() in SKIP_SUFFIXES or path.resolve() == SELF or not path.is_file():
            continue
        files.append(path)
    return files


def _offences(pattern: re.Pattern[str]) -> list[str]:
    found = []
    for path in _text_files():
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for number, line in enumerate(text.splitlines(), 1):
            if pattern.search(line):
                found.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()[:120]}")
    return found


def test_no_tracked_file_names_a_machine_path_or_a_folder_beside_the_repository() -> None:
    offences = _offences(MACHINE_PATHS)
    assert not offences, "\n".join(offences)


def test_no_tracked_file_names_a_registry_or_mirror_host() -> None:
    offences = _offences(HOSTS)
    assert not offences, "\n".join(offences)


def test_the_patterns_catch_what_they_are_for() -> None:
    for bad in ('DATA = "/work/shared/data"', "see ../shared/DESIGN.md", "/root/.cache/x", "file:///opt/pypi/simple"):
        assert MACHINE_PATHS.search(bad), bad
    for ok in ("/opt/venv/bin", "/var/lib/caging", "tests/data/2d/wrench.dxf", "/etc/ssl/certs/ca-certificates.crt"):
        assert not MACHINE_PATHS.search(ok), ok
    assert HOSTS.search("http://deb.debian.org/debian") and not HOSTS.search("python:3.11-slim-bookworm")


def test_every_data_file_the_tests_name_is_in_the_repository() -> None:
    from tests import datafiles

    for folder in (datafiles.DATA_2D, datafiles.DATA_3D, datafiles.DATA_BAD):
        assert folder.is_dir() and any(folder.iterdir()), folder
    assert datafiles.WRENCH.is_file()
    provenance = (datafiles.DATA / "README.md").read_text(encoding="utf-8")
    assert (datafiles.DATA / "LICENSE").is_file()
    listed = set(re.findall(r"^\| ([\w.-]+\.\w+) \|", provenance, flags=re.M))
    present = {p.name for folder in (datafiles.DATA_2D, datafiles.DATA_3D, datafiles.DATA_BAD) for p in folder.iterdir()}
    assert present == listed, f"not in tests/data/README.md: {present - listed}; listed but missing: {listed - present}"
