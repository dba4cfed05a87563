"""Schemathesis against the running service: every operation, valid and invalid inputs.

For generated requests (positive: valid by the schema; negative: violating it) the checks are:
no 5xx; status codes, content types, headers and bodies conform to the schema; invalid input
is rejected with a 4xx; valid input is not rejected for its shape (see ``ACCEPTED``); a
request without the API key is refused (``ignored_auth``).

The default run keeps the example count modest (``EXAMPLES``); the slow run generates many
more: ``python -m pytest -m slow tests/contract/test_schemathesis.py``.

The schema is the app's own, built in-process at collection time (``test_openapi_snapshot``
checks that a running ``caging serve`` serves exactly this schema), and the requests go to
the live server. Loading it from the live server through ``schemathesis.pytest.from_fixture``
would be simpler, but that path breaks under pytest 9.2 (schemathesis 4.32.5 sets the
private ``Function._nodeid``, which pytest 9.2 removed: ``AttributeError: 'Function' object
has no attribute '_nodeid'``).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from schemathesis.config import SchemathesisConfig

from bench.servers import LiveService
from service.app import create_app
from service.settings import Settings

EXAMPLES = 12
SLOW_EXAMPLES = 150

ACCEPTED = ["2xx", "401", "404", "409", "415", "422", "429"]
"""What a schema-valid request may get. 422 and 415 are here on purpose: geometry can be valid
JSON and still not a simple polygon or a closed mesh (a self-intersecting ring, a triangle
soup), and an upload's bytes can be of no readable format whatever its declared name; no
JSON Schema expresses either. Those answers are problem+json with a stable code, and the
response-schema checks still apply to them. 5xx is never accepted (``not_a_server_error``)."""


SEED = 20261213
"""The default run is reproducible (same cases every run); the slow run draws new ones."""


def _config(max_examples: int, seed: int | None) -> SchemathesisConfig:
    statuses = ", ".join(f'"{s}"' for s in ACCEPTED)
    seed_line = f"seed = {seed}" if seed is not None else ""
    # allow-extra-parameters = false: unknown query parameters and headers are ignored, as
    # HTTP APIs commonly do; OpenAPI does not make them invalid, so they are not negative data.
    return SchemathesisConfig.from_str(
        f"""
{seed_line}

[generation]
max-examples = {max_examples}
mode = "all"
allow-extra-parameters = false

[checks.positive_data_acceptance]
expected-statuses = [{statuses}]
"""
    )


def _app_schema() -> dict[str, Any]:
    """The OpenAPI schema of the app with default settings (its store and cache in a temp dir)."""
    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(database_url=f"sqlite:///{Path(tmp) / 'jobs.sqlite'}", cache_url=str(Path(tmp) / "cache"))
        return create_app(settings).openapi()


APP_SCHEMA = _app_schema()
schema = schemathesis.openapi.from_dict(APP_SCHEMA, config=_config(EXAMPLES, SEED))
schema_slow = schemathesis.openapi.from_dict(APP_SCHEMA, config=_config(SLOW_EXAMPLES, None))


@schema.parametrize()
def test_api_conforms_to_its_schema(case: schemathesis.Case, live: LiveService) -> None:
    case.call_and_validate(base_url=live.base_url, headers={"X-API-Key": live.api_key}, timeout=60)


@pytest.mark.slow
@schema_slow.parametrize()
def test_api_conforms_to_its_schema_many_examples(case: schemathesis.Case, live: LiveService) -> None:
    case.call_and_validate(base_url=live.base_url, headers={"X-API-Key": live.api_key}, timeout=60)
