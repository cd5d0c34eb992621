"""Where learned capabilities live: an append-only log of observations, folded on read (3.1).

A job learns when its ``job.toml`` names a learned file (``learned = "learned.toml"``) or a
run says ``--learn FILE``. That file is the human-readable summary (``learning_summary``);
the authoritative record is the observation log beside it, ``learned.observations.jsonl``,
JSON Lines, one record a line::

    {"record": "prior", "resources": "resources.toml", "resources_sha256": "9f2c...",
     "prior_strength": 10.0, "time": "2026-12-16T20:41:29Z"}
    {"record": "observation", "run": "20261216T204129Z-Cranfield", "message": 57,
     "resource": "robot", "actions": ["Insert"], "seconds": 13.2, "attempts": 2,
     "success": true, "time": "2026-12-16T20:41:29Z"}

* A ``prior`` record says which resources file (its path relative to the log, and the
  sha256 of its bytes) the observations after it refine, and at what strength. The first
  line is one. When the resources file has changed since the last one, the log is refused
  (``LearnedCapabilitiesError`` at that record) unless ``force``, which appends a new
  ``prior`` record: every observation is kept and folded over the new figures.
* An ``observation`` record is one ``Observation``, with its run id and message number.
  Reading folds the log into a ``Learner`` in the order of (run, message), whatever order
  concurrent runs appended in; an observation written twice counts once.

Concurrency: each record is appended with one ``write`` to a file opened for appending,
under an exclusive ``flock`` of the log, so records of concurrent runs never interleave or
overwrite one another. A run appends each observation as it is taken, so a run stopped by
a signal (or killed) keeps everything it had learned; the summary is rewritten from the
whole log after each run, under the same lock, through a temporary file of its own name
(``tempfile.mkstemp`` in the same folder) and one ``os.replace``. A last line without its
newline -- a write cut off by a crash or a full disk -- is ignored, with a warning.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import math
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from symbiont.allocation.learning import Learner, Observation
from symbiont.allocation.posterior import DEFAULT_PRIOR_STRENGTH
from symbiont.allocation.resources import Resources
from symbiont.errors import CapabilityError, LearnedCapabilitiesError

LOG_SUFFIX = ".observations.jsonl"
_OBSERVATION_KEYS = ("run", "message", "resource", "actions", "seconds", "attempts", "success")
_PRIOR_KEYS = ("resources", "resources_sha256", "prior_strength")


def log_path(summary: Path | str) -> Path:
    """The observation log of a learned file: ``learned.toml`` -> ``learned.observations.jsonl``."""
    summary = Path(summary)
    return summary.with_name(summary.stem + LOG_SUFFIX)


def file_sha256(path: Path | str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def utc_now() -> str:
    return datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


@dataclass(frozen=True, slots=True)
class PriorRecord:
    """A ``prior`` record of the log: what the observations after it refine."""

    resources: str
    """The resources file, relative to the log's folder."""
    sha256: str
    prior_strength: float
    time: str
    line: int


@dataclass(frozen=True, slots=True)
class LogContents:
    """A log, read: its prior records, its observations and when each was written."""

    priors: tuple[PriorRecord, ...]
    observations: tuple[tuple[Observation, str], ...]
    warnings: tuple[str, ...] = ()


