"""Runs of the Cranfield job for the journal tests, through the real command line."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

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


def run_whole(runs: Path, scenario: Path | None = None) -> Finished:
    assert main(run_args(runs, scenario)) == 0
    (log,) = runs.glob("*.jsonl")
    return Finished.of(log)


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
