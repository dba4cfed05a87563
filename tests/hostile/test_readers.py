"""Mutated real files through the library's readers: a polygon, a mesh, or a GeometryError.

Each file of ``tests/data`` is mutated (``mutations.KINDS``) and read the way the CLI reads it
(outlines: ``readers2d.read_outline`` with the format from the name, and again sniffed from
the content; meshes: ``spatial.mesh.load_mesh``). The only acceptable failure is a
``CagingError`` with a stable snake_case code and a one-line message: no other exception, no
warning turned into a crash, nothing over ``CASE_LIMIT_S``.
"""

from __future__ import annotations

import collections
import re
import warnings

import pytest

from solver.errors import CagingError
from solver.formats import resolve_format
from solver.readers2d import read_outline
from solver.spatial.mesh import load_mesh

from .conftest import CASE_LIMIT_S, PER_FILE, SLOW_PER_FILE, seed, time_limit
from .mutations import Case, cases, real_files

CODE = re.compile(r"^[a-z][a-z0-9_]*$")


def _read(case: Case, data: bytes, by_content: bool) -> str:
    name = case.path.name if not by_content else "upload"
    fmt = resolve_format(None if by_content else name, data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpy's overflow warnings on huge numbers are not failures
        if case.planar:
            read_outline(data, fmt, part=0, name=name)
        else:
            load_mesh(data, file_type=fmt)
    return "ok"


def _outcomes(per_file: int, path_name: str) -> tuple[collections.Counter, list[str]]:
    tally: collections.Counter = collections.Counter()
    failures: list[str] = []
    for case in cases(per_file, seed()):
        if case.path.name != path_name:
            continue
        data = case.data
        for by_content in (False, True) if case.planar else (False,):
            try:
                with time_limit(CASE_LIMIT_S):
                    tally[_read(case, data, by_content)] += 1
            except CagingError as exc:
                tally[exc.code] += 1
                if not CODE.match(exc.code) or "\n" in str(exc):
                    failures.append(f"{case.id}: code {exc.code!r} or message not one line: {exc}")
            except Exception as exc:  # anything else is a bug in a reader
                failures.append(f"{case.id} (by_content={by_content}): {type(exc).__name__}: {exc}")
    return tally, failures


FILES = [p.name for p in real_files()]


@pytest.mark.parametrize("name", FILES)
def test_mutated_real_file_is_read_or_refused_with_a_code(name: str, record_property) -> None:
    tally, failures = _outcomes(PER_FILE, name)
    record_property("outcomes", dict(tally))
    assert not failures, "\n".join(failures)
    assert sum(tally.values()) >= PER_FILE


@pytest.mark.slow
@pytest.mark.timeout(3600)
@pytest.mark.parametrize("name", FILES)
def test_many_mutations_of_real_file(name: str, record_property) -> None:
    tally, failures = _outcomes(SLOW_PER_FILE, name)
    record_property("outcomes", dict(tally))
    assert not failures, "\n".join(failures)
