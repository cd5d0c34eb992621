"""The journal's durability and its refusals: torn, truncated and garbage lines, a full disk,
outputs that cannot be written, changed job files, completed runs, signals (issue 12)."""

from __future__ import annotations

import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
from journal_support import (
    CRANFIELD,
    SYMBIONT,
    Finished,
    check_resumed,
    cli,
    fresh,
    killed_at,
    run_args,
    run_whole,
)

from symbiont.bus.log import CRASH_ENV, read_events, read_journal
from symbiont.bus.messages import (
    AUTOMATED_MONITOR,
    EXECUTIVE,
    Dispatch,
    RunInterrupted,
    RunResumed,
    RunStarted,
    SubtaskInterrupted,
    SubtaskStarted,
    to_json,
)


@pytest.fixture(scope="module")
def whole(tmp_path_factory: pytest.TempPathFactory) -> Finished:
    return run_whole(tmp_path_factory.mktemp("whole"))


def test_a_torn_last_line_is_left_out_with_a_warning_and_resumes(
    whole: Finished, tmp_path: Path
) -> None:
    for k, cut in ((40, 17), (200, 1)):
        log = killed_at(whole, k, tmp_path / f"k{k}")
        with log.open("ab") as f:
            f.write(whole.lines[k][:cut])  # the write a crash cut short: no newline
        read = read_journal(log)
        assert len(read.events) == k and read.torn.startswith(f"{log}:{k + 1}:1: warning:")
        done = cli("resume", str(log))
        assert done.returncode == 0, done.stderr
        assert f"{log}:{k + 1}:1: warning: the last line is torn" in done.stderr
        assert "Traceback" not in done.stderr
        check_resumed(log, whole)


def test_a_torn_multibyte_character_is_a_torn_line(tmp_path: Path, whole: Finished) -> None:
    log = killed_at(whole, 5, tmp_path / "k")
    with log.open("ab") as f:
        f.write('{"type":"Discrepancy","condition":"Grasped(Lever\u00e9'.encode()[:-1])
    assert read_journal(log).torn and len(read_journal(log).events) == 5


@pytest.mark.parametrize(
    ("damage", "line"),
    [
        ("middle", 31),  # a line cut short inside the journal, newline kept
        ("garbage", 61),  # a whole line of garbage after the last message
        ("empty", 11),
    ],
)
def test_a_damaged_journal_is_refused_at_its_place(
    whole: Finished, tmp_path: Path, damage: str, line: int
) -> None:
    lines = list(whole.lines[:60])
    if damage == "middle":
        lines[30] = lines[30][: len(lines[30]) // 2] + b"\n"
    elif damage == "garbage":
        lines.append(b"\x00\x17 not json at all\n")
    else:
        lines[10] = b"\n"
    log = tmp_path / "x.jsonl"
    log.write_bytes(b"".join(lines))
    done = cli("resume", str(log))
    assert done.returncode == 2, done.stderr
    (message,) = done.stderr.splitlines()
    assert message.startswith(f"{log}:{line}:")
    assert log.read_bytes() == b"".join(lines)  # nothing lost, nothing written


def test_resuming_a_completed_run_says_so(whole: Finished) -> None:
    done = cli("resume", str(whole.log))
    assert done.returncode == 0, done.stderr
    assert "completed already" in done.stdout and "nothing to resume" in done.stdout


def test_changed_job_files_are_refused_unless_forced(tmp_path: Path) -> None:
    job = tmp_path / "cranfield"
    shutil.copytree(CRANFIELD, job)
    runs = fresh(tmp_path / "runs")
    args = ["run", str(job), "--approve", "--runs", str(runs), "--no-learning"]
    assert cli(*args, env={CRASH_ENV: "100"}).returncode == -9
    (log,) = runs.glob("*.jsonl")
    with (job / "resources.toml").open("a", encoding="utf-8") as f:
        f.write("# a comment: the same figures\n")
    refused = cli("resume", str(log))
    assert refused.returncode == 2
    (message,) = refused.stderr.splitlines()
    assert message.startswith(f"{log}:1:1: the job's files changed since the run began")
    assert "resources.toml" in message and "--force" in message
    forced = cli("resume", str(log), "--force")
    assert forced.returncode == 0, forced.stderr
    assert any(isinstance(m, RunResumed) and m.forced for m in read_events(log))


def _mount_tmpfs(folder: Path, size: str) -> None:
    folder.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.decode().strip()}")


