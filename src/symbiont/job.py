"""A job: the five planning inputs (2.2) and how the plan is grouped for the DTA (2.3.8).

A job folder holds ``job.toml``, which names the input files relative to itself::

    name = "Cranfield Benchmark assembly"
    rules = "rules.txt"                  # 2.2.1, required
    state = "initial-disassembled.txt"   # 2.2.3, required
    goal = "Assembled(Benchmark)"        # 2.2.2: the condition, or goal_file = "goal.txt"
    types = "types.txt"                  # 2.2.4, optional: one 'OBJECT TYPE' per line
    difficulties = "difficulties.txt"    # 2.2.5, optional
    learned = "learned.toml"             # 3.1, optional: learn capabilities across runs

    [[task_tree.groups]]                 # 2.3.8: allocated as one unit
    actions = ["Find", "Move_Arm"]

Every field can be overridden (``JobInputs``), which is how the CLI's flags work.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping

from symbiont.errors import (
    ConditionSyntaxError,
    DifficultiesSyntaxError,
    InputError,
    JobFileError,
    RuleSyntaxError,
    TypesSyntaxError,
)
from symbiont.language.lexer import Source
from symbiont.language.parser import (
    parse_difficulties,
    parse_goal,
    parse_rules,
    parse_state,
    parse_types,
)
from symbiont.language.terms import ObjectTypes
from symbiont.limits import MAX_SECONDS
from symbiont.paths import file_path, is_dir, is_file, joined, parent
from symbiont.planning.problem import PlanningProblem
from symbiont.planning.task_tree import Grouping
from symbiont.tomlfile import TomlFile, toml_kind
from symbiont.values import frozen, replace


def unknown_name(name: str, known: Mapping[str, object] | Iterable[str], what: str) -> str:
    """``symbiont.schema.unknown_name``, imported when a name is wrong (start-up, issue 9)."""
    from symbiont.schema import unknown_name as message

    return message(name, known, what)


JOB_FILE = "job.toml"
_KEYS = {
    "name",
    "rules",
    "state",
    "goal",
    "goal_file",
    "types",
    "difficulties",
    "task_tree",
    "durations",
    "resources",
    "sensors",
    "recovery",
    "learned",
    "planner",
}


@frozen
class JobInputs:
    """Where a job's inputs come from: paths, and the goal as text or a file.

    Each path is text, spelled as ``str(pathlib.Path(...))`` spells it (``symbiont.paths``:
    ``symbiont plan`` imports no ``pathlib``, issue 9); a command that needs a ``Path`` makes
    one from it."""

    name: str = ""
    rules: str | None = None
    state: str | None = None
    goal: str | None = None
    goal_file: str | None = None
    types: str | None = None
    difficulties: str | None = None
    groupings: tuple[Grouping, ...] = ()
    durations: tuple[tuple[str, float], ...] = ()
    """Expected seconds per action, by operator name (``[durations]``)."""
    resources: str | None = None
    """The resources file: who can do the job's subtasks, and how well (the DTA's input)."""
    sensors: str | None = None
    """The sensor model: the suite S and the valid readings V of each condition type (3.2.1)."""
    recovery: str | None = None
    """The problem events P and their plan fixes FX (3.3)."""
    job_file: str | None = None
    """The ``job.toml`` these inputs were read from (none: flags only)."""
    learned: str | None = None
    """Where the job learns its resources' capabilities (3.1): the learned file's summary,
    beside its observation log; made by the first run that learns. None: the job does not
    learn unless a run says ``--learn FILE``."""
    planner: str | None = None
    """The planner the job asks for (``planner = "search"``); ``--planner`` overrides it."""
    goal_place: tuple[str, int, int] = ("--goal", 1, 1)
    """Where the goal text was written, for error messages."""
    goal_verbatim: bool = True
    """Whether the goal text is written as is at ``goal_place``, so that a place in it is a
    place in that file; if not (TOML escapes, a multi-line string), errors in the goal are
    reported at ``goal_place`` itself."""


@frozen
class Job:
    """A loaded job: a planning problem, its name and its task-tree groupings."""

    name: str
    problem: PlanningProblem
    groupings: tuple[Grouping, ...] = ()
    inputs: JobInputs = JobInputs()


def read_job_file(where: str | os.PathLike[str]) -> JobInputs:
    """Read ``job.toml`` (or the folder holding it) into ``JobInputs``."""
    path = file_path(os.fspath(where))
    if is_dir(path):
        path = joined(path, JOB_FILE)
    source = Source.read(path, JobFileError)
    toml = TomlFile(source, JobFileError)
    data = toml.data

    def fail(key: str, message: str) -> JobFileError:
        return toml.error((key,), message)

    toml.known_keys(data, (), tuple(sorted(_KEYS)))

    def text(key: str) -> str | None:
        value = data.get(key)
        if value is not None and not isinstance(value, str):
            raise fail(key, f"expected a string for {key!r}, found {toml_kind(value)}")
        return value

    def file(key: str) -> str | None:
        value = text(key)
        if value is None:
            return None
        p = joined(parent(path), value)
        if not is_file(p):
            raise fail(key, f"expected the {key} file {value!r}, found no such file")
        return p

    for required in ("rules", "state"):
        if required not in data:
            raise JobFileError(source.name, 1, 1, f"expected a {required!r} key, found none")
    if "goal" in data and "goal_file" in data:
        raise toml.error(
            ("goal_file",), "expected exactly one of 'goal' and 'goal_file', found both", False
        )
    if "goal" not in data and "goal_file" not in data:
        raise JobFileError(
            source.name, 1, 1, "expected exactly one of 'goal' and 'goal_file', found neither"
        )
    goal = text("goal")
    line, col = source.place(toml.places.value(("goal",)))
    # The goal's own places map into job.toml only if it is written there as is.
    verbatim = goal is not None and toml.places.raw_string(("goal",)) == goal
    return JobInputs(
        name=text("name") or "",
        rules=file("rules"),
        state=file("state"),
        goal=goal,
        goal_file=file("goal_file"),
        types=file("types"),
        difficulties=file("difficulties"),
        groupings=_groupings(data.get("task_tree", {}), toml),
        durations=_durations(data.get("durations", {}), toml),
        resources=file("resources"),
        sensors=file("sensors"),
        recovery=file("recovery"),
        job_file=path,
        learned=None if text("learned") is None else joined(parent(path), str(text("learned"))),
        planner=_planner(text("planner"), toml),
        goal_place=(source.name, line, col + 1) if verbatim else (source.name, line, col),
        goal_verbatim=verbatim,
    )


def _planner(name: str | None, toml: TomlFile[JobFileError]) -> str | None:
    """``planner = "..."``: one of the registry's (``symbiont.planners``)."""
    if name is None:
        return None
    from symbiont.planners import PLANNERS

    if name not in PLANNERS:
        raise toml.error(
            ("planner",), f"expected a planner of {', '.join(sorted(PLANNERS))}, found {name!r}"
        )
    return name


