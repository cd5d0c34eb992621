"""The human's answers to the Automated Monitor, typed in the terminal (3.2.1)."""

from __future__ import annotations

import io
import os
import re
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rich.console import Console

from symbiont.allocation.resources import read_resources
from symbiont.bus.messages import AUTOMATED_MONITOR, HumanDecisionRequested
from symbiont.execution.run import Monitoring, run_job
from symbiont.execution.scenario import read_scenario
from symbiont.interface.decide import TerminalHuman
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from conftest import EXAMPLES, REPO, load_example

CRANFIELD = EXAMPLES / "cranfield"
DROP_LEVER = CRANFIELD / "scenarios" / "drop-lever.toml"

REQUEST = HumanDecisionRequested(
    time_s=58.9,
    sender=AUTOMATED_MONITOR,
    subtask_id=8,
    resource="robot",
    problem="continuing condition Grasped(Lever) does not hold",
    condition="Grasped(Lever)",
)


def ask(typed: str, request: HumanDecisionRequested = REQUEST) -> tuple[str, str]:
    """The answer ``TerminalHuman`` returns to ``typed``, and what it showed."""
    out = io.StringIO()
    human = TerminalHuman(Console(file=out, width=200, highlight=False), io.StringIO(typed))
    return human(request), out.getvalue()


@pytest.mark.parametrize("answer", ("ignore", "reallocate", "replan"))
def test_returns_the_answer_typed(answer: str) -> None:
    decision, shown = ask(f"{answer}\n")
    assert decision == answer
    assert (
        "Automated Monitor at 58.9 s, subtask 8 (robot):"
        " continuing condition Grasped(Lever) does not hold\n"
        "  condition: Grasped(Lever)\n"
        "What now? [ignore/reallocate/replan] (replan): "
    ) in shown


def test_answers_in_any_case_and_with_spaces() -> None:
    assert ask("  Reallocate \n")[0] == "reallocate"


def test_asks_again_until_the_answer_is_one_of_the_three() -> None:
    decision, shown = ask("retry\nabort\nignore\n")
    assert decision == "ignore"
    assert shown.count("What now?") == 3
    assert shown.count("Please select one of the available options") == 2


def test_an_empty_line_or_no_more_input_is_replan() -> None:
    assert ask("\n")[0] == "replan"
    assert ask("")[0] == "replan"


def test_an_overrun_has_no_condition_line() -> None:
    overrun = HumanDecisionRequested(
        time_s=120.0,
        sender=AUTOMATED_MONITOR,
        subtask_id=3,
        resource="human",
        problem="40.0 s elapsed, 13.2 s expected",
    )
    decision, shown = ask("ignore\n", overrun)
    assert decision == "ignore"
    assert "at 120.0 s, subtask 3 (human): 40.0 s elapsed, 13.2 s expected\n" in shown
    assert "condition:" not in shown


def test_drop_lever_answered_replan_in_the_terminal_completes(tmp_path: Path) -> None:
    job = load_example("cranfield")
    assert job.inputs.resources is not None
    monitoring = Monitoring(
        read_sensor_model(CRANFIELD / "sensors.toml"),
        read_plan_fixes(CRANFIELD / "recovery.toml", job.problem.types, job.problem.rules),
        scenario=read_scenario(DROP_LEVER),
    )
    out, typed = io.StringIO(), io.StringIO("replan\n")
    human = TerminalHuman(Console(file=out, width=200, highlight=False), typed)
    s = run_job(
        job,
        read_resources(job.inputs.resources),
        runs=tmp_path,
        monitoring=monitoring,
        decider=human,
    )
    assert s.completed, s.reason
    (incident,) = s.incidents
    assert (incident.condition, incident.decision) == ("Grasped(Lever)", "replan")
    assert incident.recovery.startswith("fix: dropped(Lever)")
    assert out.getvalue().count("What now?") == 1
    assert typed.read() == ""  # the one answer was read


def run(*args: str, typed: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "symbiont", "run", "examples/cranfield", *args],
        input=typed, capture_output=True, text=True, cwd=REPO,
    )  # fmt: skip


def test_run_decide_ask_reads_the_answers_from_standard_input(tmp_path: Path) -> None:
    proc = run(
        "--approve", "--decide", "ask", "--scenario", str(DROP_LEVER),
        "--runs", str(tmp_path), "--no-learning",
        typed="replan\n",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "What now? [replan/ignore] (replan):" in proc.stdout  # only choices that can act
    assert "Cranfield Benchmark assembly: completed" in proc.stdout
    assert "human: replan; fix: dropped(Lever)" in " ".join(proc.stdout.split())


def test_run_with_approve_keeps_the_scenarios_answers(tmp_path: Path) -> None:
    proc = run(
        "--approve", "--scenario", str(DROP_LEVER), "--runs", str(tmp_path), "--no-learning",
        typed="ignore\n",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "What now?" not in proc.stdout
    assert "script: replan" in " ".join(proc.stdout.split())  # the scenario's, not a human's


ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="drives a pseudo-terminal")
def test_in_a_terminal_the_human_approves_and_answers(tmp_path: Path) -> None:
    """No --approve, a scenario without answers: both questions are put in the terminal."""
    import pty

    scenario = tmp_path / "drop.toml"
    scenario.write_text('[[faults]]\nkind = "drop"\nstep = 12\n')
    argv = [sys.executable, "-m", "symbiont", "run", "examples/cranfield", "--scenario",
            str(scenario), "--runs", str(tmp_path), "--no-learning"]  # fmt: skip
    pid, fd = pty.fork()
    if pid == 0:  # the child: the command in the terminal
        os.chdir(REPO)
        os.environ.update(COLUMNS="200", TERM="xterm")
        os.execv(sys.executable, argv)
    typed = {"Approve?": b"y\n", "(replan):": b"bogus\n"}
    screen, seen, answered, redrawn, ended = b"", 0, [], [], False
    deadline = time.monotonic() + 60
    try:
        while not ended and time.monotonic() < deadline:
            if select.select([fd], [], [], 0.1)[0]:
                try:
                    chunk = os.read(fd, 65536)
                except OSError:  # the command has ended
                    chunk = b""
                ended = not chunk
                screen += chunk
            new = ANSI.sub("", screen[seen:].decode(errors="replace"))
            prompt = next((p for p in typed if p in new), None)
            if prompt is not None:
                time.sleep(0.3)  # the live view would redraw (10 a second) over the prompt
                if select.select([fd], [], [], 0)[0]:
                    redrawn.append(prompt)
                    screen += os.read(fd, 65536)
                seen = len(screen)
                answered.append(prompt)
                os.write(fd, typed[prompt])
                if prompt == "(replan):":
                    typed[prompt] = b"\n"  # then the default
    finally:
        if not ended:
            os.kill(pid, signal.SIGKILL)
        status = os.waitpid(pid, 0)[1]
        os.close(fd)
    text = ANSI.sub("", screen.decode(errors="replace"))
    assert os.waitstatus_to_exitcode(status) == 0, text[-2000:]
    # approval, the question, asked again after "bogus", then approval of the fixed plan
    assert answered == ["Approve?", "(replan):", "(replan):", "Approve?"], text[-2000:]
    assert not redrawn, "the terminal changed while the human was asked"
    assert "Please select one of the available options" in text
    assert "Cranfield Benchmark assembly: completed" in text
    assert "human: replan; fix: dropped(Lever)" in text
