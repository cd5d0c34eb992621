"""Simulated sensors read the TRUE world, with noise and the fault injector's faults."""

from __future__ import annotations

import random
import statistics

import pytest

from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal, parse_state
from symbiont.language.terms import Condition
from symbiont.monitoring.sensors import SensorModel, parse_sensor_model, read_sensor_model
from symbiont.monitoring.simulated import Sensors, SimulatedSensors
from symbiont.planning.world import WorldModel

from conftest import EXAMPLES

CRANFIELD = EXAMPLES / "cranfield" / "sensors.toml"
START = (0.0, -20.0, 40.0, 180.0, 0.0, 0.0)  # Starting_Loc
LEVER_HOVER = (-20.0, -30.0, 11.0, 180.0, 0.0, 90.0)


def c(text: str) -> Condition:
    return parse_goal(Source("test", text))


@pytest.fixture(scope="module")
def model() -> SensorModel:
    return read_sensor_model(CRANFIELD)


def world_of(text: str) -> WorldModel:
    return WorldModel(parse_state(Source("state.txt", text)))


def sensors_on(model: SensorModel, world: WorldModel, seed: int = 1) -> SimulatedSensors:
    return SimulatedSensors(model, lambda: world, random.Random(seed))


def test_the_readings_follow_the_true_world(model: SensorModel) -> None:
    world = world_of("At(Hand,Starting_Loc) Handempty Positioned(Lever,Lever_home)")
    sensors = sensors_on(model, world)
    assert isinstance(sensors, Sensors)  # the protocol the Monitor reads through
    assert sensors.read() == {"tactile": 0, "gripper_width": 8.0, "position": START}

    world.remove(c("At(Hand,Starting_Loc)"))  # Move_Arm(Curr_Loc,Lever:Hover_pos)
    world.add(c("At(Hand,Lever:Hover_pos)"))
    assert sensors.read()["position"] == LEVER_HOVER

    world.remove(c("Handempty"))  # Grasp(Lever)
    world.add(c("Grasped(Lever)"))
    assert sensors.read() == {"tactile": 1, "gripper_width": 2.5, "position": LEVER_HOVER}
    assert model.holds(c("Grasped(Lever)"), sensors.read())

    world.remove(c("Grasped(Lever)"))  # the lever is dropped
    readings = sensors.read()
    assert (readings["tactile"], readings["gripper_width"]) == (0, 8.0)
    assert not model.holds(c("Grasped(Lever)"), readings)
    assert model.holds(c("Handempty"), readings)  # what the Monitor's correction will add


def test_the_width_is_the_grasped_objects(model: SensorModel) -> None:
    for obj, width in (("Small_pin_3", 0.5), ("Peg", 1.2), ("Casing2", 1.0), ("Widget", 2.0)):
        sensors = sensors_on(model, world_of(f"Grasped({obj}) At(Hand,Peg_home)"))
        assert sensors.read()["gripper_width"] == width


def test_a_pose_sensor_with_no_otherwise_keeps_its_last_reading(model: SensorModel) -> None:
    world = world_of("At(Hand,Lever:Hover_pos)")
    sensors = sensors_on(model, world)
    assert sensors.read()["position"] == LEVER_HOVER
    world.remove(c("At(Hand,Lever:Hover_pos)"))  # Move_Arm deleted At(Hand,-): in motion
    assert sensors.read()["position"] == LEVER_HOVER
    assert sensors_on(model, WorldModel()).read() == {
        "tactile": 0,
        "gripper_width": 8.0,
        "position": (0.0,) * 6,  # never At anywhere: the kind's zero
    }


def test_several_matches_decide_by_text_not_by_the_order_of_the_state(model: SensorModel) -> None:
    a = [c("Grasped(Peg)"), c("Grasped(Lever)")]
    for state in (a, a[::-1], set(a)):
        sensors = SimulatedSensors(model, lambda state=state: state, random.Random(0))
        assert sensors.read()["gripper_width"] == 2.5  # "Grasped(Lever)" < "Grasped(Peg)"


def test_a_sensor_without_a_rule_reads_zero() -> None:
    m = parse_sensor_model(Source("s.toml", '[sensors.force]\nkind = "scalar"\n'))
    assert SimulatedSensors(m, lambda: [], random.Random(0)).read() == {"force": 0.0}


# -- noise -----------------------------------------------------------------------------------


def test_noise_is_gaussian_and_reproducible(model: SensorModel) -> None:
    world = world_of("At(Hand,Starting_Loc) Grasped(Lever)")

    def frames(seed: int) -> list[dict[str, object]]:
        sensors = sensors_on(model, world, seed)
        sensors.set_noise("gripper_width", 0.1)
        sensors.set_noise("position", 0.2)
        return [sensors.read() for _ in range(2000)]  # type: ignore[misc]

    one = frames(7)
    assert one == frames(7)
    assert one != frames(8)
    widths = [f["gripper_width"] for f in one]
    assert abs(statistics.fmean(widths) - 2.5) < 0.01  # type: ignore[arg-type]
    assert abs(statistics.stdev(widths) - 0.1) < 0.01  # type: ignore[arg-type]
    zs = [f["position"][2] for f in one]  # type: ignore[index]
    assert abs(statistics.stdev(zs) - 0.2) < 0.02
    assert {f["tactile"] for f in one} == {1}  # no noise on tactile


