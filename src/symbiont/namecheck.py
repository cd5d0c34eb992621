"""Names in the shared input files checked against a job's rules (issue 15).

A resources, sensors or recovery file describes a cell and may serve several jobs (the
Cranfield assembly and disassembly share one resources file), so a name the job's rules do
not know is a warning, with "did you mean", not an error: ``FILE:LINE:COL: warning:
unknown action 'Graps' (did you mean 'Grasp'?)``. Files that belong to one job (job.toml's
``[durations]`` and task-tree groups, a scenario) make it an error instead; both use
``symbiont.schema.unknown_name``. ``docs/input-checks.md`` has the table.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from symbiont.errors import InputError
from symbiont.language.lexer import Source
from symbiont.planning.problem import PlanningProblem
from symbiont.schema import unknown_name
from symbiont.tomlfile import Path as KeyPath
from symbiont.tomlfile import TomlFile


def known_names(problem: PlanningProblem) -> tuple[set[str], set[str]]:
    """The action names and the condition names of a job: its rules, state and goal."""
    actions = {r.name for r in problem.rules}
    conditions = {c.name for c in (*problem.state, problem.goal)}
    for r in problem.rules:
        conditions |= {c.name for c in (*r.preconditions, *r.delete_list, *r.add_list)}
    return actions, conditions


def _head(text: object) -> str | None:
    """The name of a condition or action written as text: ``Grasped`` of ``Grasped(-)``."""
    if not isinstance(text, str) or not text.strip():
        return None
    return text.split("(", 1)[0].strip() or None


Select = Callable[[dict[str, Any]], Iterator[tuple[KeyPath, str, str, bool]]]
"""The names a file's data holds: (key path, name, "action" or "condition", placed at the
key rather than the value)."""


def _warnings(path: Path | str, select: Select, known: dict[str, set[str]]) -> list[str]:
    """One warning line per (key path, name, kind, placed at the key) not in ``known``."""
    out: list[str] = []
    try:
        toml = TomlFile(Source.read(path, InputError), InputError)
    except InputError:
        return out  # the reader of the file reports it
    seen: set[tuple[str, str]] = set()
    for key_path, name, kind, at_key in select(toml.data):
        if name in known[kind] or (kind, name) in seen:
            continue
        seen.add((kind, name))
        e = toml.error(key_path, unknown_name(name, known[kind], kind), at_value=not at_key)
        out.append(f"{e.file}:{e.line}:{e.col}: warning: {e.message}")
    return out


def _resource_names(data: dict[str, Any]) -> Iterator[tuple[KeyPath, str, str, bool]]:
    table = data.get("resources")
    if not isinstance(table, dict):
        return
    for r, value in table.items():
        if not isinstance(value, dict):
            continue
        actions = value.get("actions")
        if isinstance(actions, dict):
            for a in actions:
                yield ("resources", r, "actions", a), a, "action", True
        for key in ("must", "cannot"):
            items = value.get(key)
            if isinstance(items, list):
                for i, a in enumerate(items):
                    if isinstance(a, str):
                        yield ("resources", r, key, i), a, "action", False


def _sensor_names(data: dict[str, Any]) -> Iterator[tuple[KeyPath, str, str, bool]]:
    sensors = data.get("sensors")
    if isinstance(sensors, dict):
        for s, value in sensors.items():
            simulate = value.get("simulate") if isinstance(value, dict) else None
            name = _head(simulate.get("when")) if isinstance(simulate, dict) else None
            if name:
                yield ("sensors", s, "simulate", "when"), name, "condition", False
    conditions = data.get("conditions")
    if isinstance(conditions, dict):
        for c in conditions:
            name = _head(c)
            if name:
                yield ("conditions", c), name, "condition", True


def _recovery_names(data: dict[str, Any]) -> Iterator[tuple[KeyPath, str, str, bool]]:
    events = data.get("events")
    if not isinstance(events, list):
        return
    for i, e in enumerate(events):
        if not isinstance(e, dict):
            continue
        name = _head(e.get("when"))
        if name:
            yield ("events", i, "when"), name, "condition", False
        name = _head(e.get("during"))
        if name:
            yield ("events", i, "during"), name, "action", False
        fix = e.get("fix")
        if isinstance(fix, list):
            for j, step in enumerate(fix):
                name = _head(step)
                if name:
                    yield ("events", i, "fix", j), name, "action", False


def shared_file_warnings(
    problem: PlanningProblem,
    resources: Path | str | None = None,
    sensors: Path | str | None = None,
    recovery: Path | str | None = None,
) -> list[str]:
    """The unknown-name warnings of a job's resources, sensors and recovery files."""
    actions, conditions = known_names(problem)
    known = {"action": actions, "condition": conditions}
    out: list[str] = []
    for path, select in ((resources, _resource_names), (sensors, _sensor_names),
                         (recovery, _recovery_names)):  # fmt: skip
        if path is not None:
            out += _warnings(path, select, known)
    return out
