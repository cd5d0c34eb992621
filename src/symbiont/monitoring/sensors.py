"""The sensors file: the sensor model of 3.2.1 as data, read into a ``SensorModel``.

"For an expected condition c_i, if r_j = v_ij, j = 1..n for some set V_i, no problem exists"
(3.2.1). A job names its sensors file in ``job.toml`` (``sensors = "sensors.toml"``); the
file is TOML. The report's own example::

    [sensors.tactile]                  # S, in the order written: s_1, s_2, ...
    kind = "binary"                    # binary | scalar | pose
    simulate = { when = "Grasped(-)", value = 1, otherwise = 0 }

    [sensors.gripper_width]
    kind = "scalar"
    tolerance = 0.01                   # default 0.01 for scalar, 0.5 for pose
    noise = 0.0                        # sigma of the simulated sensor's Gaussian noise
    simulate = { when = "Grasped(*object)", value = "width(*object)", otherwise = 8.0 }

    [sensors.position]
    kind = "pose"
    simulate = { when = "At(Hand,*loc)", value = "pose(*loc)" }

    [conditions]                       # C: a pattern in the report's language = its sets V
    "Grasped(*object)" = [{ tactile = "1", gripper_width = ">0" }]   # V_1^1 = {1, >0, -}
    Handempty = [{ tactile = "0" }, { gripper_width = "0" }]          # V_2^1, V_2^2
    "At(Hand,*loc)" = [{ position = "*loc" }]                         # V_3^1 = (-, -, *loc)
    "Found(*object)" = []              # no set: no sensor of S can see it (unmonitorable)

    [locations]                        # name = [x, y, z, roll, pitch, yaw], or another name
    Lever_home = [-20.0, -30.0, 1.0, 180.0, 0.0, 90.0]
    Lever = "Lever_home"

    [derived_poses]                    # names the table does not list (see geometry.py)
    offsets = { Hover_pos = [0, 0, 10, 0, 0, 0] }
    default_offset = [0, 0, 10, 0, 0, 0]

    [objects]
    default_width = 2.0
    widths = { Lever = 2.5 }

A set is an inline table (sensor = expectation; a sensor it does not name is ``-``) or, as
the report writes them, an array with one expectation per sensor in the order of S
(``["1", ">0", "-"]``). Expectations are described in ``expectations.py``. A ground
condition belongs to the first condition type, in file order, whose pattern matches it
(``Unifier.match_ground``); with none, or one with no sets, it is unmonitorable and
``expected_sets`` returns ``None``. ``simulate`` rules are described in ``simulated.py``.

Every malformed entry is a ``SensorModelError`` placed at it: ``sensors.toml:12:40: ...``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path

from symbiont.errors import ConditionSyntaxError, SensorModelError
from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal
from symbiont.language.terms import Condition, ObjectTypes, VarRef
from symbiont.monitoring.expectations import (
    DEFAULT_TOLERANCE,
    DontCare,
    Expectation,
    Parameter,
    ReadingValue,
    SensorKind,
    parse_expectation,
    parse_reading_value,
)
from symbiont.monitoring.geometry import DEFAULT_OFFSET, DEFAULT_WIDTH, Geometry, Pose, as_pose
from symbiont.monitoring.sensor_model import (
    ConditionType,
    MonitoredCondition,
    Sensor,
    SensorModel,
    SimulationRule,
    ValidReadings,
)
from symbiont.planning.unify import Unifier
from symbiont.tomlfile import Path as KeyPath
from symbiont.tomlfile import TomlFile, toml_kind

__all__ = [  # the model's values, for ``from symbiont.monitoring.sensors import ...``
    "ConditionType",
    "MonitoredCondition",
    "Sensor",
    "SensorKind",
    "SensorModel",
    "SimulationRule",
    "ValidReadings",
    "parse_sensor_model",
    "read_sensor_model",
]


_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
_TOP_KEYS = ("sensors", "conditions", "locations", "derived_poses", "objects")
_SENSOR_KEYS = ("kind", "tolerance", "noise", "simulate")
_SIMULATE_KEYS = ("when", "value", "otherwise")
_DERIVED_KEYS = ("offsets", "default_offset")
_OBJECT_KEYS = ("default_width", "widths")
_KINDS = {k.value: k for k in SensorKind}


def read_sensor_model(path: Path | str) -> SensorModel:
    """Read a sensors file; a malformed one raises ``SensorModelError`` with its place."""
    return parse_sensor_model(Source.read(path, SensorModelError))


def parse_sensor_model(source: Source) -> SensorModel:
    return _Reader(source).model()


class _Reader(TomlFile[SensorModelError]):
    def __init__(self, source: Source) -> None:
        super().__init__(source, SensorModelError)

    def table(self, value: object, path: KeyPath, what: str) -> dict[str, object]:
        if not isinstance(value, dict):
            raise self.error(path, f"expected {what}, found {toml_kind(value)}")
        return value

    def number(self, value: object, path: KeyPath, what: str, positive: bool = False) -> float:
        ok = (
            not isinstance(value, bool)
            and isinstance(value, int | float)
            and math.isfinite(value)
            and (value > 0 if positive else value >= 0)
        )
        if not ok:
            sign = "a positive" if positive else "a non-negative"
            raise self.error(path, f"expected {sign} number for {what}, found {value!r}")
        return float(value)  # type: ignore[arg-type]

    def pose(self, value: object, path: KeyPath, what: str) -> Pose:
        pose = as_pose(value)
        if pose is None:
            raise self.error(
                path,
                f"expected a pose [x, y, z, roll, pitch, yaw] (six numbers) for {what},"
                f" found {value!r}",
            )
        return pose

    def condition(self, text: str, offset: int, what: str) -> Condition:
        """A condition pattern written at ``offset``, parsed with the report's grammar."""
        line, col = self.source.place(offset)
        placed = Source(self.source.name, "\n" * (line - 1) + " " * (col - 1) + text)
        try:
            return parse_goal(placed)
        except ConditionSyntaxError as e:
            message = e.message.replace("a goal condition", what)
            message = message.replace(
                "the end of the goal (a goal is one condition)",
                f"the end of {what} (one condition)",
            ).replace("found end of file", "found the end of the pattern")
            raise SensorModelError(e.file, e.line, e.col, message) from None

    # -- the parts of the file --------------------------------------------------------------

    def model(self) -> SensorModel:
        self.known_keys(self.data, (), _TOP_KEYS)
        if "sensors" not in self.data:
            raise SensorModelError(
                self.source.name, 1, 1, "expected [sensors.NAME] tables, found none"
            )
        table = self.table(self.data["sensors"], ("sensors",), "[sensors.NAME] tables")
        if not table:
            raise self.error(("sensors",), "expected at least one sensor, found none")
        geometry = self.geometry()
        sensors = tuple(self.sensor(name, value) for name, value in table.items())
        types = self.condition_types(sensors)
        return SensorModel(sensors, types, geometry, self.source.name)

    def sensor(self, name: str, value: object) -> Sensor:
        path: KeyPath = ("sensors", name)
        if not _NAME.match(name):
            raise self.error(
                path, f"expected a sensor name of letters, digits and '_', found {name!r}", False
            )
        t = self.table(value, path, f"a [sensors.{name}] table")
        self.known_keys(t, path, _SENSOR_KEYS)
        if "kind" not in t:
            raise self.error(path, f"expected kind = {' | '.join(_KINDS)} for {name}, found none")
        kind = _KINDS.get(t["kind"]) if isinstance(t["kind"], str) else None
        if kind is None:
            raise self.error(
                (*path, "kind"), f"expected a kind {' | '.join(_KINDS)}, found {t['kind']!r}"
            )
        if "tolerance" in t and kind is SensorKind.BINARY:
            raise self.error(
                (*path, "tolerance"), "expected no tolerance for a binary sensor (it reads 0 or 1)"
            )
        tolerance = DEFAULT_TOLERANCE[kind]
        if "tolerance" in t:
            tolerance = self.number(t["tolerance"], (*path, "tolerance"), "tolerance")
        noise = self.number(t.get("noise", 0.0), (*path, "noise"), "noise")
        simulate = None
        if "simulate" in t:
            simulate = self.simulation(t["simulate"], (*path, "simulate"), name, kind)
        return Sensor(name, kind, tolerance, noise, simulate)

    def simulation(
        self, value: object, path: KeyPath, sensor: str, kind: SensorKind
    ) -> SimulationRule:
        t = self.table(value, path, "simulate = { when = ..., value = ..., otherwise = ... }")
        self.known_keys(t, path, _SIMULATE_KEYS)
        for key in ("when", "value"):
            if key not in t:
                raise self.error(
                    path, f"expected {key} in the simulation rule of {sensor}, found none"
                )
        when_text = t["when"]
        if not isinstance(when_text, str):
            raise self.error(
                (*path, "when"), f"expected a condition pattern, found {toml_kind(when_text)}"
            )
        when = self.condition(
            when_text, self.places.value((*path, "when")) + 1, "a condition pattern"
        )
        names = {v.name for v in when.variables()}
        value_ = self.reading_value(t["value"], (*path, "value"), sensor, kind, names, str(when))
        otherwise = None
        if "otherwise" in t:
            otherwise = self.reading_value(
                t["otherwise"], (*path, "otherwise"), sensor, kind, set(), ""
            )
        return SimulationRule(when, value_, otherwise)

    def reading_value(
        self,
        value: object,
        path: KeyPath,
        sensor: str,
        kind: SensorKind,
        variables: set[str],
        pattern: str,
    ) -> ReadingValue:
        try:
            v = parse_reading_value(value, kind, sensor)
        except ValueError as e:
            raise self.error(path, str(e)) from None
        if isinstance(v, Parameter) and v.variable and v.name not in variables:
            if not pattern:
                raise self.error(
                    path,
                    f"expected a constant for otherwise (it is read when nothing matches the"
                    f" rule's condition), found *{v.name}",
                )
            raise self.error(path, f"expected a variable of {pattern}, found *{v.name}")
        return v

    def condition_types(self, sensors: tuple[Sensor, ...]) -> tuple[ConditionType, ...]:
        table = self.table(self.data.get("conditions", {}), ("conditions",), "a [conditions] table")
        by_name = {s.name: s for s in sensors}
        out: list[ConditionType] = []
        unifier = Unifier(ObjectTypes())
        for text, sets in table.items():
            path: KeyPath = ("conditions", text)
            offset = self.places.key(path) + (1 if self.places.key_is_quoted(path) else 0)
            pattern = self.condition(text, offset, "a condition pattern")
            for earlier in out:
                if _subsumes(unifier, earlier.pattern, pattern):
                    raise self.error(
                        path,
                        f"expected condition types that can be told apart, found {pattern},"
                        f" which {earlier.pattern} (written before it) already matches",
                        at_value=False,
                    )
            if not isinstance(sets, list):
                raise self.error(
                    path, f"expected an array of sets V (possibly empty), found {toml_kind(sets)}"
                )
            variables = {v.name for v in pattern.variables()}
            out.append(
                ConditionType(
                    pattern,
                    tuple(
                        self.valid_readings(s, (*path, k), sensors, by_name, variables, pattern)
                        for k, s in enumerate(sets)
                    ),
                )
            )
        return tuple(out)

    def valid_readings(
        self,
        value: object,
        path: KeyPath,
        sensors: tuple[Sensor, ...],
        by_name: Mapping[str, Sensor],
        variables: set[str],
        pattern: Condition,
    ) -> ValidReadings:
        if isinstance(value, list):  # the report's notation: one per sensor, in S order
            if len(value) != len(sensors):
                raise self.error(
                    path,
                    f"expected {len(sensors)} expectations, one per sensor"
                    f" ({', '.join(s.name for s in sensors)}), found {len(value)}",
                )
            items: list[tuple[str, object, KeyPath]] = [
                (s.name, v, (*path, i)) for i, (s, v) in enumerate(zip(sensors, value, strict=True))
            ]
        elif isinstance(value, dict):
            items = [(k, v, (*path, k)) for k, v in value.items()]
        else:
            raise self.error(
                path,
                'expected a set of expectations { sensor = "...", ... } or'
                f' ["...", ...] (one per sensor), found {toml_kind(value)}',
            )
        out: list[tuple[str, Expectation]] = []
        for name, written, at in items:
            sensor = by_name.get(name)
            if sensor is None:
                raise self.error(
                    at,
                    f"expected a sensor of S ({', '.join(by_name)}), found {name!r}",
                    at_value=False,
                )
            try:
                e = parse_expectation(written, sensor.kind, name)
            except ValueError as err:
                raise self.error(at, str(err)) from None
            if isinstance(e, Parameter) and e.variable and e.name not in variables:
                raise self.error(at, f"expected a variable of {pattern}, found *{e.name}")
            if not isinstance(e, DontCare):
                out.append((name, e))
        return ValidReadings(tuple(out))

    def geometry(self) -> Geometry:
        locations_table = self.table(
            self.data.get("locations", {}), ("locations",), "a [locations] table"
        )
        written: dict[str, Pose | str] = {}
        for name, value in locations_table.items():
            path: KeyPath = ("locations", name)
            if isinstance(value, str):
                written[name] = value
            else:
                written[name] = self.pose(value, path, name)
        locations: dict[str, Pose] = {}
        for name in written:
            locations[name] = self.resolve_alias(name, written)
        derived = self.table(
            self.data.get("derived_poses", {}), ("derived_poses",), "a [derived_poses] table"
        )
        self.known_keys(derived, ("derived_poses",), _DERIVED_KEYS)
        offsets_table = self.table(
            derived.get("offsets", {}), ("derived_poses", "offsets"), "a table of offsets"
        )
        offsets = {
            k: self.pose(v, ("derived_poses", "offsets", k), f"the offset {k}")
            for k, v in offsets_table.items()
        }
        default_offset = DEFAULT_OFFSET
        if "default_offset" in derived:
            default_offset = self.pose(
                derived["default_offset"], ("derived_poses", "default_offset"), "default_offset"
            )
        objects = self.table(self.data.get("objects", {}), ("objects",), "an [objects] table")
        self.known_keys(objects, ("objects",), _OBJECT_KEYS)
        default_width = DEFAULT_WIDTH
        if "default_width" in objects:
            default_width = self.number(
                objects["default_width"],
                ("objects", "default_width"),
                "default_width",
                positive=True,
            )
        widths_table = self.table(
            objects.get("widths", {}), ("objects", "widths"), "a table of widths"
        )
        widths = {
            k: self.number(v, ("objects", "widths", k), f"the width of {k}", positive=True)
            for k, v in widths_table.items()
        }
        return Geometry(locations, offsets, default_offset, widths, default_width)

    def resolve_alias(self, name: str, written: Mapping[str, Pose | str]) -> Pose:
        seen = [name]
        value = written[name]
        while isinstance(value, str):
            if value not in written:
                raise self.error(
                    ("locations", seen[-1]),
                    f"expected a pose or the name of a location of [locations], found {value!r}",
                )
            if value in seen:
                cycle = " -> ".join([*seen, value])
                raise self.error(
                    ("locations", name), f"expected a pose, found a cycle of names {cycle}"
                )
            seen.append(value)
            value = written[value]
        return value


def _subsumes(unifier: Unifier, earlier: Condition, later: Condition) -> bool:
    """Does ``earlier`` match every condition ``later`` matches (so ``later`` is never used)?

    ``later``'s variables and ``-`` become constants no pattern can spell; ``earlier``
    matches them exactly when it is at least as general.
    """
    if earlier.name != later.name or len(earlier.args) != len(later.args):
        return False
    args = tuple(
        a if isinstance(a, str) else f"\x00{a}" if isinstance(a, VarRef) else f"\x00-{i}"
        for i, a in enumerate(later.args)
    )
    return unifier.match_ground(earlier, Condition(later.name, args), {}) is not None
