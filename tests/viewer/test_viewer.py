"""The herd viewer in a real browser (Debian chromium, driven by Playwright), and its server.

Chromium renders WebGL with SwiftShader under --disable-gpu. A screenshot is kept in
test-artifacts/viewer.png (gitignored) for a person to look at.
"""

from __future__ import annotations

import io
import json
import shutil
import subprocess
import sys
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from equigait.anatomy.build import build_spec
from equigait.errors import InputError
from equigait.export import export_all
from equigait.export.manifest_entry import manifest_entry
from equigait.physics.model import build_model
from equigait.viewer import serve_viewer
from export.horse_fixture import scripted_motion

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",  # software WebGL without the deprecation warning
]
ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"
AGES = (120, 540, 1460)
HERD4_AGES = (150, 350, 900, 2500)  # one horse per quarter of log-age over 150-3000 d


@pytest.fixture(scope="module")
def herd(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("herd")
    entries = []
    for age in AGES:
        model = build_model(build_spec(age))
        motion = scripted_motion(model, f"horse_{age}d")
        meta = dict(
            motion.metadata, age_days=age, duty_factors={"LF": 0.62, "RF": 0.62, "LH": 0.64, "RH": 0.64}
        )
        meta["footfall_phases"] = {"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75}
        motion = type(motion)(motion.fps, motion.qpos, motion.root_speed_mps, motion.period_s, meta)
        files = export_all(model, motion, d / f"{age}", ["glb", "csv"])
        entries.append(manifest_entry(motion, files, d, mass_kg=float(model.body_subtreemass[1])))
    (d / "herd.json").write_text(json.dumps({"horses": entries}))
    return d


@pytest.fixture(scope="module")
def browser():
    if not Path(CHROMIUM).exists():
        pytest.skip("Debian chromium not installed (apt-get install chromium)")
    sync_playwright = pytest.importorskip("playwright.sync_api").sync_playwright
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        yield b
        b.close()


def _open(browser, url: str):
    page = browser.new_page(viewport={"width": 900, "height": 520})
    problems: list[str] = []
    page.on(
        "console", lambda m: problems.append(f"console.{m.type}: {m.text}") if m.type == "error" else None
    )
    page.on("pageerror", lambda e: problems.append(f"pageerror: {e}"))
    # Not `requestfailed`: Chromium now and then reports a .glb fetch as net::ERR_ABORTED although the
    # file arrived and loaded. A file that really fails makes the viewer log a console error.
    page.on("response", lambda r: problems.append(f"HTTP {r.status}: {r.url}") if r.status >= 400 else None)
    page.goto(url)
    page.wait_for_function(
        "() => window.equigaitViewer && (window.equigaitViewer.ready || window.equigaitViewer.error)",
        timeout=30_000,
    )
    return page, problems


def _canvas(page) -> np.ndarray:
    from PIL import Image

    # A clipped page screenshot: several times faster than an element screenshot of the canvas.
    box = page.locator("#stage").bounding_box()
    png = page.screenshot(clip=box)
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)


@pytest.fixture(scope="module")
def served(herd):
    url, server = serve_viewer(herd)
    yield url
    server.shutdown()
    server.server_close()


def test_herd_walks_in_the_browser(browser, served):
    page, problems = _open(browser, served)
    state = page.evaluate("() => ({...window.equigaitViewer})")
    assert state["error"] is None, state["error"]
    assert state["horseCount"] == len(AGES)
    assert state["drawnCount"] == len(AGES)  # every horse has meshes inside the camera's view
    first = _canvas(page)
    assert first.std(axis=(0, 1)).max() > 10  # not blank
    # Wait until the page's clock has moved on by 0.3 s of animation (software WebGL on a loaded
    # machine may draw only a few frames a second), then the picture must have changed. A screenshot
    # can show the compositor's previous canvas frame although the clock (DOM) has moved (seen once in
    # CI: two screenshots 0.3 s of clock apart, identical to 4e-6), so up to three clock moves are
    # allowed for the change to reach the screen; an animation that does not run fails all three.
    change = 0.0
    for _ in range(3):
        t0 = float(page.locator("#clock").inner_text().split()[0])
        page.wait_for_function(
            f"() => Math.abs(parseFloat(document.getElementById('clock').textContent) - {t0}) > 0.3",
            timeout=30_000,
        )
        change = float(np.abs(first - _canvas(page)).mean())
        if change > 0.2:
            break
    assert change > 0.2, change  # the animation runs
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "viewer.png"))
    print(f"screenshot: {ARTIFACTS / 'viewer.png'}")
    footfall = page.evaluate(
        "() => [...document.querySelectorAll('#footfalls canvas')].map((c) => { const d = c.getContext('2d')"
        ".getImageData(0, 0, c.width, c.height).data; let n = 0; for (let i = 3; i < d.length; i += 4) n += d[i] > 0; return n; })"
    )
    assert len(footfall) == len(AGES) and min(footfall) > 1000  # a footfall diagram per horse, drawn
    assert "horse_540d" in page.locator("#horse-list").inner_text()
    page.close()
    assert problems == []


