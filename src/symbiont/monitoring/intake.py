"""The Automated Monitor's sensor intake: the latest pushed reading of each sensor (3.2.1).

Sensors are pushed (issue 11, settled): a sensor driver publishes a ``SensorReading`` each
time it takes one, at its own rate, and nobody polls it. ``LatestReadings`` keeps the latest
reading of each sensor of S with the job time it was taken, and gives the Monitor its frame
of readings R (``read``) made of the fresh ones only. A reading older than the staleness
limit ``stale_s`` -- or none yet -- is **unknown**: the Monitor judges a condition without
it, as it does without a sensor set aside as faulty (``SensorModel.judge``), so a silent
sensor neither confirms nor contradicts anything (docs/decisions.md, "Sensors are pushed").

Program flow::

    on SensorReading(sensor, value, time_s): keep it as that sensor's latest (a newer one
      replaces it; an older one, or one of a sensor not in S, is dropped and counted)
      tell the listeners (the Monitor checks the running subtask at once)
    read(): every sensor whose latest reading is at most stale_s old at the clock's now

``fresh_since(t)`` says whether every sensor has reported at or after job time ``t``: the
Monitor judges a subtask's ADD LIST on readings taken after its completion (3.2.1), not on
readings that predate it.
"""

from __future__ import annotations

from collections.abc import Callable

from symbiont.bus.bus import Bus
from symbiont.bus.clock import Clock
from symbiont.bus.messages import Reading, SensorReading
from symbiont.monitoring.sensor_model import SensorModel

DEFAULT_STALE_S = 2.0
"""A reading older than this many seconds of job time is unknown: twice the Monitor's
sampling period, so a sensor that reports at every instant of the run is never stale."""


class LatestReadings:
    """The latest reading of each sensor, with its age; the Monitor's ``Sensors``."""

    def __init__(
        self, bus: Bus, clock: Clock, model: SensorModel, stale_s: float = DEFAULT_STALE_S
    ) -> None:
        self.clock = clock
        self.stale_s = stale_s
        self.names = tuple(s.name for s in model.sensors)
        self.latest: dict[str, tuple[Reading, float]] = {}
        """Each sensor's latest reading and the job time it was taken."""
        self.received = 0
        self.dropped = 0
        """Readings of a sensor not in S, or older than the one kept."""
        self._listeners: list[Callable[[SensorReading, bool], None]] = []
        bus.subscribe(SensorReading, self.take)

    def listen(self, listener: Callable[[SensorReading, bool], None]) -> None:
        """Tell ``listener(reading, changed)`` of every reading kept."""
        self._listeners.append(listener)

    def take(self, m: SensorReading) -> None:
        kept = self.latest.get(m.sensor)
        if m.sensor not in self.names or (kept is not None and m.time_s < kept[1]):
            self.dropped += 1
            return
        self.received += 1
        self.latest[m.sensor] = (m.value, m.time_s)
        changed = kept is None or kept[0] != m.value
        for listener in self._listeners:
            listener(m, changed)

    def age(self, sensor: str) -> float | None:
        """How old the sensor's latest reading is now (``None``: it has not reported)."""
        kept = self.latest.get(sensor)
        return None if kept is None else max(0.0, self.clock.now() - kept[1])

    def stale(self) -> frozenset[str]:
        """The sensors whose reading is unknown now: none yet, or older than ``stale_s``."""
        return frozenset(s for s in self.names if not self._fresh(s, self.clock.now()))

    def read(self) -> dict[str, Reading]:
        """The frame R of the fresh readings; a stale sensor is left out (unknown)."""
        now = self.clock.now()
        return {s: self.latest[s][0] for s in self.names if self._fresh(s, now)}

    def fresh_since(self, t: float) -> bool:
        """Whether every sensor has reported at or after job time ``t``."""
        return all(s in self.latest and self.latest[s][1] >= t for s in self.names)

    def _fresh(self, sensor: str, now: float) -> bool:
        kept = self.latest.get(sensor)
        return kept is not None and now - kept[1] <= self.stale_s