def test_a_full_disk_stops_the_run_naming_the_journal_and_it_resumes(
    tmp_path: Path, whole: Finished
) -> None:
    small = tmp_path / "small"
    _mount_tmpfs(small, "96k")
    try:
        done = cli(*run_args(small))
        assert done.returncode == 3, done.stderr
        (log,) = small.glob("*.jsonl")
        assert f"{log}: cannot write the event log: No space left on device" in done.stderr
        assert "Traceback" not in done.stderr and f"symbiont resume {log}" in done.stderr
        left = read_events(log)  # whole lines only: the failed write was cut back
        assert 0 < len(left) < len(whole.lines)
        subprocess.run(["mount", "-o", "remount,size=8m", str(small)], check=True)
        resumed = cli("resume", str(log))
        assert resumed.returncode == 0, resumed.stderr
        check_resumed(log, whole)
    finally:
        subprocess.run(["umount", str(small)], capture_output=True)


def test_a_report_that_cannot_be_written_names_it_after_completing(tmp_path: Path) -> None:
    """The report's disk is full: the run says it completed, names the report, exits 3.
    (An output that cannot be written at all is refused before the run: test_outputs.)"""
    full = tmp_path / "full"
    _mount_tmpfs(full, "64k")
    try:
        subprocess.run(["dd", "if=/dev/zero", f"of={full / 'fill'}", "bs=4k"], capture_output=True)
        runs = fresh(tmp_path / "runs")
        done = cli(*run_args(runs), "--report", str(full / "r.json"))
        assert done.returncode == 3, done.stderr
        assert "Cranfield Benchmark assembly: completed" in done.stdout
        assert f"{full / 'r.json'}: cannot write the report: No space left" in done.stderr
        assert "Traceback" not in done.stderr
    finally:
        subprocess.run(["umount", str(full)], capture_output=True)