def _durations(table: object, toml: TomlFile[JobFileError]) -> tuple[tuple[str, float], ...]:
    """``[durations]``: operator name = expected seconds, a positive number."""
    if not isinstance(table, dict):
        raise toml.error(("durations",), f"expected a [durations] table, found {toml_kind(table)}")
    out = []
    for name, value in table.items():
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or not 0 < value <= MAX_SECONDS:
            raise toml.error(
                ("durations", name),
                f"expected a positive number of seconds up to 1e9 for {name!r}, found {value!r}",
            )
        out.append((name, float(value)))
    return tuple(out)


def _groupings(table: object, toml: TomlFile[JobFileError]) -> tuple[Grouping, ...]:
    if not isinstance(table, dict):
        raise toml.error(("task_tree",), f"expected a [task_tree] table, found {toml_kind(table)}")
    for key in table:
        if key != "groups":
            raise toml.error(
                ("task_tree", key),
                f"expected 'groups' in [task_tree], found the key {key!r}",
                False,
            )
    path = ("task_tree", "groups")
    groups = table.get("groups", [])
    if not isinstance(groups, list):
        raise toml.error(path, f"expected [[task_tree.groups]] tables, found {toml_kind(groups)}")
    out = []
    for i, g in enumerate(groups):
        if not isinstance(g, dict):
            raise toml.error(path, f"expected a table for each group, found {toml_kind(g)}")
        for key in g:
            if key != "actions":
                raise toml.error_at(
                    _in_group(toml, i, key, at_value=False),
                    f"expected 'actions' in a group, found the key {key!r}",
                )
        actions = g.get("actions")
        if not (isinstance(actions, list) and actions and all(isinstance(a, str) for a in actions)):
            found = "none" if actions is None else repr(actions)
            raise toml.error_at(
                _in_group(toml, i, "actions"),
                f'expected actions = ["Name", ...] in each group, found {found}',
            )
        out.append(Grouping(tuple(actions)))
    return tuple(out)


def _in_group(toml: TomlFile[JobFileError], i: int, key: str, at_value: bool = True) -> int:
    """Where ``key`` of group ``i`` is written, if in its ``[[task_tree.groups]]`` table;
    else at the start of that table, or of the ``groups = [...]`` array written inline."""
    group = ("task_tree", "groups", i)
    places = toml.places
    header = places.header(group)
    if header is None:
        return places.value(group[:2])
    path = (*group, key)
    if not places.written(path):
        return header
    return places.value(path) if at_value else places.key(path)


