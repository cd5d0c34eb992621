"""Checkpoints: a run's whole state at a safe point, so that a resume replays only the
journal after it (issue 12; Sections 3.2.3, 4; ``docs/decisions.md``).

``Checkpointer`` is called by the drive loop at each safe point (the bus drained, between
two timed events, never inside a handler). Once enough of the journal has passed since the
last checkpoint -- ``MIN_LINES`` lines, or one line per ``BYTES_PER_LINE`` bytes of the last
checkpoint, so that the bytes written for checkpoints stay about linear in the run -- it
pickles the run (every module, the bus's queue and subscribers, the scheduler's timed
events, the simulated cell's true world and every random generator's state) to
``<journal stem>.<lines>.checkpoint`` beside the journal (a temporary file, ``fsync``,
``rename``), journals a ``Checkpoint`` record naming it with its SHA-256, makes the journal
durable, and removes the checkpoint before it: a record that survives a power cut follows
every line the state saved had seen, and names a file that exists. What belongs to the
process and not to the run -- the journal's writer, the human interface's approver and
decider, the learner, the progress display, the clock, the job files read -- is pickled by
name and given again by the resume (``load``).

``load`` takes the latest ``Checkpoint`` record of a journal and returns its run, or says
why it cannot in one line (``FILE: warning: ...``): the file is missing, unreadable, not
the user's own, its SHA-256 is not the record's, or it was written by another Symbiont.
"""

from __future__ import annotations

import copyreg
import dataclasses
import functools
import gc
import hashlib
import io
import os
import pickle
import sys
import types
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import symbiont
from symbiont.allocation.learning import Learner
from symbiont.allocation.resources import Resources
from symbiont.bus.bus import InProcessBus
from symbiont.bus.log import EventLog, JournalContents
from symbiont.bus.messages import EXECUTIVE, Checkpoint, Message
from symbiont.execution.scenario import ScriptedHuman
from symbiont.execution.wiring import Monitoring, Wiring
from symbiont.job import Job

MIN_LINES = 100
"""At least this many journal lines between two checkpoints."""
BYTES_PER_LINE = 16_384
"""And at least one journal line for each this many bytes of the last checkpoint."""
KEEP_ENV = "SYMBIONT_KEEP_CHECKPOINTS"
"""A test hook: ``1`` keeps every checkpoint file, not only the latest."""
EVERY_ENV = "SYMBIONT_CHECKPOINT_LINES"
"""A test hook: a checkpoint at the first safe point ``n`` lines after the last, whatever
its size (``n`` >= 1)."""
SUFFIX = ".checkpoint"
_FORMAT = 1


@dataclass(frozen=True, slots=True)
class Loaded:
    """A run loaded from a checkpoint, and where in the journal it stands."""

    wiring: Wiring
    index: int
    """The index of the ``Checkpoint`` record in the journal's events."""
    record: Checkpoint
    extra: Mapping[str, Any]


def checkpoint_name(journal: Path, lines: int) -> str:
    """``<journal stem>.<lines>.checkpoint``."""
    return f"{journal.stem}.{lines}{SUFFIX}"


def checkpoints_of(journal: Path) -> list[Path]:
    """The checkpoint files of a journal in its folder."""
    stem = journal.stem + "."
    out = []
    for p in journal.parent.glob(f"*{SUFFIX}"):
        middle = p.name[len(stem) : -len(SUFFIX)] if p.name.startswith(stem) else ""
        if middle.isdigit():
            out.append(p)
    return out


@functools.cache
def code_version() -> str:
    """The Symbiont version and a digest of its source: a checkpoint is only loaded by the
    code that wrote it (pickled state is the modules' attributes, which any change moves)."""
    root = Path(symbiont.__file__).parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(str(p.relative_to(root)).encode())
        h.update(p.read_bytes())
    return f"{symbiont.__version__}+{h.hexdigest()[:16]}"


def checkpointable(w: Wiring) -> bool:
    """Whether this run can be checkpointed: on the in-process bus, in virtual time, with
    nothing outside the process taking part (no person, no module elsewhere)."""
    return (
        isinstance(w.bus, InProcessBus)
        and bool(getattr(w.clock, "virtual", False))
        and w.sync is None
        and w.scheduler.inbox is None
        and w.human is not None
    )


def outside(
    *,
    journal: object,
    clock: object,
    job: Job,
    resources: Resources,
    monitoring: Monitoring | None,
    watch: object | None,
    approver: object,
    decider: object | None,
    learner: Learner | None,
) -> dict[str, object]:
    """What belongs to the process, by the name it is pickled as: the journal's writer, the
    clock, the inputs read from the job's files, the watcher, the approver, the decider given
    (``None``, or the scenario's: that is the run's), the learner."""
    out: dict[str, object] = {"journal": journal, "clock": clock, "job": job}
    out["resources"] = resources
    for i, r in enumerate(resources):
        out[f"resource {i}"] = r
    if monitoring is not None:
        out["monitoring"] = monitoring
        out["model"] = monitoring.model
    named = {"watch": watch, "approver": approver, "decider": decider, "learner": learner}
    out.update((k, v) for k, v in named.items() if v is not None)
    if isinstance(decider, ScriptedHuman):
        del out["decider"]
    return out


