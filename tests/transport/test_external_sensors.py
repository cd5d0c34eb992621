"""The robot, the sensors and the Monitor as processes: ``symbiont serve robot|sensors|monitor``.

Real subprocesses on loopback Zenoh. The sensors are pushed (issue 11): ``serve sensors``
publishes the readings of the simulated suite at its rate and on every change of its world,
and the run's Automated Monitor judges them by their age (``monitoring.intake``). With the
drop-lever scenario (and fault-free) the run ends as the in-process run does -- the same
completed subtasks in the same order, the same incident -- except that the drop is seen when
the reading changes rather than at the Monitor's next sample (never later). The same holds
with the Automated Monitor in a process of its own too (``serve monitor``, on the pushed
readings).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from test_external_robot import FIXES, JOB, MODEL, RESOURCES, SEED, beside, serve
from test_same_run import DROP

from symbiont.bus.log import read_events
from symbiont.bus.messages import (
    CellState,
    CellStateRequested,
    Discrepancy,
    Dispatch,
    HumanDecision,
    Message,
    ModuleStatus,
    SensorReading,
    SubtaskCompleted,
)
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, run_job
from symbiont.execution.scenario import read_scenario


@pytest.mark.parametrize(
    "external", [("robot", "sensors"), ("robot", "sensors", "monitor")], ids=["sensors", "monitor"]
)
def test_served_modules_end_the_drop_as_the_in_process_run(
    tmp_path: Path, external: tuple[str, ...]
) -> None:
    monitoring = Monitoring(MODEL, FIXES, MonitorOptions(), read_scenario(DROP))
    alone = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "in", monitoring=monitoring)
    endpoint = free_endpoint()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [serve(module, endpoint) for module in external]
        s, outs = beside(
            bus, started, external, seed=SEED, runs=tmp_path / "out", monitoring=monitoring
        )
    assert s.completed and alone.completed, s.reason
    assert [b.subtask_id for b in s.bars] == [b.subtask_id for b in alone.bars]
    assert [b.resource for b in s.bars] == [b.resource for b in alone.bars]
    assert s.log is not None and alone.log is not None
    events = read_events(s.log)
    (pushed,), (sampled,) = (
        [m for m in log if isinstance(m, Discrepancy)] for log in (events, read_events(alone.log))
    )
    assert (pushed.subtask_id, pushed.check, pushed.condition) == (
        sampled.subtask_id, sampled.check, sampled.condition,
    )  # fmt: skip
    assert pushed.time_s <= sampled.time_s  # seen when the reading changed
    decisions = [m.decision for m in events if isinstance(m, HumanDecision)]
    assert decisions == [i.decision for i in alone.incidents] == ["replan"]
    assert all("job completed" in out for out in outs)
    readings = [m for m in events if isinstance(m, SensorReading)]
    assert readings and {m.sender for m in readings} == {"sensors"}
    assert len(s.log.read_bytes().splitlines()) < len(events) - len(readings) / 2  # batches


def test_served_robot_and_sensors_end_a_fault_free_run_as_the_in_process_run(
    tmp_path: Path,
) -> None:
    """Fault-free, the pushed readings raise no alarm: the same subtasks in the same order on
    the same resources, no incident, the same world model at the end (issue 11)."""
    monitoring = Monitoring(MODEL, FIXES, MonitorOptions())
    alone = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "in", monitoring=monitoring)
    endpoint = free_endpoint()
    external = ("robot", "sensors")
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [serve(module, endpoint) for module in external]
        s, outs = beside(
            bus, started, external, seed=SEED, runs=tmp_path / "out", monitoring=monitoring
        )
    assert s.completed and alone.completed, s.reason
    assert [(b.subtask_id, b.resource) for b in s.bars] == [
        (b.subtask_id, b.resource) for b in alone.bars
    ]
    assert not s.incidents and not alone.incidents
    assert s.world_model == alone.world_model
    assert s.log is not None
    assert not [m for m in read_events(s.log) if isinstance(m, Discrepancy)]
    assert all("job completed" in out for out in outs)


@pytest.mark.parametrize(
    "external", [("robot", "sensors"), ("cell", "robot", "sensors")], ids=["run's cell", "served"]
)
def test_a_sensor_process_killed_mid_run_is_noticed_and_a_new_one_reads_the_cell_at_once(
    tmp_path: Path, external: tuple[str, ...]
) -> None:
    """Module gone -> dispatching stopped -> the human told -> back -> resumed; the new
    suite asks the cell (in the run's process, or served) for its state when it joins, and
    pushes readings before anything else is dispatched (it does not wait for a PlanRequested
    that will not come)."""
    endpoint = free_endpoint()
    procs: dict[str, list[subprocess.Popen[str]]] = {m: [] for m in external}
    dispatched = 0

    def watch(m: Message) -> None:
        nonlocal dispatched
        if isinstance(m, Dispatch):
            dispatched += 1
            if dispatched == 5:  # the fifth subtask dispatched: kill the sensors now
                procs["sensors"][0].kill()
                procs["sensors"][0].wait(timeout=30)
        if isinstance(m, ModuleStatus) and not m.present and m.module == "sensors":
            procs["sensors"].append(serve("sensors", endpoint))  # and start a new one

    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        for module in external:
            procs[module].append(serve(module, endpoint))
        monitoring = Monitoring(MODEL, FIXES, MonitorOptions())
        try:
            s, _ = beside(
                bus, [], external, seed=SEED, runs=tmp_path, monitoring=monitoring, watch=watch
            )
        finally:
            for p in (p for started in procs.values() for p in started):
                if p.poll() is None:
                    p.kill()
                p.wait(timeout=30)
                if p.stdout is not None:
                    p.stdout.close()
    assert s.completed, s.reason
    assert len(procs["sensors"]) == 2
    assert s.log is not None
    events = read_events(s.log)
    status = [(i, m) for i, m in enumerate(events) if isinstance(m, ModuleStatus)]
    assert [(m.module, m.present) for _, m in status] == [("sensors", False), ("sensors", True)]
    (lost, _), (back, _) = status
    assert not any(isinstance(m, Dispatch) for m in events[lost:back])  # dispatching stopped
    # the new suite asked the cell and pushed its readings before the run went on
    after = events[back:]
    asked = next(i for i, m in enumerate(after) if isinstance(m, CellStateRequested))
    answered = next(i for i, m in enumerate(after) if isinstance(m, CellState))
    pushed = next(i for i, m in enumerate(after) if isinstance(m, SensorReading))
    going_on = next(i for i, m in enumerate(after) if isinstance(m, Dispatch | SubtaskCompleted))
    assert asked < answered < pushed < going_on
    assert not [m for m in events if isinstance(m, Discrepancy)]  # no false alarm
