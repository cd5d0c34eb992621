"""The event log as a journal (issue 12): durability policy, torn lines, the crash hook."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from bus_examples import EXAMPLES

from symbiont.bus.log import CRASH_ENV, EventLog, SyncPolicy, read_events, read_journal
from symbiont.bus.messages import to_json

from conftest import REPO


def test_sync_policies_parse_and_refuse() -> None:
    assert SyncPolicy.parse("dispatch") == SyncPolicy()
    assert SyncPolicy.parse("batch:20") == SyncPolicy("batch", 20.0)
    assert SyncPolicy.parse("batch 5") == SyncPolicy("batch", 5.0)
    assert str(SyncPolicy.parse("every")) == "every"
    for bad in ("sometimes", "batch", "batch:-1", "none:3"):
        with pytest.raises(ValueError, match="expected|takes no"):
            SyncPolicy.parse(bad)


def test_dispatch_policy_syncs_at_each_dispatch_and_the_end(tmp_path: Path) -> None:
    from symbiont.bus.messages import Dispatch, JobAborted, JobCompleted

    with EventLog.create("j", tmp_path) as log:
        for m in EXAMPLES:
            log.write(m)
        syncs = log.syncs
    ends = sum(isinstance(m, Dispatch | JobCompleted | JobAborted) for m in EXAMPLES)
    assert syncs == ends
    assert read_events(log.path) == list(EXAMPLES)
    with EventLog.create("n", tmp_path, sync=SyncPolicy("none")) as quiet:
        for m in EXAMPLES:
            quiet.write(m)
        assert quiet.syncs == 0


def test_a_torn_last_line_is_left_out_with_a_warning(tmp_path: Path) -> None:
    lines = [to_json(m) + "\n" for m in EXAMPLES[:5]]
    path = tmp_path / "run.jsonl"
    path.write_bytes("".join(lines).encode() + to_json(EXAMPLES[5]).encode()[:17])
    read = read_journal(path)
    assert len(read.events) == 5 and read.size == len("".join(lines).encode())
    assert read.torn.startswith(f"{path}:6:1: warning: the last line is torn")
    path.write_bytes("".join(lines).encode() + b"garbage\n")
    with pytest.raises(Exception, match=r"run.jsonl:6:1:"):
        read_journal(path)


def test_the_crash_hook_kills_after_line_k(tmp_path: Path) -> None:
    env = {**os.environ, CRASH_ENV: "40"}
    done = subprocess.run(
        [sys.executable, "-m", "symbiont", "run", str(REPO / "examples" / "cranfield"),
         "--approve", "--no-learning", "--runs", str(tmp_path)],
        env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == -9
    (log,) = tmp_path.glob("*.jsonl")
    assert len(read_events(log)) == 40


def test_a_full_disk_names_the_journal_exits_3_and_leaves_whole_lines(tmp_path: Path) -> None:
    small = tmp_path / "small"
    small.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=96k", "tmpfs", str(small)], capture_output=True
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {mounted.stderr.decode().strip()}")
    try:
        done = subprocess.run(
            [sys.executable, "-m", "symbiont", "run", str(REPO / "examples" / "cranfield"),
             "--approve", "--no-learning", "--runs", str(small)],
            capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        assert done.returncode == 3, done.stderr
        (log,) = small.glob("*.jsonl")
        assert f"{log}: cannot write the event log: No space left on device" in done.stderr
        assert "Traceback" not in done.stderr
        assert len(read_events(log)) > 0  # whole lines only: the failed write was cut back
    finally:
        subprocess.run(["umount", str(small)], capture_output=True)
