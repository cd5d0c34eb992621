"""The sensor model of 3.2.1 as values: the suite S, the condition types C, their sets V.

"For an expected condition c_i, if r_j = v_ij, j = 1..n for some set V_i, no problem exists,
and execution can proceed normally. Otherwise, a discrepancy has been detected" (3.2.1).
``SensorModel`` answers that question for a ground condition of the EMT and a frame of
readings R (``holds``), gives the sets V instantiated for the condition, for the Monitor's
``Discrepancy`` messages (``expected_sets``), and says which conditions it cannot check at
all (``coverage``). A ground condition belongs to the first condition type, in the order
written, whose pattern matches it (``Unifier.match_ground``); with none, or one with no sets,
it is unmonitorable.

The first check of a condition instantiates its sets (parameters replaced by poses and
widths, ``geometry.py``) and compiles each expectation into a predicate
(``expectations.py``); the result is kept per condition, so checking a frame afterwards is a
dictionary look-up and a few comparisons per sensor. ``sensors.py`` reads the model from a
job's sensors file.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field

from symbiont.bus.messages import ExpectedReading, Reading
from symbiont.errors import SensorModelError
from symbiont.language.terms import Condition, ObjectTypes
from symbiont.monitoring.expectations import (
    Check,
    DontCare,
    Expectation,
    ReadingValue,
    SensorKind,
    compile_check,
    grounded,
)
from symbiont.monitoring.geometry import Geometry
from symbiont.planning.unify import Unifier


@dataclass(frozen=True, slots=True)
class SimulationRule:
    """How a simulated sensor reads the true world: ``value`` while some true condition
    matches ``when`` (its variables bound from that condition), else ``otherwise``."""

    when: Condition
    value: ReadingValue
    otherwise: ReadingValue | None = None


@dataclass(frozen=True, slots=True)
class Sensor:
    """A sensor s_j of the suite S."""

    name: str
    kind: SensorKind
    tolerance: float
    """How far a reading may be from an expected value and still equal it (0 for binary)."""
    noise: float = 0.0
    """Standard deviation of the simulated sensor's Gaussian noise."""
    simulate: SimulationRule | None = None


@dataclass(frozen=True, slots=True)
class ValidReadings:
    """One set V_i^k: the expectation for each sensor that matters (the rest are ``-``)."""

    expectations: tuple[tuple[str, Expectation], ...]

    def get(self, sensor: str) -> Expectation:
        return next((e for s, e in self.expectations if s == sensor), DontCare())


@dataclass(frozen=True, slots=True)
class ConditionType:
    """A generic condition type c_i: its pattern and its alternative sets V_i^1, V_i^2, ..."""

    pattern: Condition
    sets: tuple[ValidReadings, ...]

    @property
    def monitorable(self) -> bool:
        return bool(self.sets)


@dataclass(frozen=True, slots=True)
class MonitoredCondition:
    """A ground condition with its sets instantiated and compiled: what the Monitor checks."""

    condition: Condition
    type: ConditionType
    expected: tuple[tuple[ExpectedReading, ...], ...]
    """V_i^1, V_i^2, ... instantiated, one ``ExpectedReading`` per sensor of S, in S order."""
    checks: tuple[tuple[tuple[str, Check], ...], ...] = field(repr=False, compare=False)
    """Per set, the (sensor, predicate) pairs of its expectations that are not ``-``."""

    def holds(self, readings: Mapping[str, Reading]) -> bool:
        """3.2.1: some set V matches every sensor's reading."""
        for checks in self.checks:
            try:
                for sensor, check in checks:
                    if not check(readings[sensor]):
                        break
                else:
                    return True
            except (KeyError, TypeError, ValueError):  # a missing or malformed reading
                continue
        return False

    def judge(self, readings: Mapping[str, Reading], unknown: frozenset[str]) -> bool | None:
        """``holds`` when the sensors in ``unknown`` cannot be believed: ``True`` if some set
        matches on the others alone, ``False`` if every set fails on them, else ``None``."""
        if not unknown:
            return self.holds(readings)
        undecided = False
        for checks in self.checks:
            verdict: bool | None = True
            try:
                for sensor, check in checks:
                    if sensor in unknown:
                        verdict = None
                    elif not check(readings[sensor]):
                        verdict = False
                        break
            except (KeyError, TypeError, ValueError):
                verdict = False
            if verdict:
                return True
            undecided = undecided or verdict is None
        return None if undecided else False


_NOT_COMPILED = object()


