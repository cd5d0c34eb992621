"""The crash-point harness: kill a run at message k, resume it, check how it ended (issue 12).

A run is deterministic, so the journal a SIGKILL right after line k leaves is the
uninterrupted run's first k lines (``SYMBIONT_CRASH_AFTER_MESSAGE=k`` does the real kill;
the tests check on real processes that the two agree), beside the checkpoint files the run
had then (``symbiont.execution.checkpoint``; the uninterrupted run keeps them all, with
``SYMBIONT_KEEP_CHECKPOINTS=1``). ``killed_at`` writes that journal and those files,
``problems`` says what is wrong with a resumed one, measured against the uninterrupted run:

* the job completed and its goal holds -- the journal has ``JobCompleted``;
* the world model is the uninterrupted run's (``replay_world`` of the whole journal);
* every subtask was completed exactly once: no subtask recorded done twice, and every
  subtask of the last plan recorded done;
* the journal reads whole (``read_events``) and has one header.

Used by ``tests/journal`` and by ``benchmarks/journal_soak.py`` (``make soak``).
"""

from __future__ import annotations

import collections
import os
import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from symbiont.bus.errors import EventLogError
from symbiont.bus.log import read_events
from symbiont.bus.messages import (
    Checkpoint,
    JobCompleted,
    Message,
    PlanReady,
    PlanRevised,
    RunStarted,
    WorldModelUpdated,
)
from symbiont.execution.run import replay_world


@dataclass(frozen=True, slots=True)
class Finished:
    """An uninterrupted run: its journal's lines and what it ended with."""

    log: Path
    lines: tuple[bytes, ...]
    world: frozenset[str]
    checkpoints: tuple[tuple[int, Path], ...] = ()
    """The run's checkpoint files, by the journal lines before each (kept, not removed)."""

    @classmethod
    def of(cls, log: Path) -> Finished:
        events = read_events(log)
        lines = tuple(log.read_bytes().splitlines(keepends=True))
        kept = tuple(
            (m.lines, log.parent / m.file)
            for m in events
            if isinstance(m, Checkpoint) and (log.parent / m.file).exists()
        )
        return cls(log, lines, replay_world(events), kept)


def accepted(events: Sequence[Message]) -> list[int]:
    """The subtasks recorded done, in order (each WorldModelUpdated that ends one)."""
    return [m.subtask_id for m in events if isinstance(m, WorldModelUpdated) and m.subtask_id]


def killed_at(whole: Finished, k: int, folder: Path) -> Path:
    """The journal a SIGKILL right after line k of ``whole`` leaves, in ``folder``, with
    the checkpoint files it leaves: the one its latest record names, and a newer one whose
    record the kill cut off."""
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / whole.log.name
    log.write_bytes(b"".join(whole.lines[:k]))
    recorded = [p for lines, p in whole.checkpoints if lines + 1 <= k]
    unrecorded = [p for lines, p in whole.checkpoints if lines == k]
    for p in recorded[-1:] + unrecorded:
        shutil.copyfile(p, folder / p.name)
        os.chmod(folder / p.name, 0o600)
    return log


def problems(log: Path, whole: Finished) -> list[str]:
    """What is wrong with the resumed journal ``log`` (nothing: ``[]``)."""
    try:
        events = read_events(log)
    except EventLogError as e:
        return [f"the journal does not read whole: {e}"]
    found = []
    if not events or not isinstance(events[0], RunStarted):
        found.append("no RunStarted header first")
    if sum(isinstance(m, RunStarted) for m in events) != 1:
        found.append("more than one RunStarted")
    if not any(isinstance(m, JobCompleted) for m in events):
        found.append("the job did not complete")
    world = replay_world(events)
    if world != whole.world:
        extra, missing = sorted(world - whole.world), sorted(whole.world - world)
        found.append(f"another world model: extra {extra}, missing {missing}")
    done = collections.Counter(accepted(events))
    twice = sorted(i for i, n in done.items() if n > 1)
    if twice:
        found.append(f"subtasks completed more than once: {twice}")
    plans = [m for m in events if isinstance(m, PlanReady | PlanRevised)]
    skipped = sorted({s.id for s in plans[-1].task_tree.subtasks} - set(done)) if plans else []
    if skipped:
        found.append(f"subtasks of the last plan never completed: {skipped}")
    return found


def spread(n: int, count: int, first: int = 2) -> list[int]:
    """``count`` kill points spread evenly over lines ``first`` .. ``n - 1``."""
    return sorted({round(first + i * (n - 1 - first) / (count - 1)) for i in range(count)})
