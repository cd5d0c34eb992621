"""Runs with the Automated Monitor: faults detected, the human's answers, recovery (issue 5)."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

import pytest

from symbiont.allocation.resources import read_resources
from symbiont.bus.log import read_events
from symbiont.bus.messages import Dispatch, PlanRevised, SubtaskCompleted
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, RunSummary, run_job
from symbiont.execution.scenario import Fault, Scenario, read_scenario
from symbiont.execution.soak import REACHED, soak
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


FAULT_FREE_RUNS = int(os.environ.get("SYMBIONT_FAULT_FREE_RUNS", "50"))


@pytest.mark.slow
def test_no_false_alarm_on_fault_free_runs() -> None:
    """The first FAULT_FREE_RUNS seeds (50; ``make soak`` runs 500): no incident, no
    disagreement with the cell, when nothing goes wrong."""
    for seed in range(FAULT_FREE_RUNS):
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


SOAK_RUNS = int(os.environ.get("SYMBIONT_SOAK_RUNS", "100"))


@pytest.mark.slow
def test_soak_random_fault_scenarios() -> None:
    """The first SOAK_RUNS (100; ``make soak`` runs 500) seeded random fault scenarios: every
    run reaches the goal or stops with a reason; never an exception, never a model that
    disagrees with the cell (benchmarks/soak.py prints the table). A sample since the sound
    grounding (issue 9) made each replan's search about 10x slower."""
    report = soak(JOB, RESOURCES, Monitoring(MODEL, FIXES), runs=SOAK_RUNS)
    counts = report.counts()
    print(f"soak: {dict(counts)}")
    assert not report.problems, [(r.index, r.problem) for r in report.problems]
    assert sum(counts.values()) == SOAK_RUNS
    assert counts[REACHED] > 0.8 * SOAK_RUNS  # most faults are recovered from
    assert set(report.fault_counts()) == {"drop", "miss", "slow", "stuck"}


def test_monitoring_is_reproducible_from_the_seed() -> None:
    scenario = Scenario(faults=(Fault("drop", action="Move_Arm", probability=0.05),))
    a, b = monitored(scenario, seed=5), monitored(scenario, seed=5)
    assert a.makespan_s == b.makespan_s and a.faults == b.faults
    assert [replace(i, latency_s=0) for i in a.incidents] == [
        replace(i, latency_s=0) for i in b.incidents
    ]


# -- detection: each fault kind at the first sample after it shows in the readings ----------


def _dispatches(s: RunSummary) -> dict[int, Dispatch]:
    """Each subtask's first dispatch (a recovery that re-uses a subtask keeps its id)."""
    assert s.log is not None
    out: dict[int, Dispatch] = {}
    for m in read_events(s.log):
        if isinstance(m, Dispatch):
            out.setdefault(m.subtask_id, m)
    return out


def _completions(s: RunSummary) -> dict[int, float]:
    """When each subtask first completed (a recovery that re-uses a subtask keeps its id)."""
    assert s.log is not None
    out: dict[int, float] = {}
    for m in read_events(s.log):
        if isinstance(m, SubtaskCompleted):
            out.setdefault(m.subtask_id, m.time_s)
    return out


def test_a_drop_is_detected_at_the_first_sample_in_its_subtask(tmp_path: Path) -> None:
    s = monitored(Scenario(faults=(Fault("drop", step=12, at=0.3),)), runs=tmp_path)
    (fault,) = s.faults
    first = s.incidents[0]
    assert (first.subtask_id, first.check) == (fault.subtask_id, "continuing")
    assert first.condition == "Grasped(Lever)"
    assert 0 < first.time_s - fault.time_s <= MonitorOptions().sample_s
    assert s.completed and s.goal_reached


def test_a_missed_grasp_is_detected_when_its_subtask_ends(tmp_path: Path) -> None:
    s = monitored(Scenario(faults=(Fault("miss", step=3),)), runs=tmp_path)
    (fault,) = s.faults
    first = s.incidents[0]
    assert (first.subtask_id, first.check, first.condition) == (
        fault.subtask_id,
        "add",
        "Grasped(Casing1)",
    )
    assert first.time_s == _completions(s)[fault.subtask_id]
    assert s.completed and s.goal_reached


