"""A TOML table's keys declared once: name, type, range, meaning (issue 15).

A reader declares the keys of each of its tables as ``Key`` values and reads the table with
``read_table``, which checks, in order, that every key is known, that the required ones are
there, and that each value is of its type and in its range, and gives back the values (with
the defaults of the keys not written). Every error is placed at the key or value concerned::

    scenario.toml:7:8: expected a number in [0, 1] for at, found 1.5

Numbers are always finite: NaN and infinities are never a duration, probability or count.
``docs/input-checks.md`` lists, per file kind, the keys and the messages a user can get.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

from symbiont.tomlfile import Path, TomlFile, toml_kind

Kind = Literal["string", "integer", "number", "boolean", "strings", "table", "tables"]
_WHAT: dict[str, str] = {
    "string": "a string",
    "integer": "an integer",
    "number": "a number",
    "boolean": "a boolean",
    "strings": "an array of strings",
    "table": "a table",
    "tables": "an array of tables",
}


@dataclass(frozen=True, slots=True)
class Range:
    """A closed or open interval of numbers: ``Range(0, 1, low_open=True)`` is (0, 1]."""

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False

    def __contains__(self, x: float) -> bool:
        above = x > self.low if self.low_open else x >= self.low
        below = x < self.high if self.high_open else x <= self.high
        return above and below

    def __str__(self) -> str:
        if self.high == math.inf:
            return f"> {self.low:g}" if self.low_open else f">= {self.low:g}"
        left = "(" if self.low_open else "["
        right = ")" if self.high_open else "]"
        return f"in {left}{self.low:g}, {self.high:g}{right}"


POSITIVE = Range(0, low_open=True)
NON_NEGATIVE = Range(0)
FRACTION = Range(0, 1)
PROBABILITY = Range(0, 1, low_open=True)


@dataclass(frozen=True, slots=True)
class Key:
    """One key of a TOML table: its type, whether it is required, its range, its meaning."""

    name: str
    kind: Kind
    meaning: str
    required: bool = False
    default: Any = None
    range: Range | None = None
    choices: tuple[str, ...] = ()

    def expected(self) -> str:
        what = _WHAT[self.kind]
        if self.choices:
            return f"one of {', '.join(map(repr, self.choices))}"
        if self.range is not None:
            return f"{what} {self.range}"
        return what


def found(value: object) -> str:
    """How a message names a value that was found: its TOML type, and short values."""
    if isinstance(value, bool | int | float):
        return repr(value)
    if isinstance(value, str):
        shown = value if len(value) <= 40 else value[:37] + "..."
        return f"the string {shown!r}"
    return toml_kind(value)


def _of_kind(value: object, kind: Kind) -> bool:
    if kind == "string":
        return isinstance(value, str)
    if kind == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "number":
        return (
            isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
        )
    if kind == "boolean":
        return isinstance(value, bool)
    if kind == "strings":
        return isinstance(value, list) and all(isinstance(v, str) for v in value)
    if kind == "table":
        return isinstance(value, dict)
    return isinstance(value, list) and all(isinstance(v, dict) for v in value)


def check_value(toml: TomlFile[Any], path: Path, key: Key, value: object) -> Any:
    """``value`` of ``key`` at ``path`` if it is of its type and range; else the error."""
    ok = _of_kind(value, key.kind)
    if ok and key.range is not None:
        ok = value in key.range  # type: ignore[operator]
    if ok and key.choices:
        ok = value in key.choices
    if not ok:
        raise toml.error(path, f"expected {key.expected()} for {key.name}, found {found(value)}")
    return value


def read_table(
    toml: TomlFile[Any], path: Path, table: object, keys: Iterable[Key], what: str = ""
) -> dict[str, Any]:
    """The values of ``table`` (at ``path``) for ``keys``, checked; defaults where not
    written. ``what`` names the table in the error when it is not one."""
    keys = tuple(keys)
    if not isinstance(table, dict):
        name = what or (str(path[-1]) if path else "the file")
        raise toml.error(path, f"expected a table for {name}, found {found(table)}")
    toml.known_keys(table, path, tuple(k.name for k in keys))
    values: dict[str, Any] = {}
    for key in keys:
        if key.name not in table:
            if key.required:
                name = what or (str(path[-1]) if path else "the file")
                raise toml.error(path, f"expected {key.name} ({key.meaning}) in {name}, found none")
            values[key.name] = key.default
            continue
        values[key.name] = check_value(toml, (*path, key.name), key, table[key.name])
    return values


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """`` (did you mean 'X'?)`` for the known name closest to ``name``, or ``""``."""
    close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    if not close:
        lowered = {k.lower(): k for k in known}
        if name.lower() in lowered:
            close = [lowered[name.lower()]]
    return f" (did you mean {close[0]!r}?)" if close else ""


def unknown_name(name: str, known: Mapping[str, object] | Iterable[str], what: str) -> str:
    """The message for a name that the rules do not know: ``unknown action 'Graps' (did
    you mean 'Grasp'?)``. The one implementation of the unknown-name check: an error where
    the file belongs to one job, a warning where it may be shared (``docs/input-checks.md``)."""
    return f"unknown {what} {name!r}{did_you_mean(name, known)}"