def _started(runs: Path, lines: int) -> subprocess.Popen[str]:
    """A real-time run in its own process, once its journal holds ``lines`` lines."""
    process = subprocess.Popen(
        [*SYMBIONT, *run_args(runs), "--realtime", "100"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    for _ in range(600):
        logs = list(runs.glob("*.jsonl"))
        if logs and len(logs[0].read_bytes().splitlines()) >= lines:
            return process
        time.sleep(0.05)
    process.kill()
    raise AssertionError("the run did not start")


@pytest.mark.parametrize(("signals", "status"), [((signal.SIGINT,), 130), ((signal.SIGTERM,), 143)])
def test_a_signal_stops_at_a_safe_point_and_the_run_resumes(
    tmp_path: Path, whole: Finished, signals: tuple[int, ...], status: int
) -> None:
    runs = fresh(tmp_path / "runs")
    process = _started(runs, 60)
    for s in signals:
        process.send_signal(s)
    out, err = process.communicate(timeout=120)
    assert process.returncode == status, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err
    assert "symbiont resume" in err
    (log,) = runs.glob("*.jsonl")
    events = read_events(log)
    assert isinstance(events[-1], RunInterrupted) and events[-1].subtask_id == 0
    resumed = cli("resume", str(log))
    assert resumed.returncode == 0, resumed.stderr
    check_resumed(log, whole)


def test_a_second_ctrl_c_interrupts_the_subtask_through_the_monitor(
    tmp_path: Path, whole: Finished
) -> None:
    runs = fresh(tmp_path / "runs")
    process = _started(runs, 80)
    process.send_signal(signal.SIGINT)
    time.sleep(0.05)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    (log,) = runs.glob("*.jsonl")
    events = read_events(log)
    stop = next(m for m in reversed(events) if isinstance(m, RunInterrupted))
    if stop.subtask_id:  # the second signal came while a subtask ran
        assert any(
            isinstance(m, SubtaskInterrupted) and m.subtask_id == stop.subtask_id for m in events
        )
    resumed = cli("resume", str(log))
    assert resumed.returncode == 0, resumed.stderr
    check_resumed(log, whole)


def test_a_real_time_run_killed_mid_run_resumes_in_real_time(
    tmp_path: Path, whole: Finished
) -> None:
    """``kill -9`` of a ``--realtime`` run from outside, mid-run: the resume (replayed in
    virtual time, then on at the run's speed) ends as the uninterrupted run."""
    runs = fresh(tmp_path / "runs")
    process = _started(runs, 120)
    process.kill()
    process.communicate(timeout=60)
    assert process.returncode == -9
    (log,) = runs.glob("*.jsonl")
    resumed = cli("resume", str(log))
    assert resumed.returncode == 0, resumed.stderr
    assert "resumed after line" in resumed.stdout and "Traceback" not in resumed.stderr
    check_resumed(log, whole)


def test_a_subtask_stopped_by_a_second_ctrl_c_is_not_taken_as_done(
    tmp_path: Path, whole: Finished
) -> None:
    """The journal a second Ctrl-C leaves while the human moves the hand from the Lever to
    above the jig's axis (the two poses read alike): the Monitor cannot tell, the human
    (the scenario's, who looks at the cell) says redo, and it is dispatched again."""
    events = read_events(whole.log)
    d = next(
        m for m in events
        if isinstance(m, Dispatch) and "Move_Arm(Curr_Loc,Jig_axis>Hover_pos)" in m.elements
    )  # fmt: skip
    k, started = next(
        (i, m) for i, m in enumerate(events)
        if isinstance(m, SubtaskStarted) and m.subtask_id == d.subtask_id
    )  # fmt: skip
    header = events[0]
    assert isinstance(header, RunStarted)
    stop = RunInterrupted(
        time_s=started.time_s, sender=EXECUTIVE, job=header.job, signal="SIGINT",
        subtask_id=d.subtask_id,
    )  # fmt: skip
    interrupted = SubtaskInterrupted(
        time_s=started.time_s, sender=AUTOMATED_MONITOR, subtask_id=d.subtask_id,
        resource=d.resource, reason="interrupted by SIGINT",
    )  # fmt: skip
    log = killed_at(whole, k + 1, tmp_path / "k")
    with log.open("a", encoding="utf-8") as f:
        f.write(to_json(stop) + "\n" + to_json(interrupted) + "\n")
    done = cli("resume", str(log))
    assert done.returncode == 0, done.stderr
    (resumed,) = [m for m in read_events(log) if isinstance(m, RunResumed)]
    assert resumed.subtask_id == d.subtask_id and resumed.finding == "cannot tell"
    again = [m.attempt for m in read_events(log) if isinstance(m, Dispatch) and m is not d]
    assert again.count(2) == 1  # the stopped subtask, dispatched again
    check_resumed(log, whole)


def test_runs_lists_each_run_with_its_state(tmp_path: Path, whole: Finished) -> None:
    runs = fresh(tmp_path / "runs")
    shutil.copy(whole.log, runs / "a-completed.jsonl")
    killed_at(whole, 50, tmp_path / "k")
    shutil.copy(tmp_path / "k" / whole.log.name, runs / "b-stopped.jsonl")
    (runs / "c-bad.jsonl").write_text("garbage\n")
    listed = cli("runs", str(runs))
    assert listed.returncode == 0, listed.stderr
    rows = {line.split()[0]: line for line in listed.stdout.splitlines()[1:]}
    assert "completed" in rows["a-completed"]
    assert "stopped, resumable" in rows["b-stopped"] and " 50 " in rows["b-stopped"]
    assert f"unreadable: {runs / 'c-bad.jsonl'}:1:1:" in rows["c-bad"]


def test_a_sync_policy_that_does_not_parse_is_refused() -> None:
    """(``SyncPolicy.parse`` itself: tests/bus/test_journal_file.py.)"""
    refused = cli("run", str(CRANFIELD), "--approve", "--sync", "often")
    assert refused.returncode == 2 and "--sync" in refused.stderr


def test_the_learning_of_a_resumed_run_counts_each_observation_once(tmp_path: Path) -> None:
    """The observations a resumed run logs are the uninterrupted run's, each once: the
    replay learns this run's part again from what was learned before it began, and what the
    log holds already is not appended again."""
    a, b = fresh(tmp_path / "a"), fresh(tmp_path / "b")
    la, lb = fresh(tmp_path / "learned-a"), fresh(tmp_path / "learned-b")
    args = ["run", str(CRANFIELD), "--approve"]
    assert cli(*args, "--runs", str(a), "--learn", str(la / "learned.toml")).returncode == 0
    crashed = cli(
        *args, "--runs", str(b), "--learn", str(lb / "learned.toml"), env={CRASH_ENV: "150"}
    )
    assert crashed.returncode == -9
    assert len(_observations(lb)) > 0  # the run logged what it learned as it went
    (log,) = b.glob("*.jsonl")
    resumed = cli("resume", str(log))
    assert resumed.returncode == 0
    assert "from checkpoint" in resumed.stdout  # the learner given the run's part from the log
    # the same observations, each once (their message numbers after the stop count the
    # RunResumed record), and no (run, message) twice in the log
    assert _observations(la, "message") == _observations(lb, "message")
    numbers = [o["message"] for o in _observations(lb)]
    assert len(numbers) == len(set(numbers))


def _observations(folder: Path, *without: str) -> list[dict[str, object]]:
    import json

    (path,) = folder.glob("*.observations.jsonl")
    records = [json.loads(line) for line in path.read_text().splitlines()]
    return [
        {k: v for k, v in r.items() if k not in ("run", "time", *without)}
        for r in records
        if r["record"] == "observation"
    ]
