"""The run header: ``RunStarted``, what a run was started with, for the first log line.

``run_started`` gathers it from the job (every file it names, hashed as read now), the
options and the wall clock. Hashing reads each file once more; a file that has become
unreadable since the job was loaded is recorded with an empty digest rather than failing
the run.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from pathlib import Path

from symbiont import __version__
from symbiont.bus.messages import EXECUTIVE, JobFileData, OptionData, ProcessData, RunStarted
from symbiont.job import Job, input_files


def sha256_of(path: Path) -> str:
    """The hex SHA-256 of a file's bytes; "" if it cannot be read."""
    digest = hashlib.sha256()
    try:
        with path.open("rb") as f:
            for block in iter(lambda: f.read(1 << 16), b""):
                digest.update(block)
    except OSError:
        return ""
    return digest.hexdigest()


def job_file_data(job: Job, extra: Iterable[tuple[str, Path]] = ()) -> tuple[JobFileData, ...]:
    """Every file of the job, then ``extra`` (role, path) pairs, each with its SHA-256."""
    seen: dict[str, Path] = {}
    for role, name in input_files(job.inputs):
        seen[role] = Path(name)
    for role, path in extra:
        seen[role] = path  # an extra of the same role (``--resources``) replaces the job's
    # absolute: a journal resumes from any directory
    return tuple(JobFileData(role, str(p.absolute()), sha256_of(p)) for role, p in seen.items())


def run_started(
    job: Job,
    *,
    seed: int,
    planner: str,
    policy: str,
    options: Mapping[str, object] = {},  # noqa: B006 -- read only
    files: Iterable[tuple[str, Path]] = (),
    monitored: bool = False,
    started: datetime | None = None,
    time_s: float = 0.0,
    run_id: str = "",
    transport: str = "in-process",
    processes: Iterable[ProcessData] = (),
) -> RunStarted:
    """The header of a run of ``job``; ``started`` is the wall-clock start (now)."""
    when = (started or datetime.now(UTC)).astimezone(UTC)
    return RunStarted(
        time_s=time_s,
        sender=EXECUTIVE,
        job=job.name,
        version=__version__,
        seed=seed,
        planner=planner,
        policy=policy,
        started_utc=when.isoformat(timespec="milliseconds").replace("+00:00", "Z"),
        files=job_file_data(job, files),
        options=tuple(OptionData(k, _text(v)) for k, v in options.items()),
        monitored=monitored,
        run_id=run_id,
        transport=transport,
        processes=tuple(processes),
    )


def _text(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Path):
        return str(value.absolute())  # a journal resumes from any directory
    return str(value)
