"""A whole job in the simulated cell, through the bus (issue 4)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from symbiont.allocation.resources import read_resources
from symbiont.bus.bus import InProcessBus
from symbiont.bus.clock import RealClock, VirtualClock
from symbiont.bus.log import read_events
from symbiont.bus.messages import (
    EXECUTIVE,
    AllocationProposed,
    AllocationRequested,
    ApprovalRequested,
    Dispatch,
    JobCompleted,
    Override,
    ReallocateRequested,
)
from symbiont.execution.convert import tree_data
from symbiont.execution.modules import AllocatorModule
from symbiont.execution.run import RunSummary, replay_world, run_job
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.task_tree import build_task_tree

from conftest import REPO, load_example


def cranfield_run(tmp_path: Path, seed: int = 0, **kw: object) -> RunSummary:
    job = load_example("cranfield")
    assert job.inputs.resources is not None
    return run_job(job, read_resources(job.inputs.resources), seed=seed, runs=tmp_path, **kw)  # type: ignore[arg-type]


def test_cranfield_runs_to_the_goal(tmp_path: Path) -> None:
    s = cranfield_run(tmp_path)
    assert s.completed, s.reason
    assert "Assembled(Benchmark)" in s.world_model
    assert s.world_model == s.true_world  # the model agrees with the simulated world
    assert len(s.bars) == 85  # 119 actions, 34 Find+Move_Arm pairs allocated as one unit
    assert set(s.subtasks_per_resource()) == {"human", "robot"}
    assert all(n > 0 for n in s.subtasks_per_resource().values())


def test_every_subtask_is_dispatched_once_in_plan_order(tmp_path: Path) -> None:
    s = cranfield_run(tmp_path)
    assert s.log is not None
    events = read_events(s.log)
    dispatched = [m.subtask_id for m in events if isinstance(m, Dispatch)]
    assert dispatched == list(range(1, 86))
    plan = GoalStackPlanner().plan(load_example("cranfield").problem)
    elements = [e for m in events if isinstance(m, Dispatch) for e in m.elements]
    assert elements == list(plan.plan)
    (end,) = [m for m in events if isinstance(m, JobCompleted)]
    assert end.makespan_s == pytest.approx(s.makespan_s)
    times = [m.time_s for m in events]
    assert times == sorted(times)  # virtual time never goes back


def test_runs_are_reproducible_from_the_seed(tmp_path: Path) -> None:
    a = cranfield_run(tmp_path / "a", seed=7)
    b = cranfield_run(tmp_path / "b", seed=7)
    c = cranfield_run(tmp_path / "c", seed=8)
    assert a.log and b.log
    # the same messages, but for the header's wall-clock start, and the checkpoint files'
    # names and digests (the state saved names the journal)
    header_a, *rest_a = map(_without_file, a.log.read_text().splitlines())
    header_b, *rest_b = map(_without_file, b.log.read_text().splitlines())
    assert rest_a == rest_b
    assert _without_start(header_a) == _without_start(header_b)
    assert a.makespan_s == b.makespan_s != c.makespan_s


def _without_file(line: str) -> str:
    data = json.loads(line)
    if data["type"] != "Checkpoint":
        return line
    assert data.pop("file") and data.pop("sha256")
    return json.dumps(data)


def _without_start(line: str) -> dict[str, object]:
    data = json.loads(line)
    assert data.pop("started_utc")
    assert data.pop("run_id")  # the log's name: its wall-clock start
    return data


def test_the_event_log_replays_to_the_final_world_model(tmp_path: Path) -> None:
    s = cranfield_run(tmp_path, seed=3)
    assert s.log is not None
    assert replay_world(read_events(s.log)) == s.world_model


def test_the_humans_override_is_executed(tmp_path: Path) -> None:
    asked: list[ApprovalRequested] = []

    def approver(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        asked.append(request)
        if len(asked) > 1:  # the revised plan is asked again (3.3): approved as it stands
            return True, ()
        first = request.assignments[0]
        other = "robot" if first.resource == "human" else "human"
        return True, (Override(subtask_id=first.subtask_id, resource=other),)

    baseline = cranfield_run(tmp_path / "a")
    s = cranfield_run(tmp_path / "b", approver=approver)
    assert s.completed
    assert s.bars[0].resource != baseline.bars[0].resource
    assert len(asked) == 2 and asked[1].note.startswith("revised with")


def test_a_rejected_allocation_aborts_the_job(tmp_path: Path) -> None:
    s = cranfield_run(tmp_path, approver=lambda request: (False, ()))
    assert not s.completed and "not approved" in s.reason
    assert s.bars == ()


def _allocated_cranfield() -> tuple[InProcessBus, AllocationProposed]:
    """A DTA on a bus that has allocated the Cranfield plan, and its proposal."""
    job = load_example("cranfield")
    assert job.inputs.resources is not None
    resources = read_resources(job.inputs.resources)
    plan = GoalStackPlanner().plan(job.problem)
    tree = build_task_tree(job.name, plan.steps, job.groupings)
    bus, clock = InProcessBus(), VirtualClock()
    AllocatorModule(bus, clock, resources, "min-time-handover")
    first = bus.request(AllocationRequested(time_s=0, sender=EXECUTIVE, task_tree=tree_data(tree)))
    assert isinstance(first, AllocationProposed)
    return bus, first


def test_reallocation_recomputes_the_rest() -> None:
    bus, first = _allocated_cranfield()
    target = first.assignments[9]
    other = "robot" if target.resource == "human" else "human"
    again = bus.request(
        ReallocateRequested(
            time_s=0, sender="automated_monitor", subtask_id=target.subtask_id, to_resource=other
        )
    )
    assert isinstance(again, AllocationProposed)
    assert again.assignments[0].subtask_id == target.subtask_id
    assert again.assignments[0].resource == other
    assert [a.subtask_id for a in again.assignments] == list(range(target.subtask_id, 86))


def test_reallocating_to_a_resource_that_cannot_restarts_it_where_it_was() -> None:
    """Complete_Assembly is the human's alone: "reallocate" keeps it on the human."""
    bus, first = _allocated_cranfield()
    last = first.assignments[-1]
    assert last.resource == "human"
    again = bus.request(
        ReallocateRequested(time_s=0, sender="automated_monitor", subtask_id=last.subtask_id)
    )
    assert isinstance(again, AllocationProposed)
    assert [(a.subtask_id, a.resource) for a in again.assignments] == [(last.subtask_id, "human")]


