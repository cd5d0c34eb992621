"""The robot and the sensors as processes of their own: ``symbiont serve robot|sensors``.

Real subprocesses on loopback Zenoh. The sensors are pushed (issue 11): ``serve sensors``
publishes the readings of the simulated suite at its rate and on every change of its world,
and the run's Automated Monitor judges them by their age (``monitoring.intake``). With the
drop-lever scenario the run ends as the in-process run does -- the same completed subtasks
in the same order, the same incident -- except that the drop is seen when the reading
changes rather than at the Monitor's next sample (never later).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from test_external_robot import FIXES, JOB, MODEL, RESOURCES, SEED
from test_same_run import DROP

from symbiont.bus.log import read_events
from symbiont.bus.messages import SensorReading
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, run_job
from symbiont.execution.scenario import read_scenario

from conftest import EXAMPLES


def serve(module: str, endpoint: str) -> subprocess.Popen[str]:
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
        ],  # fmt: skip
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def test_served_robot_and_sensors_end_the_drop_as_the_in_process_run(tmp_path: Path) -> None:
    monitoring = Monitoring(MODEL, FIXES, MonitorOptions(), read_scenario(DROP))
    alone = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "in", monitoring=monitoring)
    endpoint = free_endpoint()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [serve("robot", endpoint), serve("sensors", endpoint)]
        try:
            for _ in range(600):
                if {"robot", "sensors"} <= bus.present():
                    break
                bus.wait(0.1)
            s = run_job(
                JOB, RESOURCES, seed=SEED, runs=tmp_path / "out", monitoring=monitoring,
                bus=bus, external=("robot", "sensors"),
            )  # fmt: skip
            outs = [p.communicate(timeout=60)[0] for p in started]
        finally:
            for p in started:
                if p.poll() is None:
                    p.kill()
                    p.wait()
    assert s.completed and alone.completed, s.reason
    assert [b.subtask_id for b in s.bars] == [b.subtask_id for b in alone.bars]
    assert [b.resource for b in s.bars] == [b.resource for b in alone.bars]
    (pushed,), (sampled,) = s.incidents, alone.incidents
    assert (pushed.subtask_id, pushed.check, pushed.condition, pushed.decision) == (
        sampled.subtask_id, sampled.check, sampled.condition, sampled.decision,
    )  # fmt: skip
    assert pushed.time_s <= sampled.time_s  # seen when the reading changed
    assert all("job completed" in out for out in outs)
    readings = [m for m in read_events(s.log) if isinstance(m, SensorReading)]
    assert readings and {m.sender for m in readings} == {"sensors"}
