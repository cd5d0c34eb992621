"""Control of a run from browsers (the hub, without a server): the first session controls,
others are read-only until they take control, and only the controller's actions go on."""

from __future__ import annotations

import asyncio
import json
from typing import Any

import pytest

from symbiont.bus.messages import GoalGiven, SensorReading, SubtaskStarted
from symbiont.monitoring.intake import DEFAULT_STALE_S

pytest.importorskip("starlette", reason="the web extra is not installed")

from symbiont.interface.web.hub import Hub  # noqa: E402

SENSORS = ("tactile", "gripper_width", "position")


def frames(loop: asyncio.AbstractEventLoop, q: asyncio.Queue[str]) -> list[dict[str, object]]:
    loop.run_until_complete(asyncio.sleep(0))
    out = []
    while not q.empty():
        out.append(json.loads(q.get_nowait()))
    return out


def test_the_first_session_controls_and_another_takes_over_explicitly() -> None:
    loop = asyncio.new_event_loop()
    try:
        hub = Hub({"job": "j"})
        acted: list[tuple[str, object]] = []
        hub.on_action = lambda session, action: acted.append((session, action["action"]))
        _, qa = hub.connect("aaaa1111", loop)
        _, qb = hub.connect("bbbb2222", loop)
        assert frames(loop, qa)[0]["control"] == {"you": True, "session": "aaaa1111"}
        assert frames(loop, qb)[0]["control"] == {"you": False, "session": "bbbb2222"}
        _, qa2 = hub.connect("aaaa1111", loop)  # a reload: the same cookie
        assert frames(loop, qa2)[0]["control"]["you"] is True

        hub.act("bbbb2222", {"action": "approve"})
        assert acted == []
        assert frames(loop, qb) == [
            {"ui": "notice", "text": "this browser is read-only: another one controls the run"}
        ]
        hub.act("bbbb2222", {"action": "take-control"})
        assert acted == [("bbbb2222", "take-control")]
        assert frames(loop, qa)[-1] == {
            "ui": "control", "control": {"you": False, "session": "aaaa1111"}
        }  # fmt: skip
        hub.act("bbbb2222", {"action": "approve"})
        hub.act("aaaa1111", {"action": "approve"})
        assert acted[1:] == [("bbbb2222", "approve")]
    finally:
        loop.close()


def test_the_run_closes_only_after_it_ended() -> None:
    loop = asyncio.new_event_loop()
    try:
        hub = Hub({})
        _, q = hub.connect("s", loop)
        hub.act("s", {"action": "close"})
        assert not hub.closed.is_set()
        hub.finish({"completed": True})
        hub.act("s", {"action": "close"})
        assert hub.closed.is_set()
        assert frames(loop, q)[-1]["ui"] == "summary"
    finally:
        loop.close()


@pytest.mark.parametrize(
    ("flags", "said"),
    [
        (["--human", "web"], "--human web needs --web"),
        (["--decide", "web"], "--decide web needs --web"),
    ],
)
def test_web_flags_without_web_are_bad_input(
    flags: list[str], said: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from symbiont.interface.cli import main

    from conftest import EXAMPLES

    assert main(["run", str(EXAMPLES / "cranfield"), "--approve", *flags]) == 2
    assert said in capsys.readouterr().err


def _readings(q: asyncio.Queue[str], loop: asyncio.AbstractEventLoop) -> list[dict[str, Any]]:
    return [f for f in frames(loop, q) if f.get("ui") == "readings"]


def test_a_burst_of_readings_reaches_a_browser_as_few_frames_with_each_sensors_last() -> None:
    """Issue 11: readings reach a browser through a throttled view, never one frame each
    (bounded by counts: 1,000 readings, at most 4 frames a second of the burst's time)."""
    loop = asyncio.new_event_loop()
    hub = Hub({"job": "j"})
    try:
        _, q = hub.connect("s", loop)
        hub.sink(GoalGiven(time_s=0.0, sender="human_interface", job="j", goal=("Done(x)",)))
        n = 1_000
        for i in range(n):
            hub.sink(SensorReading(time_s=i / 100, sender="sensors", sensor=SENSORS[i % 3],
                                   value=float(i)))  # fmt: skip
        hub.finish({"completed": True})
        got = _readings(q, loop)
        assert hub.readings.received == n
        assert 1 <= len(got) == hub.readings.updates <= 20  # not n
        last = got[-1]
        assert last["received"] == n and last["now_s"] == (n - 1) / 100
        assert [(s["sensor"], s["value"]) for s in last["sensors"]] == [
            ("gripper_width", 997.0), ("position", 998.0), ("tactile", 999.0)
        ]  # fmt: skip
        assert all(not s["stale"] for s in last["sensors"])
        # the conversation kept for a late browser holds no reading, the view's frame instead
        _, late = hub.connect("t", loop)
        kinds = [f.get("type") or f["ui"] for f in frames(loop, late)]
        assert kinds == ["hello", "GoalGiven", "summary", "readings"]
    finally:
        hub.stop()
        loop.close()


def test_a_sensor_gone_silent_is_shown_stale_as_the_monitor_judges_it() -> None:
    loop = asyncio.new_event_loop()
    hub = Hub({"job": "j"})
    try:
        _, q = hub.connect("s", loop)
        hub.sink(SensorReading(time_s=1.0, sender="sensors", sensor="tactile", value=1))
        hub.sink(SensorReading(time_s=1.0, sender="sensors", sensor="gripper_width", value=8.0))
        hub.sink(SensorReading(time_s=3.0, sender="sensors", sensor="gripper_width", value=7.5))
        hub.sink(SubtaskStarted(time_s=1.0 + DEFAULT_STALE_S + 0.5, sender="robot",
                                subtask_id=1, resource="robot"))  # fmt: skip
        hub.readings.flush()
        (*_, last) = _readings(q, loop)
        assert last["now_s"] == 3.5 and last["stale_s"] == DEFAULT_STALE_S
        by = {s["sensor"]: (s["value"], s["age_s"], s["stale"]) for s in last["sensors"]}
        assert by == {"tactile": (1, 2.5, True), "gripper_width": (7.5, 0.5, False)}
    finally:
        hub.stop()
        loop.close()
