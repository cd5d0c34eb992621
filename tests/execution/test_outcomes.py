"""A run tells the truth (issue 10): one outcome, the goal checked at the end of the plan,
one numbering, the Monitor's question with its content, who decided."""

from __future__ import annotations

from pathlib import Path

import pytest

from symbiont.allocation.resources import read_resources
from symbiont.bus.bus import InProcessBus
from symbiont.bus.clock import VirtualClock
from symbiont.bus.log import read_events
from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    Discrepancy,
    Dispatch,
    HumanDecision,
    HumanDecisionRequested,
    PlanRevised,
)
from symbiont.execution.modules import HumanInterface, approve_all
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, RunSummary, run_job
from symbiont.execution.scenario import Fault, Scenario, read_scenario
from symbiont.execution.soak import soak
from symbiont.exitcodes import Outcome
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from conftest import EXAMPLES, load_example, symbiont

JOB = load_example("cranfield")
RESOURCES = read_resources(JOB.inputs.resources)  # type: ignore[arg-type]
MODEL = read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")
FIXES = read_plan_fixes(
    EXAMPLES / "cranfield" / "recovery.toml", JOB.problem.types, JOB.problem.rules
)
DROP = Fault("drop", step=12)
DROP_LEVER = EXAMPLES / "cranfield" / "scenarios" / "drop-lever.toml"


def monitored(scenario: Scenario, runs: Path | None = None, watch: bool = True) -> RunSummary:
    monitoring = Monitoring(MODEL, FIXES, MonitorOptions(), scenario, watch=watch)
    return run_job(JOB, RESOURCES, runs=runs, monitoring=monitoring)


def test_ignoring_a_drop_to_the_end_asks_at_the_goal_and_aborts(tmp_path: Path) -> None:
    s = monitored(Scenario((DROP,), (), "ignore"), runs=tmp_path)
    assert s.outcome is Outcome.ABORTED and not s.completed
    assert s.reason == "goal not reached, accepted by the script"
    last = s.incidents[-1]
    assert (last.check, last.condition, last.decision) == ("goal", "Assembled(Benchmark)", "ignore")
    assert s.log is not None
    events = read_events(s.log)
    assert any(isinstance(m, Discrepancy) and m.check == "goal" for m in events)
    (question,) = [m for m in events if isinstance(m, HumanDecisionRequested) and m.check == "goal"]
    assert "ignore" in question.options and "reallocate" not in question.options
    assert question.problem.startswith("at the end of the plan, the goal Assembled(Benchmark)")


def test_replan_at_the_goal_check_reaches_the_goal() -> None:
    # four ignores take the run to the end of the plan with the Lever on the floor
    s = monitored(Scenario((DROP,), ("ignore",) * 4, "replan"))
    goal = [i for i in s.incidents if i.check == "goal"]
    assert s.completed, s.reason
    assert s.goal_reached
    assert all(i.decision == "replan" for i in goal)


def test_the_soak_sample_ends_completed_or_aborted_with_a_reason() -> None:
    report = soak(JOB, RESOURCES, Monitoring(MODEL, FIXES), runs=25, seed=7)
    for run in report.runs:
        s = run.summary
        assert s is not None, run.error
        assert s.outcome in (Outcome.COMPLETED, Outcome.ABORTED)
        assert s.completed == s.goal_reached  # completed only with the goal in the cell
        assert s.completed or s.reason
        assert "plan ran out" not in s.reason
    assert not report.problems


def test_one_numbering_through_a_recovery(tmp_path: Path) -> None:
    s = monitored(read_scenario(DROP_LEVER), runs=tmp_path)
    assert s.log is not None
    events = read_events(s.log)
    dispatched = [(m.subtask_id, m.label or str(m.subtask_id), m.attempt) for m in events
                  if isinstance(m, Dispatch)]  # fmt: skip
    # the plan fix's two subtasks are revisions of subtask 8; 8 is tried again, under its id
    assert dispatched[7:11] == [(8, "8", 1), (86, "8.1", 1), (87, "8.2", 1), (8, "8", 2)]
    assert [d[0] for d in dispatched[11:]] == list(range(9, 86))
    (revised,) = [m for m in events if isinstance(m, PlanRevised)]
    assert [(t.id, t.revision_of) for t in revised.task_tree.subtasks[:3]] == [
        (86, 8), (87, 8), (8, None)
    ]  # fmt: skip
    assert s.label(86) == "8.1"


def test_steps_keep_their_first_plan_numbers_after_a_recovery() -> None:
    # the second drop's fix goes in before step 39, Find(Casing_1_top_left_hole>Hover_pos),
    # as the first plan numbers it -- not by its place in the revised plan (32)
    s = monitored(Scenario((DROP, Fault("drop", step=40)), ("replan", "replan")))
    first, second = s.incidents
    assert "inserted before step 11 Find(Jig_axis)" in first.recovery
    assert "inserted before step 39 Find(Casing_1_top_left_hole>Hover_pos)" in second.recovery
    assert s.completed


def test_the_monitors_question_names_the_subtask_readings_and_choices(tmp_path: Path) -> None:
    s = monitored(read_scenario(DROP_LEVER), runs=tmp_path)
    assert s.log is not None
    (q,) = [m for m in read_events(s.log) if isinstance(m, HumanDecisionRequested)]
    assert (q.subtask_id, q.label, q.check, q.condition) == (8, "8", "continuing", "Grasped(Lever)")
    assert q.name == "Find(Jig_axis) + Move_Arm(Curr_Loc,Jig_axis>Hover_pos)"
    readings = {r.sensor: (r.expected, r.actual, r.agrees) for r in q.readings}
    assert readings["tactile"] == ("1", "0", False)
    assert 0 < q.elapsed_s < q.expected_s
    # a drop is no fault of the resource: reallocating cannot help, so it is not offered
    assert q.options == ("replan", "ignore")
    replan = q.choices[0]
    assert "dropped(Lever)" in replan.effect
    assert replan.steps == ("Find(Lever)", "Move_Arm(Curr_Loc,Lever:Hover_pos)", "Grasp(Lever)")
    assert "precondition condition" not in q.problem


