"""MkDocs hook: render the published OpenAPI schema as the page ``http-api.md``.

The schema rendered is ``tests/contract/openapi.snapshot.json``, which
``tests/contract/test_openapi_snapshot.py`` keeps equal to what the app serves at
``/openapi.json``; reading the file keeps the docs build offline and free of the service's
dependencies. The page's ``<!-- openapi -->`` marker is replaced by one section per tag
(each operation with its parameters, body and responses) and one per component schema;
the schema itself is published as ``openapi.json`` beside the page.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
SNAPSHOT = ROOT / "tests" / "contract" / "openapi.snapshot.json"
MARKER = "<!-- openapi -->"
PAGE = "http-api.md"
METHODS = ("get", "post", "put", "patch", "delete")


def _cell(text: Any) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _anchor(name: str) -> str:
    return "schema-" + name.lower()


def type_of(schema: dict[str, Any]) -> str:
    """A short type for a table cell: ``integer``, ``list of Shape``, ``Cage2DResult or null``."""
    if "$ref" in schema:
        name = schema["$ref"].rsplit("/", 1)[-1]
        return f"[{name}](#{_anchor(name)})"
    for key in ("anyOf", "oneOf"):
        if key in schema:
            return " or ".join(type_of(s) for s in schema[key])
    if "allOf" in schema and len(schema["allOf"]) == 1:
        return type_of(schema["allOf"][0])
    if "enum" in schema:
        return "one of " + ", ".join(f"`{v}`" for v in schema["enum"])
    if "const" in schema:
        return f"`{schema['const']}`"
    kind = schema.get("type", "any")
    if kind == "array":
        if "prefixItems" in schema:
            return "(" + ", ".join(type_of(s) for s in schema["prefixItems"]) + ")"
        return "list of " + type_of(schema.get("items", {}))
    if kind == "object" and "additionalProperties" in schema and isinstance(schema["additionalProperties"], dict):
        return "map to " + type_of(schema["additionalProperties"])
    return str(kind)


def _body(op: dict[str, Any]) -> list[str]:
    content = op.get("requestBody", {}).get("content", {})
    return [f"- body (`{media}`): {type_of(spec.get('schema', {}))}" for media, spec in content.items()]


def _operation(path: str, method: str, op: dict[str, Any]) -> list[str]:
    out = [f"### `{method.upper()} {path}`", "", f"`{op.get('operationId', '')}`: {_cell(op.get('summary', ''))}", ""]
    if op.get("description"):
        out += [op["description"].strip(), ""]
    params = op.get("parameters", [])
    if params:
        out += ["| parameter | in | type | required | description |", "|---|---|---|---|---|"]
        out += [
            f"| `{p['name']}` | {p['in']} | {type_of(p.get('schema', {}))} | {'yes' if p.get('required') else 'no'} | "
            f"{_cell(p.get('description', ''))} |"
            for p in params
        ]
        out.append("")
    body = _body(op)
    if body:
        out += [*body, ""]
    out += ["| status | description | body |", "|---|---|---|"]
    for status, resp in op.get("responses", {}).items():
        media = ", ".join(f"`{m}` {type_of(s.get('schema', {}))}" for m, s in resp.get("content", {}).items())
        out.append(f"| {status} | {_cell(resp.get('description', ''))} | {media} |")
    out.append("")
    return out


def _schema(name: str, schema: dict[str, Any]) -> list[str]:
    out = [f"### {name} {{ #{_anchor(name)} }}", ""]
    if schema.get("description"):
        out += [_cell(schema["description"]), ""]
    props = schema.get("properties", {})
    if not props:
        return [*out, f"Type: {type_of(schema)}", ""]
    required = set(schema.get("required", ()))
    out += ["| field | type | required | description |", "|---|---|---|---|"]
    out += [
        f"| `{k}` | {type_of(v)} | {'yes' if k in required else 'no'} | {_cell(v.get('description', ''))} |"
        for k, v in props.items()
    ]
    out.append("")
    return out


def render(spec: dict[str, Any]) -> str:
    """The Markdown of every operation (grouped by tag) and every component schema."""
    tags = [t["name"] for t in spec.get("tags", [])]
    ops: dict[str, list[tuple[str, str, dict[str, Any]]]] = {}
    for path, item in spec["paths"].items():
        for method in METHODS:
            if method in item:
                tag = (item[method].get("tags") or ["other"])[0]
                ops.setdefault(tag, []).append((path, method, item[method]))
                if tag not in tags:
                    tags.append(tag)
    out = [
        f"Schema version `{spec['info']['version']}` (OpenAPI {spec['openapi']}); "
        "the file itself: [openapi.json](openapi.json).",
        "",
    ]
    described = {t["name"]: t.get("description", "") for t in spec.get("tags", [])}
    for tag in tags:
        if tag not in ops:
            continue
        out += [f"## {tag}", ""] + ([_cell(described[tag]), ""] if described.get(tag) else [])
        for path, method, op in ops[tag]:
            out += _operation(path, method, op)
    out += ["## Schemas", ""]
    for name, schema in spec.get("components", {}).get("schemas", {}).items():
        out += _schema(name, schema)
    return "\n".join(out)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    if page.file.src_uri != PAGE:
        return markdown
    return markdown.replace(MARKER, render(json.loads(SNAPSHOT.read_text(encoding="utf-8"))))


def on_files(files: Any, config: Any) -> Any:
    from mkdocs.structure.files import File

    files.append(File.generated(config, "openapi.json", abs_src_path=str(SNAPSHOT)))
    return files
