"""The event log: the run's journal, every message in one line of JSON.

One file per run, ``runs/<UTC timestamp>-<job name>.jsonl`` (JSON Lines, UTF-8), each line
``to_json`` of one message in the order the bus sent them -- except sensor readings. Attach
it to a bus as a sink (``bus.add_sink(log.write)``). It is a journal (``docs/decisions.md``,
"The event log as a journal"): each line goes to the operating system as it is written, in
one ``write``, and is made durable (``fsync``) as the ``SyncPolicy`` says -- by default at
every ``Dispatch`` and at the run's end, the write-ahead rule: a subtask reaches the cell
only once its ``Dispatch`` is on disk, with every message before it (group commit).

**Readings in batches** (issue 11: "sensor readings ... are journalled in batches"). A served
sensor suite pushes thousands of ``SensorReading``s a run; consecutive ones are held and
written as one line, a ``SensorReadings`` record holding them in the order sent::

    {"type":"SensorReadings","readings":[{"time_s":0.0,"sender":"sensors","sensor":"tactile",
     "value":0},{"time_s":0.0,"sender":"sensors","sensor":"gripper_width","value":8.0}]}

(one line in the file): each reading is its message's JSON without its ``"type"``. A batch is
closed -- written -- before the next message that is not a reading, once its readings pass
``BATCH_BYTES``, and at every ``sync`` and ``close``; a batch of one reading is written as
the reading's own ``SensorReading`` line. So what the file holds is always the messages sent,
in order, up to some point: a ``Dispatch`` is written, and synced, after every reading before
it; what a crash can lose beyond what it loses of any line is the readings held since the
last message that was not one -- as the transport may drop a reading (they use drop). The
batch record is the journal's, never sent on a bus: ``docs/messages.schema.json`` describes
the messages it holds. ``read_events`` and ``read_journal`` give the readings back one
message each, in order, so every reader of a journal sees the messages the bus sent; every
count of the journal's *lines* -- ``EventLog.lines``, the ``Checkpoint`` and ``RunResumed``
records, the crash hook -- counts messages, a batch line as many as it holds.

A write that fails (a full disk) cuts the file back to its last whole line and raises
``JournalWriteError`` naming the journal, so that what is left resumes once there is room.

``read_events`` reads a log back; a line that is not a message is an ``EventLogError`` at
its place (``runs/x.jsonl:12:40: malformed JSON: ...``). ``read_journal`` reads a journal
after a crash: a torn last line (no newline, not a message or batch: the write the crash cut
short) is left out with a warning at its place; anything else that is not a message is
refused. ``decode_line`` gives the messages of one line (``symbiont log`` reads line by line).

The crash-point hook for tests: ``SYMBIONT_CRASH_AFTER_MESSAGE=k`` makes the process kill
itself with SIGKILL once the line holding message k of the journal is written
(``crash_after`` does the same in process, raising ``SimulatedCrash``).
"""

from __future__ import annotations

import os
import re
import signal
import time
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from types import TracebackType
from typing import Annotated

import msgspec

from symbiont.bus.errors import (
    BusError,
    EventLogError,
    JournalWriteError,
    MessageDecodeError,
    SimulatedCrash,
)
from symbiont.bus.messages import (
    Dispatch,
    JobAborted,
    JobCompleted,
    Message,
    SensorReading,
    encode,
    from_json,
    to_json,
)
from symbiont.bus.messages.codec import malformed, split_error  # the codec's wording

_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]+")

CRASH_ENV = "SYMBIONT_CRASH_AFTER_MESSAGE"
"""The test hook: kill this process with SIGKILL right after the journal line holding message
k is written (``k``; a batch's line holds several), or raise ``SimulatedCrash`` there
(``raise:k``, for tests that run in process)."""

SYNC_MODES = ("dispatch", "every", "batch", "none")

BATCH_BYTES = 16_384
"""A batch of readings is closed once its readings' JSON passes this many bytes (about 200
readings of the Cranfield suite): a bound on a line's length and on what a crash loses."""


class SensorReadings(
    msgspec.Struct, frozen=True, tag_field="type", tag=True, forbid_unknown_fields=True
):
    """The journal's record of consecutive ``SensorReading``s (the module docstring): one
    line, each reading its message's JSON without the ``"type"``, in the order sent."""

    readings: Annotated[tuple[SensorReading, ...], msgspec.Meta(min_length=1)]


