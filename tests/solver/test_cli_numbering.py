"""CLI feature references count the file's vertices (``--numbering file``, the default), as the API's
``numbering: input`` does (issue 16, item 8).

The file below is the U-shaped part written clockwise from another start, with a
collinear and a repeated vertex, so the normalised polygon numbers everything
differently. The expected normalised references are found by coordinates.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from caging_cli.main import main

U_FILE = [
    [2, 1],
    [2, 3],
    [3, 3],
    [3, 0],
    [1.5, 0],
    [0, 0],
    [0, 3],
    [0, 3],
    [1, 3],
    [1, 1],
]


def run(capsys, *argv) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cage2d_features_and_s_count_the_file(capsys, tmp_path) -> None:
    path = tmp_path / "u.json"
    path.write_text(json.dumps(U_FILE))
    _, out, _ = run(
        capsys, "cage2d", str(path), "--features", "edge:0,vertex:8", "--json"
    )
    by_file = json.loads(out)
    vertices = np.asarray(by_file["polygon"]["vertices"])
    v8 = int(np.argmin(np.hypot(*(vertices - U_FILE[8]).T)))
    # File edge 0 runs (2, 1)-(2, 3): the normalised edge from (2, 3) down to (2, 1) (counter-clockwise).
    e0 = int(np.argmin(np.hypot(*(vertices - [2, 3]).T)))
    assert np.allclose(vertices[(e0 + 1) % len(vertices)], [2, 1])
    _, out, _ = run(
        capsys,
        "cage2d",
        str(path),
        "--numbering",
        "polygon",
        "--features",
        f"edge:{e0},vertex:{v8}",
        "--json",
    )
    by_polygon = json.loads(out)
    for key in ("escape_opening", "caged", "grasp_caged"):
        assert by_file[key] == by_polygon[key]
    assert by_file["start"] == by_polygon["start"]
    # Arc length 6.5 along the file's ring is (2.5, 0).
    _, out, _ = run(capsys, "cage2d", str(path), "--s", "6.5,0", "--json")
    start = json.loads(out)["start"]
    assert np.allclose(start["finger1"]["point"], [2.5, 0]) and np.allclose(
        start["finger2"]["point"], [2, 1]
    )


def test_robust3_triads_count_the_file(capsys, tmp_path) -> None:
    angles = -np.arange(6) * np.pi / 3 + 0.3
    hexagon = np.c_[np.cos(angles), np.sin(angles)]
    path = tmp_path / "hex.json"
    path.write_text(json.dumps(hexagon.tolist()))
    _, out, _ = run(
        capsys,
        "robust3",
        str(path),
        "--triad",
        "0,2,4",
        "--shape",
        "1.2,1.2,1.2",
        "--resolution",
        "0",
        "--json",
    )
    res = json.loads(out)
    vertices = np.asarray(res["polygon"]["vertices"])
    # File edge i runs from hexagon[i] to hexagon[i + 1]; clockwise, so the normalised edge starts at hexagon[i + 1].
    expected = [
        int(np.argmin(np.hypot(*(vertices - hexagon[(i + 1) % 6]).T)))
        for i in (0, 2, 4)
    ]
    assert res["union"]["triads"] == [expected]
    code, _, err = run(
        capsys, "robust3", str(path), "--triad", "0,2,6", "--resolution", "0"
    )
    assert code != 0 and "bad_triad" in err


@pytest.mark.parametrize(
    "flag", ["--features=edge:12,vertex:0", "--features=vertex:10,vertex:0"]
)
def test_cage2d_file_indices_beyond_the_file_are_refused(
    capsys, tmp_path, flag: str
) -> None:
    path = tmp_path / "u.json"
    path.write_text(json.dumps(U_FILE))
    code, _, err = run(capsys, "cage2d", str(path), flag)
    assert (
        code != 0 and "bad_feature_index" in err and len(err.strip().splitlines()) == 1
    )