def test_noise_free_sensors_draw_nothing_from_the_rng(model: SensorModel) -> None:
    rng = random.Random(3)
    before = rng.getstate()
    sensors = SimulatedSensors(model, lambda: [c("Grasped(Lever)")], rng)
    for _ in range(10):
        sensors.read()
    assert rng.getstate() == before


def test_the_noise_in_the_file_is_used() -> None:
    text = '[sensors.w]\nkind = "scalar"\nnoise = 0.5\nsimulate = { when = "G", value = 1.0 }\n'
    m = parse_sensor_model(Source("s.toml", text))
    sensors = SimulatedSensors(m, lambda: [c("G")], random.Random(0))
    assert len({sensors.read()["w"] for _ in range(5)}) == 5
    sensors.set_noise("w", 0.0)
    assert sensors.read() == {"w": 1.0}


def test_binary_noise_flips_the_thresholded_reading(model: SensorModel) -> None:
    sensors = sensors_on(model, world_of("Grasped(Lever)"))
    sensors.add_noise("tactile", 0.5)  # P(flip) = 1 - Phi(1) = 0.159
    flips = sum(sensors.read()["tactile"] == 0 for _ in range(4000))
    assert 0.13 < flips / 4000 < 0.19
    assert {sensors.read()["tactile"] for _ in range(100)} <= {0, 1}


# -- faults ------------------------------------------------------------------------------------


def test_a_stuck_sensor_keeps_its_last_value_until_cleared(model: SensorModel) -> None:
    world = world_of("Grasped(Lever) At(Hand,Lever:Hover_pos)")
    sensors = sensors_on(model, world)
    assert sensors.read()["tactile"] == 1
    sensors.stick("tactile")
    assert sensors.faults() == {"tactile": "stuck"}
    world.remove(c("Grasped(Lever)"))
    readings = sensors.read()
    assert readings["tactile"] == 1  # stuck: it still "senses" the lever
    assert readings["gripper_width"] == 8.0  # the others see the drop
    assert model.holds(c("Grasped(Lever)"), readings)  # so V_1^1 is fooled...
    assert not model.holds(c("Handempty"), readings)  # ... and Handempty is not seen
    sensors.clear("tactile")
    assert sensors.faults() == {}
    assert sensors.read()["tactile"] == 0


def test_a_sensor_stuck_before_it_was_read_sticks_at_its_next_value(model: SensorModel) -> None:
    world = world_of("At(Hand,Starting_Loc)")
    sensors = sensors_on(model, world)
    sensors.stick("position")
    assert sensors.read()["position"] == START
    world.remove(c("At(Hand,Starting_Loc)"))
    world.add(c("At(Hand,Lever:Hover_pos)"))
    assert sensors.read()["position"] == START


def test_a_stuck_noisy_sensor_repeats_its_noisy_value(model: SensorModel) -> None:
    sensors = sensors_on(model, world_of("Grasped(Lever)"))
    sensors.set_noise("gripper_width", 0.3)
    first = sensors.read()["gripper_width"]
    sensors.stick("gripper_width")
    assert {sensors.read()["gripper_width"] for _ in range(5)} == {first}


def test_injected_noise_adds_to_the_sensors_own_and_clears(model: SensorModel) -> None:
    world = world_of("At(Hand,Starting_Loc)")
    sensors = sensors_on(model, world)
    sensors.add_noise("position", 0.3)
    sensors.add_noise("position", 0.4)
    assert sensors.faults() == {"position": "noise sigma=0.5"}
    xs = [sensors.read()["position"][0] for _ in range(3000)]  # type: ignore[index]
    assert abs(statistics.stdev(xs) - 0.5) < 0.03
    sensors.clear("position")
    assert sensors.read()["position"] == START


def test_true_readings_ignore_noise_and_faults(model: SensorModel) -> None:
    world = world_of("Grasped(Lever) At(Hand,Starting_Loc)")
    sensors = sensors_on(model, world)
    sensors.add_noise("gripper_width", 1.0)
    sensors.stick("tactile")
    sensors.read()
    world.remove(c("Grasped(Lever)"))
    assert sensors.true_readings() == {"tactile": 0, "gripper_width": 8.0, "position": START}


def test_faults_name_a_sensor_of_the_suite(model: SensorModel) -> None:
    sensors = sensors_on(model, WorldModel())
    for hook in (sensors.stick, sensors.clear):
        with pytest.raises(KeyError, match="no sensor 'vision' in the suite"):
            hook("vision")
    with pytest.raises(KeyError):
        sensors.add_noise("vision", 1.0)
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="expected a noise sigma >= 0"):
            sensors.add_noise("tactile", bad)
        with pytest.raises(ValueError):
            sensors.set_noise("tactile", bad)
