"""The sensors panel of the web page, in Debian's Chromium (issue 11: readings "reach a
browser through a throttled view").

One test drives a real run whose sensors are a process of their own (``symbiont run --web
--bus zenoh --external robot,sensors`` with ``symbiont serve robot`` and ``serve sensors``
beside it); another feeds the real hub and web server a burst of readings in this process.
Both count what reaches the page -- never how long it took.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from symbiont.bus.log import read_events
from symbiont.bus.messages import GoalGiven, SensorReading, SubtaskStarted
from symbiont.bus.zenoh import free_endpoint
from symbiont.monitoring.intake import DEFAULT_STALE_S

from conftest import EXAMPLES
from webrun import WebRun, chromium_browser  # noqa: F401 (the browser fixture)

pytestmark = pytest.mark.slow


class Page:
    """A page in its own context, counting the frames its websocket receives."""

    def __init__(self, browser: Any, url: str) -> None:
        self.context = browser.new_context(viewport={"width": 1280, "height": 1000})
        self.page = self.context.new_page()
        self.errors: list[str] = []
        self.frames: list[dict[str, Any]] = []
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("websocket", lambda ws: ws.on("framereceived", self._received))
        self.page.goto(url)

    def _received(self, payload: str | bytes) -> None:
        self.frames.extend(json.loads(payload))

    def readings(self) -> list[dict[str, Any]]:
        return [f for f in self.frames if f.get("ui") == "readings"]

    def rows(self) -> dict[str, tuple[str, str]]:
        """The panel: sensor -> (reading, age) as shown."""
        cells = self.page.locator("#sensor-rows tr").evaluate_all(
            "rows => rows.map(r => [...r.children].map(c => c.textContent))"
        )
        return {name: (value, age) for name, value, age in cells}

    def close(self) -> None:
        self.context.close()


def shown(value: Any) -> str:
    """A reading as the page shows it (app.js ``reading``)."""
    if isinstance(value, list | tuple):
        return ", ".join(f"{x:.1f}" for x in value)
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return str(int(value)) if value.is_integer() else f"{value:.2f}"
    return str(value)


def serve(module: str, endpoint: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "symbiont", "serve", module, str(EXAMPLES / "cranfield"),
         "--connect", endpoint, "--cell", "cranfield"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip


def test_a_run_with_served_sensors_shows_each_sensors_latest_reading_throttled(
    browser: Any, tmp_path: Path
) -> None:
    from playwright.sync_api import expect

    endpoint = free_endpoint()
    run = WebRun(tmp_path, "--approve", "--bus", "zenoh", "--cell", "cranfield",
                 "--listen", endpoint, "--external", "robot,sensors")  # fmt: skip
    served: list[subprocess.Popen[str]] = []
    page = Page(browser, run.url)
    try:
        served = [serve(module, endpoint) for module in ("robot", "sensors")]
        panel = page.page.get_by_test_id("sensors")
        expect(panel).to_be_visible()
        expect(page.page.get_by_test_id("sensor-tactile")).to_be_visible()
        page.page.screenshot(path=tmp_path / "running.png", full_page=True)
        expect(page.page.locator("#summary")).to_contain_text("Completed in", timeout=120_000)
        page.page.screenshot(path=tmp_path / "completed.png", full_page=True)

        events = read_events(run.log())
        readings = [m for m in events if isinstance(m, SensorReading)]
        latest = {m.sensor: m for m in readings}
        assert len(readings) > 1_000 and set(latest) == {"tactile", "gripper_width", "position"}
        # no reading reached the page as a message of its own; far fewer frames than readings
        assert not [f for f in page.frames if f.get("type") == "SensorReading"]
        frames = page.readings()
        assert 0 < len(frames) < len(readings) / 5, (len(frames), len(readings))
        last = frames[-1]
        assert last["received"] == len(readings)
        assert {s["sensor"]: s["value"] for s in last["sensors"]} == {
            name: json.loads(json.dumps(m.value)) for name, m in latest.items()
        }
        rows = page.rows()
        assert {name: value for name, (value, _) in rows.items()} == {
            name: shown(m.value) for name, m in latest.items()
        }
        page.page.get_by_test_id("finish").click()
        assert run.wait() == 0, run.lines
        assert page.errors == []
    finally:
        page.close()
        run.stop()
        for p in served:
            p.wait(30)
            if p.stdout is not None:
                p.stdout.close()


def test_a_burst_reaches_the_page_as_few_frames_and_a_silent_sensor_shows_stale(
    browser: Any, tmp_path: Path
) -> None:
    """The real hub and server in this process, given a burst of 1,000 readings as a bus
    sink would (tactile's first, then gripper_width's), then a message 0.5 s of job time
    after the last: tactile's last reading is then older than the Monitor's staleness limit
    (DEFAULT_STALE_S), gripper_width's is not."""
    from playwright.sync_api import expect

    from symbiont.interface.web.hub import Hub
    from symbiont.interface.web.server import WebServer

    hub = Hub({"job": "burst", "resources": ["robot", "human"]})
    server = WebServer(hub, "127.0.0.1", 0, None)
    server.start()
    page = Page(browser, server.url)
    try:
        expect(page.page.get_by_test_id("job-state")).to_have_text("connecting")
        hub.sink(GoalGiven(time_s=0.0, sender="human_interface", job="burst", goal=("Done(x)",)))
        expect(page.page.locator("#job")).to_have_text("burst")
        n = 1_000
        for i in range(n):
            sensor = "tactile" if i < n // 2 else "gripper_width"
            hub.sink(SensorReading(time_s=i / 100, sender="sensors", sensor=sensor,
                                   value=i % 2 if sensor == "tactile" else i / 10))  # fmt: skip
        hub.sink(SubtaskStarted(time_s=(n - 1) / 100 + 0.5, sender="robot", subtask_id=1,
                                resource="robot"))  # fmt: skip
        tactile = page.page.get_by_test_id("sensor-tactile")
        expect(tactile).to_contain_text("stale")
        expect(tactile).to_have_class("stale")
        expect(page.page.get_by_test_id("sensor-gripper_width")).to_contain_text("99.90")
        expect(page.page.get_by_test_id("sensor-gripper_width")).not_to_contain_text("stale")
        page.page.get_by_test_id("sensors").screenshot(path=tmp_path / "sensors.png")
        assert page.rows() == {
            "gripper_width": ("99.90", "0.5 s"),
            "tactile": ("1", "5.5 s · stale"),
        }
        frames = page.readings()
        assert 1 <= len(frames) == hub.readings.updates <= 20  # of 1,000 readings
        assert frames[-1]["received"] == n and frames[-1]["stale_s"] == DEFAULT_STALE_S
        assert page.errors == []
    finally:
        page.close()
        server.stop()
        hub.stop()