def load_job(inputs: JobInputs) -> Job:
    """Parse every input of a job; the first malformed one raises its ``InputError``.

    A file that is missing or unreadable is a ``JobFileError``; one whose text is not
    UTF-8 is the syntax error of the input it was to be.
    """
    if inputs.rules is None or inputs.state is None:
        missing = "rules" if inputs.rules is None else "state"
        raise JobFileError(f"--{missing}", 1, 1, f"expected a {missing} file, found none")

    def read(path: str, error: type[InputError]) -> Source:
        return Source.read(path, error, unreadable=JobFileError)

    types = parse_types(read(inputs.types, TypesSyntaxError)) if inputs.types else None
    difficulties = (
        parse_difficulties(read(inputs.difficulties, DifficultiesSyntaxError))
        if inputs.difficulties
        else ()
    )
    rules = parse_rules(read(inputs.rules, RuleSyntaxError), types)
    state = parse_state(read(inputs.state, ConditionSyntaxError))
    if inputs.goal_file is not None:
        goal = parse_goal(read(inputs.goal_file, ConditionSyntaxError), types)
    elif inputs.goal is None:
        raise JobFileError("--goal", 1, 1, "expected a goal condition, found none")
    elif inputs.goal_verbatim:
        goal = parse_goal(_goal_source(inputs.goal, inputs.goal_place), types)
    else:
        try:
            goal = parse_goal(Source("goal", inputs.goal), types)
        except ConditionSyntaxError as e:
            name, line, col = inputs.goal_place
            where = f"{e.line}:{e.col} of the goal text"
            raise ConditionSyntaxError(name, line, col, f"{e.message} (at {where})") from None
    problem = PlanningProblem(
        rules, state, goal, types or ObjectTypes(), frozenset(difficulties), inputs.durations
    )
    _check_action_names(inputs, {r.name for r in rules})
    return Job(inputs.name or str(goal), problem, inputs.groupings, inputs)


def _check_action_names(inputs: JobInputs, known: set[str]) -> None:
    """``[durations]`` and ``[[task_tree.groups]]`` name actions of the job's own rules:
    job.toml belongs to one job, so an unknown name is an error (``docs/input-checks.md``),
    placed at the name."""
    unknown_durations = [name for name, _ in inputs.durations if name not in known]
    unknown_groups = [a for g in inputs.groupings for a in g.actions if a not in known]
    if not (unknown_durations or unknown_groups):
        return
    if inputs.job_file is None:
        name = (unknown_durations or unknown_groups)[0]
        raise JobFileError("job", 1, 1, unknown_name(name, known, "action"))
    toml = TomlFile(Source.read(inputs.job_file, JobFileError), JobFileError)
    if unknown_durations:
        name = unknown_durations[0]
        raise toml.error(("durations", name), unknown_name(name, known, "action"), False)
    groups = toml.data.get("task_tree", {}).get("groups", [])
    for i, g in enumerate(groups):
        for j, action in enumerate(g.get("actions", [])):
            if action not in known:
                raise toml.error(
                    ("task_tree", "groups", i, "actions", j), unknown_name(action, known, "action")
                )


def _goal_source(text: str, place: tuple[str, int, int]) -> Source:
    """A source for goal text written at ``place``, so errors point into that file."""
    name, line, col = place
    return Source(name, "\n" * (line - 1) + " " * (col - 1) + text)


INPUT_FILES = (
    "job_file", "rules", "state", "goal_file", "types", "difficulties",
    "resources", "sensors", "recovery",
)  # fmt: skip
"""The fields of ``JobInputs`` that name files, in the order a run header lists them."""


def input_files(inputs: JobInputs) -> tuple[tuple[str, str], ...]:
    """Every file the inputs name, as (role, path); ``job_file`` is the role ``job``."""
    out = []
    for key in INPUT_FILES:
        path = getattr(inputs, key)
        if path is not None:
            out.append(("job" if key == "job_file" else key, path))
    return tuple(out)


def override(inputs: JobInputs, **changes: object) -> JobInputs:
    """``inputs`` with every change that is not ``None``."""
    given = {k: v for k, v in changes.items() if v is not None}
    for key in (*INPUT_FILES, "learned"):  # a Path given, spelled as the job's own are
        if key in given:
            given[key] = file_path(os.fspath(given[key]))  # type: ignore[call-overload]
    if "goal" in given:
        given.setdefault("goal_file", None)
        given["goal_place"] = ("--goal", 1, 1)
        given["goal_verbatim"] = True
    if "goal_file" in given and given["goal_file"] is not None:
        given["goal"] = None
    return replace(inputs, **given)
