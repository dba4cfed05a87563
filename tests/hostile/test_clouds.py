"""Mutated point clouds through `solver.scan.clouds` and on to an outline: points, an outline, or a GeometryError.

The clouds are written from a real mesh's vertices as XYZ text, CSV, ``.npy`` and PLY
(trimesh's exporter), plus the repository's broken ``bunny.ply``; each is mutated
(``mutations.KINDS``). The only acceptable failure is a ``CagingError`` with a stable
snake_case code listed in ``solver.errors.CODES``; nothing over ``CASE_LIMIT_S``.
"""

from __future__ import annotations

import io
import re
import warnings

import numpy as np
import pytest

from solver.errors import CODES, CagingError
from solver.scan.clouds import read_cloud
from solver.scan.outline import outline_from_points
from solver.spatial.mesh import load_mesh
from tests.datafiles import DATA_3D, DATA_BAD

from .conftest import CASE_LIMIT_S, PER_FILE, seed, time_limit
from .mutations import KINDS, mutate

CODE = re.compile(r"^[a-z][a-z0-9_]*$")


def _clouds() -> dict[str, tuple[str, bytes]]:
    import trimesh

    mesh, _ = load_mesh(DATA_3D / "angle_block.STL")
    pts = np.asarray(mesh.vertices)
    buf = io.BytesIO()
    np.save(buf, pts)
    return {
        "xyz": ("xyz", "\n".join(" ".join(f"{v:.6g}" for v in p) for p in pts).encode()),
        "csv": ("csv", ("x,y,z\n" + "\n".join(",".join(f"{v:.6g}" for v in p) for p in pts)).encode()),
        "npy": ("npy", buf.getvalue()),
        "ply": ("ply", trimesh.PointCloud(pts).export(file_type="ply")),
        "bunny": ("ply", (DATA_BAD / "bunny.ply").read_bytes()),
    }


@pytest.mark.parametrize("name", ["xyz", "csv", "npy", "ply", "bunny"])
def test_mutated_clouds_read_or_refuse_with_a_code(name):
    fmt, data = _clouds()[name]
    outcomes = {"ok": 0, "refused": 0}
    kinds = list(KINDS)
    for k in range(PER_FILE):
        case = mutate(data, kinds[k % len(kinds)], seed() * 1_000_003 + k)
        try:
            with time_limit(CASE_LIMIT_S), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                outline_from_points(read_cloud(case, fmt, name), plane="best_fit")
            outcomes["ok"] += 1
        except CagingError as exc:
            assert CODE.match(exc.code) and exc.code in CODES, exc.code
            assert "\n" not in exc.message
            outcomes["refused"] += 1
    assert sum(outcomes.values()) == PER_FILE


@pytest.mark.parametrize("data, fmt, code", [
    (b"", "xyz", "too_few_points"),
    (b"1 2 3\n1 2 3\n1 2 3\n", "xyz", "too_few_points"),
    (b"1 2 3\nnan 1 2\n4 5 6\n", "xyz", "non_finite_coordinate"),
    (b"1 2 3\n4 five 6\n", "csv", "bad_coordinates"),
    (b"\x93NUMPY garbage", "npy", "unreadable_file"),
    (b"ply\nformat ascii 1.0\nelement vertex 99\nend_header\n1 2 3\n", "ply", "unreadable_file"),
    (b"1 2 3", "e57", "unsupported_format"),
    (b"0 0 0\n1 0 0\n2 0 0\n3 0 0\n", "xyz", "zero_area"),
])
def test_bad_clouds_have_stable_codes(data, fmt, code):
    with pytest.raises(CagingError) as err:
        outline_from_points(read_cloud(data, fmt), plane="xy")
    assert err.value.code == code


def test_pickled_npy_is_refused_not_loaded():
    buf = io.BytesIO()
    np.save(buf, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(CagingError) as err:
        read_cloud(buf.getvalue(), "npy")
    assert err.value.code == "unreadable_file"
