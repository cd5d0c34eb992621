"""Capability learning on the command line (3.1): opt-in, reproducible, shown, noticed when
the prior changes, safe across processes and signals."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from conftest import EXAMPLES, REPO


def symbiont(*args: str | Path, cwd: Path = REPO, **kw: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "symbiont", *map(str, args)],
        capture_output=True, text=True, cwd=cwd, check=False, **kw,  # type: ignore[call-overload]
    )  # fmt: skip


@pytest.fixture
def learning_job(tmp_path: Path) -> Path:
    """A copy of the Cranfield job that learns (``learned = "learned.toml"``)."""
    job = tmp_path / "cranfield"
    shutil.copytree(EXAMPLES / "cranfield", job)
    toml = job / "job.toml"
    toml.write_text('learned = "learned.toml"\n' + toml.read_text())
    return job


def summary_lines(stdout: str) -> list[str]:
    """The run's summary without its event log's name (a timestamp)."""
    return [
        line  # (a long name wraps onto a line of its own)
        for line in stdout.splitlines()
        if not line.startswith("event log:") and not line.endswith(".jsonl")
    ]


def test_the_readme_run_is_reproduced_twice_in_a_row(tmp_path: Path) -> None:
    """examples/cranfield does not learn: its run prints the README's figures every time,
    from anywhere, and leaves nothing but its event log."""
    assert "learned" not in (EXAMPLES / "cranfield" / "job.toml").read_text()
    runs = [symbiont("run", EXAMPLES / "cranfield", "--approve", cwd=tmp_path) for _ in range(2)]
    for proc in runs:
        assert proc.returncode == 0, proc.stderr
        assert (
            proc.stderr
            == f"capabilities: {EXAMPLES / 'cranfield' / 'resources.toml'} (not learning)\n"
        )
        assert "makespan 843.5 s (expected 829.2 s), 32 handovers, 85 subtasks" in proc.stdout
        assert "│ human    │       53 │  582.8 │" in proc.stdout
    assert summary_lines(runs[0].stdout) == summary_lines(runs[1].stdout)
    assert [p.name for p in tmp_path.iterdir()] == ["runs"]


def test_a_learning_job_says_what_it_uses_and_allocate_agrees_with_run(
    learning_job: Path, tmp_path: Path
) -> None:
    runs = tmp_path / "runs"
    first = symbiont("run", learning_job, "--approve", "--runs", runs)
    assert first.returncode == 0, first.stderr
    assert first.stderr == (
        f"capabilities: {learning_job / 'learned.toml'} (no observations yet) over"
        f" {learning_job / 'resources.toml'} at prior strength 10\n"
    )
    assert "capability parameters learned this run (summary: learned.toml):" in first.stdout
    allocated = symbiont("allocate", learning_job, "--format", "json")
    assert allocated.returncode == 0, allocated.stderr
    assert "(85 observations from 1 run since 20" in allocated.stderr
    report = tmp_path / "report.json"
    second = symbiont("run", learning_job, "--approve", "--runs", runs, "--seed", "1",
                      "--report", report)  # fmt: skip
    assert second.returncode == 0, second.stderr
    assert allocated.stderr.splitlines()[-1] == second.stderr.splitlines()[-1]
    expected = json.loads(allocated.stdout)["expected_makespan_s"]
    assert json.loads(report.read_text())["expected_makespan_s"] == pytest.approx(expected)
    assert expected != pytest.approx(829.2, abs=0.05)  # learned figures, not the file's
    # --no-learning is the resources file alone, whatever the job says
    plain = symbiont("allocate", learning_job, "--no-learning")
    assert plain.stderr == f"capabilities: {learning_job / 'resources.toml'} (not learning)\n"
    assert "expected makespan 829.2 s" in plain.stdout
    data = tomllib.loads((learning_job / "learned.toml").read_text())
    assert data["observations"] == 170 and data["runs"] == 2


def test_an_edited_resources_file_is_noticed(learning_job: Path, tmp_path: Path) -> None:
    assert symbiont("run", learning_job, "--approve", "--runs", tmp_path).returncode == 0
    resources = learning_job / "resources.toml"
    resources.write_text(resources.read_text().replace("handover_s = 4.0", "handover_s = 5.0"))
    for command in ("run", "allocate", "capabilities"):
        extra = ("--approve", "--runs", tmp_path) if command == "run" else ()
        refused = symbiont(command, learning_job, *extra)
        assert refused.returncode == 2 and "Traceback" not in refused.stderr
        (line,) = refused.stderr.splitlines()
        assert line.startswith(
            f"{learning_job / 'learned.observations.jsonl'}:1:1: learned against"
        )
        assert "pass --force to fold the 85 observations over its new figures" in line
    forced = symbiont("run", learning_job, "--approve", "--runs", tmp_path, "--force")
    assert forced.returncode == 0, forced.stderr
    assert "resources file changed: observations refolded over it" in forced.stderr
    assert symbiont("allocate", learning_job).returncode == 0  # recorded: no refusal now


def test_capabilities_shows_prior_and_learned_with_the_evidence(
    learning_job: Path, tmp_path: Path
) -> None:
    before = symbiont("capabilities", learning_job)
    assert before.returncode == 0 and "(no observations yet)" in before.stderr
    assert not (learning_job / "learned.observations.jsonl").exists()  # looking writes nothing
    assert symbiont("run", learning_job, "--approve", "--runs", tmp_path).returncode == 0
    text = symbiont("capabilities", learning_job)
    assert text.returncode == 0, text.stderr
    header, *rows = [line.split() for line in text.stdout.splitlines()[:17]]
    assert header[:3] == ["resource", "action", "prior"]
    insert = next(r for r in text.stdout.splitlines() if r.split()[:2] == ["robot", "Insert"])
    assert insert.split()[2:5] == ["6.00", "2.00", "0.700"]
    as_json = json.loads(symbiont("capabilities", learning_job, "--format", "json").stdout)
    assert as_json["observations"] == 85 and as_json["runs"] == 1
    (robot_insert,) = [
        c for c in as_json["capabilities"] if (c["resource"], c["action"]) == ("robot", "Insert")
    ]
    assert robot_insert["prior"]["p_success"] == pytest.approx(0.7)
    assert (
        robot_insert["observations"] > 0
        and robot_insert["attempts"] >= robot_insert["observations"]
    )
    low, high = robot_insert["learned"]["mean_s_95"]
    assert low < robot_insert["learned"]["mean_s"] < high
    assert f"{robot_insert['learned']['mean_s']:.2f}" in insert


def test_ten_concurrent_runs_keep_every_observation(learning_job: Path, tmp_path: Path) -> None:
    """Ten processes learning into one file at once: every run's observations are in it."""
    procs = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "symbiont",
                "run",
                str(learning_job),
                "--approve",
                "--no-monitor",
                "--seed",
                str(i),
                "--runs",
                str(tmp_path / "runs"),
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=tmp_path,
        )  # fmt: skip
        for i in range(10)
    ]
    for p in procs:
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    logs = sorted((tmp_path / "runs").glob("*.jsonl"))
    assert len(logs) == 10
    records = [
        json.loads(line)
        for line in (learning_job / "learned.observations.jsonl").read_text().splitlines()
    ]
    assert [r["record"] for r in records].count("prior") == 1
    seen = {(r["run"], r["message"]) for r in records if r["record"] == "observation"}
    for log in logs:  # each run's every completed subtask, by its line in its event log
        messages = [  # not the journal's checkpoint records: lines, not messages sent
            t for t in (json.loads(line)["type"] for line in log.read_text().splitlines())
            if t != "Checkpoint"
        ]  # fmt: skip
        completed = {
            (log.stem, n) for n, t in enumerate(messages, start=1) if t == "SubtaskCompleted"
        }
        assert len(completed) == 85 and completed <= seen
    assert len(seen) == 850
    assert tomllib.loads((learning_job / "learned.toml").read_text())["observations"] == 850
    assert not list(learning_job.glob(".learned.toml.*"))


