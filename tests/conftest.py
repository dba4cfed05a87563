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
