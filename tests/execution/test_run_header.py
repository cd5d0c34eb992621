"""The run header: RunStarted, the first line of every event log (issue 10)."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

from symbiont import __version__
from symbiont.allocation.resources import read_resources
from symbiont.bus.log import read_events
from symbiont.bus.messages import RunStarted, from_json
from symbiont.execution.run import run_job

from conftest import REPO, load_example


def test_the_first_message_of_a_run_is_its_header(tmp_path: Path) -> None:
    job = load_example("cranfield")
    assert job.inputs.resources is not None
    before = datetime.now(UTC)
    s = run_job(
        job,
        read_resources(job.inputs.resources),
        seed=4,
        policy="min-time",
        runs=tmp_path,
        options={"approve": True, "realtime": None},
    )
    assert s.log is not None
    events = read_events(s.log)
    header = events[0]
    assert isinstance(header, RunStarted)
    assert [type(m) for m in events].count(RunStarted) == 1
    assert (header.job, header.version, header.seed) == (job.name, __version__, 4)
    assert (header.planner, header.policy, header.monitored) == ("goalstack", "min-time", False)
    assert [(o.name, o.value) for o in header.options] == [("approve", "true"), ("realtime", "")]
    started = datetime.fromisoformat(header.started_utc)
    assert before.replace(microsecond=0) <= started <= datetime.now(UTC)
    roles = {f.role: f for f in header.files}
    assert {"job", "rules", "state", "resources", "sensors", "recovery"} <= set(roles)
    for f in header.files:
        assert f.sha256 == hashlib.sha256(Path(f.path).read_bytes()).hexdigest()


def test_the_run_command_records_its_flags_and_the_scenario(tmp_path: Path) -> None:
    scenario = "examples/cranfield/scenarios/drop-lever.toml"
    proc = subprocess.run(
        [sys.executable, "-m", "symbiont", "run", "examples/cranfield", "--approve", "--seed", "2",
         "--scenario", scenario, "--runs", str(tmp_path), "--no-learning"],
        capture_output=True, text=True, cwd=REPO,
    )  # fmt: skip
    assert proc.returncode in (0, 1), proc.stderr
    (log,) = tmp_path.glob("*.jsonl")
    header = from_json(log.read_text().splitlines()[0])
    assert isinstance(header, RunStarted)
    options = {o.name: o.value for o in header.options}
    # paths absolute, so that a journal resumes from any directory (issue 12)
    assert options["seed"] == "2" and options["scenario"] == str(REPO / scenario)
    assert files_absolute(header)
    assert options["approve"] == "true"
    assert header.monitored
    files = {f.role: f for f in header.files}
    digest = hashlib.sha256((REPO / scenario).read_bytes()).hexdigest()
    assert files["scenario"].sha256 == digest


def files_absolute(header: RunStarted) -> bool:
    return all(Path(f.path).is_absolute() for f in header.files)


def test_a_header_written_before_a_field_existed_still_reads() -> None:
    """Later issues add fields with defaults: an older log's header reads with them."""
    old = {
        "type": "RunStarted", "time_s": 0.0, "sender": "executive", "job": "j",
        "version": "0.0.1", "seed": 0, "planner": "goalstack", "policy": "",
        "started_utc": "2026-12-16T20:00:00.000Z",
    }  # fmt: skip
    header = from_json(json.dumps(old))
    assert isinstance(header, RunStarted)
    assert header.files == () and header.options == () and not header.monitored
