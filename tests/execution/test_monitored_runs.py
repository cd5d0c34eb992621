"""Runs with the Automated Monitor: faults detected, the human's answers, recovery (issue 5)."""

from __future__ import annotations

import random
from dataclasses import replace
from pathlib import Path

import pytest

from symbiont.allocation.resources import read_resources
from symbiont.bus.log import read_events
from symbiont.bus.messages import Dispatch, PlanRevised
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, RunSummary, run_job
from symbiont.execution.scenario import Fault, Scenario, read_scenario
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import PlanFixes, read_plan_fixes

from conftest import EXAMPLES, load_example

JOB = load_example("cranfield")
RESOURCES = read_resources(JOB.inputs.resources)  # type: ignore[arg-type]
MODEL = read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")
FIXES = read_plan_fixes(
    EXAMPLES / "cranfield" / "recovery.toml", JOB.problem.types, JOB.problem.rules
)


def monitored(
    scenario: Scenario, seed: int = 0, fixes: PlanFixes = FIXES, runs: Path | None = None
) -> RunSummary:
    monitoring = Monitoring(MODEL, fixes, MonitorOptions(), scenario)
    return run_job(JOB, RESOURCES, seed=seed, runs=runs, monitoring=monitoring)


def test_drop_lever_scenario_inserts_the_fix_and_completes(tmp_path: Path) -> None:
    scenario = read_scenario(EXAMPLES / "cranfield" / "scenarios" / "drop-lever.toml")
    s = monitored(scenario, runs=tmp_path)
    assert s.completed, s.reason
    (fault,) = s.faults
    assert (fault.kind, fault.detail) == ("drop", "dropped(Lever)")
    (incident,) = s.incidents
    assert (incident.check, incident.condition, incident.decision) == (
        "continuing",
        "Grasped(Lever)",
        "replan",
    )
    assert incident.time_s - fault.time_s <= MonitorOptions().sample_s  # the first sample
    assert incident.recovery.startswith("fix: dropped(Lever)")
    assert s.log is not None
    events = read_events(s.log)
    (revised,) = [m for m in events if isinstance(m, PlanRevised)]
    assert revised.kind == "fix"
    # the three fix subtasks, then the interrupted subtask (Find + Move_Arm to the jig axis)
    assert revised.plan[:5] == (
        "Find(Lever)",
        "Move_Arm(Curr_Loc,Lever:Hover_pos)",
        "Grasp(Lever)",
        "Find(Jig_axis)",
        "Move_Arm(Curr_Loc,Jig_axis>Hover_pos)",
    )
    dispatched = [e for m in events if isinstance(m, Dispatch) for e in m.elements]
    assert dispatched.count("Grasp(Lever)") == 2
    assert "Assembled(Benchmark)" in s.world_model
    assert not s.disagreements


@pytest.mark.slow
def test_no_false_alarm_on_fault_free_runs() -> None:
    for seed in range(200):
        s = monitored(Scenario(), seed=seed)
        assert s.completed and not s.incidents, (seed, s.incidents)
        assert not s.disagreements


def test_a_fault_without_a_fix_is_recovered_by_replanning() -> None:
    scenario = Scenario(faults=(Fault("drop", step=12),), answers=("replan",))
    s = monitored(scenario, fixes=PlanFixes())
    assert s.completed, s.reason
    (incident,) = s.incidents
    assert incident.recovery.split(":")[0] in ("kernel", "replan")
    assert not s.disagreements


def test_a_missed_grasp_is_caught_on_the_add_list() -> None:
    s = monitored(Scenario(faults=(Fault("miss", step=10),), answers=("replan",)))
    assert s.completed, s.reason
    (incident,) = s.incidents
    assert (incident.check, incident.condition) == ("add", "Grasped(Lever)")
    assert not s.disagreements


def test_a_slow_resource_is_an_overrun_and_reallocation_moves_the_subtask() -> None:
    scenario = Scenario(
        faults=(Fault("slow", resource="robot", factor=8.0),),
        answers=("reallocate",),
        default_answer="ignore",
    )
    s = monitored(scenario)
    assert s.completed, s.reason
    first = s.incidents[0]
    assert first.check == "time" and first.decision == "reallocate"
    assert first.recovery.startswith("reallocated to human")


def test_a_stuck_sensor_is_detected() -> None:
    s = monitored(
        Scenario(faults=(Fault("stuck", sensor="tactile", step=10),), default_answer="ignore")
    )
    assert s.incidents and s.incidents[0].decision == "ignore"


@pytest.mark.soak
def test_soak_random_fault_scenarios() -> None:
    """Every run reaches the goal or stops with a reason; never an exception or a bad model."""
    rng = random.Random(2026)
    outcomes = {"completed": 0, "aborted": 0}
    for i in range(500):
        faults = []
        if rng.random() < 0.6:
            faults.append(Fault("drop", action="Move_Arm", probability=rng.uniform(0.0, 0.08)))
        if rng.random() < 0.4:
            faults.append(Fault("miss", action="Grasp", probability=rng.uniform(0.0, 0.1)))
        if rng.random() < 0.2:
            faults.append(
                Fault("slow", resource=rng.choice(["human", "robot"]), factor=rng.uniform(1, 8))
            )
        if rng.random() < 0.1:
            faults.append(
                Fault(
                    "stuck",
                    sensor=rng.choice(["tactile", "gripper_width"]),
                    step=rng.randint(1, 119),
                )
            )
        answers = tuple(rng.choice(["replan", "replan", "reallocate", "ignore"]) for _ in range(6))
        scenario = Scenario(tuple(faults), answers, rng.choice(["replan", "ignore"]))
        s = monitored(scenario, seed=i)
        assert s.completed or s.reason, i
        if s.completed and not any(f.kind == "stuck" for f in s.faults):
            assert not s.disagreements, (i, s.disagreements)
        outcomes["completed" if s.completed else "aborted"] += 1
    print(f"soak: {outcomes}")
    assert outcomes["completed"] > 0


def test_monitoring_is_reproducible_from_the_seed() -> None:
    scenario = Scenario(faults=(Fault("drop", action="Move_Arm", probability=0.05),))
    a, b = monitored(scenario, seed=5), monitored(scenario, seed=5)
    assert a.makespan_s == b.makespan_s and a.faults == b.faults
    assert [replace(i, latency_s=0) for i in a.incidents] == [
        replace(i, latency_s=0) for i in b.incidents
    ]
