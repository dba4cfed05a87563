"""The image built and run for real (buildah, chroot isolation): scripts/container_smoke.sh.

Slow (a debootstrap base on first use, then a pip install of every dependency into the image:
about 2.5 min cold, well under a minute with the base and layers cached) and needs root, so
it is deselected by default: ``python -m pytest -m slow tests/deploy``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
@pytest.mark.timeout(1800)
def test_container_smoke_script_passes() -> None:
    if os.geteuid() != 0:
        pytest.skip("buildah chroot isolation and debootstrap need root")
    proc = subprocess.run(
        ["bash", str(ROOT / "scripts" / "container_smoke.sh")],
        capture_output=True,
        text=True,
        timeout=1700,
        # The job check needs httpx: the interpreter running the tests has it.
        env={**os.environ, "CAGING_SMOKE_PYTHON": sys.executable},
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]
    assert "PASS" in proc.stdout
