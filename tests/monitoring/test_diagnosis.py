"""Sensor faults: frames no state of the cell explains, and which sensors are to blame."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal
from symbiont.language.terms import Condition
from symbiont.monitoring.diagnosis import diagnose
from symbiont.monitoring.sensors import SensorModel, read_sensor_model

from conftest import EXAMPLES

MODEL: SensorModel = read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")
OBJECTS = ("Lever", "Peg", "Casing1", "Small_pin_1", "Spacer")
CANDIDATES = tuple(parse_goal(Source("t", f"Grasped({o})")) for o in OBJECTS)
HOVER = (-20.0, -30.0, 11.0, 180.0, 0.0, 90.0)  # Lever:Hover_pos


def c(text: str) -> Condition:
    return parse_goal(Source("test", text))


def frame(tactile: int, width: float) -> dict[str, object]:
    return {"tactile": tactile, "gripper_width": width, "position": HOVER}


@pytest.mark.parametrize(
    ("readings", "expected"),
    [
        (frame(1, 2.5), [c("Grasped(Lever)")]),  # as planned
        (frame(0, 8.0), [c("Grasped(Lever)")]),  # dropped: the world changed, not a sensor
        (frame(0, 8.0), [c("Handempty")]),
        (frame(1, 1.2), [c("Grasped(Lever)")]),  # holds the Peg instead: still some state
    ],
)
def test_frames_some_state_explains_are_no_sensor_fault(
    readings: dict[str, object], expected: list[Condition]
) -> None:
    assert diagnose(MODEL, readings, expected, CANDIDATES) is None  # type: ignore[arg-type]


def test_tactile_stuck_at_1_after_a_release_is_blamed_on_tactile() -> None:
    fault = diagnose(MODEL, frame(1, 8.0), [c("Handempty")], CANDIDATES)  # type: ignore[arg-type]
    assert fault is not None
    assert fault.sensors == ("tactile",)
    assert fault.explanation == "no Grasped(...)"
    assert "tactile should read 0" in str(fault)


def test_tactile_stuck_at_0_after_a_grasp_is_blamed_on_tactile() -> None:
    fault = diagnose(MODEL, frame(0, 2.5), [c("Grasped(Lever)")], CANDIDATES)  # type: ignore[arg-type]
    assert fault is not None and fault.sensors == ("tactile",)
    assert fault.explanation == "Grasped(Lever)"


def test_width_stuck_on_a_released_part_is_blamed_on_the_width() -> None:
    fault = diagnose(MODEL, frame(0, 0.5), [c("Handempty")], CANDIDATES)  # type: ignore[arg-type]
    assert fault is not None and fault.sensors == ("gripper_width",)


def test_a_sensor_set_aside_is_not_judged_again() -> None:
    readings = frame(1, 8.0)
    assert diagnose(MODEL, readings, [], CANDIDATES, frozenset({"tactile"})) is None  # type: ignore[arg-type]


@settings(max_examples=200, deadline=None)
@given(
    held=st.sampled_from((None, *OBJECTS)),
    belief=st.sampled_from((None, *OBJECTS)),
)
def test_true_readings_never_look_faulty(held: str | None, belief: str | None) -> None:
    """Whatever the model believes, the readings of a real state are consistent."""
    width = {"Lever": 2.5, "Peg": 1.2, "Casing1": 1.0, "Small_pin_1": 0.5, "Spacer": 2.0}
    readings = frame(1, width[held]) if held else frame(0, 8.0)
    expected = [c(f"Grasped({belief})")] if belief else [c("Handempty")]
    assert diagnose(MODEL, readings, expected, CANDIDATES) is None  # type: ignore[arg-type]


def test_judging_without_a_sensor_is_three_valued() -> None:
    grasped, empty = c("Grasped(Lever)"), c("Handempty")
    aside = frozenset({"tactile"})
    # {tactile 1, width > 0} cannot decide without tactile while the width is above 0
    assert MODEL.judge(grasped, frame(0, 8.0), aside) is None
    assert MODEL.judge(grasped, frame(0, 0.0), aside) is False
    # Handempty: V_2^1 (tactile 0) cannot decide, V_2^2 (width 0) holds or fails
    assert MODEL.judge(empty, frame(1, 0.0), aside) is True
    assert MODEL.judge(empty, frame(1, 8.0), aside) is None
    assert MODEL.judge(grasped, frame(1, 2.5), frozenset()) is True
