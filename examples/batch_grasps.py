"""A batch over a folder of parts: every immobilizing grasp of each, written to one CSV.

    python examples/batch_grasps.py tests/data/2d grasps.csv

Each outline (DXF, SVG, WKT, GeoJSON or JSON vertex list; a drawing's largest outline) gets
its merge tree, which lists all immobilizing grasps with their escape openings in one pass. A
part that cannot be read is reported on stderr with its error code and skipped, so one bad
file does not stop the batch.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

from solver.errors import CagingError
from solver.planar.listing import immobilizing_grasps
from solver.planar.mergetree import build_merge_tree
from solver.readers2d import read_polygon

SUFFIXES = {".dxf", ".svg", ".wkt", ".json", ".geojson"}
COLUMNS = ["part", "vertices", "node_type", "x1", "y1", "x2", "y2", "opening", "escape_opening", "caging_margin"]


def grasp_rows(path: Path) -> list[dict[str, object]]:
    """One row per immobilizing grasp of the outline in ``path``."""
    # part=0: a drawing with several outlines is read by its largest (parts are numbered by area).
    poly, _report = read_polygon(str(path), part=0)
    rows = []
    for g in immobilizing_grasps(poly, build_merge_tree(poly)):
        (x1, y1), (x2, y2) = g["finger1"]["point"], g["finger2"]["point"]
        esc = g["escape_opening"]
        rows.append(
            {
                "part": path.name,
                "vertices": poly.n,
                "node_type": g["node_type"],
                "x1": x1,
                "y1": y1,
                "x2": x2,
                "y2": y2,
                "opening": g["opening"],
                # None: the grasp is not caged (nothing stops the fingers from closing).
                "escape_opening": esc,
                "caging_margin": None if esc is None else esc - g["opening"],
            }
        )
    return rows


def main(folder: str, out: str) -> int:
    parts = sorted(p for p in Path(folder).iterdir() if p.suffix.lower() in SUFFIXES)
    failed = 0
    with open(out, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        for path in parts:
            try:
                rows = grasp_rows(path)
            except CagingError as exc:
                failed += 1
                print(f"{path.name}: skipped [{exc.code}] {exc.message}", file=sys.stderr)
                continue
            writer.writerows(rows)
            print(f"{path.name}: {len(rows)} grasps")
    return 1 if failed == len(parts) else 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
