"""The event log: one JSON line per message, read back identical, bad lines at their place."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta, timezone
from pathlib import Path

import pytest
from bus_examples import EXAMPLES, PLAN, TREE

from symbiont.bus.bus import InProcessBus
from symbiont.bus.errors import BusError, EventLogError
from symbiont.bus.log import EventLog, log_name, read_events
from symbiont.bus.messages import (
    GoalGiven,
    Message,
    PlanReady,
    Reply,
    Request,
    SensorReading,
    to_json,
)
from symbiont.errors import InputError

STARTED = datetime(2024, 5, 17, 9, 30, 5, tzinfo=UTC)


def test_the_log_is_named_after_the_utc_start_and_the_job(tmp_path: Path) -> None:
    runs = tmp_path / "runs"
    with EventLog.create("cranfield", runs, STARTED) as log:
        assert log.path == runs / "20240517T093005Z-cranfield.jsonl"
    assert log.path.exists()
    eastern = STARTED.astimezone(timezone(timedelta(hours=-5)))
    assert log_name("cranfield", eastern) == "20240517T093005Z-cranfield.jsonl"
    assert log_name("pin kitting/2", STARTED) == "20240517T093005Z-pin_kitting_2.jsonl"
    assert log_name("..", STARTED) == "20240517T093005Z-job.jsonl"


def test_a_second_run_in_the_same_second_gets_its_own_file(tmp_path: Path) -> None:
    paths = []
    for _ in range(3):
        with EventLog.create("cranfield", tmp_path, STARTED) as log:
            paths.append(log.path.name)
    assert paths == [
        "20240517T093005Z-cranfield.jsonl",
        "20240517T093005Z-cranfield-2.jsonl",
        "20240517T093005Z-cranfield-3.jsonl",
    ]


def test_every_message_is_one_flushed_line_read_back_identical(tmp_path: Path) -> None:
    """A lone reading is its own line too, written with the next message (a batch of one)."""
    with EventLog.create("cranfield", tmp_path / "runs", STARTED) as log:
        for n, message in enumerate(EXAMPLES, start=1):
            log.write(message)
            held = isinstance(message, SensorReading)
            assert len(log.path.read_text(encoding="utf-8").splitlines()) == n - held  # flushed
    lines = log.path.read_text(encoding="utf-8").splitlines()
    assert lines == [to_json(m) for m in EXAMPLES]
    assert read_events(log.path) == list(EXAMPLES)


def test_a_bus_sink_records_the_whole_conversation(tmp_path: Path) -> None:
    bus = InProcessBus()
    bus.respond(
        GoalGiven,
        lambda r: PlanReady(
            time_s=1.0,
            sender="job_planner",
            correlation_id=r.correlation_id,
            plan=PLAN,
            emt=(),
            task_tree=TREE,
        ),
    )
    delivered: list[Message] = []
    bus.subscribe(Message, delivered.append)
    with EventLog.create("j", tmp_path, STARTED) as log:
        bus.add_sink(log.write)
        for message in EXAMPLES:
            if type(message) is GoalGiven:
                bus.request(message)
            elif not isinstance(message, Request | Reply):
                bus.publish(message)
        bus.run_until_idle()
    assert read_events(log.path) == delivered
    assert [type(m).__name__ for m in delivered][:3] == ["RunStarted", "GoalGiven", "PlanReady"]


def write_lines(path: Path, *lines: str) -> Path:
    path.write_text("".join(line + "\n" for line in lines), encoding="utf-8")
    return path


def test_a_malformed_line_is_one_line_error_at_its_place(tmp_path: Path) -> None:
    good = to_json(EXAMPLES[0])
    path = write_lines(tmp_path / "run.jsonl", good, good[:-1] + ",}")
    with pytest.raises(EventLogError) as caught:
        read_events(path)
    text = str(caught.value)
    place = f"{path}:2:{len(good) + 1}"
    assert text == f"{place}: malformed JSON: trailing comma in object"
    assert "\n" not in text
    assert isinstance(caught.value, InputError) and isinstance(caught.value, BusError)
    assert (caught.value.line, caught.value.col) == (2, len(good) + 1)


@pytest.mark.parametrize(
    ("line", "match"),
    [
        ('{"type":"Gossip","time_s":0}', r":3:1: unknown message type 'Gossip'"),
        (
            '{"type":"JobAborted","time_s":0,"sender":"x","job":"j"}',
            r":3:1: JobAborted: missing field 'reason'",
        ),
        ("", ":3:1: expected a message, found an empty line"),
        ('{"type": "JobAborted"', ":3:22: malformed JSON"),
    ],
)
def test_each_kind_of_bad_line_is_named(tmp_path: Path, line: str, match: str) -> None:
    good = to_json(EXAMPLES[0])
    path = write_lines(tmp_path / "run.jsonl", good, good, line, good)
    with pytest.raises(EventLogError, match=match):
        read_events(path)


def test_a_log_that_is_not_text_or_not_there(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    path.write_bytes(to_json(EXAMPLES[0]).encode() + b'\n{"type":\xff}\n')
    with pytest.raises(EventLogError, match=r"run.jsonl:2:9: expected UTF-8 text"):
        read_events(path)
    with pytest.raises(EventLogError, match=r"missing.jsonl:1:1: expected a file"):
        read_events(tmp_path / "missing.jsonl")


def test_an_empty_log_has_no_events(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    path.write_text("", encoding="utf-8")
    assert read_events(path) == []
