"""The ``symbiont plan`` command line read without argparse when it is plain (start-up, issue 9).

``argparse``, with the ``gettext`` and ``locale`` it asks for translations and the parser it
builds, is about a sixth of a ``symbiont plan`` process (``benchmarks/startup.py``). A plain
``plan`` command line -- each option spelled in full, ``--flag VALUE``, ``--flag=VALUE`` or
``-o VALUE``, at most one job -- is read here into the same values argparse gives; anything
else (``--help``, an abbreviated or unknown option, a value argparse would refuse, a second
job, ``--``, a value beginning with ``-``) is left to argparse, which reads it or says what is
wrong exactly as before. ``OPTIONS`` is checked against the argparse parser of ``plan``
(``tests/interface/test_plainargs.py``), and a property test checks that every command line read
here gives what argparse gives.
"""

from __future__ import annotations

from symbiont.paths import as_path, file_path

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from argparse import Namespace
    from collections.abc import Callable, Sequence
else:  # the same attributes, vars() and ==, without argparse: ``types`` is imported already
    from types import SimpleNamespace as Namespace


def _planner(name: str) -> str:
    """``--planner``'s value, one of the registry's (``sorted(PLANNERS)`` are argparse's
    choices); ``ValueError`` otherwise (argparse then says so)."""
    from symbiont.planners import PLANNERS

    if name not in PLANNERS:
        raise ValueError(name)
    return name


def _format(name: str) -> str:
    if name not in ("text", "json"):
        raise ValueError(name)
    return name


def _text(value: str) -> str:
    return value


_FLAG = None
"""An option without a value (``store_true``)."""

OPTIONS: dict[str, tuple[str, Callable[[str], object] | None]] = {
    "--rules": ("rules", file_path),
    "--state": ("state", file_path),
    "--goal": ("goal", _text),
    "--goal-file": ("goal_file", file_path),
    "--types": ("types", file_path),
    "--difficulties": ("difficulties", file_path),
    "--planner": ("planner", _planner),
    "--format": ("format", _format),
    "--emt": ("emt", _FLAG),
    "--tree": ("tree", _FLAG),
    "--emt-rows": ("emt_rows", _FLAG),
    "-o": ("output", as_path),
    "--output": ("output", as_path),
    "--time-limit": ("time_limit", float),
    "--max-iterations": ("max_iterations", int),
}
"""``plan``'s options: option string -> (attribute, how its value is read; ``None``: none)."""

DEFAULTS: dict[str, object] = {
    "command": "plan",
    "job": None,
    "rules": None,
    "state": None,
    "goal": None,
    "goal_file": None,
    "types": None,
    "difficulties": None,
    "planner": None,
    "format": "text",
    "emt": False,
    "tree": False,
    "emt_rows": False,
    "output": None,
    "time_limit": None,
    "max_iterations": None,
}
"""What argparse gives ``plan``'s attributes that the command line does not set."""


def plain_plan_args(argv: Sequence[str]) -> Namespace | None:
    """The arguments of a plain ``plan`` command line, as argparse reads them; ``None`` for
    any other command line (argparse's to read, or to refuse)."""
    if not argv or argv[0] != "plan":
        return None
    values = dict(DEFAULTS)
    job: str | None = None
    i, n = 1, len(argv)
    while i < n:
        word = argv[i]
        i += 1
        if not word.startswith("-"):
            if job is not None:
                return None  # a second job: argparse's "unrecognized arguments"
            job = word
            continue
        flag, equals, value = word.partition("=")
        option = OPTIONS.get(flag)
        if option is None or (equals and flag == "-o"):
            return None  # unknown, abbreviated, -h, --, -oFILE, -o=FILE...
        attribute, read = option
        if read is None:
            if equals:
                return None  # "ignored explicit argument"
            values[attribute] = True
            continue
        if not equals:
            if i == n or argv[i].startswith("-"):
                return None  # no value, or one argparse may take for an option
            value = argv[i]
            i += 1
        try:
            values[attribute] = read(value)
        except (ValueError, TypeError):
            return None  # argparse says "invalid ... value" with the usage line
    if job is not None:
        try:
            values["job"] = file_path(job)
        except (ValueError, TypeError):
            return None
    return Namespace(**values)
