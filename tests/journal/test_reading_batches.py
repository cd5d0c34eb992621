"""Sensor readings journalled in batches (issue 11, settled: "sensor readings ... are
journalled in batches"): consecutive readings are one line, read back one message each."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from symbiont.bus.errors import EventLogError, SimulatedCrash
from symbiont.bus.log import (
    BATCH_BYTES,
    CRASH_ENV,
    EventLog,
    SyncPolicy,
    decode_line,
    read_events,
    read_journal,
)
from symbiont.bus.messages import (
    Dispatch,
    JobCompleted,
    Message,
    SensorReading,
    SubtaskStarted,
    to_json,
)
from symbiont.interface.cli import main

SENSORS = ("tactile", "gripper_width", "position")


def reading(i: int, sender: str = "sensors") -> SensorReading:
    value: bool | float | tuple[float, ...] = (
        (float(i), -20.0, 40.0, 180.0, 0.0, 0.0)
        if i % 3 == 2
        else bool(i % 2)
        if i % 3
        else i * 0.5
    )
    return SensorReading(time_s=i / 3, sender=sender, sensor=SENSORS[i % 3], value=value)


def dispatch(t: float, subtask: int = 1) -> Dispatch:
    return Dispatch(time_s=t, sender="executive", subtask_id=subtask, resource="robot",
                    elements=("Move_Arm(Curr_Loc,Lever:Hover_pos)",), expected_s=4.0)  # fmt: skip


def lines_of(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").splitlines()


def test_consecutive_readings_are_one_line_closed_before_the_next_message(tmp_path: Path) -> None:
    readings = [reading(i) for i in range(6)]
    with EventLog.create("j", tmp_path) as log:
        for m in readings:
            log.write(m)
        assert log.path.read_bytes() == b""  # held for the batch
        assert log.lines == 6
        log.write(dispatch(2.0))
        first, second = lines_of(log.path)  # the batch, then the Dispatch: written, synced
        assert log.syncs == 1 and log.records == 2 and log.lines == 7
        assert read_events(log.path) == [*readings, dispatch(2.0)]
    record = json.loads(first)
    assert record["type"] == "SensorReadings"
    assert record["readings"][0] == {"time_s": 0.0, "sender": "sensors",
                                     "sensor": "tactile", "value": 0.0}  # fmt: skip
    assert [json.loads(to_json(m)) | {"type": None} for m in readings] == [
        r | {"type": None} for r in record["readings"]
    ]
    assert second == to_json(dispatch(2.0))


def test_a_lone_reading_is_its_own_message_line(tmp_path: Path) -> None:
    with EventLog.create("j", tmp_path) as log:
        log.write(reading(1))
        log.write(dispatch(1.0))
    assert lines_of(log.path) == [to_json(reading(1)), to_json(dispatch(1.0))]


def test_a_batch_is_closed_at_its_size_bound_at_sync_and_at_close(tmp_path: Path) -> None:
    n = 1_000
    with EventLog.create("j", tmp_path, sync=SyncPolicy("none")) as log:
        for i in range(n):
            log.write(reading(i))
        bounded = lines_of(log.path)
        assert 0 < len(bounded) < n // 100
        assert all(len(line) < BATCH_BYTES + 200 for line in bounded)
        log.sync()  # even with --sync none: what is held is written
        synced = len(lines_of(log.path))
        assert synced == len(bounded) + 1
        log.write(reading(n))
        log.write(reading(n + 1))
    assert len(lines_of(log.path)) == synced + 1  # the close wrote the last two
    assert read_events(log.path) == [reading(i) for i in range(n + 2)]


def _messages() -> st.SearchStrategy[list[Message]]:
    one = st.one_of(
        st.integers(0, 99).map(reading),
        st.integers(0, 99).map(lambda i: reading(i, sender="suite2")),
        st.integers(1, 9).map(lambda i: dispatch(float(i), i)),
        st.integers(1, 9).map(
            lambda i: SubtaskStarted(
                time_s=float(i), sender="robot", subtask_id=i, resource="robot"
            )
        ),
    )
    return st.lists(one, max_size=60)


@given(messages=_messages(), mode=st.sampled_from(["dispatch", "every", "batch 0", "none"]))
def test_any_mix_reads_back_as_written_and_every_dispatch_follows_its_readings(
    tmp_path_factory: pytest.TempPathFactory, messages: list[Message], mode: str
) -> None:
    folder = tmp_path_factory.mktemp("mix")
    with EventLog.create("j", folder, sync=SyncPolicy.parse(mode)) as log:
        for k, m in enumerate(messages, start=1):
            log.write(m)
            if isinstance(m, Dispatch):  # the write-ahead rule: on file with all before it
                assert read_events(log.path) == messages[:k]
    assert read_events(log.path) == messages
    held = [isinstance(m, SensorReading) for m in messages]
    runs = sum(1 for k, r in enumerate(held) if not r or k == 0 or not held[k - 1])
    assert log.records == (len(messages) if mode in ("every", "batch 0") else runs)


def test_a_torn_last_batch_is_left_out_and_the_journal_goes_on(tmp_path: Path) -> None:
    with EventLog.create("j", tmp_path) as log:
        log.write(dispatch(0.0))
        for i in range(9):
            log.write(reading(i))
    whole = log.path.read_bytes()
    head = whole[: whole.index(b"\n") + 1]
    log.path.write_bytes(whole[:-40])  # the crash cut the batch's write short
    torn = read_journal(log.path)
    assert torn.events == (dispatch(0.0),) and torn.size == len(head)
    assert torn.torn.startswith(f"{log.path}:2:1: warning: the last line is torn")
    with EventLog.append_to(log.path, len(torn.events), torn.size) as more:
        more.write(reading(20))
        more.write(reading(21))
        assert more.lines == 3
    assert read_events(log.path) == [dispatch(0.0), reading(20), reading(21)]


@pytest.mark.parametrize(
    ("line", "match"),
    [
        ('{"type":"SensorReadings","readings":[]}',
         r"run.jsonl:2:1: SensorReadings.readings: expected array of length >= 1"),
        ('{"type":"SensorReadings","readings":[{"time_s":"0","sender":"s","sensor":"t","value":1}]}',
         r"run.jsonl:2:1: SensorReadings.readings\[0\].time_s: expected float, got str"),
        ('{"type":"SensorReadings","readings":[{"time_s":0,"sender":"s","sensor":"t"}]}',
         r"run.jsonl:2:1: SensorReadings.readings\[0\]: object missing required field value"),
        ('{"type":"SensorReadings","readings":[{"time_s":0,"sender":"","sensor":"t","value":1}]}',
         r"run.jsonl:2:1: SensorReading.sender: expected a module name"),
        ('{"type":"SensorReadings","readings":[{"time_s":0,', r"run.jsonl:2:\d+: malformed JSON"),
    ],
)  # fmt: skip
def test_a_bad_batch_is_refused_at_its_place(tmp_path: Path, line: str, match: str) -> None:
    path = tmp_path / "run.jsonl"
    path.write_text(f"{to_json(dispatch(0.0))}\n{line}\n{to_json(dispatch(1.0))}\n")
    with pytest.raises(EventLogError, match=match):
        read_events(path)


def test_a_hand_spaced_batch_reads_and_a_journal_of_reading_lines_still_does(
    tmp_path: Path,
) -> None:
    spaced = (
        '{ "type" : "SensorReadings", "readings": [ {"time_s": 1, "sender": "s",'
        ' "sensor": "t", "value": 1} ] }'
    )
    assert decode_line(spaced) == [SensorReading(time_s=1.0, sender="s", sensor="t", value=1)]
    path = tmp_path / "old.jsonl"  # as written before batches: one line a reading
    path.write_text("".join(to_json(m) + "\n" for m in [reading(0), reading(1), dispatch(1.0)]))
    assert read_events(path) == [reading(0), reading(1), dispatch(1.0)]


def test_the_crash_hook_counts_messages_and_fires_once_the_batch_holding_k_is_written(
    tmp_path: Path,
) -> None:
    log = EventLog.create("j", tmp_path, crash_after=5)
    log.write(dispatch(0.0))
    for i in range(6):
        log.write(reading(i))  # messages 2..7, held
    with pytest.raises(SimulatedCrash, match="crash after message 5"):
        log.write(JobCompleted(time_s=3.0, sender="executive", job="j", makespan_s=3.0))
    assert read_events(log.path) == [dispatch(0.0), *(reading(i) for i in range(6))]


def test_symbiont_log_reads_a_batched_journal_as_the_same_messages_one_a_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    messages: list[Message] = [dispatch(0.0), *(reading(i) for i in range(7)), dispatch(3.0, 2)]
    with EventLog.create("j", tmp_path / "batched") as log:
        for m in messages:
            log.write(m)
    plain = tmp_path / "plain.jsonl"
    plain.write_text("".join(to_json(m) + "\n" for m in messages))
    shown = []
    for path in (log.path, plain):
        main(["log", str(path)])
        shown.append(capsys.readouterr().out)
    assert shown[0] == shown[1]
    assert "not ended (the log stops here)" in shown[0]


def test_a_real_kill_inside_a_batch_leaves_the_journal_whole_to_the_batchs_end(
    tmp_path: Path,
) -> None:
    """SIGKILL by the hook at message 5, a reading held in a batch: the kill comes once the
    batch's line is written (before the message that closed it), and the journal reads whole."""
    script = (
        "import sys\n"
        "from pathlib import Path\n"
        "sys.path.insert(0, sys.argv[2])\n"
        "from test_reading_batches import dispatch, reading\n"
        "from symbiont.bus.log import EventLog\n"
        "log = EventLog.create('j', Path(sys.argv[1]))\n"
        "log.write(dispatch(0.0))\n"
        "for i in range(6):\n"
        "    log.write(reading(i))\n"
        "log.write(dispatch(3.0, 2))\n"
        "print('not killed')\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script, str(tmp_path), str(Path(__file__).parent)],
        env={**os.environ, CRASH_ENV: "5"}, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == -9, done.stdout + done.stderr
    (log,) = tmp_path.glob("*.jsonl")
    journal = read_journal(log)
    assert journal.torn == "" and journal.events == (dispatch(0.0), *(reading(i) for i in range(6)))
    assert len(lines_of(log)) == 2
