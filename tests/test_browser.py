"""report.html and the live page in headless Chromium: they render, move and re-plot.

Driven by Playwright's Python package pointed at the system's Chromium (Debian's
``chromium``; ``DELTAROBOT_CHROMIUM`` names another), never a browser Playwright
downloads. Rendering is checked on screenshots' pixels, not only in the DOM. Set
``DELTAROBOT_SCREENSHOTS=DIR`` to keep the screenshots.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import statistics
from io import BytesIO
from pathlib import Path

import numpy as np
import pytest

import deltarobot as dr

sync_api = pytest.importorskip(
    "playwright.sync_api", reason="browser tests need Playwright's Python package (test extra)"
)
pytest.importorskip("plotly", reason="the pages need Plotly (the web extra)")
pytest.importorskip("fastapi", reason="the live page needs FastAPI (the web extra)")
from PIL import Image  # noqa: E402

from deltarobot.web import server  # noqa: E402
from deltarobot.web.app import create_app  # noqa: E402
from deltarobot.web.reports import write_run_report  # noqa: E402

#: software WebGL (SwiftShader) for the 3-D view on machines without a GPU
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"]
ARM = (0x1F, 0x3B, 0x73)  # upper arms in viewer.js
PLATFORM = (0xD5, 0x5E, 0x00)
SERIES = [(0x00, 0x72, 0xB2), (0xD5, 0x5E, 0x00), (0x00, 0x9E, 0x73)]  # payload.COLOURS


def _chromium() -> str | None:
    named = os.environ.get("DELTAROBOT_CHROMIUM")
    if named:
        return named
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        if path := shutil.which(name):
            return path
    return None


@pytest.fixture(scope="module")
def browser():
    exe = _chromium()
    if exe is None:
        pytest.skip(
            "no Chromium on this machine (Debian: apt-get install chromium, which `make test` "
            "does as root; or set DELTAROBOT_CHROMIUM to a Chromium executable)"
        )
    with sync_api.sync_playwright() as pw:
        try:
            b = pw.chromium.launch(executable_path=exe, args=ARGS)
        except sync_api.Error as exc:
            pytest.skip(f"Chromium at {exe} does not start headless: {str(exc)[:200]}")
        yield b
        b.close()


@pytest.fixture(scope="module")
def shots(tmp_path_factory):
    named = os.environ.get("DELTAROBOT_SCREENSHOTS")
    folder = Path(named) if named else tmp_path_factory.mktemp("screenshots")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


class Page:
    """A browser tab with its console errors and the requests it made."""

    def __init__(self, browser, block_network: bool):
        self.context = browser.new_context(viewport={"width": 1440, "height": 1000})
        self.requests: list[str] = []
        self.errors: list[str] = []
        if block_network:
            self.context.route("**/*", self._block)
        self.page = self.context.new_page()
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))

    def _block(self, route):
        url = route.request.url
        if url.startswith(("file:", "data:", "blob:")):
            route.continue_()
        else:
            self.requests.append(url)
            route.abort()

    def pixels(self, selector: str, shots: Path, name: str) -> np.ndarray:
        """A screenshot of ``selector`` as (H, W, 3) uint8, saved as ``name``.png."""
        png = self.page.locator(selector).screenshot()
        (shots / f"{name}.png").write_bytes(png)
        return np.asarray(Image.open(BytesIO(png)).convert("RGB"))


def _near(img: np.ndarray, colour: tuple[int, int, int], tol: int = 40) -> int:
    """How many pixels are within ``tol`` of ``colour`` in every channel."""
    return int((np.abs(img.astype(int) - colour) <= tol).all(axis=-1).sum())


def _traces(img: np.ndarray) -> int:
    """Pixels of the three series' colours (they overlap where the joints agree)."""
    return sum(_near(img, c, 50) for c in SERIES)


def _changed(a: np.ndarray, b: np.ndarray) -> int:
    return int((np.abs(a.astype(int) - b.astype(int)).sum(axis=-1) > 60).sum())


@pytest.fixture(scope="module")
def report(browser, tmp_path_factory):
    sc = dataclasses.replace(dr.load_scenario("thesis-circle"), duration=4.0)
    path = write_run_report(dr.simulate(sc), sc, tmp_path_factory.mktemp("report"))
    tab = Page(browser, block_network=True)
    tab.page.goto(path.as_uri())
    tab.page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    yield tab
    tab.context.close()


