"""What an operator reads (issue 10): the Gantt chart, the report, symbiont log."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from symbiont.allocation.resources import read_resources
from symbiont.bus.log import read_events
from symbiont.execution.monitor import MonitorOptions
from symbiont.execution.run import Monitoring, run_job
from symbiont.execution.scenario import read_scenario
from symbiont.execution.timeline import timeline_of
from symbiont.interface.gantt import draw_gantt
from symbiont.interface.run_outputs import report_json
from symbiont.monitoring.sensors import read_sensor_model
from symbiont.recovery.fixes import read_plan_fixes

from conftest import EXAMPLES, REPO, load_example

JOB = load_example("cranfield")
RESOURCES = read_resources(JOB.inputs.resources)  # type: ignore[arg-type]
MODEL = read_sensor_model(EXAMPLES / "cranfield" / "sensors.toml")
FIXES = read_plan_fixes(
    EXAMPLES / "cranfield" / "recovery.toml", JOB.problem.types, JOB.problem.rules
)
DROP_LEVER = EXAMPLES / "cranfield" / "scenarios" / "drop-lever.toml"


def drop_lever(tmp_path: Path):  # type: ignore[no-untyped-def]
    monitoring = Monitoring(MODEL, FIXES, MonitorOptions(), read_scenario(DROP_LEVER))
    return run_job(JOB, RESOURCES, runs=tmp_path, monitoring=monitoring)


def test_the_report_lists_every_attempt_and_incident(tmp_path: Path) -> None:
    s = drop_lever(tmp_path)
    data = report_json(s)
    outcomes = [a["outcome"] for a in data["attempts"]]
    assert outcomes.count("interrupted") == 1  # subtask 8, when the Lever fell
    assert len(data["attempts"]) == len(s.bars) + 1
    (interrupted,) = [a for a in data["attempts"] if a["outcome"] == "interrupted"]
    assert (interrupted["id"], interrupted["attempt"]) == (8, 1)
    (incident,) = data["incidents"]
    assert incident["decision"] == "replan" and incident["decided_by"] == "script"
    assert {"sensor": "tactile", "expected": "1", "actual": "0", "agrees": False} in incident[
        "readings"
    ]
    per = data["per_resource"]
    assert sum(r["subtasks"] for r in per.values()) == len(s.bars)
    assert sum(r["busy_s"] for r in per.values()) == data["work_s"]
    assert data["waiting_for_human_s"] == 0.0  # virtual time: an answer takes none
    assert data["outcome"] == "completed"


def test_the_timeline_from_the_log_is_the_runs(tmp_path: Path) -> None:
    s = drop_lever(tmp_path)
    assert s.log is not None and s.timeline is not None
    assert timeline_of(read_events(s.log), RESOURCES.names) == s.timeline
    kinds = [m.kind for m in s.timeline.marks]
    assert kinds == ["fault", "detection", "decision", "recovery"]
    assert len(s.timeline.handovers) == s.handovers


def test_gantt_pngs_of_a_fault_free_and_a_drop_lever_run(tmp_path: Path) -> None:
    free = run_job(JOB, RESOURCES, runs=None)
    drawn = draw_gantt(free, tmp_path / "free.png")
    assert (drawn.bars, drawn.marks) == (85, 0)
    assert drawn.named == 85  # every bar named, alone or in a run of narrow ones ("4-5")
    assert drawn.labels >= 60
    drawn = draw_gantt(drop_lever(tmp_path), tmp_path / "drop.png")
    assert (drawn.bars, drawn.marks) == (88, 4)  # 87 done and the interrupted attempt
    assert drawn.named == 88
    assert (tmp_path / "drop.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_gantt_of_a_500_subtask_job(tmp_path: Path) -> None:
    sys.path.insert(0, str(REPO / "benchmarks"))
    from symbiont.job import load_job, read_job_file

    from cranfield_n import write_job

    write_job(tmp_path, 100)
    s = run_job(load_job(read_job_file(tmp_path)), RESOURCES, runs=None)
    drawn = draw_gantt(s, tmp_path / "big.png")
    assert drawn.bars == 500
    assert 60 <= drawn.labels < 500  # aggregated where they do not fit, never none
    assert drawn.named >= 200 and drawn.named > drawn.labels  # runs ("33-36") name several


def test_symbiont_log_prints_the_timeline_and_follows(tmp_path: Path) -> None:
    s = drop_lever(tmp_path)
    assert s.log is not None
    done = subprocess.run(
        [sys.executable, "-m", "symbiont", "log", str(s.log)],
        capture_output=True, text=True, cwd=REPO,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("Cranfield Benchmark assembly: symbiont ")
    assert any("fault" in x and "drop dropped(Lever)" in x for x in lines)
    assert any("decision" in x and "script: replan" in x for x in lines)
    assert lines[-1].endswith("completed")
    as_json = subprocess.run(
        [sys.executable, "-m", "symbiont", "log", str(s.log), "--format", "json"],
        capture_output=True, text=True, cwd=REPO,
    )  # fmt: skip
    data = json.loads(as_json.stdout)
    assert data["header"]["type"] == "RunStarted"
    assert [e["kind"] for e in data["events"]] == ["fault", "detection", "decision", "recovery"]
    # --follow on a log still being written: half of it now, the rest later
    text = s.log.read_text().splitlines(keepends=True)
    growing = tmp_path / "growing.jsonl"
    growing.write_text("".join(text[: len(text) // 2]))
    follow = subprocess.Popen(
        [sys.executable, "-m", "symbiont", "log", str(growing), "--follow"],
        stdout=subprocess.PIPE, text=True, cwd=REPO,
    )  # fmt: skip
    assert follow.stdout is not None
    first = follow.stdout.readline()  # the header: it reads while the run goes on
    assert first.startswith("Cranfield Benchmark assembly")
    with growing.open("a") as f:
        f.write("".join(text[len(text) // 2 :]))
    out, _ = follow.communicate(timeout=60)
    assert follow.returncode == 0
    assert out.splitlines()[-1].endswith("completed")
