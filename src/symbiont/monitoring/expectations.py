"""The valid expected readings v_ij of 3.2.1: what they may say, and how they are checked.

Each element of a set V_i^k says what one sensor's reading r_j must be for condition c_i to
hold. As written in a sensors file it is one of:

=================  ===================================================  ==================
written            the reading r must be                                 sensors
=================  ===================================================  ==================
``-``              anything: "not applicable, or does not matter"       all
``1``, ``2.5``     that value: |r - v| <= tolerance                     binary (0, 1),
                                                                        scalar
``>v`` ``>=v``     r > v + tol, r >= v - tol,                           binary, scalar
``<v`` ``<=v``     r < v - tol, r <= v + tol,
``!=v``            |r - v| > tol
``a..b``           a - tol <= r <= b + tol                              binary, scalar
``width(*obj)``    the width of the object the condition names,         scalar
``width(Name)``    or of a named object, within the tolerance
``*loc``,          the pose of the location the condition names         pose
``pose(*loc)``     (or a named one), each of the six components
``pose(Name)``     within the tolerance, angles compared modulo 360
``(x,y,z,r,p,w)``  that pose, likewise                                  pose
=================  ===================================================  ==================

The tolerance makes a reading within ``tol`` of ``v`` count as equal to ``v`` everywhere,
so ``>0`` on a gripper width is not met by a closed gripper whose reading is 0.004. A binary
sensor's tolerance is 0: its readings are 0 and 1 (``True`` and ``False`` count as 1 and 0).

A parameter names a variable of the condition type's pattern (``*loc`` of
``At(Hand,*loc)``); it is replaced when the Monitor instantiates the sets for a ground
condition (``grounded``), which leaves only ground expectations. Those are compiled once into
plain predicates on one reading (``compile_check``), so checking a frame is a few
comparisons per sensor: the Monitor's hot path.

A reading of the wrong shape (a string for a scalar, three numbers for a pose), NaN, or a
missing sensor never matches.
"""

from __future__ import annotations

import enum
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from symbiont.bus.messages import Reading
from symbiont.monitoring.geometry import Geometry, Pose, as_pose


class SensorKind(enum.Enum):
    """What a sensor of the suite S returns (3.2.1's tactile, gripper_width, position)."""

    BINARY = "binary"
    """0 or 1: "no object sensed" or "object sensed" (a tactile sensor)."""
    SCALAR = "scalar"
    """One number, compared within the sensor's tolerance (a gripper width, 0 = closed)."""
    POSE = "pose"
    """(x, y, z, roll, pitch, yaw), each component within the tolerance (end-effector)."""


DEFAULT_TOLERANCE = {SensorKind.BINARY: 0.0, SensorKind.SCALAR: 0.01, SensorKind.POSE: 0.5}

FUNCTION_OF_KIND = {SensorKind.SCALAR: "width", SensorKind.POSE: "pose"}
"""The one parameter function each kind of sensor takes."""


def format_number(x: float) -> str:
    """``2.5``, ``10`` (not ``10.0``), ``-0.25``: the shortest text that reads back as ``x``."""
    if x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


@dataclass(frozen=True, slots=True)
class DontCare:
    """``-``: the reading does not matter for this condition."""

    def __str__(self) -> str:
        return "-"


@dataclass(frozen=True, slots=True)
class Equal:
    """A value: the reading equals ``value`` within the tolerance."""

    value: float

    def __str__(self) -> str:
        return format_number(self.value)


COMPARISONS = (">=", "<=", "!=", ">", "<")


@dataclass(frozen=True, slots=True)
class Compare:
    """A comparison ``>v``, ``>=v``, ``<v``, ``<=v`` or ``!=v``."""

    op: str
    value: float

    def __str__(self) -> str:
        return f"{self.op}{format_number(self.value)}"


@dataclass(frozen=True, slots=True)
class InRange:
    """A range ``low..high``, both ends included."""

    low: float
    high: float

    def __str__(self) -> str:
        return f"{format_number(self.low)}..{format_number(self.high)}"


@dataclass(frozen=True, slots=True)
class PoseEqual:
    """A pose: each component within the tolerance (angles modulo 360)."""

    pose: Pose

    def __str__(self) -> str:
        return "(" + ",".join(format_number(c) for c in self.pose) + ")"


