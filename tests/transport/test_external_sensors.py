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

from pathlib import Path

import pytest
from test_external_robot import FIXES, JOB, MODEL, RESOURCES, SEED, beside, serve
from test_same_run import DROP

from symbiont.bus.log import read_events
from symbiont.bus.messages import Discrepancy, HumanDecision, SensorReading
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
