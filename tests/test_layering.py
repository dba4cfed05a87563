"""The packages' layers, read from the source: every ``import`` and ``from ... import``,
at module level or inside a function (a lazy import is still a dependency).

    caging_cli   the command line: may use everything below
    service      the HTTP service: uses schemas and solver
    schemas      the API models: nothing of ours
    solver       pure computation: nothing of ours

A test over the syntax trees rather than a linter: it runs in the default suite with no tool
of its own, and its failure names the file, line and import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from solver.robust3.api import MAX_COORDINATE

ROOT = Path(__file__).resolve().parents[1]
OURS = ("solver", "schemas", "service", "caging_cli")
FORBIDDEN = {
    "solver": {"schemas", "service", "caging_cli"},
    "schemas": {"solver", "service", "caging_cli"},
    "service": {"caging_cli"},
    "caging_cli": set(),
}


def _imports(path: Path, package: str, root: Path) -> list[tuple[int, str]]:
    """(line, top-level package) of every absolute or relative import in ``path``, by line."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    depth = len(path.relative_to(root).parts) - 1  # the package path of the module's folder
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name.split(".")[0]) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                out.append((node.lineno, (node.module or "").split(".")[0]))
            elif node.level > depth:
                out.append((node.lineno, "<above the package root>"))
            else:
                out.append((node.lineno, package))
    return sorted(out)


def _violations(package: str, root: Path = ROOT) -> list[str]:
    bad = []
    for path in sorted((root / package).rglob("*.py")):
        for line, top in _imports(path, package, root):
            if top in FORBIDDEN[package] or top == "<above the package root>":
                bad.append(f"{path.relative_to(root).as_posix()}:{line} imports {top}")
    return bad


@pytest.mark.parametrize("package", OURS)
def test_each_package_imports_only_the_layers_below_it(package: str) -> None:
    assert _violations(package) == []


def test_the_check_sees_lazy_and_relative_imports(tmp_path: Path) -> None:
    # The reader itself, on a made-up solver: a function-level import, a relative import that
    # climbs out of the package, and allowed relative and third-party imports.
    (tmp_path / "solver" / "sub").mkdir(parents=True)
    (tmp_path / "solver" / "sub" / "m.py").write_text(
        "import numpy\nfrom . import x\nfrom .. import y\n\ndef f():\n    from service import app\n\nfrom ... import schemas\n",
        encoding="utf-8",
    )
    assert _violations("solver", tmp_path) == ["solver/sub/m.py:6 imports service",
                                               "solver/sub/m.py:8 imports <above the package root>"]


def test_solver_and_schemas_agree_on_the_largest_coordinate() -> None:
    # Two layers that may not import each other state the same limit; this keeps them equal.
    from schemas.robust3 import MAX_BOUND

    assert MAX_COORDINATE == MAX_BOUND
