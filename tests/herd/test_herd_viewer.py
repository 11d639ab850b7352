"""The herd made by `equigait herd` in the browser viewer (headless Debian chromium via Playwright)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from equigait.cli.main import main
from equigait.herd import DEFAULT_VARIATION, sample_herd
from equigait.viewer import serve_viewer
from viewer.test_viewer import ARGS, ARTIFACTS, CHROMIUM, _open

from .conftest import TINY


def _browser_state(herd_dir: Path, view: str | None = None, screenshot: Path | None = None):
    if not Path(CHROMIUM).exists():
        pytest.skip("Debian chromium not installed (apt-get install chromium)")
    sync_playwright = pytest.importorskip("playwright.sync_api").sync_playwright
    url, server = serve_viewer(herd_dir)
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
            try:
                page, problems = _open(browser, url + (f"?view={view}" if view else ""))
                state = page.evaluate("() => ({...window.equigaitViewer})")
                listed = page.locator("#horse-list").inner_text()
                pixels = None
                if screenshot is not None:
                    page.evaluate("() => window.equigaitViewer.pause()")
                    pixels = page.evaluate("() => window.equigaitViewer.visiblePixels()")
                    screenshot.parent.mkdir(exist_ok=True)
                    page.screenshot(path=str(screenshot))
                page.close()
            finally:
                browser.close()
    finally:
        server.shutdown()
        server.server_close()
    return state, listed, problems, pixels


def test_the_herd_loads_in_the_viewer(herd_dir: Path, manifest: dict) -> None:
    state, listed, problems, _ = _browser_state(herd_dir)
    assert state["error"] is None, state["error"]
    assert state["horseCount"] == 3
    assert state["skinnedCount"] == 3  # every horse drawn by its skinned mesh
    assert all(h["id"] in listed for h in manifest["horses"])
    assert problems == []


def _quarters(ages, lo: float, hi: float) -> list[int]:
    return sorted(int(4 * (math.log(a) - math.log(lo)) / (math.log(hi) - math.log(lo))) for a in ages)


def test_herd_ages_are_stratified_in_log_age() -> None:
    for seed in range(20):
        horses = sample_herd(4, (150.0, 3000.0), DEFAULT_VARIATION, seed)
        assert _quarters([h.age_days for h in horses], 150.0, 3000.0) == [0, 1, 2, 3], seed
        eight = sample_herd(8, (150.0, 3000.0), DEFAULT_VARIATION, seed)
        assert eight[:4] == horses  # adding horses keeps the first ones
        eighths = sorted(int(8 * (math.log(h.age_days / 150.0)) / math.log(20.0)) for h in eight)
        assert eighths == list(range(8))
    ages = [h.age_days for h in sample_herd(4, (150.0, 3000.0), DEFAULT_VARIATION, 7)]
    assert ages != [h.age_days for h in sample_herd(4, (150.0, 3000.0), DEFAULT_VARIATION, 8)]


def test_a_four_horse_herd_spreads_its_ages_and_every_horse_is_visible(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    import json

    out = tmp_path / "herd4"
    args = ["herd", "--count", "4", "--ages", "150:3000", "--seed", "7", *TINY, "--out", str(out)]
    assert main([*args, "--formats", "glb,usd"]) == 0
    manifest = json.loads((out / "herd.json").read_text())
    # a horse whose trunk faces more than 2 deg off its travel is named on stderr, and only such one
    crabbing = {h["id"] for h in manifest["horses"] if abs(h["trunk_heading_error_deg"]) > 2.0}
    warned = {
        line.split(": ")[1] for line in capsys.readouterr().err.splitlines() if line.startswith("warning: ")
    }
    assert warned == crabbing, (warned, [h["trunk_heading_error_deg"] for h in manifest["horses"]])
    ages = [h["age_days"] for h in manifest["horses"]]
    print("ages (d):", ages)
    assert _quarters(ages, 150.0, 3000.0) == [0, 1, 2, 3]  # one in each quarter of log-age
    assert all((out / h["files"]["usd"]).is_file() for h in manifest["horses"])
    _check_herd_stage(out / "herd.usda", manifest["horses"])

    shot = ARTIFACTS / "herd4_viewer.png"
    state, listed, problems, pixels = _browser_state(out, screenshot=shot)
    print("visible pixels per horse:", pixels, "screenshot:", shot)
    assert state["error"] is None, state["error"]
    assert state["horseCount"] == 4 and state["skinnedCount"] == 4
    assert pixels is not None and len(pixels) == 4 and min(pixels) > 300, pixels
    assert np.argmin(pixels) == int(np.argmin(ages))  # the smallest on screen is the youngest
    assert problems == []


def _check_herd_stage(path: Path, horses: list[dict]) -> None:
    """`herd --formats usd` wrote herd.usda: every horse referenced, composed as a SkelRoot, none overlapping."""
    Usd = pytest.importorskip("pxr.Usd")
    UsdGeom = pytest.importorskip("pxr.UsdGeom")
    UsdSkel = pytest.importorskip("pxr.UsdSkel")
    stage = Usd.Stage.Open(str(path))
    herd = stage.GetDefaultPrim()
    assert herd.GetPath().pathString == "/herd"
    prims = list(herd.GetChildren())
    assert len(prims) == len(horses)
    places = []
    for prim, horse in zip(prims, horses, strict=True):
        [ref] = prim.GetMetadata("references").GetAddedOrExplicitItems()
        assert (path.parent / ref.assetPath).resolve() == (path.parent / horse["files"]["usd"]).resolve()
        assert prim.IsA(UsdSkel.Root)  # the reference composed: the horse's own SkelRoot
        places.append(np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(0).ExtractTranslation()))
    gaps = [np.linalg.norm(a - b) for i, a in enumerate(places) for b in places[i + 1 :]]
    longest = max(h["dimensions"]["body_length_m"] for h in horses)
    assert min(gaps) > longest  # side by side, not inside one another


def test_crab_warnings_name_only_horses_past_the_limit() -> None:
    from equigait.cli.herd_cmd import crab_warnings

    horses = [
        {"id": "a", "trunk_heading_error_deg": 4.33},
        {"id": "b", "trunk_heading_error_deg": -2.5},
        {"id": "c", "trunk_heading_error_deg": 1.99},
        {"id": "d"},  # an export without the figure (older herd)
    ]
    lines = crab_warnings(horses)
    assert [line.split(": ")[1] for line in lines] == ["a", "b"]
    assert "+4.3 deg" in lines[0] and "-2.5 deg" in lines[1]
