"""Killing the Cranfield run at 50+ message numbers, then resuming it (issue 12).

The in-process part resumes the journal a SIGKILL after line k leaves -- the uninterrupted
run's first k lines -- through the command line's ``main``; the subprocess part kills real
``symbiont run`` processes with the test hook and resumes them in other processes."""

from __future__ import annotations

from pathlib import Path

import pytest
from journal_support import (
    DROP_LEVER,
    Finished,
    check_resumed,
    cli,
    fresh,
    killed_at,
    run_args,
    run_whole,
    same_lines,
    spread,
)

from symbiont.bus.log import CRASH_ENV, read_events
from symbiont.bus.messages import RunResumed
from symbiont.interface.cli import main


@pytest.fixture(scope="module")
def fault_free(tmp_path_factory: pytest.TempPathFactory) -> Finished:
    return run_whole(tmp_path_factory.mktemp("whole"))


@pytest.fixture(scope="module")
def dropped(tmp_path_factory: pytest.TempPathFactory) -> Finished:
    return run_whole(tmp_path_factory.mktemp("whole-drop"), DROP_LEVER)


def _resume_each(
    whole: Finished, points: list[int], tmp: Path, capsys: pytest.CaptureFixture[str]
) -> list[str]:
    """Resume each kill; those after the run's first checkpoint resume from one."""
    findings = []
    first = next(n for n, _ in whole.checkpoints) + 1
    for k in points:
        log = killed_at(whole, k, tmp / f"k{k}")
        capsys.readouterr()
        assert main(["resume", str(log)]) == 0, k
        out = capsys.readouterr()
        assert "warning" not in out.err, (k, out.err)
        assert ("from checkpoint" in out.out) == (k >= first), (k, out.out)
        check_resumed(log, whole)
        findings += [m.finding for m in read_events(log) if isinstance(m, RunResumed)]
    return findings


def test_killed_at_50_points_fault_free_resumes_to_the_same_end(
    fault_free: Finished, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    points = spread(len(fault_free.lines), 50)
    assert len(points) == 50
    findings = _resume_each(fault_free, points, tmp_path, capsys)
    # the Monitor judged subtasks in flight both ways: seen done, and asked about
    assert {"done", ""} <= set(findings)


def test_killed_at_50_points_with_the_dropped_lever_resumes_to_the_same_end(
    dropped: Finished, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    points = spread(len(dropped.lines), 50)
    assert len(points) == 50
    _resume_each(dropped, points, tmp_path, capsys)


def test_a_real_sigkill_leaves_the_prefix_and_resumes(fault_free: Finished, tmp_path: Path) -> None:
    """Real processes: the hook's SIGKILL after line k leaves exactly k lines, and a resume
    in another process, from another directory, completes the job."""
    for k in (3, 120, len(fault_free.lines) - 5):
        runs = fresh(tmp_path / f"k{k}")
        killed = cli(*run_args(runs), env={CRASH_ENV: str(k)})
        assert killed.returncode == -9, killed.stderr
        (log,) = runs.glob("*.jsonl")
        lines = log.read_bytes().splitlines(keepends=True)
        assert len(lines) == k and same_lines(lines[1:], fault_free.lines[1:k])
        resumed = cli("resume", str(log), cwd=tmp_path)
        assert resumed.returncode == 0, resumed.stderr
        assert "completed" in resumed.stdout and "Traceback" not in resumed.stderr
        check_resumed(log, fault_free)


def test_a_resumed_run_killed_again_resumes_again(dropped: Finished, tmp_path: Path) -> None:
    """Crash, resume, crash during the resume, resume: the earlier crossing replays."""
    runs = fresh(tmp_path / "twice")
    k = len(dropped.lines) // 3
    log = killed_at(dropped, k, runs / "x")
    second = cli("resume", str(log), env={CRASH_ENV: str(2 * k)})
    assert second.returncode == -9
    assert len(log.read_bytes().splitlines()) == 2 * k
    third = cli("resume", str(log))
    assert third.returncode == 0, third.stderr
    check_resumed(log, dropped)
    assert [type(m) for m in read_events(log)].count(RunResumed) == 2


def test_a_cut_among_the_last_lines_of_a_completed_run_resumes(
    fault_free: Finished, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A kill between the last subtask and JobCompleted (the goal check's request and
    reply, the closing record): the resume ends the job once (benchmarks/journal.py cuts
    3 lines before the end)."""
    n = len(fault_free.lines)
    _resume_each(fault_free, list(range(n - 6, n)), tmp_path, capsys)
