"""The one exit-code table: the code, the docs and the CLI say the same."""

from __future__ import annotations

import re
import signal
from pathlib import Path

import pytest

from symbiont.exitcodes import ExitCode, Outcome
from symbiont.interface.cli import main

DOCS = Path(__file__).parents[1] / "docs" / "exit-codes.md"


def test_the_settled_table() -> None:
    assert [(c.name, int(c)) for c in ExitCode] == [
        ("OK", 0),
        ("ABORTED", 1),
        ("BAD_INPUT", 2),
        ("ENVIRONMENT", 3),
        ("SIGINT", 130),
        ("SIGTERM", 143),
    ]
    assert ExitCode.NO_PLAN is ExitCode.ABORTED
    # written as numbers, so that ``symbiont`` need not import ``signal`` (start-up)
    assert ExitCode.SIGINT == 128 + signal.SIGINT and ExitCode.SIGTERM == 128 + signal.SIGTERM


def test_the_docs_table_is_the_code_table() -> None:
    rows = re.findall(r"^\| (\d+) \| `(\w+)` \|", DOCS.read_text(), flags=re.M)
    assert [(name, int(n)) for n, name in rows] == [(c.name, int(c)) for c in ExitCode]


def test_only_completed_exits_zero() -> None:
    assert Outcome.COMPLETED.exit_code() == 0
    assert Outcome.ABORTED.exit_code() == 1
    assert Outcome.INTERRUPTED.exit_code(signal.SIGINT) == 130
    assert Outcome.INTERRUPTED.exit_code(signal.SIGTERM) == 143
    assert [o.value for o in Outcome] == ["completed", "aborted", "interrupted"]


def test_an_unwritable_output_is_the_environment(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "no-such-folder" / "plan.txt"
    assert main(["plan", "examples/cranfield", "-o", str(out)]) == ExitCode.ENVIRONMENT
    assert capsys.readouterr().err.startswith(f"{out}:1:1: ")