def read_log(path: Path | str) -> LogContents:
    """Every record of a log, in file order; a malformed line is a
    ``LearnedCapabilitiesError`` at its place."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as e:
        raise LearnedCapabilitiesError(str(path), 1, 1, f"not UTF-8 text: {e}") from None
    except OSError as e:
        raise LearnedCapabilitiesError(str(path), 1, 1, e.strerror or str(e)) from None
    lines = text.split("\n")
    warnings = []
    if lines[-1]:
        warnings.append(
            f"{path}:{len(lines)}: ignored a last line without its newline (a write cut off)"
        )
    priors: list[PriorRecord] = []
    observations: list[tuple[Observation, str]] = []
    for number, line in enumerate(lines[:-1], start=1):
        record = _record(path, number, line)
        kind = record.get("record")
        if kind == "prior":
            priors.append(_prior(path, number, record))
        elif kind == "observation":
            if not priors:
                raise LearnedCapabilitiesError(
                    str(path), number, 1, "expected a prior record before any observation"
                )
            observations.append((_observation(path, number, record), str(record.get("time", ""))))
        else:
            raise LearnedCapabilitiesError(
                str(path), number, 1, f"expected a 'prior' or 'observation' record, found {kind!r}"
            )
    return LogContents(tuple(priors), tuple(observations), tuple(warnings))


def _record(path: Path, number: int, line: str) -> dict[str, object]:
    try:
        value = json.loads(line)
    except json.JSONDecodeError as e:
        raise LearnedCapabilitiesError(
            str(path), number, e.colno, f"malformed JSON: {e.msg}"
        ) from None
    if not isinstance(value, dict):
        raise LearnedCapabilitiesError(str(path), number, 1, "expected a JSON object")
    return value


def _missing(path: Path, number: int, record: dict[str, object], keys: tuple[str, ...]) -> None:
    for key in keys:
        if key not in record:
            raise LearnedCapabilitiesError(str(path), number, 1, f"expected {key!r}, found none")


def _prior(path: Path, number: int, record: dict[str, object]) -> PriorRecord:
    _missing(path, number, record, _PRIOR_KEYS)
    resources, sha, strength = (record[k] for k in _PRIOR_KEYS)
    if not isinstance(resources, str) or not isinstance(sha, str):
        raise LearnedCapabilitiesError(
            str(path), number, 1, "expected strings for resources and resources_sha256"
        )
    if isinstance(strength, bool) or not isinstance(strength, int | float) or not strength > 2:
        raise LearnedCapabilitiesError(
            str(path), number, 1, f"expected a prior_strength above 2, found {strength!r}"
        )
    return PriorRecord(resources, sha, float(strength), str(record.get("time", "")), number)


def _observation(path: Path, number: int, record: dict[str, object]) -> Observation:
    _missing(path, number, record, _OBSERVATION_KEYS)
    actions = record["actions"]
    if not isinstance(actions, list):
        raise LearnedCapabilitiesError(str(path), number, 1, "expected a list of actions")
    try:
        return Observation(
            resource=record["resource"],  # type: ignore[arg-type]
            actions=tuple(actions),
            seconds=record["seconds"],  # type: ignore[arg-type]
            attempts=record["attempts"],  # type: ignore[arg-type]
            success=record["success"] is True,
            run=record["run"],  # type: ignore[arg-type]
            message=record["message"],  # type: ignore[arg-type]
        )
    except CapabilityError as e:  # every field is checked where the observation is built
        raise LearnedCapabilitiesError(str(path), number, 1, str(e)) from None


def observation_record(observation: Observation, time: str) -> dict[str, object]:
    o = observation
    return {
        "record": "observation",
        "run": o.run,
        "message": o.message,
        "resource": o.resource,
        "actions": list(o.actions),
        "seconds": o.seconds,
        "attempts": o.attempts,
        "success": o.success,
        "time": time,
    }


@contextmanager
def _locked(path: Path) -> Iterator[int]:
    """The log opened for appending (made if missing), under an exclusive lock."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield fd
    finally:
        os.close(fd)  # closing releases the lock


def _append(fd: int, record: dict[str, object]) -> None:
    data = (json.dumps(record, ensure_ascii=False, allow_nan=False) + "\n").encode("utf-8")
    written = os.write(fd, data)
    if written != len(data):
        raise OSError(f"wrote {written} of {len(data)} bytes")


@dataclass(frozen=True, slots=True)
class LearningState:
    """The learned capabilities of a job, as read: which files, against which resources
    file, and the observations to fold, in order."""

    summary: Path
    log: Path
    resources_file: Path
    sha256: str
    prior_strength: float
    observations: tuple[Observation, ...]
    """Sorted by (run, message); only of resources the resources file still has."""
    runs: int
    since: str | None
    """When the first observation was written (UTC), if any."""
    skipped: int = 0
    """Observations of resources the resources file no longer has (after ``force``)."""
    rebased: bool = False
    """Whether the resources file changed since the last prior record, and ``force`` said
    to fold the observations over its new figures."""
    warnings: tuple[str, ...] = ()

    def learner(
        self, resources: Resources, record: Callable[[Observation], None] | None = None
    ) -> Learner:
        return Learner(resources, self.prior_strength, self.observations, record)

    def describe(self) -> str:
        """The line that says which capabilities a run uses."""
        n = len(self.observations)
        if n == 0:
            evidence = "no observations yet"
        else:
            runs = f"{self.runs} run{'s' if self.runs != 1 else ''}"
            evidence = f"{n} observation{'s' if n != 1 else ''} from {runs} since {self.since}"
        note = "; resources file changed: observations refolded over it" if self.rebased else ""
        return (
            f"capabilities: {self.summary} ({evidence}) over {self.resources_file}"
            f" at prior strength {self.prior_strength:g}{note}"
        )