_BATCH_HEAD = b'{"type":"SensorReadings","readings":['
_BATCH_LINE = re.compile(rb'\s*\{\s*"type"\s*:\s*"SensorReadings"')
_BATCH_DECODER = msgspec.json.Decoder(SensorReadings, strict=True)
_READING_TAG = b'{"type":"SensorReading",'


def _entry(reading: SensorReading) -> bytes:
    """The reading's JSON without its ``"type"``: an item of a batch (``encode`` puts the
    type first, and raises a ``BusError`` for a reading with no JSON form)."""
    data = encode(reading)
    if not data.startswith(_READING_TAG):
        raise BusError(f"SensorReading: expected its JSON to begin {_READING_TAG.decode()}")
    return b"{" + data[len(_READING_TAG) :]


def decode_line(line: str | bytes) -> list[Message]:
    """The messages of one journal line: one message, or the readings of a batch.

    A ``MessageDecodeError`` says what is wrong (``pos``: where, for malformed JSON), as
    ``from_json`` does; a batch's errors name the reading (``SensorReadings.readings[3]...``).
    """
    data = line.encode("utf-8") if isinstance(line, str) else line
    if not _BATCH_LINE.match(data):
        return [from_json(line)]
    try:
        return list(_BATCH_DECODER.decode(data).readings)
    except msgspec.ValidationError as e:
        what, path = split_error(str(e))
        what = what.replace("`", "")
        text = f"SensorReadings{path[1:]}: {what[:1].lower()}{what[1:]}"
        raise MessageDecodeError(text) from None
    except msgspec.DecodeError as e:  # malformed JSON: the codec's words, with the place
        raise malformed(data, str(e)) from None
    except BusError as e:  # a reading's own check (an empty sender)
        raise MessageDecodeError(str(e)) from None


@dataclass(frozen=True, slots=True)
class SyncPolicy:
    """When the journal is made durable (``fsync``).

    ``dispatch`` (the default): at every Dispatch and at the run's end -- the write-ahead
    rule, the messages since the last sync committed together. ``every``: after each
    message. ``batch``: at most ``batch_ms`` after a message was written (and at the end);
    a Dispatch may reach the cell before it is durable. ``none``: never (the operating
    system writes when it will; a killed process loses nothing, a power cut may).
    """

    mode: str = "dispatch"
    batch_ms: float = 0.0

    @classmethod
    def parse(cls, text: str) -> SyncPolicy:
        """``dispatch``, ``every``, ``none``, or ``batch MS`` (also ``batch:MS``, ``batch=MS``)."""
        words = re.split(r"[\s:=]+", text.strip())
        mode = words[0] if words else ""
        if mode not in SYNC_MODES:
            raise ValueError(f"expected one of dispatch, every, batch MS, none, found {text!r}")
        if mode != "batch":
            if len(words) > 1:
                raise ValueError(f"--sync {mode} takes no milliseconds, found {text!r}")
            return cls(mode)
        try:
            ms = float(words[1]) if len(words) == 2 else -1.0
        except ValueError:
            ms = -1.0
        if not ms >= 0 or ms == float("inf"):
            raise ValueError(f"expected 'batch MS' with MS milliseconds >= 0, found {text!r}")
        return cls("batch", ms)

    def __str__(self) -> str:
        return f"batch {self.batch_ms:g}" if self.mode == "batch" else self.mode


DEFAULT_SYNC = SyncPolicy()


def log_name(job: str, started: datetime) -> str:
    """``<UTC timestamp>-<job name>.jsonl``; characters unsafe in a file name become ``_``."""
    stamp = started.astimezone(UTC).strftime("%Y%m%dT%H%M%SZ")
    name = _UNSAFE.sub("_", job).strip("._") or "job"
    return f"{stamp}-{name}.jsonl"


def _crash_after_env() -> tuple[int | None, int | None]:
    """(kill after, raise after) from ``CRASH_ENV``."""
    value = os.environ.get(CRASH_ENV, "").strip()
    raising = value.startswith("raise:")
    value = value.removeprefix("raise:")
    if not value.isdigit():
        return None, None
    return (None, int(value)) if raising else (int(value), None)