def test_pause_scrub_and_select(browser, served):
    page, problems = _open(browser, served)
    page.click("#play")
    assert page.locator("#play").inner_text() == "play"
    page.wait_for_timeout(200)
    a = _canvas(page)
    page.wait_for_timeout(500)
    assert np.abs(a - _canvas(page)).mean() < 0.05  # paused: nothing moves
    # Scrub half a cycle away from where the pause landed (a fixed target could be where it paused),
    # then wait for the render loop to draw it: the clock text changes in the frame that draws it.
    here = float(page.locator("#scrub").input_value())
    clock = page.locator("#clock").inner_text()
    page.locator("#scrub").fill(f"{(here + 0.5) % 1.0:.3f}")
    page.wait_for_function(
        f"() => document.getElementById('clock').textContent !== {json.dumps(clock)}", timeout=30_000
    )
    page.wait_for_timeout(200)
    assert np.abs(a - _canvas(page)).mean() > 0.2  # scrubbing moves the horses
    page.locator("#horse-list button").nth(2).click()
    assert "1460" in page.locator("#info").inner_text()
    page.close()
    assert problems == []


def test_a_run_dir_without_manifest_is_viewable(browser, herd):
    url, server = serve_viewer(herd / "540")
    try:
        manifest = json.loads(urllib.request.urlopen(url + "herd/herd.json", timeout=10).read())
        assert [h["id"] for h in manifest["horses"]] == ["horse_540d"]
        assert manifest["horses"][0]["files"] == {"glb": "horse_540d.glb", "csv": "horse_540d.csv"}
        page, problems = _open(browser, url)
        assert page.evaluate("() => window.equigaitViewer.horseCount") == 1
        page.close()
        assert problems == []
    finally:
        server.shutdown()
        server.server_close()


def test_server_is_local_and_stays_in_its_folders(served, herd):
    assert served.startswith("http://127.0.0.1:")
    ok = urllib.request.urlopen(served + "vendor/three/build/three.module.js", timeout=10)
    assert ok.status == 200 and "javascript" in ok.headers["Content-Type"]
    for bad in ("herd/../../../../etc/passwd", "herd/%2e%2e/%2e%2e/etc/passwd", "herd/", "vendor/"):
        with pytest.raises(urllib.error.HTTPError) as err:
            urllib.request.urlopen(served + bad, timeout=10)
        assert err.value.code == 404


def test_bad_manifest_is_an_input_error(tmp_path):
    (tmp_path / "herd.json").write_text('{"horses": [{"id": "a", "files": {}}]}')
    with pytest.raises(InputError, match=r"herd.json.*horses\[0\].files.glb"):
        serve_viewer(tmp_path)
    (tmp_path / "herd.json").write_text("{not json")
    with pytest.raises(InputError, match="line 1"):
        serve_viewer(tmp_path)


