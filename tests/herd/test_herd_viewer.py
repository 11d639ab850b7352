"""The herd made by `equigait herd` in the browser viewer (headless Debian chromium via Playwright)."""

from __future__ import annotations

from pathlib import Path

import pytest

from equigait.viewer import serve_viewer
from viewer.test_viewer import ARGS, CHROMIUM, _open


def test_the_herd_loads_in_the_viewer(herd_dir: Path, manifest: dict) -> None:
    if not Path(CHROMIUM).exists():
        pytest.skip("Debian chromium not installed (apt-get install chromium)")
    sync_playwright = pytest.importorskip("playwright.sync_api").sync_playwright
    url, server = serve_viewer(herd_dir)
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
            try:
                page, problems = _open(browser, url)
                state = page.evaluate("() => ({...window.equigaitViewer})")
                listed = page.locator("#horse-list").inner_text()
                page.close()
            finally:
                browser.close()
    finally:
        server.shutdown()
        server.server_close()
    assert state["error"] is None, state["error"]
    assert state["horseCount"] == 3
    assert all(h["id"] in listed for h in manifest["horses"])
    assert problems == []