def _drag_slider(tab: Page, fraction: float) -> None:
    box = tab.page.locator("#dr-time").bounding_box()
    y = box["y"] + box["height"] / 2
    frame = tab.page.evaluate("document.getElementById('dr-root').dataset.frame")
    tab.page.mouse.move(box["x"] + 6, y)
    tab.page.mouse.down()
    tab.page.mouse.move(box["x"] + fraction * box["width"], y, steps=10)
    tab.page.mouse.up()
    tab.page.wait_for_function(f"document.getElementById('dr-root').dataset.frame !== '{frame}'")
    tab.page.wait_for_timeout(300)  # WebGL redraw


def test_the_report_renders_offline_without_console_errors(report, shots):
    assert report.requests == []  # nothing fetched: Plotly and the data are inline
    view = report.pixels("#dr-3d", shots, "report-3d")
    assert _near(view, ARM) > 300, "the upper arms are not drawn in the 3-D view"
    assert _near(view, PLATFORM) > 50, "the platform is not drawn in the 3-D view"
    for scope in ("joint_errors", "xyz_errors", "torques", "sliding"):
        img = report.pixels(f"#dr-scope-{scope}", shots, f"report-{scope}")
        assert _traces(img) > 400, f"no trace drawn in the {scope} scope"
    report.page.screenshot(path=str(shots / "report-page.png"), full_page=True)
    assert report.errors == []


def test_dragging_the_time_slider_moves_the_robot_and_the_cursor(report, shots):
    report.page.evaluate("window.drViewer.setFrame(0, true)")
    report.page.wait_for_timeout(300)
    before = report.pixels("#dr-3d", shots, "report-3d-t0")
    arms0 = report.page.evaluate("Array.from(document.getElementById('dr-3d').data[3].x)")
    _drag_slider(report, 0.6)
    after = report.pixels("#dr-3d", shots, "report-3d-dragged")
    assert _changed(before, after) > 500, "the robot did not move on the screenshot"
    arms1 = report.page.evaluate("Array.from(document.getElementById('dr-3d').data[3].x)")
    assert arms1 != arms0
    state = report.page.evaluate(
        "[window.drViewer.fr.t[window.drViewer.frame],"
        " document.getElementById('dr-scope-torques').layout.shapes[0].x0]"
    )
    assert state[0] == pytest.approx(state[1]) and 1.5 < state[0] < 3.5  # cursor at slider time
    assert report.errors == []


def test_zooming_one_scope_zooms_them_all(report):
    box = report.page.locator("#dr-scope-joint_errors .nsewdrag").first.bounding_box()
    y = box["y"] + box["height"] / 2
    report.page.mouse.move(box["x"] + 0.3 * box["width"], y)
    report.page.mouse.down()
    report.page.mouse.move(box["x"] + 0.5 * box["width"], y, steps=6)
    report.page.mouse.up()
    report.page.wait_for_timeout(300)
    ranges = report.page.evaluate(
        "['joint_errors', 'torques', 'sliding'].map("
        "id => document.getElementById('dr-scope-' + id).layout.xaxis.range)"
    )
    lo, hi = ranges[0]
    assert 0.8 < lo < hi < 2.4  # about 30 % to 50 % of 4 s
    for r in ranges[1:]:
        assert r == pytest.approx(ranges[0])
    report.page.dblclick("#dr-scope-joint_errors .nsewdrag")  # autorange, linked too
    report.page.wait_for_timeout(300)
    assert report.page.evaluate(
        "document.getElementById('dr-scope-torques').layout.xaxis.range[1]"
    ) == pytest.approx(4.0, abs=0.05)
    assert report.errors == []


@pytest.fixture(scope="module")
def live(browser, tmp_path_factory):
    dr.simulate(dr.load_scenario("thesis-circle"))  # compiled before the page asks
    running = server.start(create_app("thesis-circle", tmp_path_factory.mktemp("saved")))
    tab = Page(browser, block_network=False)
    try:
        tab.page.goto(running.url + "/")
        tab.page.wait_for_selector("body[data-ready='1']", timeout=30_000)
        yield tab
    finally:
        tab.context.close()
        running.stop()


COUNT = "(window.drLive.simulations + window.drLive.errors)"


def _count(tab: Page) -> int:
    """Requests the page has answered so far, drawn or refused."""
    return int(tab.page.evaluate(COUNT))


