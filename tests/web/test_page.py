"""The page in a real headless Chromium (Debian's /usr/bin/chromium driven by Playwright): load a
built-in scene, drag the goal, plan, wait for the result, check the drawing, download the result
JSON and validate it with `parkmind validate`; then drag the goal into an obstacle and see the
error instead of a plan. Screenshots of each state go to the pytest tmp dir (or
$PARKMIND_SCREENSHOT_DIR).

Without Chromium or Playwright the test is skipped, except where PARKMIND_REQUIRE_BROWSER=1 (CI)
makes that a failure."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from parkmind.cli.main import app

CHROMIUM = os.environ.get("PARKMIND_CHROMIUM", "/usr/bin/chromium")
# Flags known to work on this kind of machine (closed network, root, no GPU).
CHROMIUM_FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]
REQUIRED = bool(os.environ.get("PARKMIND_REQUIRE_BROWSER"))
runner = CliRunner()


def _missing(reason: str):
    if REQUIRED:
        pytest.fail(f"{reason} (PARKMIND_REQUIRE_BROWSER is set, so the browser test must run)")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("playwright is not installed: pip install -e '.[test]'")
    if not Path(CHROMIUM).is_file():
        _missing(f"no Chromium at {CHROMIUM}: apt-get install chromium (or set PARKMIND_CHROMIUM)")
    with sync_playwright() as p:
        # Playwright starts it headless with a fresh, empty profile directory
        chromium = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=CHROMIUM_FLAGS)
        yield chromium
        chromium.close()


@pytest.fixture()
def shots(tmp_path):
    folder = Path(os.environ.get("PARKMIND_SCREENSHOT_DIR") or tmp_path / "screenshots")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _centre(box) -> tuple[float, float]:
    return box["x"] + box["width"] / 2, box["y"] + box["height"] / 2


def _drag(page, start, end, steps: int = 12) -> None:
    page.mouse.move(*start)
    page.mouse.down()
    page.mouse.move(*end, steps=steps)
    page.mouse.up()


def test_plan_a_moved_goal_in_the_browser_and_refuse_a_goal_in_an_obstacle(web, browser, shots, tmp_path):
    page = browser.new_page(viewport={"width": 1400, "height": 860}, accept_downloads=True)
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    # the browser logs every 4xx answer (an invalid edit is one); anything else in red is a bug
    page.on("console", lambda msg: errors.append(msg.text)
            if msg.type == "error" and "responded with a status of 422" not in msg.text else None)
    page.goto(web.url)
    page.wait_for_selector("body[data-ready=true]", timeout=30_000)

    # 1. a built-in scene
    page.select_option("[data-testid=builtin-select]", "bay-reverse-01")
    page.wait_for_selector("[data-testid=validation].ok", timeout=30_000)
    assert page.input_value("[data-testid=goal-y]") == "-3.800"
    page.screenshot(path=str(shots / "01-scene.png"))

    # 2. drag the goal 0.4 m further out of the bay (its body; the scale comes from the drawing)
    goal_body = page.locator("g.car.goal polygon.body")
    box = goal_body.bounding_box()
    px_per_m = box["height"] / 4.5  # the sedan is 4.50 m long and the goal points up the screen
    start = _centre(box)
    _drag(page, start, (start[0], start[1] - 0.4 * px_per_m))
    page.wait_for_selector("[data-testid=validation].ok", timeout=30_000)
    moved_y = float(page.input_value("[data-testid=goal-y]"))
    assert -3.55 < moved_y < -3.25, moved_y
    assert page.is_enabled("[data-testid=plan-button]")
    page.screenshot(path=str(shots / "02-goal-moved.png"))

    # 3. plan with the defaults (se-llm-ocp, geometric decider, closed loop) and watch the progress
    assert page.input_value("[data-testid=planner-select]") == "se-llm-ocp"
    page.click("[data-testid=plan-button]")
    page.wait_for_selector("[data-testid=progress] li.attempt", timeout=60_000)
    page.wait_for_selector("[data-testid=result-status]", timeout=300_000)
    page.screenshot(path=str(shots / "03-planned.png"))
    status = page.inner_text("[data-testid=result-status]")
    assert "validated" in status, status + "\n" + page.inner_text("[data-testid=progress]")
    progress = page.inner_text("[data-testid=progress]")
    assert "attempt 1 of 3" in progress and "proposal:" in progress and "segment 1/" in progress
    assert "closed loop: reached" in progress

    # the trajectory is drawn: both gears, sampled footprints, anchors, the closed loop and the car
    assert page.locator("[data-testid=trajectory] polyline[data-dir=forward]").count() >= 1
    assert page.locator("[data-testid=trajectory] polyline[data-dir=reverse]").count() >= 1
    assert page.locator("[data-testid=footprints] polygon").count() >= 10
    assert page.locator("[data-testid=executed-path]").count() == 1
    anchors = page.locator("polygon[data-kind=anchor]")
    assert anchors.count() >= 2
    page.fill("[data-testid=time-slider]", "10")
    page.dispatch_event("[data-testid=time-slider]", "input")
    assert page.locator("[data-testid=moving-car]").count() == 1 and page.locator("[data-testid=moving-sim]").count() == 1
    label = page.inner_text("#time-label")
    assert label.startswith("t = 10.0 /"), label
    anchors.first.hover(force=True)
    page.wait_for_selector("#tooltip:not([hidden])", timeout=5_000)
    tooltip = page.inner_text("#tooltip")
    page.screenshot(path=str(shots / "04-result.png"))
    page.click("#play-button")
    page.wait_for_function("() => !document.querySelector('#time-label').textContent.startsWith('t = 10.0')", timeout=10_000)
    page.click("#play-button")

    # 4. the downloaded result is the server's result JSON and validates with the CLI
    run_id = re.search(r"run ([0-9a-f]{12})", page.inner_text("[data-testid=run-state]")).group(1)
    with page.expect_download() as download:
        page.click("[data-testid=dl-result]")
    result_path = tmp_path / "result.json"
    download.value.save_as(result_path)
    with page.expect_download() as download:
        page.click("[data-testid=dl-scene]")
    scene_path = tmp_path / "scene.json"
    download.value.save_as(scene_path)
    assert result_path.read_text() == web.get(f"/api/runs/{run_id}/result").body.decode()
    result, scene = json.loads(result_path.read_text()), json.loads(scene_path.read_text())
    assert scene["goal"][1] == pytest.approx(moved_y, abs=5e-4)
    assert result["plan"]["segments"][-1]["anchor"] == pytest.approx(scene["goal"])
    assert result["plan"]["segments"][0]["rationale"] in tooltip
    res = runner.invoke(app, ["validate", str(scene_path), str(result_path)])
    assert res.exit_code == 0 and "valid" in res.output, res.output
    with page.expect_download() as download:
        page.click("[data-testid=dl-png]")
    assert Path(download.value.path()).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with page.expect_download(timeout=120_000) as download:
        page.click("[data-testid=dl-gif]")
    assert download.value.suggested_filename == "bay-reverse-01.gif"
    assert Path(download.value.path()).read_bytes()[:6] == b"GIF89a"

    # 5. drag the goal into an obstacle: the server's message, the collision drawn, no plan
    runs_before = len(web.get("/api/runs").json()["runs"])
    target = _centre(page.locator("polygon.obstacle[data-index='1']").bounding_box())
    _drag(page, _centre(goal_body.bounding_box()), target)
    page.wait_for_selector("[data-testid=validation].error", timeout=30_000)
    message = page.inner_text("[data-testid=validation]")
    assert "goal pose" in message and "is not collision-free" in message and "obstacles[1]" in message
    assert page.locator("g.car.goal.collide").count() == 1
    assert page.locator("polygon.obstacle.hit[data-index='1']").count() == 1
    assert not page.is_enabled("[data-testid=plan-button]")
    page.click("[data-testid=plan-button]", force=True)  # a disabled button does nothing
    page.wait_for_timeout(500)
    page.screenshot(path=str(shots / "05-goal-in-obstacle.png"))
    assert len(web.get("/api/runs").json()["runs"]) == runs_before

    # undo brings the valid goal back
    page.keyboard.press("Control+z")
    page.wait_for_selector("[data-testid=validation].ok", timeout=30_000)
    assert float(page.input_value("[data-testid=goal-y]")) == pytest.approx(moved_y, abs=1e-3)
    assert not errors, errors
    page.close()
