"""What ``run`` and ``resume`` share about the journal: ``--sync``, signals, a full disk.

``--sync`` says when the event log is made durable (``symbiont.bus.log.SyncPolicy``).
``signals_to`` counts SIGINT and SIGTERM while a run goes on instead of raising: the first
stops the run at the next safe point (the running subtask finishes), the second interrupts
the running subtask through the Monitor (``symbiont.execution.run.drive``); the run exits
130/143. ``journal_failed`` says which journal could not be written and how to go on.
"""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from symbiont.bus.log import SyncPolicy
    from symbiont.execution.run import Interrupts


def sync_policy(text: str) -> SyncPolicy:
    """``--sync``'s value, an argparse type."""
    from symbiont.bus.log import SyncPolicy

    try:
        return SyncPolicy.parse(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


SYNC_HELP = (
    "when the event log is made durable (fsync): at every Dispatch, the write-ahead rule"
    " (dispatch, the default); after every message (every); at most MS ms after a message"
    " (batch:MS); never (none)"
)


def add_sync_argument(p: argparse.ArgumentParser) -> None:
    from symbiont.bus.log import SyncPolicy

    p.add_argument(
        "--sync",
        type=sync_policy,
        default=SyncPolicy(),
        metavar="dispatch|every|batch:MS|none",
        help=SYNC_HELP,
    )


def shown(path: Path) -> Path:
    """A path as the user would write it: relative to the current folder when inside it (the
    journal keeps it absolute, so that it can be found from anywhere)."""
    try:
        return path.relative_to(Path.cwd())
    except ValueError:
        return path


def journal_failed(e: Exception) -> int:
    """The event log could not be written: say which, and that it resumes (exit 3)."""
    from symbiont.exitcodes import ExitCode

    path = str(getattr(e, "path", ""))
    print(f"symbiont: {e}; the run stopped", file=sys.stderr)
    if path.endswith(".jsonl"):
        print(f"symbiont: once there is room: symbiont resume {shown(Path(path))}", file=sys.stderr)
    return ExitCode.ENVIRONMENT


def interrupted_line(signal_name: str, log: Path | None) -> str:
    """What an interrupted run says last, on standard error."""
    where = shown(log) if log is not None else "RUNLOG"
    return f"symbiont: interrupted by {signal_name}; continue it with: symbiont resume {where}"


@contextmanager
def signals_to(interrupts: Interrupts) -> Iterator[None]:
    """While the run goes on, SIGINT and SIGTERM are counted, not raised (see the module's
    docstring). Once the run is interrupted, a late signal is ignored: it must not cut the
    saves short."""

    def handler(signum: int, frame: object) -> None:
        name = signal.Signals(signum).name
        interrupts.received(name)
        if interrupts.count == 1:
            print(
                f"symbiont: {name}: stopping after the running subtask (again: interrupt it now)",
                file=sys.stderr,
            )

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, signal.SIG_IGN if interrupts.count else h)
