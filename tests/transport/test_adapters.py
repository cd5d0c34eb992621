"""The example adapters (examples/adapters/robot.py, sensors.py) meet docs/adapters.md.

They are standalone -- zenoh and the standard library only -- so they are tested as a user
would run them: real subprocesses beside a run with ``external=("robot",)`` or
``("robot", "sensors")``, which must complete the Cranfield job with the robot's subtasks
done by the adapter (its own draws, not the cell's) and, with the sensors pushed by the
sensor adapter, the Automated Monitor watching; and a drop the robot adapter injects
(``--drop-at``) is seen on the pushed readings and recovered by the plan fix (3.2.1, 3.3).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from test_external_robot import beside

from symbiont.allocation.resources import read_resources
from symbiont.bus.messages import ApprovalRequested, Override
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.run import Monitoring, RunSummary
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from conftest import EXAMPLES, REPO, load_example

ADAPTER = REPO / "examples" / "adapters" / "robot.py"
SENSORS = REPO / "examples" / "adapters" / "sensors.py"
JOB = load_example("cranfield")
RESOURCES = read_resources(JOB.inputs.resources)  # type: ignore[arg-type]
MODEL = read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")
FIXES = read_plan_fixes(
    EXAMPLES / "cranfield" / "recovery.toml", JOB.problem.types, JOB.problem.rules
)


@pytest.mark.parametrize("adapter", [ADAPTER, SENSORS], ids=["robot", "sensors"])
def test_the_adapter_imports_nothing_of_symbiont(adapter: Path) -> None:
    tree = ast.parse(adapter.read_text(encoding="utf-8"))
    imported = {
        (n.module or "") if isinstance(n, ast.ImportFrom) else a.name
        for n in ast.walk(tree)
        if isinstance(n, ast.Import | ast.ImportFrom)
        for a in n.names
    }
    assert {m.split(".")[0] for m in imported} <= set(sys.stdlib_module_names) | {"zenoh"}


def test_the_example_robot_adapter_completes_the_cranfield_job(tmp_path: Path) -> None:
    endpoint = free_endpoint()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        robot = subprocess.Popen(
            [
                sys.executable,
                str(ADAPTER),
                str(EXAMPLES / "cranfield" / "resources.toml"),
                "--cell",
                "cranfield",
                "--connect",
                endpoint,
                "--seed",
                "1",
            ],  # fmt: skip
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        s, (out,) = beside(bus, [robot], ("robot",), seed=1, runs=tmp_path)
    assert s.completed, s.reason
    assert s.goal_reached
    robot_bars = [b for b in s.bars if b.resource == "robot"]
    assert robot_bars and all(b.end_s > b.start_s for b in robot_bars)
    assert "robot: the job ended at" in out


def adapters_run(
    tmp_path: Path, *robot_args: str, approver: Any = None
) -> tuple[RunSummary, list[str]]:
    """The monitored Cranfield run with robot.py and sensors.py as its robot and sensors."""
    endpoint = free_endpoint()
    where = ["--cell", "cranfield", "--connect", endpoint]
    commands = [
        [str(ADAPTER), str(EXAMPLES / "cranfield" / "resources.toml"), *where, *robot_args],
        [str(SENSORS), str(EXAMPLES / "cranfield" / "sensors.toml"), *where],
    ]
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [
            subprocess.Popen(
                [sys.executable, *c], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
            )
            for c in commands
        ]
        more = {} if approver is None else {"approver": approver}
        s, outs = beside(
            bus, started, ("robot", "sensors"), seed=1, runs=tmp_path,
            monitoring=Monitoring(MODEL, FIXES), **more,
        )  # fmt: skip
    return s, outs


def test_the_robot_and_sensor_adapters_complete_the_cranfield_job(tmp_path: Path) -> None:
    s, (robot, sensors) = adapters_run(tmp_path)
    assert s.completed and s.goal_reached, s.reason
    assert s.incidents == ()  # the pushed readings agree with the plan all along
    assert any(b.resource == "robot" for b in s.bars)
    assert "robot: the job ended at" in robot
    assert "sensors: the job ended at" in sensors and " readings" in sensors


def test_a_drop_by_the_robot_adapter_is_seen_on_the_pushed_readings_and_recovered(
    tmp_path: Path,
) -> None:
    asked: list[ApprovalRequested] = []

    def robot_carries_the_lever(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        asked.append(request)  # subtask 8 carries the Lever to the jig axis: the robot's
        return True, (Override(8, "robot"),) if len(asked) == 1 else ()

    s, _ = adapters_run(tmp_path, "--drop-at", "8", approver=robot_carries_the_lever)
    assert s.completed and s.goal_reached, s.reason
    (incident,) = s.incidents
    assert (incident.subtask_id, incident.check, incident.condition) == (
        8,
        "continuing",
        "Grasped(Lever)",
    )
    assert incident.decision == "replan" and incident.recovery.startswith("fix: dropped(Lever)")
    assert [r.agrees for r in incident.readings] == [False, True]  # tactile 0, the gripper open
