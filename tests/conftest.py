"""Suite-wide test settings.

Under CI (``CI=true``, as ``.ci/run`` is run) hypothesis draws its examples
deterministically, so that a landing cannot depend on the luck of the draw;
locally every run explores new examples. ``HYPOTHESIS_PROFILE`` overrides.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci" if os.environ.get("CI") == "true" else "dev"))


import pytest  # noqa: E402  (after the profile, which must load first)


@pytest.fixture(autouse=True, scope="session")
def _user_cache_in_a_temp_dir(tmp_path_factory: pytest.TempPathFactory):
    """The CLI keeps a per-user cache under ``$XDG_CACHE_HOME``: never the real one in tests
    (CLI subprocesses inherit the variable)."""
    mp = pytest.MonkeyPatch()
    mp.setenv("XDG_CACHE_HOME", str(tmp_path_factory.mktemp("xdg-cache")))
    yield
    mp.undo()
