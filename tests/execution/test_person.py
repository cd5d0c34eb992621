"""A person performs the human's subtasks (``--human web`` without the page): Done applies
the subtask's effects to the simulated cell, Failed goes to the Monitor as a problem."""

from __future__ import annotations

from pathlib import Path

from symbiont.allocation.resources import read_resources
from symbiont.bus.clock import PacedClock
from symbiont.bus.log import read_events
from symbiont.bus.messages import (
    Dispatch,
    HumanDecisionRequested,
    Message,
    PlanRevised,
    SubtaskCompleted,
    SubtaskFailed,
)
from symbiont.execution.cell import Inbox
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.person import PersonResource
from symbiont.execution.run import Monitoring, RunSummary, run_job
from symbiont.execution.scenario import Scenario
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from conftest import EXAMPLES, load_example

JOB = load_example("cranfield")
RESOURCES = read_resources(JOB.inputs.resources)  # type: ignore[arg-type]
MODEL = read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")
FIXES = read_plan_fixes(
    EXAMPLES / "cranfield" / "recovery.toml", JOB.problem.types, JOB.problem.rules
)


def _run(tmp_path: Path, fail_once: bool, answer: str) -> tuple[RunSummary, list[str]]:
    """Cranfield with a person doing the human's subtasks at once: every one Done, but the
    first one Failed when ``fail_once``; the Monitor's questions answered ``answer``."""
    inbox = Inbox()
    people: list[PersonResource] = []
    said: list[str] = []

    def watch(m: Message) -> None:
        if isinstance(m, Dispatch) and m.resource == "human":
            person = people[0]
            if fail_once and not any(s.startswith("failed") for s in said):
                said.append(f"failed {m.subtask_id}")
                inbox.post(lambda: person.failed(m.subtask_id, "could not reach it"))
            else:
                said.append(f"done {m.subtask_id}")
                inbox.post(lambda: person.done(m.subtask_id))

    summary = run_job(
        JOB,
        RESOURCES,
        clock=PacedClock(1000.0),
        runs=tmp_path,
        watch=watch,
        monitoring=Monitoring(MODEL, FIXES, MonitorOptions(), Scenario()),
        decider=lambda request: answer,
        inbox=inbox,
        people={"human": people.append},
    )
    return summary, said


def test_every_done_applies_its_effects_and_the_job_completes(tmp_path: Path) -> None:
    s, said = _run(tmp_path, fail_once=False, answer="replan")
    assert s.completed, s.reason
    assert s.goal_reached  # the person's Done changed the simulated cell
    assert not s.incidents and not s.disagreements
    human = [b for b in s.bars if b.resource == "human"]
    assert len(human) == len(said) > 0


def test_a_failed_subtask_goes_to_the_monitor_and_is_reallocated(tmp_path: Path) -> None:
    s, said = _run(tmp_path, fail_once=True, answer="reallocate")
    assert s.completed, s.reason
    failed = int(said[0].split()[1])
    (incident,) = s.incidents
    assert (incident.check, incident.subtask_id, incident.decision) == (
        "failed",
        failed,
        "reallocate",
    )
    assert s.log is not None
    events = read_events(s.log)
    (gave_up,) = [m for m in events if isinstance(m, SubtaskFailed)]
    assert gave_up.subtask_id == failed and gave_up.reason == "could not reach it"
    (asked,) = [m for m in events if isinstance(m, HumanDecisionRequested)]
    assert asked.problem.startswith(f"subtask {failed} failed on human")
    (revised,) = [m for m in events if isinstance(m, PlanRevised)]
    assert revised.kind == "reallocate"
    done = [m for m in events if isinstance(m, SubtaskCompleted) and m.subtask_id == failed]
    assert [m.resource for m in done] == ["robot"]


def test_ignore_tries_the_failed_subtask_again(tmp_path: Path) -> None:
    s, said = _run(tmp_path, fail_once=True, answer="ignore")
    assert s.completed, s.reason
    failed = int(said[0].split()[1])
    assert said[1] == f"done {failed}"  # dispatched to the person again
    (incident,) = s.incidents
    assert incident.recovery == "tried again on human"
    assert s.log is not None
    (again,) = [
        m
        for m in read_events(s.log)
        if isinstance(m, Dispatch) and m.subtask_id == failed and m.attempt == 2
    ]
    assert again.resource == "human"
