"""Same job, scenario and seed, any transport: the same run (issue 11, "Same run").

The in-process run and the run with every module on Zenoh in one process end in the same
world model, with the same subtasks completed in the same order by the same resources, the
same faults and the same decisions; the event log says which transport carried it.
"""

from __future__ import annotations

from pathlib import Path

import msgspec
import pytest

from symbiont.allocation.resources import read_resources
from symbiont.bus.log import read_events
from symbiont.bus.messages import Checkpoint, RunStarted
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
DROP = EXAMPLES / "cranfield" / "scenarios" / "drop-lever.toml"


def run(scenario: Scenario, runs: Path, bus: ZenohBus | None = None) -> RunSummary:
    monitoring = Monitoring(MODEL, FIXES, MonitorOptions(), scenario)
    return run_job(JOB, RESOURCES, seed=3, runs=runs, monitoring=monitoring, bus=bus)


def outcome(s: RunSummary) -> dict[str, object]:
    """What must agree: everything but wall-clock figures."""
    return {
        "completed": s.completed,
        "reason": s.reason,
        "world_model": s.world_model,
        "true_world": s.true_world,
        "bars": [(b.subtask_id, b.name, b.resource, b.outcome) for b in s.bars],
        "times": [(b.start_s, b.end_s) for b in s.bars],  # virtual time: exact
        "decisions": [
            (i.subtask_id, i.check, i.condition, i.decision, i.recovery) for i in s.incidents
        ],
        "faults": s.faults,
        "messages": s.messages,
    }


@pytest.mark.parametrize("scenario", ["fault-free", "drop-lever"])
def test_the_zenoh_run_in_one_process_is_the_in_process_run(scenario: str, tmp_path: Path) -> None:
    chosen = read_scenario(DROP) if scenario == "drop-lever" else Scenario()
    local = run(chosen, tmp_path / "in-process")
    endpoint = free_endpoint()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        zenoh_run = run(chosen, tmp_path / "zenoh", bus)
    assert local.completed
    if scenario == "drop-lever":
        assert [i.decision for i in local.incidents] == ["replan"]
    assert outcome(zenoh_run) == outcome(local)
    assert zenoh_run.log is not None and local.log is not None
    zenoh_events = read_events(zenoh_run.log)
    local_events = read_events(local.log)
    header = zenoh_events[0]
    assert isinstance(header, RunStarted)
    assert header.transport == f"zenoh cell cranfield (listen {endpoint})"
    assert "robot" in header.processes[0].modules and header.processes[0].pid > 0
    # message for message the same, but for the header and the recovery latency; the
    # in-process run's journal also holds its checkpoints (a Zenoh run is not checkpointed)
    strip = {"latency_s": 0.0}
    assert [
        msgspec.structs.replace(m, **{k: v for k, v in strip.items() if hasattr(m, k)})
        for m in zenoh_events[1:]
    ] == [
        msgspec.structs.replace(m, **{k: v for k, v in strip.items() if hasattr(m, k)})
        for m in local_events[1:]
        if not isinstance(m, Checkpoint)
    ]
