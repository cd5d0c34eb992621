"""Fast Downward and pyperplan accept the exports and find plans that, read back, validate."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from symbiont.language.lexer import Source
from symbiont.pddl.errors import PddlError
from symbiont.pddl.export import export_pddl
from symbiont.pddl.fast_downward import fast_downward_script
from symbiont.pddl.files import read_names, write_pddl
from symbiont.pddl.plans import read_plan
from symbiont.planning.validate import validate_plan

from conftest import load_example


def _pyperplan() -> str | None:
    beside = Path(sys.executable).with_name("pyperplan")
    return str(beside) if beside.is_file() else shutil.which("pyperplan")


FD = fast_downward_script()
PYPERPLAN = _pyperplan()
needs_fd = pytest.mark.skipif(FD is None, reason="Fast Downward (up-fast-downward) not installed")
needs_pyperplan = pytest.mark.skipif(PYPERPLAN is None, reason="pyperplan is not installed")


def _export(example: str, folder: Path) -> tuple[Path, Path, Path]:
    job = load_example(example)
    return write_pddl(export_pddl(job.problem, job.name), folder)


def _validates(example: str, plan_file: Path, names_file: Path) -> None:
    job = load_example(example)
    actions = read_plan(Source.read(plan_file, PddlError), read_names(names_file))
    replay = validate_plan(job.problem, [a.header for a in actions if a.header is not None])
    assert replay.ok, replay.reason


@needs_fd
@pytest.mark.parametrize("example", ["cranfield", "pin-kitting"])
def test_fast_downward_plans_the_export(example: str, tmp_path: Path) -> None:
    domain, problem, names = _export(example, tmp_path)
    plan = tmp_path / "plan.txt"
    proc = subprocess.run(
        [sys.executable, str(FD), "--plan-file", str(plan), "--alias", "lama-first"]
        + [str(domain), str(problem)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout[-2000:]
    _validates(example, plan, names)


@needs_pyperplan
# Cranfield's sound export (issue 9: every name Find can find may be grasped, 268 actions) is
# beyond pyperplan's pure-Python GBF in minutes; Fast Downward plans it in tests/pddl
@pytest.mark.parametrize("example", ["pin-kitting"])
def test_pyperplan_plans_the_export(example: str, tmp_path: Path) -> None:
    domain, problem, names = _export(example, tmp_path)
    assert PYPERPLAN is not None
    proc = subprocess.run(
        [PYPERPLAN, "-s", "gbf", "-H", "hff", str(domain), str(problem)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    _validates(example, problem.with_name(problem.name + ".soln"), names)
