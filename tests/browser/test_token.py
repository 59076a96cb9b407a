"""With HAVLAB_API_TOKEN set, the dashboard asks for the token once (on the first 401), keeps it in sessionStorage
for the tab, and sends it as a bearer token; reads stay open."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from tests.browser.conftest import new_page, serve

TOKEN = "s3cret-lab-token"


@pytest.fixture(scope="module")
def token_server(tmp_path_factory: pytest.TempPathFactory) -> Any:
    with serve(tmp_path_factory.mktemp("token-server"), HAVLAB_API_TOKEN=TOKEN) as base:
        yield base


def test_token_asked_once_and_kept_for_the_session(browser: Any, token_server: str, tmp_path: Path) -> None:
    from playwright.sync_api import expect

    page = new_page(browser, token_server)
    try:
        page.goto("/#/materials")
        expect(page.locator("table")).to_contain_text("Paper isolator (Table 1)")  # reads need no token
        page.click("#new-material")
        page.fill("form.material-form input[name=name]", "Cork 3 mm")
        page.click("form.material-form button[type=submit]")
        dialog = page.locator("dialog.token-dialog")
        expect(dialog).to_be_visible()
        page.fill("#api-token-input", TOKEN)
        dialog.locator("button[type=submit]").click()
        expect(page.locator(".alert-success")).to_contain_text("Added “Cork 3 mm”")
        assert page.evaluate("sessionStorage.getItem('havlab.apiToken')") == TOKEN
        # a second change goes through without asking again
        page.click("#new-material")
        page.fill("form.material-form input[name=name]", "Cork 5 mm")
        page.click("form.material-form button[type=submit]")
        expect(page.locator(".alert-success")).to_contain_text("Added “Cork 5 mm”")
        assert page.locator("dialog.token-dialog").count() == 0
        # the first, token-less POST is the only failed request
        assert [p for p in page.problems if "status of 401" not in p] == []
        assert len(page.problems) == 1
    finally:
        page.context.close()
