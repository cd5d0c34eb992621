"""Runs of the Cranfield job for the journal tests, through the real command line."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from symbiont.bus.messages import Checkpoint, from_json
from symbiont.execution.checkpoint import EVERY_ENV, KEEP_ENV
from symbiont.execution.crash_points import Finished, killed_at, problems, spread
from symbiont.interface.cli import main

from conftest import REPO

__all__ = ["Finished", "check_resumed", "cli", "fresh", "killed_at", "run_args", "spread"]


CRANFIELD = REPO / "examples" / "cranfield"
DROP_LEVER = CRANFIELD / "scenarios" / "drop-lever.toml"
SYMBIONT = [sys.executable, "-m", "symbiont.interface.cli"]


def run_args(runs: Path, scenario: Path | None = None, *extra: str) -> list[str]:
    args = ["run", str(CRANFIELD), "--approve", "--runs", str(runs), "--no-learning", *extra]
    return args + (["--scenario", str(scenario)] if scenario else [])


def run_whole(runs: Path, scenario: Path | None = None, every: int = 0) -> Finished:
    """The uninterrupted run, keeping all its checkpoints (one each ``every`` lines)."""
    hooks = {KEEP_ENV: "1", **({EVERY_ENV: str(every)} if every else {})}
    saved = {k: os.environ.get(k) for k in hooks}
    os.environ.update(hooks)
    try:
        assert main(run_args(runs, scenario)) == 0
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    (log,) = runs.glob("*.jsonl")
    return Finished.of(log)


def same_lines(a: Sequence[bytes], b: Sequence[bytes]) -> bool:
    """The same journal lines, but for the names and digests of checkpoint files (another
    process pickles its sets in another order, and names its journal by its start)."""

    def plain(line: bytes) -> object:
        m = from_json(line.decode())
        return (m.lines, m.messages, m.time_s) if isinstance(m, Checkpoint) else line

    return [plain(x) for x in a] == [plain(x) for x in b]


def check_resumed(log: Path, whole: Finished) -> None:
    """Goal reached, the same world model, every subtask done exactly once, read whole."""
    assert problems(log, whole) == [], log


def cli(
    *args: str, env: dict[str, str] | None = None, cwd: Path | None = None
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*SYMBIONT, *args], capture_output=True, text=True, timeout=300,
        env={**os.environ, **(env or {})}, cwd=cwd,
    )  # fmt: skip


def fresh(folder: Path) -> Path:
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    return folder