@dataclass(frozen=True, slots=True)
class Parameter:
    """``width(...)`` or ``pose(...)`` of a condition's variable (or of a named object)."""

    function: str
    """``width`` or ``pose``."""
    name: str
    """The variable's name, case-folded as the parser folds it, or a constant."""
    variable: bool
    written: str = field(default="", compare=False)

    def __str__(self) -> str:
        if self.written:
            return self.written
        return f"{self.function}({'*' if self.variable else ''}{self.name})"


GroundExpectation = DontCare | Equal | Compare | InRange | PoseEqual
Expectation = GroundExpectation | Parameter
Check = Callable[[Any], bool]
"""A compiled expectation: does this one reading meet it? A reading of the wrong type makes
it raise ``TypeError`` or ``ValueError``, which the caller counts as "no"."""

_NUM = r"[-+]?(?:\d+(?:\.\d+)?|\.\d+)(?:[eE][-+]?\d+)?"
_NUMBER = re.compile(rf"({_NUM})\Z")
_COMPARISON = re.compile(rf"(>=|<=|!=|>|<|==|=)\s*({_NUM})\Z")
_RANGE = re.compile(rf"({_NUM})\s*\.\.\s*({_NUM})\Z")
_FUNCTION = re.compile(r"([A-Za-z_]+)\(\s*(\*?)([^\s(),*#]+)\s*\)\Z")
_VARIABLE = re.compile(r"\*([^\s(),*#]+)\Z")
_POSE = re.compile(r"\((.*)\)\Z")


def _finite(text: str) -> float:
    x = float(text)
    if not math.isfinite(x):
        raise ValueError(f"expected a finite number, found {text!r}")
    return x


def _what(kind: SensorKind) -> str:
    if kind is SensorKind.BINARY:
        return "0, 1, a comparison (>0, !=1), a range (0..1) or '-'"
    if kind is SensorKind.SCALAR:
        return (
            "a value (2.5), a comparison (>0, <=5, >=1, <3, !=0), a range (1..4),"
            " width(*object) or '-'"
        )
    return "a parameter (*loc, pose(*loc), pose(Name)), a pose (x,y,z,roll,pitch,yaw) or '-'"


def parse_expectation(written: object, kind: SensorKind, sensor: str) -> Expectation:
    """An expectation as written in a sensors file (a string, or a number for a value).

    Raises ``ValueError`` with an ``expected ..., found ...`` message.
    """
    expected = f"expected {_what(kind)} for the {kind.value} sensor {sensor}"
    if isinstance(written, bool) or not isinstance(written, str | int | float):
        raise ValueError(f"{expected}, found {written!r}")
    if not isinstance(written, str):
        if not math.isfinite(written):
            raise ValueError(f"{expected}, found {written!r}")
        e: Expectation = Equal(float(written))
    else:
        e = _parse_text(written.strip(), expected, written)
    _check_kind(e, kind, expected, written)
    return e


def _parse_text(text: str, expected: str, written: str) -> Expectation:
    if text == "-":
        return DontCare()
    if m := _NUMBER.match(text):
        return Equal(_finite(m.group(1)))
    if m := _COMPARISON.match(text):
        op, value = m.group(1), _finite(m.group(2))
        return Equal(value) if op in ("=", "==") else Compare(op, value)
    if m := _RANGE.match(text):
        low, high = _finite(m.group(1)), _finite(m.group(2))
        if low > high:
            raise ValueError(f"expected a range low..high with low <= high, found {written!r}")
        return InRange(low, high)
    if m := _FUNCTION.match(text):
        function = m.group(1)
        if function not in ("width", "pose"):
            raise ValueError(f"{expected}, found the function {function!r} in {written!r}")
        variable = bool(m.group(2))
        name = m.group(3).casefold() if variable else m.group(3)
        return Parameter(function, name, variable, text)
    if m := _VARIABLE.match(text):
        return Parameter("pose", m.group(1).casefold(), True, text)
    if m := _POSE.match(text):
        parts = [p.strip() for p in m.group(1).split(",")]
        if len(parts) == 6 and all(_NUMBER.match(p) for p in parts):
            pose = as_pose([float(p) for p in parts])
            if pose is not None:
                return PoseEqual(pose)
        raise ValueError(
            f"expected a pose of six numbers (x,y,z,roll,pitch,yaw), found {written!r}"
        )
    raise ValueError(f"{expected}, found {written!r}")