class EventLog:
    """Appends messages to one run's JSON Lines journal (see the module docstring)."""

    def __init__(
        self,
        path: Path,
        fd: int,
        sync: SyncPolicy = DEFAULT_SYNC,
        *,
        lines: int = 0,
        crash_after: int | None = None,
    ) -> None:
        self.path = path
        self._fd: int | None = fd
        self.sync_policy = sync
        self.lines = lines
        """How many messages the journal holds, the readings of a batch each one and those
        held for the next batch too (a resumed journal counts its earlier messages)."""
        self.records = 0
        """How many lines this writer wrote (a batch is one)."""
        self._size = os.fstat(fd).st_size
        self._unsynced = 0
        self._oldest = 0.0
        self.syncs = 0
        self._batch: list[bytes] = []
        self._batch_bytes = 0
        self._written = lines
        """Messages in the file (``lines`` less the readings held)."""
        self._checked = lines
        self._kill_after, raise_after = _crash_after_env()
        self._raise_after = crash_after if crash_after is not None else raise_after

    @classmethod
    def create(
        cls,
        job: str,
        runs: Path | str = "runs",
        started: datetime | None = None,
        sync: SyncPolicy = DEFAULT_SYNC,
        crash_after: int | None = None,
    ) -> EventLog:
        """A new log for a run of ``job`` started at ``started`` (now), under ``runs``.

        Creates the folder. A second run in the same second gets ``-2``, ``-3``, ... after
        the job name rather than overwriting the first's record.
        """
        folder = Path(runs)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise JournalWriteError(str(folder), e.strerror or str(e)) from None
        base = log_name(job, started or datetime.now(UTC)).removesuffix(".jsonl")
        n = 1
        while True:
            path = folder / (f"{base}.jsonl" if n == 1 else f"{base}-{n}.jsonl")
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_APPEND, 0o644)
            except FileExistsError:
                n += 1
                continue
            except OSError as e:
                raise JournalWriteError(str(path), e.strerror or str(e)) from None
            return cls(path.absolute(), fd, sync, crash_after=crash_after)

    @classmethod
    def append_to(
        cls,
        path: Path,
        lines: int,
        size: int,
        sync: SyncPolicy = DEFAULT_SYNC,
        crash_after: int | None = None,
    ) -> EventLog:
        """Go on writing a journal of ``lines`` whole lines, cut back to its first ``size``
        bytes (what follows them: a torn last line)."""
        try:
            fd = os.open(path, os.O_WRONLY | os.O_APPEND)
            if os.fstat(fd).st_size > size:
                os.ftruncate(fd, size)
                os.fsync(fd)
        except OSError as e:
            raise JournalWriteError(str(path), e.strerror or str(e)) from None
        return cls(path, fd, sync, lines=lines, crash_after=crash_after)

    def write(self, message: Message) -> None:
        """Append the message (a reading: to the batch held); sync as the policy says."""
        if self._fd is None:
            raise JournalWriteError(str(self.path), "the event log is closed")
        if isinstance(message, SensorReading):
            entry = _entry(message)
            self._batch.append(entry)
            self._batch_bytes += len(entry) + 1  # and its comma
            if self._batch_bytes >= BATCH_BYTES:
                self._close_batch()
        else:
            data = (to_json(message) + "\n").encode("utf-8")
            self._close_batch()
            self._crash_point()  # the line holding message k is written: kill there
            self._append(data, 1)
        self.lines += 1
        if not self._unsynced:
            self._oldest = time.monotonic()
        self._unsynced += 1
        mode = self.sync_policy.mode
        if (
            mode == "every"
            or (mode == "dispatch" and isinstance(message, Dispatch | JobCompleted | JobAborted))
            or (
                mode == "batch"
                and (time.monotonic() - self._oldest) * 1000 >= self.sync_policy.batch_ms
            )
        ):
            self.sync()
        self._crash_point()

    def _close_batch(self) -> None:
        """Write the readings held as one line (one reading: its own line)."""
        batch = self._batch
        if not batch:
            return
        if len(batch) == 1:
            data = _READING_TAG + batch[0][1:] + b"\n"
        else:
            data = _BATCH_HEAD + b",".join(batch) + b"]}\n"
        self._batch, self._batch_bytes = [], 0
        self._append(data, len(batch))

    def _append(self, data: bytes, messages: int) -> None:
        """One line, in one ``write`` (however many the system call needs)."""
        if self._fd is None:
            raise JournalWriteError(str(self.path), "the event log is closed")
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as e:
            self._fail(e)
        self._size += len(data)
        self._written += messages
        self.records += 1

    def _crash_point(self) -> None:
        """The test hook: once the line holding message k is written, kill or raise."""
        before, self._checked = self._checked, self._written
        if self._kill_after is not None and before < self._kill_after <= self._written:
            os.kill(os.getpid(), signal.SIGKILL)
        if self._raise_after is not None and before < self._raise_after <= self._written:
            raise SimulatedCrash(f"crash after message {self._raise_after}")

    def sync(self) -> None:
        """Write the readings held, and make everything written so far durable (unless the
        policy is ``none``)."""
        if self._fd is None:
            return
        self._close_batch()
        if not self._unsynced or self.sync_policy.mode == "none":
            return
        try:
            os.fsync(self._fd)
        except OSError as e:
            self._fail(e)
        self._unsynced = 0
        self.syncs += 1

    def _fail(self, e: OSError) -> None:
        """Cut the journal back to its last whole line, close it, and say which file."""
        fd, self._fd = self._fd, None
        if fd is not None:
            try:
                os.ftruncate(fd, self._size)
            except OSError:
                pass
            try:
                os.close(fd)
            except OSError:
                pass
        raise JournalWriteError(str(self.path), e.strerror or str(e)) from None

    def close(self) -> None:
        """Write the readings held, sync, close."""
        if self._fd is None:
            return
        self.sync()
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> EventLog:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


