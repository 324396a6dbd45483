"""``roadtrain demo --quick`` end to end: its report's contents, then the report in a real
headless Chromium (no console errors, the animation advances, PBS table and figures present);
the PBS certificate (``roadtrain pbs``, the same shared report) in the same browser.

The browser part skips cleanly when chromium or chromedriver is absent; CI installs Debian's
``chromium`` and ``chromium-driver`` (``.ci/run``). Screenshots are kept in
``$ROADTRAIN_ARTEFACTS`` (default ``out/artefacts`` under the repository).
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from roadtrain.cli.main import app

pytestmark = pytest.mark.slow  # the quick demo compiles and runs the driver, traffic and PBS

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1280,2000",
)


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("demo")
    result = CliRunner().invoke(app, ["demo", "--quick", "--out", str(out)])
    assert result.exit_code == 0, result.output
    return out / "report.html", result.output


def test_quick_demo_prints_a_summary_and_the_report_path(demo: tuple[Path, str]) -> None:
    report, output = demo
    assert report.is_file()
    assert f"report: {report.resolve()}" in output.replace("\n", "")
    assert '"pbs_standards": 4' in output
    assert '"drive_units": 4' in output  # the A-double: tractor, semitrailer, dolly, semitrailer


def test_quick_demo_report_is_self_contained_and_has_every_part(demo: tuple[Path, str]) -> None:
    page = demo[0].read_text(encoding="utf-8")
    for ident in (
        "drive-animation",
        "gg-diagram",
        "time-histories",
        "pbs-table",
        "pbs-lane-change-paths",
        "demo-summary",
    ):
        assert f'id="{ident}"' in page or f"id='{ident}'" in page, ident
    # no resource fetched from the network: no external script, stylesheet or image
    assert not re.search(r"<(script|link|img)[^>]+(src|href)=[\"']https?://", page)
    assert "Plotly" in page and len(page) > 3_000_000  # the library itself is inline
    for standard in ("Rearward amplification", "Yaw damping"):
        assert standard.lower() in page.lower()
    if importlib.util.find_spec("roadtrain.ocp") is not None:
        assert 'id="cornering-gg"' in page and 'id="cornering-summary"' in page


def _browser(profile: Path):  # type: ignore[no-untyped-def]
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    if not (Path(CHROMIUM).exists() and Path(CHROMEDRIVER).exists()):
        pytest.skip(
            "chromium / chromedriver not installed (apt-get install chromium chromium-driver)"
        )
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={profile}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


def _artefacts() -> Path:
    root = Path(
        os.environ.get("ROADTRAIN_ARTEFACTS", Path(__file__).parents[2] / "out" / "artefacts")
    )
    root.mkdir(parents=True, exist_ok=True)
    return root


SUBJECT_X = "var gd = document.getElementById('drive-animation'); " \
    "var t = gd.data.filter(function (d) { return d.name === 'subject units'; })[0]; " \
    "return t.x.slice(0, 10);"  # fmt: skip


def test_demo_report_in_headless_chromium(demo: tuple[Path, str], tmp_path: Path) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    browser = _browser(tmp_path / "profile")
    try:
        browser.get(demo[0].resolve().as_uri())
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            ready = browser.execute_script(
                "var gd = document.getElementById('drive-animation');"
                "return !!(gd && gd._fullLayout && gd.data);"
            )
            if ready:
                break
            time.sleep(0.2)
        assert ready, "the drive animation never rendered"
        before = browser.execute_script(SUBJECT_X)
        play = browser.find_elements(By.CSS_SELECTOR, "#drive-animation .updatemenu-button")
        assert play, "no play button"
        ActionChains(browser).move_to_element(play[0]).click().perform()
        time.sleep(2.0)
        after = browser.execute_script(SUBJECT_X)
        active = browser.execute_script(
            "return document.getElementById('drive-animation')._fullLayout.sliders[0].active;"
        )
        assert after != before, "the animation did not advance"
        assert active > 0, "the timeline did not move with the animation"
        # pause (the second button), then scrub: jump to the last frame as the slider does
        ActionChains(browser).move_to_element(play[1]).click().perform()
        time.sleep(0.3)
        browser.execute_script(
            "var gd = document.getElementById('drive-animation');"
            "var steps = gd.layout.sliders[0].steps;"
            "Plotly.animate(gd, [steps[steps.length - 1].label], "
            "{frame: {duration: 0, redraw: false}, mode: 'immediate'});"
        )
        time.sleep(0.5)
        assert browser.execute_script(SUBJECT_X) != after
        rows = browser.find_elements(By.CSS_SELECTOR, "table#pbs-table tbody tr")
        assert len(rows) == 4
        for ident in ("gg-diagram", "time-histories", "pbs-lane-change-paths"):
            svg = browser.find_elements(By.CSS_SELECTOR, f"#{ident} .main-svg")
            assert svg, f"figure {ident} not drawn"
        browser.save_screenshot(str(_artefacts() / "demo_report.png"))
        errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert not errors, errors
    finally:
        browser.quit()


@pytest.fixture(scope="module")
def pbs_page(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int]:
    from roadtrain import pbs
    from roadtrain.parameter_sets import load_combination
    from roadtrain.viz.pbs_report import write_report

    report = pbs.assess(load_combination("tractor_semitrailer_6x2"), "ntc")
    files = write_report(report, tmp_path_factory.mktemp("pbs"))
    return files["html"], len(report)


def test_pbs_report_in_headless_chromium(pbs_page: tuple[Path, int], tmp_path: Path) -> None:
    """The PBS certificate (shared report) renders every figure with no console error."""
    from selenium.webdriver.common.by import By

    page, n_standards = pbs_page
    browser = _browser(tmp_path / "profile")
    figures = (
        "vehicle-drawing",
        "pbs-lane-change-paths",
        "pbs-lane-change-ay",
        "pbs-swept-path",
        "pbs-yaw-damping",
    )
    try:
        browser.get(page.resolve().as_uri())
        deadline = time.monotonic() + 60
        drawn: list[str] = []
        while time.monotonic() < deadline:
            drawn = [
                f for f in figures if browser.find_elements(By.CSS_SELECTOR, f"#{f} .main-svg")
            ]
            if len(drawn) == len(figures):
                break
            time.sleep(0.2)
        assert drawn == list(figures), f"figures not drawn: {set(figures) - set(drawn)}"
        rows = browser.find_elements(By.CSS_SELECTOR, "table#pbs-table tbody tr")
        assert len(rows) == n_standards
        labels = browser.execute_script(
            "return document.getElementById('vehicle-drawing').layout.annotations"
            ".map(function (a) { return a.text; });"
        )
        assert "14.30 m" in labels  # the overall length of the tractor-semitrailer
        browser.save_screenshot(str(_artefacts() / "pbs_report.png"))
        errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert not errors, errors
    finally:
        browser.quit()