@dataclass(frozen=True, slots=True)
class SensorModel:
    """S, C with the sets V, and the geometry that parameters refer to (3.2.1)."""

    sensors: tuple[Sensor, ...]
    condition_types: tuple[ConditionType, ...]
    geometry: Geometry = field(default_factory=Geometry)
    source: str = "sensors"
    """The file the model was read from, for messages."""
    _by_name: dict[tuple[str, int], tuple[ConditionType, ...]] = field(
        init=False, repr=False, compare=False, hash=False
    )
    _sensor: dict[str, Sensor] = field(init=False, repr=False, compare=False, hash=False)
    _compiled: dict[Condition, MonitoredCondition | None] = field(
        init=False, repr=False, compare=False, hash=False
    )
    _unifier: Unifier = field(init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        def fail(message: str) -> SensorModelError:
            return SensorModelError(self.source, 1, 1, message)

        sensors = {s.name: s for s in self.sensors}
        if len(sensors) != len(self.sensors):
            raise fail("expected each sensor once, found a name twice")
        for t in self.condition_types:
            for v in t.sets:
                for name, _ in v.expectations:
                    if name not in sensors:
                        raise fail(f"the sets of {t.pattern} name an unknown sensor {name!r}")
        by_name: dict[tuple[str, int], list[ConditionType]] = {}
        for t in self.condition_types:
            by_name.setdefault((t.pattern.name, len(t.pattern.args)), []).append(t)
        object.__setattr__(self, "_by_name", {k: tuple(v) for k, v in by_name.items()})
        object.__setattr__(self, "_sensor", sensors)
        object.__setattr__(self, "_compiled", {})
        object.__setattr__(self, "_unifier", Unifier(ObjectTypes()))

    def __iter__(self) -> Iterator[Sensor]:
        return iter(self.sensors)

    def sensor(self, name: str) -> Sensor | None:
        return self._sensor.get(name)

    def condition_type(self, condition: Condition) -> tuple[ConditionType, dict[str, str]] | None:
        """The first condition type whose pattern matches ``condition``, with the constants
        its variables take (by variable name), or ``None``."""
        for t in self._by_name.get((condition.name, len(condition.args)), ()):
            found = self._unifier.match_ground(t.pattern, condition, {})
            if found is not None:
                bindings = {v.name: p for v, p in found.items() if type(p) is str}
                return t, bindings
        return None

    def monitor(self, condition: Condition) -> MonitoredCondition | None:
        """``condition`` ready to check, or ``None`` if it is unmonitorable. Cached."""
        cached = self._compiled.get(condition, _NOT_COMPILED)
        if cached is not _NOT_COMPILED:
            return cached  # type: ignore[return-value]
        m = self._instantiate(condition)
        self._compiled[condition] = m
        return m

    def _instantiate(self, condition: Condition) -> MonitoredCondition | None:
        found = self.condition_type(condition)
        if found is None or not found[0].sets:
            return None
        t, bindings = found
        expected: list[tuple[ExpectedReading, ...]] = []
        checks: list[tuple[tuple[str, Check], ...]] = []
        for v in t.sets:
            row: list[ExpectedReading] = []
            compiled: list[tuple[str, Check]] = []
            for s in self.sensors:
                e = grounded(v.get(s.name), bindings, self.geometry)
                if e is None:  # a parameter the condition leaves open (a '-' in it)
                    return None
                row.append(ExpectedReading(s.name, str(e)))
                check = compile_check(e, s.tolerance)
                if check is not None:
                    compiled.append((s.name, check))
            expected.append(tuple(row))
            checks.append(tuple(compiled))
        return MonitoredCondition(condition, t, tuple(expected), tuple(checks))

    def expected_sets(self, condition: Condition) -> tuple[tuple[ExpectedReading, ...], ...] | None:
        """The sets V_i^1, V_i^2, ... instantiated for ``condition``, one ``ExpectedReading``
        per sensor in S order (``-`` where it does not matter); ``None`` if unmonitorable."""
        m = self.monitor(condition)
        return None if m is None else m.expected

    def monitorable(self, condition: Condition) -> bool:
        return self.monitor(condition) is not None

    def monitorable_of(self, conditions: Iterable[Condition]) -> list[Condition]:
        """The monitorable ones among ``conditions``, in their order (``monitorable`` on
        each, without a call per condition: a world model of a large job is long)."""
        compiled, missing = self._compiled, _NOT_COMPILED
        return [
            c
            for c in conditions
            if (m := compiled.get(c, missing)) is not None
            and (m is not missing or self.monitor(c) is not None)
        ]

    def holds(self, condition: Condition, readings: Mapping[str, Reading]) -> bool:
        """3.2.1: some set V of ``condition`` matches every sensor's reading.

        An unmonitorable condition has no set, so it never holds: filter with
        ``monitorable`` or ``coverage`` first (the Monitor checks only what it can see).
        """
        m = self._compiled.get(condition)
        if m is None:
            m = self.monitor(condition)
            if m is None:
                return False
        return m.holds(readings)

    def judge(
        self, condition: Condition, readings: Mapping[str, Reading], unknown: frozenset[str]
    ) -> bool | None:
        """``holds`` with the sensors in ``unknown`` set aside: ``None`` when the rest cannot
        tell (``MonitoredCondition.judge``); ``None`` for an unmonitorable condition."""
        m = self.monitor(condition)
        return None if m is None else m.judge(readings, unknown)

    def violated(
        self, conditions: Iterable[Condition], readings: Mapping[str, Reading]
    ) -> tuple[Condition, ...]:
        """The monitorable ``conditions`` that do not hold on ``readings``."""
        out = []
        for c in conditions:
            m = self.monitor(c)
            if m is not None and not m.holds(readings):
                out.append(c)
        return tuple(out)

    def coverage(
        self, conditions: Iterable[Condition]
    ) -> tuple[tuple[Condition, ...], tuple[Condition, ...]]:
        """``(monitorable, unmonitorable)``, each in the order given."""
        yes: list[Condition] = []
        no: list[Condition] = []
        for c in conditions:
            (yes if self.monitorable(c) else no).append(c)
        return tuple(yes), tuple(no)

    def ground_conditions(self) -> tuple[Condition, ...]:
        """The monitorable condition types that name nothing (``Handempty``): what readings
        alone can assert. ``Grasped(*object)`` cannot be read back -- the report's sensors
        tell that something is grasped, not what -- so correcting a world model adds only
        these, and removes whatever no longer holds."""
        return tuple(
            t.pattern
            for t in self.condition_types
            if t.sets and all(type(a) is str for a in t.pattern.args)
        )
