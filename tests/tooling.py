"""Find the command-line tools the test extra installs."""

from __future__ import annotations

import shutil
import sysconfig
from pathlib import Path

__all__ = ["installed_tool"]


def installed_tool(name: str) -> str | None:
    """Path of ``name``: on PATH, or in this interpreter's scripts directory.

    The second place matters where PATH goes through shims that are only refreshed later
    (pyenv): ``pip install`` put the tool beside this Python, which is the one that counts.
    """
    found = shutil.which(name)
    if found:
        return found
    candidate = Path(sysconfig.get_path("scripts")) / name
    return str(candidate) if candidate.exists() else None
