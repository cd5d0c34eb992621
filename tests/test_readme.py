"""The README's shown outputs are what its commands print (issue 10).

Every ``console`` block is a session, run in order: ``$ `` lines are commands (a trailing
``\\`` continues one), the lines up to the next command their expected output. Commands that
start with ``.venv/bin/symbiont`` are run from the repository and their output compared: a
``...`` line stands for any number of lines, and timestamps, durations in milliseconds and
event-log names are masked, and runs of spaces compared as one (table widths follow the
terminal). A command shown without output must succeed. Set-up lines (``echo``, ``cp``,
``sed``) are run by the shell. ``runs/`` and ``/tmp/`` go to a temporary folder (and are shown
back as the README writes them), so that nothing is left behind and sessions run at once do
not meet. A block with any other command is left out: the resume session (a run killed by
``SYMBIONT_CRASH_AFTER_MESSAGE``) is ``tests/journal/test_readme_resume.py``'s.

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
from dataclasses import dataclass
from pathlib import Path

import pytest

from conftest import REPO

README = REPO / "README.md"
_RUN = ".venv/bin/symbiont"
_SETUP = ("echo ", "cp ", "sed ")
_ROBOT = "python examples/adapters/robot.py"  # the second process of an --external robot run
_PORT = "tcp/127.0.0.1:7447"  # the README's endpoint; the test uses a free one in its place
_BLOCK = re.compile(r"```console\n(.*?)```", re.S)
_MASKS = (
    (re.compile(r"\d{8}T\d{6}Z-[\w.-]+\.jsonl"), "<LOG>"),
    (re.compile(r"\(\d+(\.\d+)? ms\)"), "(<MS>)"),
    (re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?Z"), "<UTC>"),
)


@dataclass(frozen=True, slots=True)
class Shown:
    """One command of the README and what it shows after it."""

    line: int
    command: str
    expected: list[str]


def blocks() -> list[list[Shown]]:
    """Every ``console`` block, as its commands in order."""
    text = README.read_text(encoding="utf-8")
    out = []
    for block in _BLOCK.finditer(text):
        first = text.count("\n", 0, block.start()) + 2
        lines = block.group(1).splitlines()
        shown: list[Shown] = []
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
            shown.append(Shown(at, command, expected))
        out.append(shown)
    return out


ALL = blocks()
SESSIONS = [
    b for b in ALL if b and all(s.command.startswith((_RUN, *_SETUP)) for s in b)
]  # the adapter's block is run with the --external run before it


def _robot_of(at: int) -> Shown:
    """The adapter command that follows the --external run shown at line ``at``."""
    return next(s for b in ALL for s in b if s.line > at and s.command.startswith(_ROBOT))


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


@pytest.mark.parametrize("session", SESSIONS, ids=[f"README:{b[0].line}" for b in SESSIONS])
def test_readme_block_prints_what_the_readme_shows(session: list[Shown], tmp_path: Path) -> None:
    runs, scratch = tmp_path / "runs", tmp_path / "tmp"
    scratch.mkdir()

    def here(text: str) -> str:  # the README's runs/ and /tmp/ in the temporary folder
        return re.sub(r"(?<![\w/.])/tmp/", f"{scratch}/", text)

    def shown(text: str) -> str:  # and back, as the README writes them
        return text.replace(f"{runs}/", "runs/").replace(f"{scratch}/", "/tmp/")

    for s in session:
        if s.command.startswith(_SETUP):
            subprocess.run(here(s.command), shell=True, check=True, cwd=REPO)  # noqa: S602 -- the README's own
            continue
        argv = [here(a) for a in shlex.split(s.command)]
        argv = [sys.executable, "-m", "symbiont", *argv[1:]]
        if argv[3:4] == ["run"] and "--runs" not in argv:
            argv += ["--runs", str(runs)]
        argv = [str(runs / a[len("runs/") :]) if a.startswith("runs/") else a for a in argv]
        if "--external" in argv:
            done = _with_robot(s.line, argv)
        else:
            done = subprocess.run(
                argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=REPO,
                stdin=subprocess.DEVNULL,
            )  # fmt: skip
        out = shown(done.stdout)
        if not s.expected:  # the README shows the command only: it must run
            assert done.returncode == 0, f"README line {s.line}: {s.command}\n{out}"
            continue
        lines = out.splitlines()
        assert matches(s.expected, lines), f"README line {s.line}: {s.command}\n{out}"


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
    robot = _robot_of(line)
    robot_argv = [sys.executable, *shlex.split(robot.command)[1:]]
    robot_argv = [endpoint if a == _PORT else a for a in robot_argv]
    try:
        served = subprocess.run(
            robot_argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=REPO,
            stdin=subprocess.DEVNULL, timeout=600,
        )  # fmt: skip
        rest, _ = run.communicate(timeout=600)
    finally:
        if run.poll() is None:
            run.kill()
            run.communicate()
    assert matches(robot.expected, served.stdout.splitlines()), (
        f"README line {robot.line}: {robot.command}\n{served.stdout}"
    )
    shown = ("".join(head) + rest).replace(endpoint, _PORT)
    return subprocess.CompletedProcess(argv, run.returncode, shown)
