"""The human's approval (issue 10): names in the table, overrides shown revised and asked
again with the new expected makespan, typos asked again, ``run --override``."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

from rich.console import Console

from symbiont.allocation.resources import read_resources
from symbiont.bus.messages import ApprovalRequested, Override
from symbiont.execution.executive import MAX_APPROVAL_ROUNDS
from symbiont.execution.run import run_job
from symbiont.exitcodes import Outcome
from symbiont.interface.terminal import allocation_table, parse_overrides, terminal_approver

from conftest import REPO, load_example

JOB = load_example("cranfield")
RESOURCES = read_resources(JOB.inputs.resources)  # type: ignore[arg-type]


def test_an_override_is_shown_revised_and_asked_again() -> None:
    asked: list[ApprovalRequested] = []

    def approver(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        asked.append(request)
        if len(asked) == 1:
            return True, (Override(subtask_id=3, resource="robot"),)
        return True, ()

    s = run_job(JOB, RESOURCES, runs=None, approver=approver)
    first, second = asked
    assert first.assignments[2].resource == "human"
    assert second.assignments[2].resource == "robot"
    assert second.note == "revised with 3=robot; the allocator also moved 2 to robot"
    assert second.assignments[1].resource == "robot"  # 2 moved with it (a handover saved)
    assert second.expected_makespan_s != first.expected_makespan_s
    assert s.expected_makespan_s == second.expected_makespan_s  # not the stale first figure
    assert s.bars[2].resource == "robot"


def test_an_override_the_allocator_cannot_apply_is_said_and_asked_again() -> None:
    asked: list[ApprovalRequested] = []

    def approver(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        asked.append(request)
        last = request.assignments[-1].subtask_id  # Complete_Assembly: the human must
        return True, ((Override(subtask_id=last, resource="robot"),) if len(asked) == 1 else ())

    run_job(JOB, RESOURCES, runs=None, approver=approver)
    assert asked[1].note.startswith("not applied (85=robot)")
    assert asked[1].assignments[-1].resource == "human"


def test_the_table_names_each_subtask() -> None:
    asked: list[ApprovalRequested] = []
    run_job(JOB, RESOURCES, runs=None, approver=lambda r: asked.append(r) or (True, ()))  # type: ignore[func-returns-value]
    console = Console(file=io.StringIO(), width=200)
    console.print(allocation_table(asked[0]))
    text = console.file.getvalue()  # type: ignore[attr-defined]
    assert "Grasp(Casing1)" in text and "Complete_Assembly(Benchmark)" in text
    assert "subtask" in text.splitlines()[2] or "subtask" in text


def test_a_typo_is_asked_again() -> None:
    ids = {"3": 3, "8.1": 86}
    assert parse_overrides("3=robto", ids, ("human", "robot")) == (
        "no resource 'robto': expected one of human, robot"
    )
    assert parse_overrides("4=robot", ids, ("human", "robot")) == "no subtask '4' in the allocation"
    assert parse_overrides("8.1=human", ids, ("human", "robot")) == (
        Override(subtask_id=86, resource="human"),
    )
    answers = io.StringIO("3=robto\ny\n")
    console = Console(file=io.StringIO(), width=200)
    console.input = lambda prompt="": answers.readline().rstrip("\n")  # type: ignore[method-assign]
    asked: list[ApprovalRequested] = []
    run_job(JOB, RESOURCES, runs=None, approver=lambda r: asked.append(r) or (True, ()))  # type: ignore[func-returns-value]
    ok, overrides = terminal_approver(console)(asked[0])
    assert (ok, overrides) == (True, ())
    assert "no resource 'robto'" in console.file.getvalue()  # type: ignore[attr-defined]


def test_run_override_for_scripts(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "symbiont", "run", "examples/cranfield", "--override", "3=robot",
         "--runs", str(tmp_path), "--report", str(tmp_path / "r.json")],
        capture_output=True, text=True, cwd=REPO, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    bad = subprocess.run(
        [sys.executable, "-m", "symbiont", "run", "examples/cranfield", "--override", "3=robto",
         "--runs", str(tmp_path)],
        capture_output=True, text=True, cwd=REPO, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert bad.returncode == 2
    assert bad.stderr.splitlines()[-1] == (
        "--override:1:1: no resource 'robto': expected one of human, robot"
    )


def test_an_answer_that_revises_for_ever_ends_the_run_after_50_revisions() -> None:
    asked: list[ApprovalRequested] = []

    def approver(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        asked.append(request)  # 3 to the other resource, every time: never as it stands
        now = request.assignments[2].resource
        return True, (Override(subtask_id=3, resource="robot" if now == "human" else "human"),)

    s = run_job(JOB, RESOURCES, runs=None, approver=approver)
    assert len(asked) == MAX_APPROVAL_ROUNDS == 50
    assert s.outcome is Outcome.ABORTED
    assert s.reason == "the allocation was not approved as it stands after 50 revisions"
    assert not s.bars  # nothing was dispatched
