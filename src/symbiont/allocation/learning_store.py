"""Learned capability parameters, saved with the job's state for the next run (3.1).

The run keeps them beside its logs (``runs/<job name>.capabilities.toml``); this module only
takes a path. The file is TOML, shaped like the resources file it refines::

    # Capability parameters learned by symbiont from observed runs (report 3.1). ...
    prior_weight = 5.0

    [resources.robot.actions]
    Insert = { n = 18.0, mean_s = 17.2, spread_s = 4.1, attempts = 43.5, successes = 18.5 }

One line per (resource, action) learned: the state of its ``CapabilityEstimate``, the
prior's pseudo-observations included (``p_success = successes / attempts``). Floats are
written in full, so that what is loaded is what was saved, to the bit. ``load_learned``
merges the file over the resources file's priors: an action it lists has its learned
estimate, any other starts from the resources file. A missing file is no learning yet; a
malformed one is a ``LearnedCapabilitiesError`` with its place.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Mapping
from pathlib import Path

from symbiont.allocation.learning import DEFAULT_PRIOR_WEIGHT, CapabilityEstimate, Key, Learner
from symbiont.allocation.resources import Resources
from symbiont.errors import LearnedCapabilitiesError
from symbiont.language.lexer import Source
from symbiont.tomlfile import Path as KeyPath
from symbiont.tomlfile import TomlFile, toml_kind

_TOP_KEYS = ("prior_weight", "resources")
_ESTIMATE_KEYS = ("n", "mean_s", "spread_s", "attempts", "successes")
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+\Z")

_HEADER = """\
# Capability parameters learned by symbiont from observed runs (report 3.1): the running
# estimate of one attempt of each resource at each action it was seen doing. n, attempts and
# successes count the resources file's figures as prior_weight pseudo-observations;
# p_success = successes / attempts. The next run's allocation uses these figures in place
# of the resources file's; delete this file to start learning afresh.
"""


def save_learned(learned: Learner | Mapping[Key, CapabilityEstimate], path: Path | str) -> None:
    """Write the learned estimates to ``path`` (its folder made if need be), replacing the
    file in one step so that an interrupted save leaves the old one."""
    path = Path(path)
    text = format_learned(learned)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    partial.write_text(text, encoding="utf-8")
    os.replace(partial, path)


def format_learned(learned: Learner | Mapping[Key, CapabilityEstimate]) -> str:
    if isinstance(learned, Learner):
        estimates, prior_weight = learned.estimates, learned.prior_weight
    else:
        estimates, prior_weight = learned, None
    lines = [_HEADER]
    if prior_weight is not None:
        lines.append(f"prior_weight = {_number(prior_weight)}\n")
    by_resource: dict[str, list[tuple[str, CapabilityEstimate]]] = {}
    for (resource, action), e in estimates.items():
        by_resource.setdefault(resource, []).append((action, e))
    for resource, entries in by_resource.items():
        lines.append(f"\n[resources.{_key(resource)}.actions]\n")
        for action, e in entries:
            values = ", ".join(f"{k} = {_number(getattr(e, k))}" for k in _ESTIMATE_KEYS)
            lines.append(f"{_key(action)} = {{ {values} }}\n")
    return "".join(lines)


def _key(name: str) -> str:
    return name if _BARE_KEY.match(name) else json.dumps(name)


def _number(value: float) -> str:
    return repr(float(value))  # the shortest text that reads back as the same float


def load_learned(
    resources: Resources, path: Path | str, prior_weight: float | None = None
) -> Learner:
    """A ``Learner`` holding what earlier runs learned, over the priors of ``resources``.

    ``prior_weight`` is the file's (``DEFAULT_PRIOR_WEIGHT`` if it has none, or no file
    exists) unless given.
    """
    path = Path(path)
    if not path.exists():
        return Learner(resources, DEFAULT_PRIOR_WEIGHT if prior_weight is None else prior_weight)
    estimates, weight = parse_learned(Source.read(path, LearnedCapabilitiesError), resources)
    if prior_weight is None:
        prior_weight = DEFAULT_PRIOR_WEIGHT if weight is None else weight
    return Learner(resources, prior_weight, estimates)


def parse_learned(
    source: Source, resources: Resources
) -> tuple[dict[Key, CapabilityEstimate], float | None]:
    """The estimates of a learned-capabilities file, and its ``prior_weight`` if written."""
    reader = _Reader(source)
    data = reader.data
    reader.known_keys(data, (), _TOP_KEYS)
    weight = data.get("prior_weight")
    if weight is not None and not (_is_number(weight) and weight > 0):
        raise reader.error(
            ("prior_weight",), f"expected a positive number for prior_weight, found {weight!r}"
        )
    table = data.get("resources", {})
    if not isinstance(table, dict):
        raise reader.error(
            ("resources",), f"expected [resources.NAME.actions] tables, found {toml_kind(table)}"
        )
    estimates: dict[Key, CapabilityEstimate] = {}
    for name, value in table.items():
        path = ("resources", name)
        if resources.get(name) is None:  # placed at its name, perhaps in [resources.NAME.actions]
            raise reader.error_at(
                reader.places.name(path),
                f"expected a resource of {resources.source} ({', '.join(resources.names)}),"
                f" found {name!r} (delete this file to start learning afresh)",
            )
        if not isinstance(value, dict):
            raise reader.error(
                path, f"expected a [resources.{name}.actions] table, found {toml_kind(value)}"
            )
        reader.known_keys(value, path, ("actions",))
        actions = value.get("actions", {})
        if not isinstance(actions, dict):
            raise reader.error(
                path + ("actions",),
                f"expected a [resources.{name}.actions] table, found {toml_kind(actions)}",
            )
        for action, entry in actions.items():
            estimates[(name, action)] = reader.estimate(entry, path + ("actions", action))
    return estimates, None if weight is None else float(weight)


def _is_number(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float) and math.isfinite(value)


class _Reader(TomlFile[LearnedCapabilitiesError]):
    """One learned-capabilities file, read, and the places of its errors."""

    def __init__(self, source: Source) -> None:
        super().__init__(source, LearnedCapabilitiesError)

    def estimate(self, value: object, path: KeyPath) -> CapabilityEstimate:
        keys = ", ".join(f"{k} = ..." for k in _ESTIMATE_KEYS)
        if not isinstance(value, dict):
            raise self.error(path, f"expected {{ {keys} }}, found {toml_kind(value)}")
        self.known_keys(value, path, _ESTIMATE_KEYS)
        for key in _ESTIMATE_KEYS:
            if key not in value:
                raise self.error(path, f"expected {key} in the learned estimate, found none")
            if not _is_number(value[key]):
                raise self.error(
                    path + (key,), f"expected a number for {key}, found {value[key]!r}"
                )
        n, mean, spread, attempts, successes = (float(value[k]) for k in _ESTIMATE_KEYS)
        for key, ok, what in (
            ("n", n > 0, "a positive count"),
            ("mean_s", mean > 0, "a positive number of seconds"),
            ("spread_s", spread >= 0, "a non-negative number of seconds"),
            ("attempts", attempts > 0, "a positive count"),
            ("successes", 0 < successes <= attempts, f"a count in (0, attempts = {attempts}]"),
        ):
            if not ok:
                raise self.error(path + (key,), f"expected {what} for {key}, found {value[key]!r}")
        return CapabilityEstimate(n, mean, spread, attempts, successes)
