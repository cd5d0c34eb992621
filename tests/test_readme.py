"""The README's shown outputs are what its commands print (issue 10).

Every ``console`` block is a session (one with a command other than these, some set-up
this test does not do, is left out): ``$ `` lines are commands (a trailing ``\\`` continues
one), the lines up to the next command their expected output. Commands that start with
``.venv/bin/symbiont`` are run from the repository (``echo ... > FILE`` set-up lines too) and
their output compared: a ``...`` line stands for any number of lines, and timestamps,
durations in milliseconds and event-log names are masked, and runs of spaces compared as
one (table widths follow the terminal). A command shown without output must succeed.
``runs/`` goes to a temporary folder so that nothing is left behind.

A run with ``--external robot`` waits for a robot of its own process ("Connecting a real
cell"): the test starts it, as the README says, with the adapter block that follows (``python
examples/adapters/robot.py``), both on a free loopback port shown as the README's 7447, and
compares what each of the two processes prints.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO

README = REPO / "README.md"
_RUN = (".venv/bin/symbiont", "echo ")
_ROBOT = "python examples/adapters/robot.py"  # the second process of an --external robot run
_PORT = "tcp/127.0.0.1:7447"  # the README's endpoint; the test uses a free one in its place
_BLOCK = re.compile(r"```console\n(.*?)```", re.S)
_MASKS = (
    (re.compile(r"\d{8}T\d{6}Z-[\w.-]+\.jsonl"), "<LOG>"),
    (re.compile(r"\(\d+(\.\d+)? ms\)"), "(<MS>)"),
    (re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?Z"), "<UTC>"),
)


def sessions() -> list[tuple[int, str, list[str]]]:
    """(line in the README, command, expected output lines) of every command shown."""
    text = README.read_text(encoding="utf-8")
    out = []
    for block in _BLOCK.finditer(text):
        first = text.count("\n", 0, block.start()) + 2
        lines = block.group(1).splitlines()
        block_commands: list[str] = []
        i = 0
        while i < len(lines):
            if not lines[i].startswith("$ "):
                i += 1
                continue
            at = first + i
            command = lines[i][2:]
            while command.endswith("\\"):
                i += 1
                command = command[:-1] + lines[i].strip()
            i += 1
            expected = []
            while i < len(lines) and not lines[i].startswith("$ "):
                expected.append(lines[i])
                i += 1
            out.append((at, command, expected))
            block_commands.append(command if not command.startswith(_ROBOT) else _ROBOT)
        if block_commands == [_ROBOT] * len(block_commands):
            continue  # kept: the robot of the --external run before it
        if any(not c.startswith(_RUN) for c in block_commands):
            out = out[: len(out) - len(block_commands)]  # needs set-up this test does not do
    return out


def _robot_of(at: int) -> tuple[int, str, list[str]]:
    """The adapter session that follows the --external run shown at line ``at``."""
    return next(s for s in ALL if s[0] > at and s[1].startswith(_ROBOT))


def _mask(line: str) -> str:
    """Timestamps and durations masked; runs of spaces as one (a table's column widths
    follow the terminal's width)."""
    for pattern, mask in _MASKS:
        line = pattern.sub(mask, line)
    return re.sub(r" {2,}", " ", line.rstrip())


def matches(expected: list[str], actual: list[str]) -> bool:
    """Whether ``actual`` is ``expected`` with each ``...`` line any number of lines."""
    expected = [_mask(x) for x in expected]
    actual = [_mask(x) for x in actual]

    def at(i: int, j: int) -> bool:
        if i == len(expected):
            return j == len(actual)
        if expected[i] == "...":
            return any(at(i + 1, k) for k in range(j, len(actual) + 1))
        return j < len(actual) and expected[i] == actual[j] and at(i + 1, j + 1)

    return at(0, 0)


ALL = sessions()
CASES = [c for c in ALL if not c[1].startswith(_ROBOT)]


@pytest.mark.parametrize(
    ("line", "command", "expected"), CASES, ids=[f"README:{c[0]}" for c in CASES]
)
def test_readme_command_prints_what_the_readme_shows(
    line: int, command: str, expected: list[str], tmp_path: Path
) -> None:
    if command.startswith("echo "):
        subprocess.run(command, shell=True, check=True, cwd=REPO)  # noqa: S602 -- the README's own
        return
    argv = shlex.split(command)
    argv = [sys.executable, "-m", "symbiont", *argv[1:]]
    if argv[3:4] == ["run"] and "--runs" not in argv:
        argv += ["--runs", str(tmp_path / "runs")]
    argv = [str(tmp_path / a[len("runs/") :]) if a.startswith("runs/") else a for a in argv]
    if "--external" in argv:
        done = _with_robot(line, argv)
    else:
        done = subprocess.run(
            argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=REPO,
            stdin=subprocess.DEVNULL,
        )  # fmt: skip
    if not expected:  # the README shows the command only: it must run
        assert done.returncode == 0, f"README line {line}: {command}\n{done.stdout}"
        return
    shown = done.stdout.splitlines()
    shown = [
        x.replace(str(tmp_path / "runs") + "/", "runs/").replace(str(tmp_path) + "/", "runs/")
        for x in shown
    ]
    assert matches(expected, shown), f"README line {line}: {command}\n" + "\n".join(shown)


def _with_robot(line: int, argv: list[str]) -> subprocess.CompletedProcess[str]:
    """The run and, once it waits, the adapter of the README's next block; the adapter's
    output compared here, the run's returned (with the free port shown as the README's)."""
    from symbiont.bus.zenoh import free_endpoint

    endpoint = free_endpoint()
    run = subprocess.Popen(
        [*argv, "--listen", endpoint], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
        text=True, cwd=REPO, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert run.stdout is not None
    head = [run.stdout.readline() for _ in range(2)]  # the second line: "waiting ... for robot"
    at, command, expected = _robot_of(line)
    robot_argv = [sys.executable, *shlex.split(command)[1:]]
    robot_argv = [endpoint if a == _PORT else a for a in robot_argv]
    try:
        robot = subprocess.run(
            robot_argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=REPO,
            stdin=subprocess.DEVNULL, timeout=600,
        )  # fmt: skip
        rest, _ = run.communicate(timeout=600)
    finally:
        if run.poll() is None:
            run.kill()
            run.communicate()
    assert matches(expected, robot.stdout.splitlines()), (
        f"README line {at}: {command}\n{robot.stdout}"
    )
    shown = ("".join(head) + rest).replace(endpoint, _PORT)
    return subprocess.CompletedProcess(argv, run.returncode, shown)