def test_view_command_prints_the_url_and_serves(herd):
    exe = shutil.which("equigait")
    cmd = [exe] if exe else [sys.executable, "-m", "equigait.cli.main"]
    proc = subprocess.Popen([*cmd, "view", str(herd)], stdout=subprocess.PIPE, text=True)
    try:
        url = proc.stdout.readline().strip()
        assert url.startswith("http://127.0.0.1:")
        manifest = json.loads(urllib.request.urlopen(url + "herd/herd.json", timeout=10).read())
        assert len(manifest["horses"]) == len(AGES)
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def _herd_of(d: Path, ages: tuple[int, ...]) -> Path:
    entries = []
    for age in ages:
        model = build_model(build_spec(age))
        motion = scripted_motion(model, f"horse_{age}d")
        meta = dict(
            motion.metadata,
            age_days=age,
            duty_factors={"LF": 0.62, "RF": 0.62, "LH": 0.64, "RH": 0.64},
            footfall_phases={"LH": 0.0, "LF": 0.25, "RH": 0.5, "RF": 0.75},
            footfall_order=["LH", "LF", "RH", "RF"],
            conformation={"mass": 1.02, "height": 0.98},
        )
        motion = type(motion)(motion.fps, motion.qpos, motion.root_speed_mps, motion.period_s, meta)
        files = export_all(model, motion, d / f"{age}", ["glb"])
        entries.append(
            manifest_entry(
                motion,
                files,
                d,
                mass_kg=float(model.body_subtreemass[1]),
                footfall_order=meta["footfall_order"],
                conformation=meta["conformation"],
            )
        )
    (d / "herd.json").write_text(json.dumps({"horses": entries}))
    return d


@pytest.mark.parametrize("view", ["quarter", "side"])
def test_every_horse_of_a_four_horse_herd_is_visible(browser, tmp_path_factory, view):
    herd = _herd_of(tmp_path_factory.mktemp("herd4"), HERD4_AGES)
    url, server = serve_viewer(herd)
    try:
        page, problems = _open(browser, f"{url}?view={view}")
        state = page.evaluate("() => ({...window.equigaitViewer})")
        assert state["error"] is None, state["error"]
        assert state["horseCount"] == 4 and state["skinnedCount"] == 4  # one skinned mesh per horse
        page.evaluate("() => window.equigaitViewer.pause()")
        pixels = page.evaluate("() => window.equigaitViewer.visiblePixels()")
        print(view, "visible pixels per horse:", pixels)
        # Each horse is seen, not hidden behind another: a few hundred pixels at the least (the
        # smallest, a foal, covers ~2000 in this 580x520 view).
        assert len(pixels) == 4 and min(pixels) > 300, pixels
        # every horse is named by its own label, floating above it, at its own place in the herd
        labels = page.evaluate("() => window.equigaitViewer.labels()")
        ids = [e["id"] for e in json.loads((herd / "herd.json").read_text())["horses"]]
        assert [lab["text"] for lab in labels] == ids
        assert all(lab["position"][1] > lab["horseTop"] for lab in labels), labels
        assert len({(round(lab["position"][0], 3), round(lab["position"][2], 3)) for lab in labels}) == 4
        ARTIFACTS.mkdir(exist_ok=True)
        shot = ARTIFACTS / f"viewer_herd4_{view}.png"
        page.screenshot(path=str(shot))
        print(f"screenshot: {shot}")
        info = page.locator("#info").inner_text()
        assert "[object Object]" not in info
        assert "LH, LF, RH, RF" in info  # a list is a list, not "0 LH, 1 LF, ..."
        assert "mass" in info and "1.020" in info  # a nested value is shown, key by key
        page.close()
        assert problems == []
    finally:
        server.shutdown()
        server.server_close()
