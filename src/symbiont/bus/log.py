"""The event log: the run's journal, every message as one line of JSON.

One file per run, ``runs/<UTC timestamp>-<job name>.jsonl`` (JSON Lines, UTF-8), each line
``to_json`` of one message in the order the bus sent them. Attach it to a bus as a sink
(``bus.add_sink(log.write)``). It is a journal (``docs/decisions.md``, "The event log as a
journal"): each line goes to the operating system as it is written, in one ``write``, and
is made durable (``fsync``) as the ``SyncPolicy`` says -- by default at every ``Dispatch``
and at the run's end, the write-ahead rule: a subtask reaches the cell only once its
``Dispatch`` is on disk, with every message before it (group commit).

A write that fails (a full disk) cuts the file back to its last whole line and raises
``JournalWriteError`` naming the journal, so that what is left resumes once there is room.

``read_events`` reads a log back; a line that is not a message is an ``EventLogError`` at
its place (``runs/x.jsonl:12:40: malformed JSON: ...``). ``read_journal`` reads a journal
after a crash: a torn last line (no newline, not a message: the write the crash cut short)
is left out with a warning at its place; anything else that is not a message is refused.

The crash-point hook for tests: ``SYMBIONT_CRASH_AFTER_MESSAGE=k`` makes the process kill
itself with SIGKILL once line k of the journal is written (``crash_after`` does the same in
process, raising ``SimulatedCrash``).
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

from symbiont.bus.errors import EventLogError, JournalWriteError, MessageDecodeError, SimulatedCrash
from symbiont.bus.messages import Dispatch, JobAborted, JobCompleted, Message, from_json, to_json

_UNSAFE = re.compile(r"[^A-Za-z0-9_.-]+")

CRASH_ENV = "SYMBIONT_CRASH_AFTER_MESSAGE"
"""The test hook: kill this process with SIGKILL right after journal line k is written
(``k``), or raise ``SimulatedCrash`` there (``raise:k``, for tests that run in process)."""

SYNC_MODES = ("dispatch", "every", "batch", "none")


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
        """How many lines the journal holds (a resumed one counts its earlier lines)."""
        self._size = os.fstat(fd).st_size
        self._unsynced = 0
        self._oldest = 0.0
        self.syncs = 0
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
        """Append the message as one line; sync as the policy says."""
        if self._fd is None:
            raise JournalWriteError(str(self.path), "the event log is closed")
        data = (to_json(message) + "\n").encode("utf-8")
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._fd, view) :]
        except OSError as e:
            self._fail(e)
        self._size += len(data)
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
        if self._kill_after is not None and self.lines == self._kill_after:
            os.kill(os.getpid(), signal.SIGKILL)
        if self._raise_after is not None and self.lines == self._raise_after:
            raise SimulatedCrash(f"crash after message {self.lines}")

    def sync(self) -> None:
        """Make everything written so far durable (unless the policy is ``none``)."""
        if self._fd is None or not self._unsynced or self.sync_policy.mode == "none":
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
    """The messages of a journal; a torn last line is left out with a warning (above)."""
    name = str(path)
    data = _read_bytes(path)
    cut = data.rfind(b"\n") + 1
    tail = data[cut:]
    events = _parse(name, data[:cut])
    torn = ""
    if tail:
        number = data.count(b"\n") + 1
        try:
            events.append(from_json(tail.decode("utf-8")))
            cut = len(data)
        except (UnicodeDecodeError, MessageDecodeError):
            torn = (
                f"{name}:{number}:1: warning: the last line is torn ({len(tail)} bytes, no"
                " newline: the write a crash cut short); it is left out"
            )
    return JournalContents(Path(path), tuple(events), cut, torn)


def read_events(path: Path | str) -> list[Message]:
    """The messages of an event log, in order; an ``EventLogError`` at the first bad line."""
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
            events.append(from_json(line))
        except MessageDecodeError as e:
            col = 1 if e.pos is None else e.pos + 1
            raise EventLogError(name, number, col, str(e)) from None
    return events
