"""Resources and their capability parameters: the Dynamic Task Allocator's second input.

The report's symbiont has two resources sharing one arm -- the human, teleoperating it, and
the robot, autonomous -- and the DTA "uses the capability parameters to derive appropriate
task allocation recommendations" (3.1). A job names its resources file in ``job.toml``
(``resources = "resources.toml"``); the file is TOML::

    handover_s = 6.0                   # each time control of the arm passes between resources

    [resources.human]
    kind = "teleoperated"
    default = { mean_s = 10.0, spread_s = 3.0, p_success = 0.95 }   # any action not listed
    must = ["Complete_Assembly"]       # actions only this resource may do
    cannot = []                        # actions this resource cannot do

    [resources.human.actions]          # capability parameters per action (operator) name
    Find = { mean_s = 4.0, spread_s = 1.5, p_success = 0.99 }

    [resources.robot]
    kind = "autonomous"
    ...

Any number of resources, in the order written (the last tie-break of every policy).
A capability is one attempt at an action: its mean duration, the standard deviation of that
duration (``spread_s``), and the probability that the attempt succeeds.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from symbiont.errors import CapabilityError, ResourcesError
from symbiont.language.lexer import Source
from symbiont.limits import MAX_SECONDS
from symbiont.tomlfile import Path as KeyPath
from symbiont.tomlfile import TomlFile, toml_kind

KINDS = ("teleoperated", "autonomous")
"""The report's two kinds of resource; others may be written (a second robot, a tool)."""

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]*\Z")
_TOP_KEYS = ("handover_s", "resources")
_RESOURCE_KEYS = ("kind", "default", "actions", "cannot", "must")
_CAPABILITY_KEYS = ("mean_s", "spread_s", "p_success")


@dataclass(frozen=True, slots=True)
class Capability:
    """One attempt of a resource at an action (3.1's resource capability parameters)."""

    mean_s: float
    """Mean duration of an attempt, in seconds."""
    spread_s: float
    """Standard deviation of the duration of an attempt, in seconds."""
    p_success: float
    """Probability that an attempt succeeds, in (0, 1]; a failed attempt is retried."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.mean_s) and self.mean_s > 0):
            raise CapabilityError(f"mean_s must be a positive number of seconds, not {self.mean_s}")
        if not (math.isfinite(self.spread_s) and self.spread_s >= 0):
            raise CapabilityError(f"spread_s must be at least 0 seconds, not {self.spread_s}")
        if not 0 < self.p_success <= 1:
            raise CapabilityError(f"p_success must be in (0, 1], not {self.p_success}")


@dataclass(frozen=True, slots=True)
class Resource:
    """A resource that can hold the arm, and what it can do."""

    name: str
    kind: str
    """``teleoperated`` (a human through the arm) or ``autonomous`` (the robot), or another."""
    default: Capability
    """The capability for an action that ``actions`` does not list."""
    actions: Mapping[str, Capability] = field(default_factory=dict, hash=False)
    cannot: frozenset[str] = frozenset()
    """Action names this resource cannot do: a subtask holding one is never given to it."""
    must: frozenset[str] = frozenset()
    """Action names only this resource may do: a subtask holding one is always given to it."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "actions", MappingProxyType(dict(self.actions)))
        both = self.cannot & self.must
        if both:
            raise CapabilityError(f"{self.name} both cannot and must do {', '.join(sorted(both))}")

    def capability(self, action: str) -> Capability:
        return self.actions.get(action, self.default)


@dataclass(frozen=True, slots=True)
class Resources:
    """Every resource of a job, in the order written, and the cost of passing the arm."""

    resources: tuple[Resource, ...]
    handover_s: float = 0.0
    """Seconds lost each time control of the arm passes from one resource to another."""
    source: str = "resources"
    """The file the resources were read from, for messages."""

    def __post_init__(self) -> None:
        if not self.resources:
            raise CapabilityError("expected at least one resource")
        names = [r.name for r in self.resources]
        if len(set(names)) != len(names):
            raise CapabilityError(f"resource names repeat: {', '.join(names)}")
        if not (math.isfinite(self.handover_s) and self.handover_s >= 0):
            raise CapabilityError(f"handover_s must be at least 0 seconds, not {self.handover_s}")

    def __iter__(self) -> Iterator[Resource]:
        return iter(self.resources)

    def __len__(self) -> int:
        return len(self.resources)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.resources)

    def get(self, name: str) -> Resource | None:
        return next((r for r in self.resources if r.name == name), None)


def read_resources(path: Path | str) -> Resources:
    """Read a resources file; a malformed one raises ``ResourcesError`` with its place."""
    return parse_resources(Source.read(path, ResourcesError))


