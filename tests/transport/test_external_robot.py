"""The robot as a process of its own: ``symbiont serve robot`` beside the run (issue 11).

Real subprocesses on loopback Zenoh, each test on a port of its own. With the same job,
scenario and seed the run with an external robot ends as the in-process run does; a robot
that is killed mid-run is noticed (dispatching stops, the human is told) and the run goes on
when it is back.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from test_same_run import DROP, outcome

from symbiont.allocation.resources import read_resources
from symbiont.bus.log import read_events
from symbiont.bus.messages import Dispatch, JobCompleted, Message, ModuleStatus, RunStarted
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, RunSummary, run_job
from symbiont.execution.scenario import Scenario, read_scenario
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from conftest import EXAMPLES, load_example

JOB = load_example("cranfield")
RESOURCES = read_resources(JOB.inputs.resources)  # type: ignore[arg-type]
MODEL = read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")
FIXES = read_plan_fixes(
    EXAMPLES / "cranfield" / "recovery.toml", JOB.problem.types, JOB.problem.rules
)
SEED = 3


def serve(module: str, endpoint: str, *extra: str) -> subprocess.Popen[str]:
    """``symbiont serve MODULE`` of the Cranfield job, connected to ``endpoint`` (``extra``:
    more of its command line)."""
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "symbiont.interface.cli",
            "serve",
            module,
            str(EXAMPLES / "cranfield"),
            "--connect",
            endpoint,
            "--cell",
            "cranfield",
            "--seed",
            str(SEED),
            *extra,
        ],  # fmt: skip
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def serve_robot(endpoint: str) -> subprocess.Popen[str]:
    return serve("robot", endpoint)


def beside(
    bus: ZenohBus, started: list[subprocess.Popen[str]], modules: tuple[str, ...], **run: Any
) -> tuple[RunSummary, list[str]]:
    """The Cranfield run on ``bus`` with ``modules`` external, once they are present, and
    the output of the processes ``started`` beside it (killed if they outlive it)."""
    try:
        wait_present(bus, modules)
        s = run_job(JOB, RESOURCES, bus=bus, external=modules, **run)
        return s, [p.communicate(timeout=60)[0] for p in started]
    finally:
        for p in started:
            if p.poll() is None:
                p.kill()
                p.wait()


@pytest.fixture
def robots() -> Iterator[list[subprocess.Popen[str]]]:
    started: list[subprocess.Popen[str]] = []
    yield started
    for p in started:
        if p.poll() is None:
            p.kill()
        p.wait(timeout=30)
        if p.stdout is not None:
            p.stdout.close()


def wait_present(bus: ZenohBus, modules: tuple[str, ...]) -> bool:
    """Whether ``modules`` announced themselves within 600 rounds of 0.1 s (a Python process
    starting on a loaded machine: bounded by rounds, not by time)."""
    for _ in range(600):
        if set(modules) <= bus.present():
            return True
        bus.wait(0.1)
    return False


def wait_for_robot(bus: ZenohBus) -> None:
    if not wait_present(bus, ("robot",)):
        raise AssertionError("the robot never announced itself")


def monitoring(scenario: Scenario) -> Monitoring:
    return Monitoring(MODEL, FIXES, MonitorOptions(), scenario)


def external_run(
    scenario: Scenario,
    runs: Path,
    robots: list[subprocess.Popen[str]],
    watch: object = None,
    endpoint: str | None = None,
) -> RunSummary:
    endpoint = endpoint or free_endpoint()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        robots.append(serve_robot(endpoint))
        wait_for_robot(bus)
        return run_job(
            JOB, RESOURCES, seed=SEED, runs=runs, monitoring=monitoring(scenario), bus=bus,
            external=("robot",), watch=watch,  # type: ignore[arg-type]
        )  # fmt: skip


@pytest.mark.parametrize("scenario", ["fault-free", "drop-lever"])
def test_the_run_with_an_external_robot_is_the_in_process_run(
    scenario: str, tmp_path: Path, robots: list[subprocess.Popen[str]]
) -> None:
    chosen = read_scenario(DROP) if scenario == "drop-lever" else Scenario()
    local = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "a", monitoring=monitoring(chosen))
    remote = external_run(chosen, tmp_path / "b", robots)
    assert local.completed and remote.completed
    mine, theirs = outcome(remote), outcome(local)
    # the same subtasks, by the same resources, at the same virtual times, the same world
    # and decisions; the count of messages may differ (the robot's are counted as they come)
    for key in ("completed", "world_model", "true_world", "bars", "times", "decisions", "faults"):
        assert mine[key] == theirs[key], key
    assert robots[0].wait(timeout=60) == 0
    assert robots[0].stdout is not None
    assert "robot: job completed at" in robots[0].stdout.read()
    assert remote.log is not None
    header = read_events(remote.log)[0]
    assert isinstance(header, RunStarted) and "robot" not in header.processes[0].modules


def test_a_robot_killed_mid_run_is_noticed_and_the_run_resumes_when_it_is_back(
    tmp_path: Path, robots: list[subprocess.Popen[str]]
) -> None:
    endpoint = free_endpoint()
    to_robot = 0

    def watch(m: Message) -> None:
        nonlocal to_robot
        if isinstance(m, Dispatch) and m.resource == "robot":
            to_robot += 1
            if to_robot == 5:  # the fifth subtask dispatched to the robot: kill it now
                robots[0].kill()
                robots[0].wait(timeout=30)
        if isinstance(m, ModuleStatus) and not m.present:
            robots.append(serve_robot(endpoint))  # and start a new one

    s = external_run(Scenario(), tmp_path, robots, watch, endpoint)
    assert s.completed, s.reason
    assert s.goal_reached
    assert s.log is not None
    events = read_events(s.log)
    lost = next(i for i, m in enumerate(events) if isinstance(m, ModuleStatus) and not m.present)
    back = next(i for i, m in enumerate(events) if isinstance(m, ModuleStatus) and m.present)
    assert lost < back
    # nothing was dispatched while the robot was gone, and the killed subtask went again
    assert not any(isinstance(m, Dispatch) for m in events[lost:back])
    again = next(m for m in events[back:] if isinstance(m, Dispatch))
    killed = [m for m in events[:lost] if isinstance(m, Dispatch)][-1]
    assert (again.subtask_id, again.attempt) == (killed.subtask_id, killed.attempt + 1)
    assert isinstance(events[-1], JobCompleted)