@dataclass(frozen=True, slots=True)
class JournalContents:
    """What ``read_journal`` found: the messages, and a torn last line if there was one."""

    path: Path
    events: tuple[Message, ...]
    size: int
    """Bytes of whole lines: where the next message goes (a torn line is cut off)."""
    torn: str = ""
    """``FILE:LINE:COL: warning: ...`` for a torn last line, left out; else empty."""


def read_journal(path: Path | str) -> JournalContents:
    """The messages of a journal, a batch's readings each one; a torn last line (a torn
    batch too) is left out with a warning (above)."""
    name = str(path)
    data = _read_bytes(path)
    cut = data.rfind(b"\n") + 1
    tail = data[cut:]
    events = _parse(name, data[:cut])
    torn = ""
    if tail:
        number = data.count(b"\n") + 1
        try:
            events.extend(decode_line(tail.decode("utf-8")))
            cut = len(data)
        except (UnicodeDecodeError, MessageDecodeError):
            torn = (
                f"{name}:{number}:1: warning: the last line is torn ({len(tail)} bytes, no"
                " newline: the write a crash cut short); it is left out"
            )
    return JournalContents(Path(path), tuple(events), cut, torn)


def read_events(path: Path | str) -> list[Message]:
    """The messages of an event log, in order, a batch's readings each one; an
    ``EventLogError`` at the first bad line."""
    name = str(path)
    data = _read_bytes(path)
    return _parse(name, data)


def _read_bytes(path: Path | str) -> bytes:
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise EventLogError(str(path), 1, 1, "expected a file, found none at this path") from None
    except IsADirectoryError:
        raise EventLogError(str(path), 1, 1, "expected a file, found a directory") from None
    except OSError as e:
        raise EventLogError(str(path), 1, 1, f"expected a readable file: {e.strerror}") from None


def _parse(name: str, data: bytes) -> list[Message]:
    events: list[Message] = []
    lines = data.split(b"\n")
    if lines and lines[-1] == b"":
        lines.pop()  # the newline that ends the last line
    for number, raw in enumerate(lines, start=1):
        try:
            line = raw.decode("utf-8").removesuffix("\r")
        except UnicodeDecodeError as e:
            col = len(raw[: e.start].decode("utf-8", "replace")) + 1
            raise EventLogError(name, number, col, "expected UTF-8 text") from None
        if not line.strip():
            raise EventLogError(name, number, 1, "expected a message, found an empty line")
        try:
            events.extend(decode_line(line))
        except MessageDecodeError as e:
            col = 1 if e.pos is None else e.pos + 1
            raise EventLogError(name, number, col, str(e)) from None
    return events
