"""A job: the five planning inputs (2.2) and how the plan is grouped for the DTA (2.3.8).

A job folder holds ``job.toml``, which names the input files relative to itself::

    name = "Cranfield Benchmark assembly"
    rules = "rules.txt"                  # 2.2.1, required
    state = "initial-disassembled.txt"   # 2.2.3, required
    goal = "Assembled(Benchmark)"        # 2.2.2: the condition, or goal_file = "goal.txt"
    types = "types.txt"                  # 2.2.4, optional: one 'OBJECT TYPE' per line
    difficulties = "difficulties.txt"    # 2.2.5, optional

    [[task_tree.groups]]                 # 2.3.8: allocated as one unit
    actions = ["Find", "Move_Arm"]

Every field can be overridden (``JobInputs``), which is how the CLI's flags work.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from symbiont.errors import ConditionSyntaxError, JobFileError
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
from symbiont.planning.task_tree import Grouping

JOB_FILE = "job.toml"
_KEYS = {"name", "rules", "state", "goal", "goal_file", "types", "difficulties", "task_tree"}


@dataclass(frozen=True, slots=True)
class JobInputs:
    """Where a job's inputs come from: paths, and the goal as text or a file."""

    name: str = ""
    rules: Path | None = None
    state: Path | None = None
    goal: str | None = None
    goal_file: Path | None = None
    types: Path | None = None
    difficulties: Path | None = None
    groupings: tuple[Grouping, ...] = ()
    goal_place: tuple[str, int, int] = ("--goal", 1, 1)
    """Where the goal text was written, for error messages."""


@dataclass(frozen=True, slots=True)
class Job:
    """A loaded job: a planning problem, its name and its task-tree groupings."""

    name: str
    problem: PlanningProblem
    groupings: tuple[Grouping, ...] = ()
    inputs: JobInputs = JobInputs()


def read_job_file(path: Path) -> JobInputs:
    """Read ``job.toml`` (or the folder holding it) into ``JobInputs``."""
    if path.is_dir():
        path = path / JOB_FILE
    source = Source.read(path, JobFileError)
    try:
        data = tomllib.loads(source.text)
    except tomllib.TOMLDecodeError as e:
        m = re.search(r"\(at line (\d+), column (\d+)\)$", str(e))
        line, col = (int(m.group(1)), int(m.group(2))) if m else (1, 1)
        msg = re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)$", "", str(e))
        raise JobFileError(source.name, line, col, f"expected valid TOML: {msg}") from None

    def place(key: str) -> tuple[int, int]:
        m = re.search(rf"^[ \t]*{re.escape(key)}[ \t]*=[ \t]*", source.text, re.MULTILINE)
        return source.place(m.end()) if m else (1, 1)

    def fail(key: str, message: str) -> JobFileError:
        return JobFileError(source.name, *place(key), message)

    for key in data:
        if key not in _KEYS:
            raise fail(key, f"expected one of {', '.join(sorted(_KEYS))}, found the key {key!r}")

    def text(key: str) -> str | None:
        value = data.get(key)
        if value is not None and not isinstance(value, str):
            raise fail(key, f"expected a string for {key!r}, found {type(value).__name__}")
        return value

    def file(key: str) -> Path | None:
        value = text(key)
        if value is None:
            return None
        p = path.parent / value
        if not p.is_file():
            raise fail(key, f"expected the {key} file {value!r}, found no such file")
        return p

    for required in ("rules", "state"):
        if required not in data:
            raise JobFileError(source.name, 1, 1, f"expected a {required!r} key, found none")
    if ("goal" in data) == ("goal_file" in data):
        raise JobFileError(
            source.name, 1, 1, "expected exactly one of 'goal' and 'goal_file'"
        )
    line, col = place("goal")
    return JobInputs(
        name=text("name") or "",
        rules=file("rules"),
        state=file("state"),
        goal=text("goal"),
        goal_file=file("goal_file"),
        types=file("types"),
        difficulties=file("difficulties"),
        groupings=_groupings(data.get("task_tree", {}), fail),
        goal_place=(source.name, line, col + 1),
    )


def _groupings(table: object, fail: Callable[[str, str], JobFileError]) -> tuple[Grouping, ...]:
    if not isinstance(table, dict):
        raise fail("task_tree", "expected a [task_tree] table")
    groups = table.get("groups", [])
    if not isinstance(groups, list):
        raise fail("groups", "expected [[task_tree.groups]] tables")
    out = []
    for g in groups:
        actions = g.get("actions") if isinstance(g, dict) else None
        if not (isinstance(actions, list) and actions and all(isinstance(a, str) for a in actions)):
            raise fail("actions", "expected actions = [\"Name\", ...] in each group")
        out.append(Grouping(tuple(actions)))
    return tuple(out)


def load_job(inputs: JobInputs) -> Job:
    """Parse every input of a job; the first malformed one raises its ``InputError``."""
    if inputs.rules is None or inputs.state is None:
        missing = "rules" if inputs.rules is None else "state"
        raise JobFileError(f"--{missing}", 1, 1, f"expected a {missing} file, found none")
    types = parse_types(Source.read(inputs.types)) if inputs.types else ObjectTypes()
    difficulties = (
        parse_difficulties(Source.read(inputs.difficulties)) if inputs.difficulties else ()
    )
    rules = parse_rules(Source.read(inputs.rules), types)
    state = parse_state(Source.read(inputs.state, ConditionSyntaxError))
    if inputs.goal_file is not None:
        goal_source = Source.read(inputs.goal_file, ConditionSyntaxError)
    elif inputs.goal is not None:
        goal_source = _goal_source(inputs.goal, inputs.goal_place)
    else:
        raise JobFileError("--goal", 1, 1, "expected a goal condition, found none")
    goal = parse_goal(goal_source, types)
    problem = PlanningProblem(rules, state, goal, types, frozenset(difficulties))
    return Job(inputs.name or str(goal), problem, inputs.groupings, inputs)


def _goal_source(text: str, place: tuple[str, int, int]) -> Source:
    """A source for goal text written at ``place``, so errors point into that file."""
    name, line, col = place
    return Source(name, "\n" * (line - 1) + " " * (col - 1) + text)


def override(inputs: JobInputs, **changes: object) -> JobInputs:
    """``inputs`` with every change that is not ``None``."""
    given = {k: v for k, v in changes.items() if v is not None}
    if "goal" in given:
        given.setdefault("goal_file", None)
        given["goal_place"] = ("--goal", 1, 1)
    if "goal_file" in given and given["goal_file"] is not None:
        given["goal"] = None
    return replace(inputs, **given)  # type: ignore[arg-type]