def outside_of(
    w: Wiring,
    journal: object,
    watch: object | None,
    decider: object | None,
    learner: Learner | None,
) -> dict[str, object]:
    """``outside`` for the run ``w``."""
    approver = w.human.approver if w.human is not None else None
    return outside(
        journal=journal, clock=w.clock, job=w.job, resources=w.resources,
        monitoring=w.monitoring, watch=watch, approver=approver, decider=decider,
        learner=learner,
    )  # fmt: skip


def learned_by(learner: Learner | None, run_id: str) -> dict[str, int]:
    """What a checkpoint says of the learner (which belongs to the command): how many of
    this run's observations it had taken."""
    if learner is None:
        return {}
    return {"learned": sum(o.run == run_id for o in learner.observations)}


def _mappingproxy(m: types.MappingProxyType[Any, Any]) -> tuple[Any, ...]:
    return read_only, (dict(m),)


def read_only(d: dict[Any, Any]) -> types.MappingProxyType[Any, Any]:
    """A read-only view of ``d`` (how a checkpoint rebuilds one: pickle cannot name the
    ``mappingproxy`` type itself)."""
    return types.MappingProxyType(d)


@functools.cache
def dataclass_slots(cls: type) -> tuple[str, ...] | None:
    """The fields of a ``@dataclass(slots=True)`` class whose state is dataclasses' own (its
    ``__getstate__`` calls ``fields()`` for every instance: a third of a checkpoint's time),
    or ``None``."""
    getstate = cls.__dict__.get("__getstate__")
    if getattr(getstate, "__qualname__", "") != "_dataclass_getstate":
        return None
    return tuple(f.name for f in dataclasses.fields(cls))


def rebuilt(cls: type, values: tuple[Any, ...]) -> object:
    """An instance of a slotted dataclass from its fields' values (``dataclass_slots``)."""
    obj: object = object.__new__(cls)
    for name, value in zip(dataclass_slots(cls) or (), values, strict=True):
        object.__setattr__(obj, name, value)
    return obj


def outside_object(name: str) -> object:
    """Stands, in a checkpoint, for an object of the process (``_Unpickler`` gives it)."""
    raise pickle.UnpicklingError(f"{name!r} belongs to the process that resumes")


class _Pickler(pickle.Pickler):
    """Pickles the objects of the process by name. ``reducer_override`` rather than
    ``persistent_id``: it is not called for strings, numbers and objects already pickled,
    which halves the time of a checkpoint."""

    dispatch_table = copyreg.dispatch_table.copy()
    dispatch_table[types.MappingProxyType] = _mappingproxy

    def __init__(self, file: io.BytesIO, names: dict[int, str]) -> None:
        super().__init__(file, protocol=5)
        self._names = names
        self._fields: dict[type, tuple[str, ...] | None] = {}

    def reducer_override(self, obj: object) -> Any:
        name = self._names.get(id(obj))
        if name is not None:
            return outside_object, (name,)
        cls = type(obj)
        fields = self._fields.get(cls, ())
        if fields == ():
            fields = self._fields[cls] = dataclass_slots(cls)  # type: ignore[arg-type]
        if fields is None:
            return NotImplemented
        return rebuilt, (cls, tuple([getattr(obj, f) for f in fields]))


class _Unpickler(pickle.Unpickler):
    def __init__(self, file: io.BytesIO, objects: Mapping[str, object]) -> None:
        super().__init__(file)
        self._objects = objects

    def find_class(self, module: str, name: str) -> Any:
        if module == __name__ and name == "outside_object":
            return self._outside
        return super().find_class(module, name)

    def _outside(self, name: str) -> object:
        if name not in self._objects:
            raise pickle.UnpicklingError(f"it needs {name!r}, which this resume does not have")
        return self._objects[name]


def dumps(w: Wiring, names: Mapping[str, object], extra: Mapping[str, Any]) -> bytes:
    """The run ``w`` pickled, the objects of ``names`` by their names."""
    f = io.BytesIO()
    by_id = {id(o): name for name, o in names.items()}
    collecting = gc.isenabled()
    gc.disable()  # pickling creates no cycles; a collection over a large run's heap is slow
    try:
        _Pickler(f, by_id).dump((_FORMAT, w.clock.now(), dict(extra), w))
    finally:
        if collecting:
            gc.enable()
    return f.getvalue()


