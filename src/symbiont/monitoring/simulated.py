"""Simulated sensors: readings computed from the simulated world's TRUE state (3.2.1).

The Monitor reads the world only through its sensors, so a fault in the world -- a dropped
lever -- must show in the readings, not in the world model. The sensor suite stands behind
the ``Sensors`` protocol (one frame of readings per ``read``); ``SimulatedSensors`` is the
simulator beside it. It is given the model, a function returning the true state (the
simulated cell's, never the Monitor's world model) and the run's random generator.

Each sensor reads by its ``simulate`` rule in the sensors file::

    simulate = { when = "Grasped(*object)", value = "width(*object)", otherwise = 8.0 }

* ``when`` is a condition pattern in the report's language (``-`` matches anything);
  while some true condition matches it, the sensor reads ``value`` with the pattern's
  variables bound from that condition -- ``width(*object)``, ``pose(*loc)`` (or ``*loc``),
  or a constant: 0/1 for a binary sensor, a number for a scalar, six numbers for a pose.
  When several true conditions match, the one whose canonical text sorts first decides,
  so a reading never depends on the order in which the state is kept.
* ``otherwise`` (a constant) is read when nothing matches. Without it the sensor keeps
  its last true reading -- an arm that is At nowhere has not moved -- which is, before the
  first, its kind's zero (0, 0.0, or the pose of six zeros), as is every reading of a
  sensor with no rule.

Noise is Gaussian with standard deviation ``hypot(noise, fault noise)``: the sensor's
``noise`` from the file (settable with ``set_noise``) and what ``add_noise`` injected. It is
added to a scalar, to each of a pose's six components, and to a binary sensor's 0 or 1
before thresholding at 0.5 (so a binary reading flips with probability 1 - Phi(0.5/sigma)).

Fault hooks, for the fault injector: ``stick(sensor)`` -- the sensor keeps returning the
last value it returned (its next value, if it has not been read yet); ``add_noise(sensor,
sigma)``; ``clear(sensor)`` ends both.

Only the injected ``rng`` is drawn from, in a fixed order (sensors in S order, a pose's
components in order) and only for a sensor whose sigma is above 0, so a seeded run is
reproducible and a noise-free sensor draws nothing.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Iterable, Mapping
from typing import Any, Protocol, runtime_checkable

from symbiont.bus.messages import Reading
from symbiont.language.terms import Condition, ObjectTypes
from symbiont.monitoring.expectations import SensorKind, evaluate
from symbiont.monitoring.sensor_model import Sensor, SensorModel
from symbiont.planning.unify import Unifier
from symbiont.planning.world import WorldModel

ZERO: dict[SensorKind, Reading] = {
    SensorKind.BINARY: 0,
    SensorKind.SCALAR: 0.0,
    SensorKind.POSE: (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
}


@runtime_checkable
class Sensors(Protocol):
    """The sensor suite S as the Monitor sees it: one frame of readings R per call."""

    def read(self) -> dict[str, Reading]: ...


class SimulatedSensors:
    """The suite S of a sensor model, reading a simulated world's true state (see above)."""

    def __init__(
        self,
        model: SensorModel,
        true_state: Callable[[], Iterable[Condition]],
        rng: random.Random,
    ) -> None:
        self.model = model
        self._true_state = true_state
        self._rng = rng
        self._unifier = Unifier(ObjectTypes())
        self._noise = {s.name: s.noise for s in model.sensors}
        self._fault_noise: dict[str, float] = {}
        self._stuck: set[str] = set()
        self._last: dict[str, Reading] = {}
        self._last_true: dict[str, Reading] = {}
        self._wanted = {
            (s.simulate.when.name, len(s.simulate.when.args))
            for s in model.sensors
            if s.simulate is not None
        }

    # -- reading ------------------------------------------------------------------------------

    def read(self) -> dict[str, Reading]:
        """One frame: every sensor's reading, with noise and faults."""
        index = self._index()
        out: dict[str, Reading] = {}
        for s in self.model.sensors:
            name = s.name
            if name in self._stuck and name in self._last:
                out[name] = self._last[name]
                continue
            value = self._true_value(s, index)
            sigma = math.hypot(self._noise[name], self._fault_noise.get(name, 0.0))
            out[name] = self._noisy(s.kind, value, sigma) if sigma > 0 else value
        self._last.update(out)
        return out

    def true_readings(self) -> dict[str, Reading]:
        """What a perfect suite would read now: no noise, no faults, no rng drawn."""
        index = self._index()
        return {s.name: self._true_value(s, index, remember=False) for s in self.model.sensors}

    def _index(self) -> Mapping[tuple[str, int], Iterable[Condition]]:
        state = self._true_state()
        if isinstance(state, WorldModel):  # indexed already: nothing scanned
            return {key: state.named(*key) for key in self._wanted}
        index: dict[tuple[str, int], list[Condition]] = {}
        wanted = self._wanted
        for c in state:
            key = (c.name, len(c.args))
            if key in wanted:
                index.setdefault(key, []).append(c)
        return index

    def _true_value(
        self, s: Sensor, index: Mapping[tuple[str, int], Iterable[Condition]], remember: bool = True
    ) -> Reading:
        rule = s.simulate
        previous = self._last_true.get(s.name, ZERO[s.kind])
        if rule is None:
            return previous
        geometry = self.model.geometry
        matches = []
        for c in index.get((rule.when.name, len(rule.when.args)), ()):
            found = self._unifier.match_ground(rule.when, c, {})
            if found is not None:
                matches.append((str(c), found))
        value: Reading | None = None
        if matches:
            _, found = min(matches, key=lambda m: m[0]) if len(matches) > 1 else matches[0]
            bindings = {v.name: p for v, p in found.items() if type(p) is str}
            value = evaluate(rule.value, s.kind, bindings, geometry)
        if value is None and rule.otherwise is not None:
            value = evaluate(rule.otherwise, s.kind, {}, geometry)
        if value is None:
            value = previous
        if remember:
            self._last_true[s.name] = value
        return value

    def _noisy(self, kind: SensorKind, value: Any, sigma: float) -> Reading:
        """``value`` (a reading of ``kind``, as the rules make them) with noise of ``sigma``."""
        gauss = self._rng.gauss
        if kind is SensorKind.POSE:
            return tuple(c + gauss(0.0, sigma) for c in value)
        if kind is SensorKind.BINARY:
            return 1 if value + gauss(0.0, sigma) >= 0.5 else 0
        return float(value + gauss(0.0, sigma))

    # -- noise and faults -----------------------------------------------------------------------

    def _known(self, sensor: str) -> str:
        if self.model.sensor(sensor) is None:
            names = ", ".join(s.name for s in self.model.sensors)
            raise KeyError(f"no sensor {sensor!r} in the suite ({names})")
        return sensor

    def set_noise(self, sensor: str, sigma: float) -> None:
        """Set the sensor's own noise (the file's ``noise``)."""
        self._noise[self._known(sensor)] = _sigma(sigma)

    def stick(self, sensor: str) -> None:
        """Fault: the sensor keeps returning the last value it returned."""
        self._stuck.add(self._known(sensor))

    def add_noise(self, sensor: str, sigma: float) -> None:
        """Fault: extra Gaussian noise of ``sigma`` (several add up in quadrature)."""
        name = self._known(sensor)
        self._fault_noise[name] = math.hypot(self._fault_noise.get(name, 0.0), _sigma(sigma))

    def clear(self, sensor: str) -> None:
        """End the sensor's faults: it reads the world again, with only its own noise."""
        name = self._known(sensor)
        self._stuck.discard(name)
        self._fault_noise.pop(name, None)

    def faults(self) -> dict[str, str]:
        """The sensors with a fault, and what it is (``stuck``, ``noise sigma=0.3``)."""
        out: dict[str, str] = {}
        for s in self.model.sensors:
            parts = []
            if s.name in self._stuck:
                parts.append("stuck")
            if s.name in self._fault_noise:
                parts.append(f"noise sigma={self._fault_noise[s.name]:g}")
            if parts:
                out[s.name] = ", ".join(parts)
        return out


def _sigma(sigma: float) -> float:
    if isinstance(sigma, bool) or not (math.isfinite(sigma) and sigma >= 0):
        raise ValueError(f"expected a noise sigma >= 0, found {sigma!r}")
    return float(sigma)
