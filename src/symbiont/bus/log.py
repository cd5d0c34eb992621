"""The event log: the record of a run, every message as one line of JSON.

One file per run, ``runs/<UTC timestamp>-<job name>.jsonl`` (JSON Lines, UTF-8), each line
``to_json`` of one message in the order the bus sent them, flushed as it is written so
that a run that stops mid-way leaves every message up to that point. Attach it to a bus as
a sink (``bus.add_sink(log.write)``). ``read_events`` reads a log back; a line that is not
a message is an ``EventLogError`` at its place (``runs/x.jsonl:12:40: malformed JSON: ...``).
"""

from __future__ import annotations

import re
from datetime import UTC, datetime
from pathlib import Path
from types import TracebackType
from typing import TextIO

from symbiont.bus.errors import EventLogError, MessageDecodeError
from symbiont.bus.messages import Message, from_json, to_json
from symbiont.language.lexer import Source

_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]+")


def log_name(job: str, started: datetime) -> str:
    """``<UTC timestamp>-<job name>.jsonl``; characters unsafe in a file name become ``_``."""
    stamp = started.astimezone(UTC).strftime("%Y%m%dT%H%M%SZ")
    name = _UNSAFE.sub("_", job).strip("._") or "job"
    return f"{stamp}-{name}.jsonl"


class EventLog:
    """Appends messages to one run's JSON Lines file."""

    def __init__(self, path: Path, stream: TextIO) -> None:
        self.path = path
        self._stream = stream

    @classmethod
    def create(
        cls, job: str, runs: Path | str = "runs", started: datetime | None = None
    ) -> EventLog:
        """A new log for a run of ``job`` started at ``started`` (now), under ``runs``.

        Creates the folder. A second run in the same second gets ``-2``, ``-3``, ... after
        the job name rather than overwriting the first's record.
        """
        folder = Path(runs)
        folder.mkdir(parents=True, exist_ok=True)
        base = log_name(job, started or datetime.now(UTC)).removesuffix(".jsonl")
        n = 1
        while True:
            path = folder / (f"{base}.jsonl" if n == 1 else f"{base}-{n}.jsonl")
            try:
                stream = path.open("x", encoding="utf-8", newline="\n")
            except FileExistsError:
                n += 1
                continue
            return cls(path, stream)

    def write(self, message: Message) -> None:
        """Append the message as one line and flush it."""
        self._stream.write(to_json(message) + "\n")
        self._stream.flush()

    def close(self) -> None:
        self._stream.close()

    def __enter__(self) -> EventLog:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def read_events(path: Path | str) -> list[Message]:
    """The messages of an event log, in order; an ``EventLogError`` at the first bad line."""
    source = Source.read(path, EventLogError)
    events: list[Message] = []
    lines = source.text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the newline that ends the last line
    for number, line in enumerate(lines, start=1):
        line = line.removesuffix("\r")
        if not line.strip():
            raise EventLogError(source.name, number, 1, "expected a message, found an empty line")
        try:
            events.append(from_json(line))
        except MessageDecodeError as e:
            col = 1 if e.pos is None else e.pos + 1
            raise EventLogError(source.name, number, col, str(e)) from None
    return events