class Checkpointer:
    """Called at each safe point of a run that writes ``log``: takes a checkpoint when due."""

    def __init__(
        self,
        w: Wiring,
        log: EventLog,
        names: Callable[[], Mapping[str, object]],
        extra: Callable[[], Mapping[str, Any]] = dict,
    ) -> None:
        self.w, self.log, self.names, self.extra = w, log, names, extra
        self.since = log.lines
        every = os.environ.get(EVERY_ENV, "").strip()
        self.every = int(every) if every.isdigit() and int(every) > 0 else 0
        self.interval = self.every or MIN_LINES
        self.keep = os.environ.get(KEEP_ENV, "") == "1"
        self.taken = 0

    def __call__(self) -> None:
        w, log = self.w, self.log
        if log.lines - self.since < self.interval or w.executive.finished:
            return
        if w.recorder.end is not None or w.scheduler.stopped or _pending(w):
            return
        self.take()

    def take(self) -> None:
        w, log = self.w, self.log
        lines = log.lines  # a record durable is after these lines: they are durable too
        name = checkpoint_name(log.path, lines)
        try:
            data = dumps(w, self.names(), {**self.extra(), "lines": lines})
        except (pickle.PicklingError, TypeError, AttributeError, RecursionError) as e:
            # a checkpoint only makes a resume faster: the run goes on without them
            self.interval = sys.maxsize
            print(
                f"{log.path}: warning: no checkpoints for this run (its state cannot be"
                f" saved: {e}); a resume replays it whole",
                file=sys.stderr,
            )
            return
        self.since = lines
        self.interval = self.every or max(MIN_LINES, len(data) // BYTES_PER_LINE)
        durable = log.sync_policy.mode != "none"
        if not _write(log.path.parent / name, data, durable):
            return  # no room: the run goes on, a resume replays more
        log.write(
            Checkpoint(
                time_s=w.clock.now(), sender=EXECUTIVE, file=name,
                sha256=hashlib.sha256(data).hexdigest(), lines=lines,
                messages=w.recorder.count, version=code_version(),
            )
        )  # fmt: skip
        log.sync()
        self.since = log.lines
        self.taken += 1
        if not self.keep:
            for p in checkpoints_of(log.path):
                if p.name != name:
                    p.unlink(missing_ok=True)

    def ended(self) -> None:
        """The job completed or was aborted: its journal resumes no more, so its checkpoint
        goes (an interrupted or crashed run keeps it)."""
        if self.w.recorder.end is not None and not self.keep:
            for p in checkpoints_of(self.log.path):
                p.unlink(missing_ok=True)


def _pending(w: Wiring) -> bool:
    bus = w.bus
    return isinstance(bus, InProcessBus) and bus.pending > 0


def _write(path: Path, data: bytes, durable: bool) -> bool:
    """Write ``data`` to ``path`` whole or not at all; whether it was written."""
    tmp = path.with_name(path.name + ".tmp")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
            if durable:
                os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
        if durable:
            folder = os.open(path.parent, os.O_RDONLY)
            try:
                os.fsync(folder)
            finally:
                os.close(folder)
    except OSError:
        tmp.unlink(missing_ok=True)
        return False
    return True


def latest(events: Iterable[Message]) -> tuple[int, Checkpoint] | None:
    """The index and record of the journal's last ``Checkpoint``."""
    found = None
    for i, m in enumerate(events):
        if isinstance(m, Checkpoint):
            found = (i, m)
    return found


def load(journal: JournalContents, objects: Mapping[str, object]) -> tuple[Loaded | None, str]:
    """The run at the journal's latest checkpoint, or ``None`` and why not (a one-line
    warning naming the file; empty when the journal has no checkpoint)."""
    found = latest(journal.events)
    if found is None:
        return None, ""
    index, record = found
    path = journal.path.parent / record.file
    problem = _problem(path, record)
    if problem:
        return None, f"{path}: warning: {problem}; replaying the whole journal"
    try:
        data = path.read_bytes()
        if hashlib.sha256(data).hexdigest() != record.sha256:
            return (
                None,
                f"{path}: warning: its SHA-256 is not the journal's record of it"
                "; replaying the whole journal",
            )
        collecting = gc.isenabled()
        gc.disable()  # as in ``dumps``: millions of new objects, no cycle among them to free
        try:
            form, now, extra, w = _Unpickler(io.BytesIO(data), objects).load()
        finally:
            if collecting:
                gc.enable()
    except Exception as e:  # noqa: BLE001 -- any failure to load: the slow way, correct
        return (
            None,
            f"{path}: warning: cannot load it ({type(e).__name__}: {e})"
            "; replaying the whole journal",
        )
    if form != _FORMAT or not isinstance(w, Wiring) or extra.get("lines") != record.lines:
        return None, f"{path}: warning: not a checkpoint of this journal; replaying it whole"
    clock = objects.get("clock")
    if clock is not None:
        clock.advance_to(now)  # type: ignore[attr-defined]
    return Loaded(w, index, record, extra), ""


def _problem(path: Path, record: Checkpoint) -> str:
    if record.version != code_version():
        return f"written by Symbiont {record.version}, this is {code_version()}"
    try:
        st = path.stat()
    except FileNotFoundError:
        return "the checkpoint the journal names is missing"
    except OSError as e:
        return f"cannot read it ({e.strerror})"
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return "it is not the user's own file"
    if st.st_mode & 0o022:
        return "others may write to it"
    return ""
