"""Sensor faults: readings that no state of the cell explains (beyond 3.2.1).

The report's Monitor takes its readings at their word: a tactile sensor stuck at 1 says an
object is still held after a Release, the ADD LIST ``Handempty`` fails, and a replan from
"the current world model", corrected from those readings, goes wrong. The sensors of a
suite are redundant, though: ``tactile`` and ``gripper_width`` both look at ``Grasped``.
Each sensor's ``simulate`` rule in the sensors file is a forward model -- what the sensor
reads in a given state -- so the Monitor can ask whether ANY state explains a frame.

``diagnose`` does that per group of sensors whose rules look at the same condition
(``Grasped(-)`` and ``Grasped(*object)``: name and arity). The candidate states of a group
are "no instance holds" and each instance of the condition named in the plan or the world
model (``Grasped(Lever)``, ``Grasped(Peg)``, ...), one at a time -- the rules pick one
instance, so one is what they can tell apart. A candidate predicts each sensor's reading
(its rule's ``value`` bound from the instance, or ``otherwise``; a rule without
``otherwise`` predicts nothing for "no instance": the sensor keeps its last reading, so it
agrees with anything). A prediction agrees with a reading within the sensor's tolerance,
widened to three standard deviations of its own noise.

If some candidate agrees with every sensor of the group, the group is consistent: the
world may have changed (a drop reads ``tactile 0, gripper_width 8``, which "no instance"
explains), and the V sets of 3.2.1 decide as before. If none does, a sensor is wrong. The
fewest sensors that must be set aside for some candidate to agree are the suspects; among
equally small explanations the one the world model expects wins (the plan is believed
unless the evidence says otherwise), then the first in canonical order. A stuck tactile
sensor reading 1 after a Release, with the gripper open at 8 cm: "no instance" disagrees
only with tactile, ``Grasped(Lever)`` only with gripper_width; the model expects no
instance, so tactile is the suspect.

Pure: the readings, the expected state and the candidates in; a ``SensorFault`` out.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from symbiont.bus.messages import Reading
from symbiont.language.terms import Condition, ObjectTypes
from symbiont.monitoring.expectations import Equal, PoseEqual, compile_check, evaluate
from symbiont.monitoring.sensor_model import Sensor, SensorModel
from symbiont.planning.unify import Unifier

NOISE_SIGMAS = 3.0
"""A prediction agrees with a reading within tolerance + this many sigmas of sensor noise."""


@dataclass(frozen=True, slots=True)
class SensorFault:
    """Sensors whose readings no state explains, and the state that explains the rest."""

    sensors: tuple[str, ...]
    """The suspects, in S order."""
    explanation: str
    """The state the other sensors of the group agree on: an instance, or ``no X(...)``."""
    predicted: tuple[tuple[str, Reading | None], ...]
    """What each suspect would read in that state."""

    def __str__(self) -> str:
        what = ", ".join(f"{s} should read {_text(v)}" for s, v in self.predicted)
        return f"the readings fit no state of the cell; they fit {self.explanation} if {what}"


def diagnose(
    model: SensorModel,
    readings: Mapping[str, Reading],
    expected: Iterable[Condition],
    candidates: Iterable[Condition],
    set_aside: frozenset[str] = frozenset(),
) -> SensorFault | None:
    """The sensors of the first inconsistent group (see the module docstring), or ``None``.

    ``expected`` is the state the world model expects now; ``candidates`` the conditions
    whose instances may hold (the plan's and the model's); sensors in ``set_aside`` are
    already known to be faulty and are not judged again."""
    unifier = Unifier(ObjectTypes())
    expected = tuple(expected)
    pool = tuple(dict.fromkeys((*expected, *candidates)))
    for key, group in _groups(model, set_aside).items():
        instances = sorted(
            {c for c in pool if (c.name, len(c.args)) == key and _ground(c)}, key=str
        )
        blamed = _blame(model, group, instances, expected, readings, unifier)
        if blamed is not None:
            state, wrong = blamed
            return SensorFault(
                wrong,
                str(state) if state else f"no {key[0]}(...)",
                tuple((s, _prediction(model, model.sensor(s), state, unifier)) for s in wrong),
            )
    return None


def _blame(
    model: SensorModel,
    group: list[Sensor],
    instances: list[Condition],
    expected: tuple[Condition, ...],
    readings: Mapping[str, Reading],
    unifier: Unifier,
) -> tuple[Condition | None, tuple[str, ...]] | None:
    """``None`` if some state of the group agrees with all its sensors; else the state that
    needs the fewest set aside (the one the model expects first, then in canonical order),
    and those sensors."""
    verdicts = []
    for state in (None, *instances):
        wrong = tuple(s.name for s in group if not _agrees(model, s, state, readings, unifier))
        if not wrong:
            return None
        believed = (state in expected) if state else not any(i in expected for i in instances)
        verdicts.append((len(wrong), not believed, str(state), state, wrong))
    _, _, _, state, wrong = min(verdicts, key=lambda v: v[:3])
    return state, wrong


def _groups(model: SensorModel, set_aside: frozenset[str]) -> dict[tuple[str, int], list[Sensor]]:
    groups: dict[tuple[str, int], list[Sensor]] = {}
    for s in model.sensors:
        if s.simulate is not None and s.name not in set_aside:
            when = s.simulate.when
            groups.setdefault((when.name, len(when.args)), []).append(s)
    return groups


def _ground(c: Condition) -> bool:
    return all(type(a) is str for a in c.args)


def _prediction(
    model: SensorModel, s: Sensor | None, state: Condition | None, unifier: Unifier
) -> Reading | None:
    """What ``s`` reads when ``state`` is the one instance of its condition (``None``: no
    instance); ``None`` if it predicts nothing (it keeps its last reading)."""
    if s is None or s.simulate is None:
        return None
    rule = s.simulate
    if state is not None:
        found = unifier.match_ground(rule.when, state, {})
        if found is not None:
            bindings = {v.name: p for v, p in found.items() if type(p) is str}
            return evaluate(rule.value, s.kind, bindings, model.geometry)
    if rule.otherwise is None:
        return None
    return evaluate(rule.otherwise, s.kind, {}, model.geometry)


def _agrees(
    model: SensorModel,
    s: Sensor,
    state: Condition | None,
    readings: Mapping[str, Reading],
    unifier: Unifier,
) -> bool:
    predicted = _prediction(model, s, state, unifier)
    if predicted is None or s.name not in readings:
        return True
    tolerance = s.tolerance + NOISE_SIGMAS * s.noise
    expectation = (
        PoseEqual(predicted) if isinstance(predicted, tuple) else Equal(float(predicted))  # type: ignore[arg-type]
    )
    check = compile_check(expectation, tolerance)
    try:
        return check is None or bool(check(readings[s.name]))
    except (TypeError, ValueError):
        return False


def _text(value: Reading | None) -> str:
    if value is None:
        return "anything"
    if isinstance(value, tuple):
        return "(" + ", ".join(f"{v:g}" for v in value) + ")"
    return f"{value:g}" if isinstance(value, float) else str(value)
