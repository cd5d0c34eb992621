"""The example robot adapter (examples/adapters/robot.py) meets the contract of docs/adapters.md.

It is standalone -- zenoh and the standard library only -- so it is tested as a user would
run it: a real subprocess beside a run with ``external=("robot",)``, which must complete the
Cranfield job with the robot's subtasks done by the adapter (its own draws, not the cell's).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

from symbiont.allocation.resources import read_resources
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.run import run_job

from conftest import EXAMPLES, REPO, load_example

ADAPTER = REPO / "examples" / "adapters" / "robot.py"
JOB = load_example("cranfield")
RESOURCES = read_resources(JOB.inputs.resources)  # type: ignore[arg-type]


def test_the_adapter_imports_nothing_of_symbiont() -> None:
    tree = ast.parse(ADAPTER.read_text(encoding="utf-8"))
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
        try:
            for _ in range(600):
                if "robot" in bus.present():
                    break
                bus.wait(0.1)
            s = run_job(JOB, RESOURCES, seed=1, runs=tmp_path, bus=bus, external=("robot",))
            out, _ = robot.communicate(timeout=60)
        finally:
            if robot.poll() is None:
                robot.kill()
                robot.wait()
    assert s.completed, s.reason
    assert s.goal_reached
    robot_bars = [b for b in s.bars if b.resource == "robot"]
    assert robot_bars and all(b.end_s > b.start_s for b in robot_bars)
    assert "robot: the job ended at" in out
