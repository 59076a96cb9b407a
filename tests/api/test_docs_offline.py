"""/docs (Swagger UI) comes from local files: no foreign host, no inline script, and it runs under the dashboard's
Content-Security-Policy (api/docs.py); /redoc sends to /docs. The browser side is tests/browser/test_docs_offline.py.
"""

from __future__ import annotations

from html.parser import HTMLParser
from typing import Any

import pytest
from fastapi.testclient import TestClient

from havlab.api.docs import SWAGGER_INIT_URL, DocsPageError, externalize_inline_script
from havlab.api.security import CSP

JS_TYPES = ("text/javascript", "application/javascript")


class _Tags(HTMLParser):
    """Collects every tag with its attributes and the text inside each <script>."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.script_texts: list[str] = []
        self._in_script = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))
        if tag == "script":
            self._in_script = True
            self.script_texts.append("")

    def handle_endtag(self, tag: str) -> None:
        if tag == "script":
            self._in_script = False

    def handle_data(self, data: str) -> None:
        if self._in_script:
            self.script_texts[-1] += data


def _parse(html: str) -> _Tags:
    tags = _Tags()
    tags.feed(html)
    return tags


def _assets(tags: _Tags) -> list[tuple[str, str]]:
    """(kind, url) of every <script src> and <link href> of the page."""
    out: list[tuple[str, str]] = []
    for tag, attrs in tags.tags:
        if tag == "script" and attrs.get("src"):
            out.append(("script", str(attrs["src"])))
        elif tag == "link" and attrs.get("href"):
            kind = "stylesheet" if attrs.get("rel") == "stylesheet" else "icon"
            out.append((kind, str(attrs["href"])))
    return out


def _check_page(client: TestClient, path: str) -> list[tuple[str, str]]:
    r = client.get(path)
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert "http://" not in r.text and "https://" not in r.text, f"{path} names a foreign host"
    # the same CSP as the dashboard: no inline script may run there
    assert r.headers["content-security-policy"] == CSP
    tags = _parse(r.text)
    assert all(not text.strip() for text in tags.script_texts), f"{path} has an inline <script>"
    assets = _assets(tags)
    for kind, url in assets:
        assert url.startswith("/"), f"{path}: {kind} {url} is not served by us"
        a = client.get(url)
        assert a.status_code == 200, f"{path}: {url} answers {a.status_code}"
        ctype = a.headers["content-type"]
        if kind == "script":
            assert ctype.startswith(JS_TYPES), f"{url}: {ctype}"
        elif kind == "stylesheet":
            assert ctype.startswith("text/css"), f"{url}: {ctype}"
        else:
            assert ctype.startswith("image/"), f"{url}: {ctype}"
        assert len(a.content) > 0
    return assets


def test_swagger_ui_page_is_local(client: TestClient) -> None:
    assets = _check_page(client, "/docs")
    scripts = [url for kind, url in assets if kind == "script"]
    assert len(scripts) == 2 and scripts[-1] == SWAGGER_INIT_URL  # the bundle, then our init script
    assert [kind for kind, _ in assets].count("stylesheet") == 1
    assert b"SwaggerUIBundle" in client.get(scripts[0]).content
    init = client.get(SWAGGER_INIT_URL).text
    assert "SwaggerUIBundle(" in init and "url: '/openapi.json'" in init and '"dom_id": "#swagger-ui"' in init


def test_redoc_sends_to_docs(client: TestClient) -> None:
    r = client.get("/redoc", follow_redirects=False)
    assert r.status_code == 307 and r.headers["location"] == "/docs"


def test_docs_assets_serve_no_other_files(client: TestClient) -> None:
    assert client.get("/docs-assets/missing.js").status_code == 404
    assert client.get("/docs-assets/../core.py").status_code == 404
    assert client.get("/docs-assets/%2e%2e/core.py").status_code == 404


def _refs(node: Any) -> list[str]:
    if isinstance(node, dict):
        found = [node["$ref"]] if isinstance(node.get("$ref"), str) else []
        return found + [r for v in node.values() for r in _refs(v)]
    if isinstance(node, list):
        return [r for v in node for r in _refs(v)]
    return []


def test_openapi_json_is_valid(client: TestClient) -> None:
    from schemathesis.specs.openapi.definitions import OPENAPI_30_VALIDATOR, OPENAPI_31_VALIDATOR

    r = client.get("/openapi.json")
    assert r.status_code == 200 and r.headers["content-type"].startswith("application/json")
    schema = r.json()
    version = schema["openapi"]
    assert version.startswith("3.")
    # the official OpenAPI meta-schema (as shipped by schemathesis, a test dependency)
    validator = OPENAPI_31_VALIDATOR if version.startswith("3.1") else OPENAPI_30_VALIDATOR
    errors = [f"{e.instance_path}: {e.message}" for e in validator.iter_errors(schema)]
    assert errors == []
    assert schema["info"]["title"] == "HAVlab"
    assert "/api/materials" in schema["paths"] and "/docs" not in schema["paths"]
    # every local $ref points at an existing component
    for ref in set(_refs(schema)):
        assert ref.startswith("#/"), ref
        node: Any = schema
        for part in ref[2:].split("/"):
            assert isinstance(node, dict) and part in node, f"dangling $ref {ref}"
            node = node[part]


def test_externalize_inline_script() -> None:
    page, body = externalize_inline_script('<p><script src="/a.js"></script><script>\n go(1)\n</script></p>', "/i.js")
    assert page == '<p><script src="/a.js"></script><script src="/i.js"></script></p>'
    assert body == "go(1)\n"
    for html, count in (("<p>no script</p>", 0), ("<script>a()</script><script>b()</script>", 2)):
        with pytest.raises(DocsPageError, match=f"found {count}"):
            externalize_inline_script(html, "/i.js")
