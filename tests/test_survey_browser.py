"""map.html in a real browser: headless Chromium loads it without a JavaScript error.

Run by ``make browser-test`` (marked ``browser``, so the plain test run leaves
it out). The page is served from 127.0.0.1. It inlines Leaflet, so it needs
no network but for the OpenStreetMap background tiles; with the network
closed those tile requests fail, and those failures, of that host only, are
the one kind of console error allowed. The segments must be drawn (one SVG
path each) and a click on one must open its popup.
"""

from __future__ import annotations

import functools
import http.server
import shutil
import threading
from pathlib import Path

import pytest

pytestmark = pytest.mark.browser

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
CHROMEDRIVER = shutil.which("chromedriver")
TILE_HOST = "tile.openstreetmap.org"


def _skip_reason() -> str | None:
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (pip install 'roadfrf[browser]')"
    if CHROMIUM is None:
        return "no chromium on PATH (apt-get install chromium)"
    if CHROMEDRIVER is None:
        return "no chromedriver on PATH (apt-get install chromium-driver)"
    return None


@pytest.fixture(scope="module")
def survey_map(tmp_path_factory) -> tuple[Path, int]:
    """A small simulated survey's map.html and its number of segments."""
    pytest.importorskip("folium")
    from roadfrf.survey import run_survey, write_survey_files
    from roadfrf.survey.outputs import survey_inputs
    from roadfrf.survey.synthetic import simulate_survey

    folder = tmp_path_factory.mktemp("map")
    files = simulate_survey(2, length_m=400.0, fs_hz=100.0, stop_every=0, seed=11).write(folder)
    result = run_survey(files["drives"], frf_map=files["frf_map"], segment_m=50.0)
    write_survey_files(result, folder / "out", inputs=survey_inputs(result))
    return folder / "out" / "map.html", result.segments["iri"].size


@pytest.fixture(scope="module")
def browser():
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    profile = Path(__import__("tempfile").mkdtemp(prefix="roadfrf-chromium-"))
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1200,900",
        f"--user-data-dir={profile}",
    ):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(60)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):  # noqa: D401 - http.server API
        pass


@pytest.fixture(scope="module")
def served(survey_map):
    """The map's folder served on 127.0.0.1 (an ephemeral port)."""
    page, _ = survey_map
    handler = functools.partial(_QuietHandler, directory=str(page.parent))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/{page.name}"
    finally:
        server.shutdown()
        server.server_close()


def test_map_loads_without_errors_and_draws_every_segment(browser, served, survey_map):
    from selenium.webdriver.support.ui import WebDriverWait

    _, n_segments = survey_map
    browser.get(served)
    WebDriverWait(browser, 30).until(
        lambda d: d.execute_script("return document.readyState") == "complete"
    )
    assert browser.execute_script("return typeof L") == "object"  # Leaflet, inlined
    paths = "return document.querySelectorAll('path.leaflet-interactive').length"
    WebDriverWait(browser, 30).until(lambda d: d.execute_script(paths) == n_segments)

    # a click on the middle of the first segment opens its popup
    opened = browser.execute_script(
        """
        const path = document.querySelectorAll('path.leaflet-interactive')[0];
        const length = path.getTotalLength();
        const point = path.getPointAtLength(length / 2);
        const box = path.ownerSVGElement.getBoundingClientRect();
        const matrix = path.getScreenCTM();
        const x = matrix.a * point.x + matrix.e, y = matrix.d * point.y + matrix.f;
        for (const type of ['mousedown', 'mouseup', 'click']) {
            path.dispatchEvent(new MouseEvent(type, {bubbles: true, clientX: x, clientY: y}));
        }
        const popup = document.querySelector('.leaflet-popup-content');
        return popup ? popup.textContent : null;
        """
    )
    assert opened is not None and "Segment 0" in opened and "passes" in opened, opened

    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    offline_tiles = [e for e in errors if TILE_HOST in e["message"]]
    other = [e for e in errors if e not in offline_tiles]
    assert other == [], other