def _check_kind(e: Expectation, kind: SensorKind, expected: str, written: object) -> None:
    ok: bool
    if isinstance(e, DontCare):
        ok = True
    elif kind is SensorKind.POSE:
        ok = isinstance(e, PoseEqual) or (isinstance(e, Parameter) and e.function == "pose")
    elif kind is SensorKind.SCALAR:
        ok = isinstance(e, Equal | Compare | InRange) or (
            isinstance(e, Parameter) and e.function == "width"
        )
    else:
        ok = isinstance(e, Compare | InRange) or (isinstance(e, Equal) and e.value in (0, 1))
    if not ok:
        raise ValueError(f"{expected}, found {written!r}")


def grounded(
    e: Expectation, bindings: Mapping[str, str], geometry: Geometry
) -> GroundExpectation | None:
    """``e`` with its parameter replaced by the value it stands for; ``None`` if it names a
    variable that ``bindings`` (variable name -> constant) does not bind."""
    if not isinstance(e, Parameter):
        return e
    if e.variable:
        name = bindings.get(e.name)
        if name is None:
            return None
    else:
        name = e.name
    if e.function == "pose":
        return PoseEqual(geometry.pose(name))
    return Equal(geometry.width(name))


def compile_check(e: GroundExpectation, tolerance: float) -> Check | None:
    """A predicate on one reading for ``e`` (``None`` for ``-``, which needs no check)."""
    tol = tolerance
    if isinstance(e, DontCare):
        return None
    if isinstance(e, Equal):
        v = e.value
        if tol == 0:
            return lambda r: r == v
        return lambda r: abs(r - v) <= tol
    if isinstance(e, Compare):
        v = e.value
        if e.op == ">":
            t = v + tol
            return lambda r: r > t
        if e.op == ">=":
            t = v - tol
            return lambda r: r >= t
        if e.op == "<":
            t = v - tol
            return lambda r: r < t
        if e.op == "<=":
            t = v + tol
            return lambda r: r <= t
        return lambda r: abs(r - v) > tol
    if isinstance(e, InRange):
        low, high = e.low - tol, e.high + tol
        return lambda r: low <= r <= high
    return _pose_check(e.pose, tol)


def _pose_check(pose: Pose, tol: float) -> Check:
    ex, ey, ez, ea, eb, ec = pose

    def check(r: Any) -> bool:
        x, y, z, a, b, c = r  # not six values: ValueError or TypeError
        return (
            abs(x - ex) <= tol
            and abs(y - ey) <= tol
            and abs(z - ez) <= tol
            and abs((a - ea + 180.0) % 360.0 - 180.0) <= tol
            and abs((b - eb + 180.0) % 360.0 - 180.0) <= tol
            and abs((c - ec + 180.0) % 360.0 - 180.0) <= tol
        )

    return check


# -- the values of simulation rules -------------------------------------------------------

ReadingValue = Equal | PoseEqual | Parameter
"""What a simulated sensor reads when its rule applies: a constant or a parameter."""


def parse_reading_value(written: object, kind: SensorKind, sensor: str) -> ReadingValue:
    """A simulation rule's ``value`` or ``otherwise``: a reading, or width/pose of a name."""
    if kind is SensorKind.POSE and isinstance(written, list):
        pose = as_pose(written)
        if pose is None:
            raise ValueError(
                f"expected a pose of six numbers [x, y, z, roll, pitch, yaw] for {sensor},"
                f" found {written!r}"
            )
        return PoseEqual(pose)
    if kind is SensorKind.BINARY:
        if isinstance(written, bool) or written not in (0, 1):
            raise ValueError(f"expected 0 or 1 for the binary sensor {sensor}, found {written!r}")
        return Equal(1.0 if written == 1 else 0.0)
    try:
        e = parse_expectation(written, kind, sensor)
    except ValueError:
        e = DontCare()
    if isinstance(e, Equal | PoseEqual | Parameter):
        return e
    what = (
        "a number or width(*object)"
        if kind is SensorKind.SCALAR
        else "pose(*loc), *loc, pose(Name) or [x, y, z, roll, pitch, yaw]"
    )
    raise ValueError(f"expected {what} for the {kind.value} sensor {sensor}, found {written!r}")


def evaluate(
    value: ReadingValue, kind: SensorKind, bindings: Mapping[str, str], geometry: Geometry
) -> Reading | None:
    """The reading ``value`` stands for; ``None`` if it names an unbound variable."""
    e = grounded(value, bindings, geometry)
    if isinstance(e, PoseEqual):
        return e.pose
    if isinstance(e, Equal):
        return int(e.value) if kind is SensorKind.BINARY else e.value
    return None
