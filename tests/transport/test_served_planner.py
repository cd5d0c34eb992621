"""The Job Planner and the DTA as processes: ``symbiont serve planner|allocator`` (issue 11).

Their requests (``PlanRequested``; ``AllocationRequested``, ``AllocationOverridden``,
``ReallocateRequested``) cross processes as request/reply messages matched by correlation
id. With the same job, scenario and seed the run that asks a served planner and a served
allocator ends as the in-process run: the same world, subtasks, times, faults and decisions
(the drop-lever's plan fix is allocated by the served DTA). Real subprocesses on loopback.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from test_external_robot import JOB, RESOURCES, SEED, beside, monitoring, serve
from test_same_run import DROP, outcome
from test_served_cell import AGREE

from symbiont.bus.log import read_events
from symbiont.bus.messages import AllocationProposed, HumanDecision, PlanReady, RunStarted
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.run import run_job
from symbiont.execution.scenario import Scenario, read_scenario


@pytest.mark.parametrize("scenario", ["fault-free", "drop-lever"])
def test_the_run_with_a_served_planner_and_allocator_is_the_in_process_run(
    scenario: str, tmp_path: Path
) -> None:
    chosen = read_scenario(DROP) if scenario == "drop-lever" else Scenario()
    local = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "in", monitoring=monitoring(chosen))
    endpoint = free_endpoint()
    external = ("planner", "allocator")
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [serve(m, endpoint) for m in external]
        s, outs = beside(
            bus, started, external, seed=SEED, runs=tmp_path / "out", monitoring=monitoring(chosen)
        )
    assert local.completed, local.reason
    mine, theirs = outcome(s), outcome(local)
    for key in (*AGREE, "times"):
        assert mine[key] == theirs[key], key
    assert all("job completed" in out for out in outs), outs
    assert s.log is not None
    events = read_events(s.log)
    header = events[0]
    assert isinstance(header, RunStarted)
    assert not set(external) & set(header.processes[0].modules)
    proposals = [m for m in events if isinstance(m, AllocationProposed)]
    assert [type(m).__name__ for m in events if isinstance(m, PlanReady)] == ["PlanReady"]
    assert len(proposals) == (2 if scenario == "drop-lever" else 1)  # the plan fix's too


@pytest.mark.parametrize(
    "external",
    [
        ("planner", "allocator", "cell", "monitor"),
        ("planner", "allocator", "cell", "robot", "sensors", "monitor"),
    ],
    ids=["four", "six"],
)
def test_with_every_module_served_the_run_is_the_executive_and_the_human(
    external: tuple[str, ...], tmp_path: Path
) -> None:
    """Every module but the executive (which owns the clock) and the human interface in a
    process of its own: the drop is found, the human asked, the plan fixed, as in-process."""
    chosen = read_scenario(DROP)
    local = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "in", monitoring=monitoring(chosen))
    endpoint = free_endpoint()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [serve("cell", endpoint, "--scenario", str(DROP))]
        started += [serve(m, endpoint) for m in external if m != "cell"]
        s, outs = beside(
            bus, started, external, seed=SEED, runs=tmp_path / "out", monitoring=monitoring(chosen)
        )
    assert s.completed, s.reason
    mine, theirs = outcome(s), outcome(local)
    for key in ("completed", "world_model", "true_world", "faults"):
        assert mine[key] == theirs[key], key
    assert [(b.subtask_id, b.resource) for b in s.bars] == [
        (b.subtask_id, b.resource) for b in local.bars
    ]
    assert s.log is not None
    events = read_events(s.log)
    decisions = [m.decision for m in events if isinstance(m, HumanDecision)]
    assert decisions == [i.decision for i in local.incidents] == ["replan"]
    header = events[0]
    assert isinstance(header, RunStarted)
    assert set(header.processes[0].modules) == {"executive", "human"}
    assert all("job completed" in out for out in outs), outs


@pytest.mark.parametrize("scenario", ["fault-free", "drop-lever"])
def test_the_run_that_follows_a_served_executive_is_the_in_process_run(
    scenario: str, tmp_path: Path
) -> None:
    """The executive owns the clock: served (``serve executive``), it is the clock's master
    and the run's process follows it, with every other module in it. The drop-lever run
    once diverged before the modules the clock waits for included the run's header's list
    (docs/decisions.md, "The executive in a process of its own"); 190 runs since, none."""
    chosen = read_scenario(DROP) if scenario == "drop-lever" else Scenario()
    local = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "in", monitoring=monitoring(chosen))
    endpoint = free_endpoint()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [serve("executive", endpoint)]
        s, outs = beside(
            bus, started, ("executive",), seed=SEED, runs=tmp_path / "out",
            monitoring=monitoring(chosen),
        )  # fmt: skip
    assert s.completed, s.reason
    mine, theirs = outcome(s), outcome(local)
    for key in (*AGREE, "times"):
        assert mine[key] == theirs[key], key
    if scenario == "drop-lever":
        assert [i.decision for i in s.incidents] == ["replan"]
    assert "executive: job completed at" in outs[0], outs
    assert s.log is not None
    events = read_events(s.log)
    header = events[0]
    assert isinstance(header, RunStarted) and "executive" not in header.processes[0].modules
