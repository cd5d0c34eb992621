"""Shared fixtures: where the report's files and the examples are, and a problem builder."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import settings

from symbiont.job import Job, load_job, read_job_file
from symbiont.language.lexer import Source
from symbiont.language.parser import (
    parse_difficulties,
    parse_goal,
    parse_rules,
    parse_state,
    parse_types,
)
from symbiont.language.terms import ObjectTypes
from symbiont.planning.problem import PlanningProblem

# No test asserts a wall-clock time (the brief): Hypothesis's 200 ms deadline per example is
# one, and a loaded 2-core machine misses it (a FlakyFailure of the RunResumed round trip).
settings.register_profile("symbiont", deadline=None, print_blob=True)
settings.load_profile("symbiont")

REPO = Path(__file__).resolve().parent.parent
EXAMPLES = REPO / "examples"
CRANFIELD_SEED = REPO / "tests" / "fixtures" / "cranfield"

ProblemFactory = Callable[..., PlanningProblem]


def make_problem(
    rules: str,
    state: str,
    goal: str,
    types: str | None = None,
    difficulties: str = "",
) -> PlanningProblem:
    """A planning problem from the texts of its five inputs, through the real parsers."""
    object_types = parse_types(Source("types.txt", types)) if types else ObjectTypes()
    return PlanningProblem(
        parse_rules(Source("rules.txt", rules), object_types),
        parse_state(Source("state.txt", state)),
        parse_goal(Source("goal", goal), object_types),
        object_types,
        frozenset(parse_difficulties(Source("difficulties.txt", difficulties))),
    )


@pytest.fixture
def problem_from() -> ProblemFactory:
    return make_problem


def load_example(name: str) -> Job:
    return load_job(read_job_file(EXAMPLES / name))


def symbiont(*argv: str, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    """``python -m symbiont ARGV`` from the repository, a real process; ``stdin`` its input
    (none: no input at all, as when piped from nothing)."""
    return subprocess.run(
        [sys.executable, "-m", "symbiont", *argv],
        capture_output=True, text=True, cwd=REPO, input=stdin,
        stdin=None if stdin is not None else subprocess.DEVNULL,
    )  # fmt: skip
