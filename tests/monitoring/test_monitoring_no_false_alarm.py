"""No false alarm along the fault-free Cranfield plan; a drop is seen; coverage per EMT row.

The true state is replayed from the job's environment by the goal-stack plan
(``validate_plan(...).steps``), each step's DELETE and ADD lists applied to a world model.
At every row of the EMT (2.3.3) the simulated readings of the true state must satisfy every
monitorable condition: the PRECONDITIONS before the step, the CONTINUING conditions before
and after it, and the ADD LIST after it (3.2.1).
"""

from __future__ import annotations

import random

import pytest

from symbiont.job import Job
from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal
from symbiont.language.terms import Condition
from symbiont.monitoring.coverage import coverage_report, row_coverage
from symbiont.monitoring.sensors import SensorModel, read_sensor_model
from symbiont.monitoring.simulated import SimulatedSensors
from symbiont.planning.emt import ExecutionMonitoringTable, build_emt
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.steps import PlanStep, apply_step
from symbiont.planning.validate import validate_plan
from symbiont.planning.world import WorldModel

from conftest import EXAMPLES, load_example


def c(text: str) -> Condition:
    return parse_goal(Source("test", text))


@pytest.fixture(scope="module")
def model() -> SensorModel:
    return read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")


@pytest.fixture(scope="module")
def job() -> Job:
    return load_example("cranfield")


@pytest.fixture(scope="module")
def steps(job: Job) -> tuple[PlanStep, ...]:
    plan = GoalStackPlanner().plan(job.problem)
    assert plan.solved
    replay = validate_plan(job.problem, [s.name for s in plan.steps])
    assert replay.ok and len(replay.steps) == 119
    return replay.steps


@pytest.fixture(scope="module")
def emt(steps: tuple[PlanStep, ...]) -> ExecutionMonitoringTable:
    return build_emt(steps)


@pytest.mark.parametrize("seed", [None, 1, 2, 3])
def test_no_false_alarm_along_the_whole_plan(
    model: SensorModel,
    job: Job,
    steps: tuple[PlanStep, ...],
    emt: ExecutionMonitoringTable,
    seed: int | None,
) -> None:
    """Fault-free, and (seeded) with noise of a tenth of each sensor's tolerance."""
    world = WorldModel(job.problem.state)
    sensors = SimulatedSensors(model, lambda: world, random.Random(seed))
    if seed is not None:
        sensors.set_noise("gripper_width", 0.001)
        sensors.set_noise("position", 0.05)
    checked = 0
    alarms = []
    for k, (step, row) in enumerate(zip(steps, emt, strict=True), 1):
        before = sensors.read()
        for check, conditions in (
            ("precondition", row.preconditions),
            ("continuing", row.continuing),
        ):
            for cond in model.coverage(conditions)[0]:
                checked += 1
                if not model.holds(cond, before):
                    alarms.append((k, check, str(cond)))
        apply_step(step, world)
        after = sensors.read()
        for check, conditions in (("continuing", row.continuing), ("add", row.add_list)):
            for cond in model.coverage(conditions)[0]:
                checked += 1
                if not model.holds(cond, after):
                    alarms.append((k, check, str(cond)))
    assert alarms == []
    assert checked == 84 + 2 * 66 + 67  # every monitorable condition of every row


def test_a_dropped_lever_is_seen_during_the_move_to_the_jig(
    model: SensorModel, job: Job, steps: tuple[PlanStep, ...], emt: ExecutionMonitoringTable
) -> None:
    """3.3's example: the lever is dropped while the arm moves it to the jig axis."""
    k = next(
        i for i, s in enumerate(steps) if str(s.name) == "Move_Arm(Curr_Loc,Jig_axis>Hover_pos)"
    )
    row = emt.row(k)
    assert c("Grasped(Lever)") in row.continuing
    world = WorldModel(job.problem.state)
    for step in steps[:k]:
        apply_step(step, world)
    sensors = SimulatedSensors(model, lambda: world, random.Random(0))
    assert model.violated(row.continuing, sensors.read()) == ()
    world.remove(c("Grasped(Lever)"))  # the fault: the true world changes, not the model
    assert model.violated(row.continuing, sensors.read()) == (c("Grasped(Lever)"),)
    assert model.expected_sets(c("Grasped(Lever)")) is not None


def test_coverage_report_per_emt_row(model: SensorModel, emt: ExecutionMonitoringTable) -> None:
    lines = coverage_report(model, emt)
    assert len(lines) == 119 + 1
    assert lines[0] == "  1 Find(Casing1): preconditions 0/0, continuing 0/0, ADD 0/1"
    assert lines[2] == "  3 Grasp(Casing1): preconditions 2/3, continuing 0/0, ADD 1/1"
    assert lines[11] == (
        " 12 Move_Arm(Curr_Loc,Jig_axis>Hover_pos): preconditions 0/0, continuing 1/3, ADD 1/1"
    )
    assert lines[118].startswith("119 Complete_Assembly(Benchmark): preconditions 0/17,")
    assert lines[-1] == (
        "monitorable: preconditions 84/135, continuing 66/1052, ADD 67/119;"
        " no V sets: Found, Positioned, Inserted, Assembled"
    )
    row = row_coverage(model, emt)[11]
    assert [str(x) for x in row.unmonitorable] == [
        "Found(Jig_axis)",
        "Positioned(Casing1,Jig_lower_center)",
    ]


def test_coverage_names_condition_types_the_model_lacks(emt: ExecutionMonitoringTable) -> None:
    from symbiont.monitoring.sensors import parse_sensor_model

    m = parse_sensor_model(
        Source("s.toml", '[sensors.t]\nkind = "binary"\n[conditions]\nHandempty = [{ t = "0" }]\n')
    )
    summary = coverage_report(m, emt)[-1]
    assert summary.endswith(
        "no condition type: Found, At, Grasped, Positioned, Inserted, Assembled"
    )
