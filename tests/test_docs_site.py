"""The docs site's generated parts: the OpenAPI page covers the whole published schema, and
every page is in the navigation (``mkdocs build --strict`` itself runs in ``.ci/run``)."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _hook():
    spec = importlib.util.spec_from_file_location("openapi_page", ROOT / "docs" / "hooks" / "openapi_page.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_api_page_renders_every_operation_and_schema() -> None:
    hook = _hook()
    spec = json.loads(hook.SNAPSHOT.read_text(encoding="utf-8"))
    page = hook.render(spec)
    for path, item in spec["paths"].items():
        for method, op in item.items():
            assert f"### `{method.upper()} {path}`" in page and f"`{op['operationId']}`" in page, (method, path)
    for name in spec["components"]["schemas"]:
        assert f"{{ #schema-{name.lower()} }}" in page, name
    # Every schema link points at a rendered schema.
    anchors = set(re.findall(r"\{ #(schema-[\w-]+) \}", page))
    assert set(re.findall(r"\]\(#(schema-[\w-]+)\)", page)) <= anchors
    assert hook.MARKER in (ROOT / "docs" / hook.PAGE).read_text(encoding="utf-8")


def test_the_types_read_as_text() -> None:
    t = _hook().type_of
    assert t({"type": "integer"}) == "integer"
    assert t({"anyOf": [{"$ref": "#/components/schemas/Shape"}, {"type": "null"}]}) == "[Shape](#schema-shape) or null"
    assert t({"type": "array", "items": {"type": "number"}}) == "list of number"
    assert t({"enum": ["queued", "running"]}) == "one of `queued`, `running`"


def test_every_page_is_in_the_navigation() -> None:
    nav = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    pages = {p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md")}
    listed = set(re.findall(r":\s*([\w/.-]+\.md)\s*$", nav, flags=re.M))
    assert pages == listed, (pages - listed, listed - pages)


def test_every_setting_is_on_the_settings_page() -> None:
    from service.settings import Settings

    names = {f"CAGING_{n.upper()}" for n in Settings.model_fields}
    rows = set(re.findall(r"^\| `(CAGING_[A-Z0-9_]+)` \|", (ROOT / "docs" / "settings.md").read_text(encoding="utf-8"), flags=re.M))
    assert names <= rows, names - rows