def open_learning(
    summary: Path | str,
    resources: Resources,
    resources_file: Path | str,
    *,
    force: bool = False,
    write: bool = True,
) -> LearningState:
    """The learning state of ``summary`` over ``resources`` (read from ``resources_file``).

    With ``write``, a log that does not exist is started (its prior record written) and
    ``force`` records the changed resources file; without it nothing is written (``symbiont
    allocate`` and ``capabilities`` only look). A summary whose log is missing is refused:
    it would be overwritten, and what it says lost.
    """
    summary, resources_file = Path(summary), Path(resources_file)
    log = log_path(summary)
    sha = file_sha256(resources_file)
    relative = os.path.relpath(resources_file.resolve(), log.parent.resolve())
    if not log.exists():
        if summary.exists():
            raise LearnedCapabilitiesError(
                str(summary), 1, 1,
                f"expected its observation log {log}, found none: the log is the record;"
                " delete this file to start learning afresh",
            )  # fmt: skip
        if write:
            with _locked(log) as fd:
                if os.fstat(fd).st_size == 0:  # another run may have started it meanwhile
                    _append(fd, _prior_record(relative, sha, DEFAULT_PRIOR_STRENGTH))
    contents = read_log(log) if log.exists() else LogContents((), ())
    if not contents.priors:
        return LearningState(
            summary, log, resources_file, sha, DEFAULT_PRIOR_STRENGTH, (), 0, None,
            warnings=contents.warnings,
        )  # fmt: skip
    last = contents.priors[-1]
    rebased = last.sha256 != sha
    if rebased and not force:
        n = len(contents.observations)
        raise LearnedCapabilitiesError(
            str(log), last.line, 1,
            f"learned against {last.resources} with sha256 {last.sha256[:12]}, which has"
            f" changed since (now {sha[:12]}): pass --force to fold the {n} observations over"
            " its new figures, or --no-learning to run without them",
        )  # fmt: skip
    strength = last.prior_strength
    if rebased and write:
        with _locked(log) as fd:
            _append(fd, _prior_record(relative, sha, strength))
    names = set(resources.names)
    kept = [(o, t) for o, t in contents.observations if o.resource in names]
    kept.sort(key=lambda ot: (ot[0].run, ot[0].message))
    times = sorted(t for _, t in kept if t)
    return LearningState(
        summary=summary,
        log=log,
        resources_file=resources_file,
        sha256=sha,
        prior_strength=strength,
        observations=tuple(o for o, _ in kept),
        runs=len({o.run for o, _ in kept}),
        since=times[0] if times else None,
        skipped=len(contents.observations) - len(kept),
        rebased=rebased,
        warnings=contents.warnings,
    )


def _prior_record(resources: str, sha: str, strength: float) -> dict[str, object]:
    if not math.isfinite(strength):
        raise CapabilityError(f"prior strength {strength}")
    return {
        "record": "prior",
        "resources": resources,
        "resources_sha256": sha,
        "prior_strength": strength,
        "time": utc_now(),
    }


def append_observation(log: Path | str, observation: Observation) -> None:
    """Append one observation to the log, under its lock: ``Learner``'s ``record``."""
    with _locked(Path(log)) as fd:
        _append(fd, observation_record(observation, utc_now()))


def rewrite_summary(
    state: LearningState, resources: Resources, format: Callable[[LearningState, Learner], str]
) -> LearningState:
    """Fold the whole log again -- with what concurrent runs appended -- and replace the
    summary with ``format`` of it, under the log's lock; the state folded."""
    with _locked(state.log):
        fresh = open_learning(state.summary, resources, state.resources_file, force=True,
                              write=False)  # fmt: skip
        text = format(fresh, fresh.learner(resources))
        write_atomically(state.summary, text)
    return fresh


def write_atomically(path: Path, text: str) -> None:
    """Replace ``path`` with ``text`` in one step, through a temporary file of its own."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, partial = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".partial")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.replace(partial, path)
    except BaseException:
        Path(partial).unlink(missing_ok=True)
        raise