def test_an_overrun_is_detected_at_the_first_sample_past_the_limit(tmp_path: Path) -> None:
    options = MonitorOptions()
    scenario = Scenario(faults=(Fault("slow", resource="robot", factor=8.0),))
    s = monitored(scenario, runs=tmp_path)
    first = s.incidents[0]
    assert first.check == "time"
    d = _dispatches(s)[first.subtask_id]
    assert d.resource == "robot"
    limit = d.expected_s * (1 + options.time_tolerance)
    late = first.time_s - (d.time_s + limit)
    assert 0 < late <= options.sample_s


@pytest.mark.parametrize(
    ("sensor", "step", "condition"),
    [
        ("tactile", 10, "Grasped(Lever)"),  # stuck at 0 through Grasp(Lever)
        ("gripper_width", 10, "Grasped(Lever)"),  # stuck open at 8 cm: fits Grasped; then
        ("tactile", 12, "Handempty"),  # stuck at 1 from the move on: fails Release's Handempty
    ],
)
def test_a_stuck_sensor_is_diagnosed_and_set_aside(
    sensor: str, step: int, condition: str, tmp_path: Path
) -> None:
    s = monitored(Scenario(faults=(Fault("stuck", sensor=sensor, step=step),)), runs=tmp_path)
    sensor_incidents = [i for i in s.incidents if i.check == "sensor"]
    if sensor == "gripper_width":
        # open at 8 cm, it reads as the report's Grasped {1, >0} wants, and as Handempty's
        # V_2^1 (tactile 0): nothing the V sets check ever fails, so nothing is set aside
        assert not s.incidents and s.goal_reached and not s.disagreements
        return
    (first,) = sensor_incidents
    assert first.condition == condition and sensor in first.detail
    assert s.set_aside == (sensor,)
    assert s.completed and s.goal_reached and not s.disagreements


def test_a_noisy_sensor_is_set_aside_at_its_first_wrong_reading(tmp_path: Path) -> None:
    scenario = Scenario(faults=(Fault("noise", sensor="tactile", sigma=1.0, step=10),))
    s = monitored(scenario, runs=tmp_path)
    (fault,) = s.faults
    assert s.incidents and s.incidents[0].check == "sensor"
    assert s.incidents[0].time_s >= fault.time_s
    assert s.set_aside == ("tactile",)
    assert s.completed and not s.disagreements


def test_an_ignored_drop_is_not_taken_for_a_placed_part() -> None:
    """The human ignores the dropped Lever: the Place that follows cannot have happened, so
    the model must not say the lever is placed -- the Monitor asks again, the human says
    replan, and the job completes in the cell, not just in the model."""
    scenario = Scenario(faults=(Fault("drop", step=12),), answers=("ignore",))
    s = monitored(scenario)
    assert [i.decision for i in s.incidents][:2] == ["ignore", "replan"]
    assert s.completed and s.goal_reached and not s.disagreements


def test_a_run_that_cannot_progress_gives_up_with_a_reason() -> None:
    """A robot 8x slow and a human who always replans, with nothing learned: every attempt
    overruns again; after max_recoveries in a row the run stops and says why."""
    scenario = Scenario(faults=(Fault("slow", resource="robot", factor=8.0),))
    s = monitored(scenario)
    assert not s.completed
    assert s.reason.startswith("gave up after 5 recoveries in a row with no subtask completing")
    assert sum(i.check == "time" for i in s.incidents) == 6
    assert not s.disagreements


def test_learning_during_the_run_moves_work_off_a_slow_resource() -> None:
    """The same run with a learner: the overruns teach the DTA that the robot is slow, the
    revised plans go to the human, and the job completes (3.1, fourth duty)."""
    from symbiont.allocation.learning import Learner

    scenario = Scenario(faults=(Fault("slow", resource="robot", factor=8.0),))
    learner = Learner(RESOURCES)
    monitoring = Monitoring(MODEL, FIXES, MonitorOptions(), scenario)
    s = run_job(JOB, RESOURCES, seed=0, runs=None, monitoring=monitoring, learner=learner)
    assert s.completed and s.goal_reached, s.reason
    overruns = [i for i in s.incidents if i.check == "time"]
    assert 0 < len(overruns) <= MonitorOptions().max_recoveries
    late = [b for b in s.bars if b.start_s > overruns[-1].time_s]
    assert late and sum(b.resource == "human" for b in late) > len(late) / 2