def test_a_run_stopped_by_a_signal_keeps_what_it_learned(
    learning_job: Path, tmp_path: Path
) -> None:
    log = learning_job / "learned.observations.jsonl"
    p = subprocess.Popen(
        [sys.executable, "-m", "symbiont", "run", str(learning_job), "--approve",
         "--no-monitor", "--realtime", "50", "--runs", str(tmp_path)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        for _ in range(600):  # until a few observations are in (bounded: 60 s)
            if log.exists() and log.read_text().count('"observation"') >= 3:
                break
            time.sleep(0.1)
        os.kill(p.pid, signal.SIGTERM)
        p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 128 + signal.SIGTERM  # stopped at a safe point (issue 12)
    kept = log.read_text().count('"observation"')
    assert 3 <= kept < 85
    shown = symbiont("capabilities", learning_job, "--format", "json")
    assert json.loads(shown.stdout)["observations"] == kept


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--explore", "0.02"), "--explore learns for the next runs: name a learned file"),
        (("--explore", "lots"), "expected a fraction of the expected makespan such as 0.02"),
        (("--explore", "2"), "must be below 1, not 2.0 (write seconds as 2s)"),
        (("--truth", "examples/cranfield/rules.txt"), "rules.txt:"),
    ],
)
def test_bad_learning_flags_are_one_line_and_exit_2(args: tuple[str, ...], message: str) -> None:
    proc = symbiont("run", "examples/cranfield", "--approve", "--runs", "/nonexistent/x", *args)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert message in proc.stderr.splitlines()[-1]


def test_allocate_explore_marks_the_subtasks_given_to_learn(learning_job: Path) -> None:
    """``allocate --explore`` shows what ``run --explore`` would allocate, the explored
    subtasks marked and within the budget."""
    shutil.copy(
        REPO / "benchmarks" / "learning" / "robot-underrated.toml", learning_job / "resources.toml"
    )
    plain = json.loads(symbiont("allocate", learning_job, "--format", "json").stdout)
    marked = []
    for seed in range(6):
        proc = symbiont("allocate", learning_job, "--format", "json", "--explore", "15s",
                        "--seed", str(seed))  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        data = json.loads(proc.stdout)
        assert data["expected_makespan_s"] <= plain["expected_makespan_s"] + 15 + 1e-6
        marked += [a for a in data["assignments"] if a["learning"]]
    assert marked and all(a["reason"].startswith("to learn: ") for a in marked)
    assert not any(a["learning"] for a in plain["assignments"])