def test_disassembly_runs_too(tmp_path: Path) -> None:
    job = load_example("cranfield-disassembly")
    assert job.inputs.resources is not None
    s = run_job(job, read_resources(job.inputs.resources), runs=tmp_path)
    assert s.completed and "Disassembled(Benchmark)" in s.world_model


def test_realtime_clock_runs_the_same_job(tmp_path: Path) -> None:
    s = cranfield_run(tmp_path, clock=RealClock(1e6))
    assert s.completed


def test_run_command_prints_a_summary_and_draws_the_gantt(tmp_path: Path) -> None:
    gantt, report = tmp_path / "gantt.png", tmp_path / "report.json"
    proc = subprocess.run(
        [sys.executable, "-m", "symbiont", "run", "examples/cranfield", "--approve",
         "--gantt", str(gantt), "--report", str(report), "--runs", str(tmp_path / "runs")],
        capture_output=True, text=True, cwd=REPO,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "Cranfield Benchmark assembly: completed" in proc.stdout
    assert "handovers" in proc.stdout
    assert gantt.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(report.read_text())
    assert data["completed"] and set(data["per_resource"]) == {"human", "robot"}
    assert len(data["subtasks"]) == 85
    assert list((tmp_path / "runs").glob("*.jsonl"))


def test_run_without_approval_and_no_terminal_says_how(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "symbiont", "run", "examples/cranfield", "--runs", str(tmp_path)],
        capture_output=True, text=True, cwd=REPO, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert proc.returncode == 2
    assert "--approve" in proc.stderr and "Traceback" not in proc.stderr


def test_observations_name_their_run_and_their_line_in_the_event_log(tmp_path: Path) -> None:
    """What issue 12's resume needs: each observation's (run id, message number) is the event
    log's name and the number of the SubtaskCompleted it was read from among the log's
    messages (the journal's ``Checkpoint`` records are not messages)."""
    from symbiont.allocation.learning import Learner

    job = load_example("cranfield")
    assert job.inputs.resources is not None
    resources = read_resources(job.inputs.resources)
    learner = Learner(resources)
    s = run_job(job, resources, runs=tmp_path, learner=learner)
    assert s.log is not None and s.run_id == s.log.stem
    records = [json.loads(line) for line in s.log.read_text().splitlines()]
    assert records[0]["run_id"] == s.run_id
    messages = [r for r in records if r["type"] != "Checkpoint"]
    assert len(messages) < len(records)  # the run took checkpoints
    assert len(learner.observations) == 85
    for o in learner.observations:
        record = messages[o.message - 1]
        assert o.run == s.run_id and record["type"] == "SubtaskCompleted"
        assert (record["resource"], record["actual_s"]) == (o.resource, o.seconds)
