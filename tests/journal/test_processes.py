"""A run whose robot is a process of its own, killed: the run's process dies at message k
and ``symbiont resume`` continues it (issue 12 with issue 11's Zenoh transport).

The robot process killed while the run goes on is tests/transport/test_external_robot.py's
(the run notices, waits, and dispatches its subtask again when a robot is back). Here the
other process dies: the run itself, SIGKILLed by the crash hook; its journal is resumed in
one process (the robot simulated as it would have been, ``docs/decisions.md``)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from journal_support import SYMBIONT, Finished, check_resumed, cli, fresh, run_args

from symbiont.bus.log import CRASH_ENV, read_events
from symbiont.bus.messages import RunStarted
from symbiont.bus.zenoh import free_endpoint
from symbiont.interface.cli import main

from conftest import EXAMPLES


def test_the_run_process_of_an_external_robot_run_killed_resumes(tmp_path: Path) -> None:
    whole_runs = fresh(tmp_path / "whole")
    assert main(run_args(whole_runs, None, "--seed", "3")) == 0
    (whole_log,) = whole_runs.glob("*.jsonl")
    whole = Finished.of(whole_log)
    endpoint = free_endpoint()
    runs = fresh(tmp_path / "runs")
    k = len(whole.lines) // 2
    zenoh = ["--bus", "zenoh", "--cell", "cranfield", "--seed", "3"]
    run = subprocess.Popen(
        [*SYMBIONT, *run_args(runs, None, *zenoh, "--external", "robot", "--listen", endpoint)],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        env={**os.environ, CRASH_ENV: str(k)},
    )  # fmt: skip
    robot = subprocess.Popen(
        [*SYMBIONT, "serve", "robot", str(EXAMPLES / "cranfield"), *zenoh, "--connect", endpoint],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    try:
        out, _ = run.communicate(timeout=300)
    finally:
        robot.kill()
        robot.communicate(timeout=60)
        if run.poll() is None:
            run.kill()
            run.communicate()
    assert run.returncode == -9, out
    (log,) = runs.glob("*.jsonl")
    header = read_events(log)[0]
    assert isinstance(header, RunStarted) and header.transport.startswith("zenoh")
    assert len(log.read_bytes().splitlines()) == k
    resumed = cli("resume", str(log))
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert "completed" in resumed.stdout and "Traceback" not in resumed.stderr
    check_resumed(log, whole)
