"""The Monitor's intake of pushed readings (issue 11): the latest per sensor, stale = unknown."""

from __future__ import annotations

from symbiont.bus.bus import InProcessBus
from symbiont.bus.clock import VirtualClock
from symbiont.bus.messages import SensorReading
from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal
from symbiont.monitoring.intake import LatestReadings
from symbiont.monitoring.sensors import read_sensor_model

from conftest import EXAMPLES

MODEL = read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")
GRASPED = parse_goal(Source("test", "Grasped(Lever)"))


def reading(t: float, sensor: str, value: object) -> SensorReading:
    return SensorReading(time_s=t, sender="sensors", sensor=sensor, value=value)  # type: ignore[arg-type]


def test_the_latest_fresh_reading_of_each_sensor_is_the_frame() -> None:
    bus, clock = InProcessBus(), VirtualClock()
    intake = LatestReadings(bus, clock, MODEL, stale_s=2.0)
    heard: list[tuple[str, bool]] = []
    intake.listen(lambda m, changed: heard.append((m.sensor, changed)))
    assert intake.read() == {} and intake.stale() == {"tactile", "gripper_width", "position"}
    for m in (reading(0, "tactile", 1), reading(0, "gripper_width", 2.5), reading(1, "tactile", 1)):
        bus.publish(m)
    bus.run_until_idle()
    assert intake.read() == {"tactile": 1, "gripper_width": 2.5}
    assert heard == [("tactile", True), ("gripper_width", True), ("tactile", False)]
    clock.advance_to(2.5)  # gripper_width's reading is 2.5 s old: stale, unknown
    assert intake.read() == {"tactile": 1}
    assert intake.age("tactile") == 1.5 and intake.age("position") is None
    assert intake.stale() == {"gripper_width", "position"}


def test_an_older_reading_or_an_unknown_sensor_is_dropped() -> None:
    bus, clock = InProcessBus(), VirtualClock()
    intake = LatestReadings(bus, clock, MODEL)
    for m in (reading(3, "tactile", 0), reading(2, "tactile", 1), reading(3, "sonar", 1.0)):
        bus.publish(m)
    bus.run_until_idle()
    assert intake.latest == {"tactile": (0, 3.0)}
    assert (intake.received, intake.dropped) == (1, 2)


def test_readings_since_a_time_and_a_stale_sensor_judged_unknown() -> None:
    bus, clock = InProcessBus(), VirtualClock()
    intake = LatestReadings(bus, clock, MODEL, stale_s=2.0)
    bus.publish(reading(0, "tactile", 1))
    bus.publish(reading(0, "gripper_width", 0.0))
    bus.publish(reading(0, "position", (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)))
    bus.run_until_idle()
    assert intake.fresh_since(0) and not intake.fresh_since(0.5)
    # on fresh readings the gripper closed on nothing says Grasped(Lever) is false ...
    assert MODEL.judge(GRASPED, intake.read(), frozenset()) is False
    clock.advance_to(1.0)
    bus.publish(reading(1, "tactile", 1))
    bus.run_until_idle()
    clock.advance_to(2.5)  # ... a stale gripper_width is unknown: the tactile alone cannot tell
    frame = intake.read()
    assert frame == {"tactile": 1}
    assert MODEL.judge(GRASPED, frame, frozenset(intake.stale())) is None