def parse_resources(source: Source) -> Resources:
    toml = TomlFile(source, ResourcesError)
    data = toml.data
    toml.known_keys(data, (), _TOP_KEYS)
    handover = _seconds(data.get("handover_s", 0.0), ("handover_s",), toml, zero_ok=True)
    table = data.get("resources")
    if table is None:
        raise ResourcesError(source.name, 1, 1, "expected a [resources.NAME] table, found none")
    if not isinstance(table, dict):
        raise toml.error(
            ("resources",), f"expected [resources.NAME] tables, found {toml_kind(table)}"
        )
    if not table:
        raise toml.error(("resources",), "expected at least one resource, found none")
    resources = [_resource(name, value, toml) for name, value in table.items()]
    must_of: dict[str, str] = {}
    for r in resources:
        for action in sorted(r.must):
            other = must_of.setdefault(action, r.name)
            if other != r.name:
                raise _entry_error(
                    toml,
                    ("resources", r.name, "must"),
                    table[r.name]["must"],
                    action,
                    f"expected {action!r} in the must list of one resource,"
                    f" found it in {other}'s and {r.name}'s",
                )
    return Resources(tuple(resources), handover, source.name)


def _resource(name: str, value: object, toml: TomlFile[ResourcesError]) -> Resource:
    path = ("resources", name)
    if not _NAME.match(name):
        raise toml.error(
            path, f"expected a resource name of letters, digits, '_' and '-', found {name!r}"
        )
    if not isinstance(value, dict):
        raise toml.error(path, f"expected a [resources.{name}] table, found {toml_kind(value)}")
    toml.known_keys(value, path, _RESOURCE_KEYS)
    kind = value.get("kind")
    kinds = " or ".join(map(repr, KINDS))
    if kind is None:
        raise toml.error(path, f"expected kind = {kinds} (or another), found none")
    if not isinstance(kind, str) or not _NAME.match(kind):
        raise toml.error(path + ("kind",), f"expected a kind such as {kinds}, found {kind!r}")
    if "default" not in value:
        raise toml.error(
            path, "expected default = { mean_s = ..., spread_s = ..., p_success = ... }, found none"
        )
    default = _capability(value["default"], path + ("default",), toml)
    actions = value.get("actions", {})
    if not isinstance(actions, dict):
        raise toml.error(
            path + ("actions",),
            f"expected a [resources.{name}.actions] table of capabilities,"
            f" found {toml_kind(actions)}",
        )
    capabilities = {
        action: _capability(cap, path + ("actions", action), toml)
        for action, cap in actions.items()
    }
    cannot = _names(value.get("cannot", []), path + ("cannot",), toml)
    must = _names(value.get("must", []), path + ("must",), toml)
    for action in must:
        if action in cannot:
            raise _entry_error(
                toml,
                path + ("must",),
                must,
                action,
                f"expected {action!r} in at most one of cannot and must, found it in both",
            )
    return Resource(name, kind, default, capabilities, frozenset(cannot), frozenset(must))


def _capability(value: object, path: KeyPath, toml: TomlFile[ResourcesError]) -> Capability:
    if not isinstance(value, dict):
        raise toml.error(
            path,
            "expected { mean_s = ..., spread_s = ..., p_success = ... },"
            f" found {toml_kind(value)}",
        )
    toml.known_keys(value, path, _CAPABILITY_KEYS)
    for key in _CAPABILITY_KEYS:
        if key not in value:
            raise toml.error(path, f"expected {key} in the capability, found none")
    mean = _seconds(value["mean_s"], path + ("mean_s",), toml, zero_ok=False)
    spread = _seconds(value["spread_s"], path + ("spread_s",), toml, zero_ok=True)
    p = value["p_success"]
    if isinstance(p, bool) or not isinstance(p, int | float) or not 0 < p <= 1:
        raise toml.error(
            path + ("p_success",),
            f"expected a probability in (0, 1] for p_success, found {p!r}"
            " (an action a resource cannot do goes in its cannot list)",
        )
    return Capability(mean, spread, float(p))


def _seconds(value: object, path: KeyPath, toml: TomlFile[ResourcesError], zero_ok: bool) -> float:
    ok = (
        not isinstance(value, bool)
        and isinstance(value, int | float)
        and math.isfinite(value)
        and (value >= 0 if zero_ok else value > 0)
        and value <= MAX_SECONDS
    )
    if not ok:
        sign = "a non-negative" if zero_ok else "a positive"
        raise toml.error(
            path,
            f"expected {sign} number of seconds up to 1e9 for {path[-1]}, found {value!r}",
        )
    return float(value)  # type: ignore[arg-type]


def _names(value: object, path: KeyPath, toml: TomlFile[ResourcesError]) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise toml.error(
            path, f'expected an array of action names ["Name", ...], found {toml_kind(value)}'
        )
    for item in value:
        if not isinstance(item, str) or not item:
            raise toml.error(path, f"expected action names, found {item!r}")
    return tuple(value)


def _entry_error(
    toml: TomlFile[ResourcesError],
    path: KeyPath,
    entries: Sequence[str],
    entry: str,
    message: str,
) -> ResourcesError:
    """An error placed at (the first) ``entry`` of the array of action names at ``path``."""
    return toml.error((*path, entries.index(entry)), message)