def test_an_overrun_offers_reallocation_to_the_other_resource(tmp_path: Path) -> None:
    s = monitored(Scenario((Fault("slow", resource="robot", factor=8.0),), ("reallocate",)),
                  runs=tmp_path)  # fmt: skip
    assert s.log is not None
    q = next(m for m in read_events(s.log) if isinstance(m, HumanDecisionRequested))
    assert q.check == "time" and q.resource == "robot"
    (move,) = [c for c in q.choices if c.decision == "reallocate"]
    assert move.to_resource == "human"
    assert s.incidents[0].decided_by == "script"


def test_one_choice_only_is_the_systems() -> None:
    bus, clock = InProcessBus(), VirtualClock()
    asked: list[HumanDecisionRequested] = []
    HumanInterface(bus, clock, approve_all, lambda r: asked.append(r) or "replan")  # type: ignore[func-returns-value]
    reply = bus.request(
        HumanDecisionRequested(
            time_s=0.0, sender=AUTOMATED_MONITOR, subtask_id=3, resource="robot",
            problem="p", options=("ignore",),
        )
    )  # fmt: skip
    assert isinstance(reply, HumanDecision)
    assert (reply.decision, reply.decided_by) == ("ignore", "system")
    assert asked == []  # nobody was asked


def test_a_scenario_without_the_monitor_is_injected_unwatched(tmp_path: Path) -> None:
    s = monitored(read_scenario(DROP_LEVER), watch=False)
    assert s.faults and not s.incidents and not s.monitored
    assert not s.completed and "does not hold in the simulated cell" in s.reason
    done = symbiont("run", "examples/cranfield", "--approve", "--no-monitor", "--scenario",
                    str(DROP_LEVER), "--runs", str(tmp_path))  # fmt: skip
    assert done.returncode == 1, done.stderr
    assert "unmonitored (--no-monitor)" in done.stdout
    assert "human:" not in done.stdout  # nobody was asked


def test_piped_answers_that_run_out_abort_with_that_reason(tmp_path: Path) -> None:
    done = symbiont("run", "examples/cranfield", "--approve", "--decide", "ask", "--scenario",
                    str(DROP_LEVER), "--runs", str(tmp_path), stdin="ignore\n")  # fmt: skip
    assert done.returncode == 1, done.stderr
    assert "the answers on standard input ran out" in done.stdout
    assert "tactile: expected 1, read 0" in done.stdout


def test_a_flag_that_cannot_take_effect_is_refused(tmp_path: Path) -> None:
    done = symbiont("run", "examples/cranfield", "--approve", "--no-monitor", "--decide", "ask",
                    "--runs", str(tmp_path))  # fmt: skip
    assert done.returncode == 2
    assert "--decide has no effect" in done.stderr
    assert not list(tmp_path.glob("*.jsonl"))


@pytest.mark.parametrize(
    ("flags", "said"),
    [
        (["--connect", "tcp/127.0.0.1:7447"], "--connect has no effect: the modules are on one"),
        (["--cell", "c"], "--cell has no effect"),
        (["--bus", "zenoh", "--wait", "5"], "--wait has no effect: no module is external"),
        (["--port", "9000"], "--port has no effect: no web page is served (--web)"),
        (["--token", "t"], "--token has no effect"),
    ],
)
def test_a_transport_or_web_flag_of_another_mode_is_refused(
    flags: list[str], said: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from symbiont.interface.cli import main

    job = str(EXAMPLES / "cranfield")
    assert main(["run", job, "--approve", *flags, "--runs", str(tmp_path)]) == 2
    assert said in capsys.readouterr().err
    assert not list(tmp_path.glob("*.jsonl"))


def test_a_scenario_step_the_plan_does_not_have_is_bad_input(tmp_path: Path) -> None:
    scenario = tmp_path / "far.toml"
    scenario.write_text('[[faults]]\nkind = "drop"\nstep = 500\n')
    done = symbiont("run", "examples/cranfield", "--approve", "--scenario", str(scenario),
                    "--runs", str(tmp_path))  # fmt: skip
    assert done.returncode == 2
    assert done.stderr.endswith(
        f"{scenario}:3:8: expected a plan step in [1, 119] for step, found 500"
        " (the plan has 119 actions)\n"
    )


def test_a_fault_that_did_not_happen_is_said_so(tmp_path: Path) -> None:
    """A scenario's drop while nothing is held, and one at a step a shorter plan never has
    reached, did not happen: the run says so, rather than let the user think the Monitor
    handled them (issue 10)."""
    nothing_held = Fault("drop", step=1)  # Find(Casing1): the hand is empty
    s = monitored(Scenario((nothing_held, DROP), (), "replan"))
    assert s.completed
    assert s.faults_not_happened == (
        "the drop at 0.5 of subtask 1 (step 1) did not happen: nothing was held",
    )
    assert [f.kind for f in s.faults] == ["drop"]  # step 12's did
    (tmp_path / "s.toml").write_text('[[faults]]\nkind = "drop"\nstep = 1\n', encoding="utf-8")
    done = symbiont("run", "examples/cranfield", "--approve", "--scenario",
                    str(tmp_path / "s.toml"), "--runs", str(tmp_path))  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "scenario: the drop at 0.5 of subtask 1 (step 1) did not happen" in done.stdout