def _settle(tab: Page, answered: int) -> None:
    """Wait until ``answered`` requests are answered and none is in flight."""
    tab.page.wait_for_function(f"{COUNT} >= {answered} && !window.drLive.busy")


def _enter(tab: Page, selector: str, text: str) -> None:
    """Type ``text`` into a field and press Enter; wait for the page's answer (a field
    that held ``text`` already fires no change, so Simulate is pressed instead)."""
    n = _count(tab)
    same = tab.page.locator(selector).input_value() == text
    tab.page.fill(selector, text)
    tab.page.press(selector, "Enter")
    if same:
        tab.page.click("#dr-simulate")
    _settle(tab, n + 1)


def _metrics(tab: Page) -> str:
    return tab.page.inner_text(".dr-tables .dr-table tbody")


def test_the_live_page_renders_and_a_gain_change_replots(live, shots):
    view = live.pixels("#dr-3d", shots, "live-3d")
    assert _near(view, ARM) > 300
    before = live.pixels("#dr-scope-joint_errors", shots, "live-joint-errors-k320")
    assert _traces(before) > 400
    metrics = _metrics(live)
    _enter(live, "#dr-gain-k", "40")
    after = live.pixels("#dr-scope-joint_errors", shots, "live-joint-errors-k40")
    assert _metrics(live) != metrics
    assert _changed(before, after) > 200, "the scope looks the same after the gain change"
    live.page.screenshot(path=str(shots / "live-page.png"), full_page=True)
    assert live.errors == []


def test_the_live_round_trip_is_measured_and_printed(live, capsys):
    _enter(live, "#dr-gain-k", "320")
    live.page.focus("#dr-gains input[type=range][data-key=eta]")
    times = []
    for _ in range(5):
        n = _count(live)
        live.page.keyboard.press("ArrowRight")
        _settle(live, n + 1)
        times.append(live.page.evaluate("window.drLive.last.ms"))
    last = live.page.evaluate("window.drLive.last")
    with capsys.disabled():
        print(
            f"\n  live page, gain change to new plot (10 s simulated): median "
            f"{statistics.median(times):.0f} ms, max {max(times):.0f} ms over {len(times)} "
            f"changes; last: simulation {last['sim_ms']:.0f} ms, server "
            f"{last['server_ms']:.0f} ms, request {last['fetch_ms']:.0f} ms, drawing "
            f"{last['draw_ms']:.0f} ms"
        )
    assert len(times) == 5 and all(t > 0 for t in times)  # a measurement, not a timing test
    assert live.errors == []


def test_a_bad_value_shows_the_schemas_error_in_the_page(live, shots):
    _enter(live, "#dr-gain-k", "-5")
    text = live.page.inner_text("#dr-error")
    assert "controller.gains for 'anftsmc'" in text and "k must be a finite number > 0" in text
    box = live.pixels("#dr-error", shots, "live-error")
    assert box.shape[0] > 10 and _near(box, (0xFD, 0xE8, 0xE8), 10) > 1000  # shown, in red
    assert live.page.get_attribute("#dr-gain-k", "class") == "dr-invalid"
    assert all("status of 400" in e for e in live.errors)  # only the refused request
    live.errors.clear()
    _enter(live, "#dr-gain-k", "320")
    assert live.page.inner_text("#dr-error") == ""


def test_another_controller_brings_its_own_gains(live):
    n = _count(live)
    live.page.select_option("#dr-controller", "csmc")
    _settle(live, n + 1)
    assert live.page.locator("#dr-gain-lam").input_value() == "170"
    assert "csmc" in _metrics(live)
    assert live.errors == []


def test_the_buttons_download_the_toml_and_save_the_run_folder(live):
    _enter(live, "#dr-duration", "2.5")
    with live.page.expect_download() as download:
        live.page.click("#dr-toml")
    text = Path(download.value.path()).read_text()
    assert download.value.suggested_filename.endswith(".toml")
    assert "duration = 2.5" in text and "[controller.gains]" in text
    live.page.fill("#dr-folder", "from-the-page")
    live.page.click("#dr-save")
    live.page.wait_for_function(
        "document.getElementById('dr-saved').textContent.startsWith('saved:')", timeout=60_000
    )
    folder = Path(live.page.inner_text("#dr-saved").split()[1].rstrip("/"))
    assert folder.name == "from-the-page" and (folder / "report.html").is_file()
    assert live.errors == []
