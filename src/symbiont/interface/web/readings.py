"""The page's view of the sensors: the latest reading of each, sent throttled (issue 11).

A served sensor suite pushes readings at its rate -- thousands a run, 10,000 a second at the
transport's bound -- and a browser shown each would be flooded (issue 11, settled: readings
"reach a browser through a throttled view"). ``ReadingsView`` keeps, on the run's thread,
only the latest ``SensorReading`` of each sensor, and a pacing thread sends the browsers one
``readings`` frame of them at most ``1 / period_s`` times a second of wall time (4 by
default): the first reading after a quiet spell at once, the readings of a burst in the
next frame when the period has passed. A browser that connects is given the frame at once
(``frame``); the run's end sends the last one (``flush``).

The frame, a ``ui`` frame like the hello (not a bus message)::

    {"ui": "readings", "now_s": 12.0, "stale_s": 2.0, "received": 37,
     "sensors": [{"sensor": "gripper_width", "value": 8.0, "time_s": 11.5,
                  "sender": "sensors", "age_s": 0.5, "stale": false}, ...]}

``now_s`` is the latest job time of any message the page was sent, ``age_s`` the reading's
age then, and ``stale`` says what the Automated Monitor's intake says of it: older than its
staleness limit (``symbiont.monitoring.intake.DEFAULT_STALE_S``, 3.2.1), so unknown. A
message that moves job time on makes a frame due too (throttled the same way), so a sensor
that falls silent is shown ageing and then stale; the page shows each frame as it is (it
does not age the readings itself: between two frames the readings went on arriving).
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from typing import Any

from symbiont.bus.messages import SensorReading, to_json
from symbiont.monitoring.intake import DEFAULT_STALE_S

PERIOD_S = 0.25
"""At most one readings frame this often (wall clock): 4 a second."""


class ReadingsView:
    """The latest reading per sensor, and the throttled frames of them (module docstring)."""

    def __init__(
        self,
        send: Callable[[str], None],
        stale_s: float = DEFAULT_STALE_S,
        period_s: float = PERIOD_S,
    ) -> None:
        self.send = send
        """Given each frame to pass to every browser (not kept)."""
        self.stale_s, self.period_s = stale_s, period_s
        self.received = 0
        """Readings taken."""
        self.updates = 0
        """Frames sent to the browsers (those a connecting browser is given not counted)."""
        self._latest: dict[str, SensorReading] = {}
        self._now = 0.0
        self._wake = threading.Condition()
        self._order = threading.Lock()
        """Held from taking a frame to sending it, so frames go out in the order taken (before
        ``_wake``; never while the hub's lock is held)."""
        self._due = False
        self._sent_at = -float("inf")
        self._stopping = False
        self._pacer: threading.Thread | None = None

    def seen(self, time_s: float) -> None:
        """A message of job time ``time_s`` went to the page: the readings are older now, so
        a frame is due (throttled as ever) -- a sensor gone silent is shown going stale."""
        with self._wake:
            if time_s <= self._now:
                return
            self._now = time_s
            if self._latest:
                self._due = True
                self._wake.notify()

    def take(self, m: SensorReading) -> None:
        """A reading: keep it as its sensor's latest, and have it sent."""
        with self._wake:
            kept = self._latest.get(m.sensor)
            if kept is None or m.time_s >= kept.time_s:  # an older one does not replace it
                self._latest[m.sensor] = m
            self.received += 1
            self._now = max(self._now, m.time_s)
            self._due = True
            if self._pacer is None and not self._stopping:
                self._pacer = threading.Thread(
                    target=self._pace, name="symbiont-web-readings", daemon=True
                )
                self._pacer.start()
            self._wake.notify()

    def frame(self) -> str | None:
        """The readings frame now; ``None`` before any reading."""
        with self._wake:
            return self._frame() if self._latest else None

    def flush(self) -> None:
        """Send the frame now if a reading is waiting for one (the run's end)."""
        with self._order:
            with self._wake:
                if not self._due:
                    return
                frame = self._sent()
            self.send(frame)

    def stop(self) -> None:
        """End the pacing thread."""
        with self._wake:
            self._stopping = True
            self._wake.notify()
            pacer = self._pacer
        if pacer is not None:
            pacer.join(timeout=5)

    def _pace(self) -> None:
        while True:
            with self._wake:
                while not self._due and not self._stopping:
                    self._wake.wait()
                if self._stopping:
                    return
                wait = self._sent_at + self.period_s - time.monotonic()
                if wait > 0:
                    self._wake.wait(wait)  # readings of the burst gather meanwhile
                    continue
            with self._order:
                with self._wake:
                    if not self._due:  # flushed meanwhile
                        continue
                    frame = self._sent()
                self.send(frame)

    def _sent(self) -> str:
        """The frame, counted as sent (the lock held)."""
        self._due = False
        self._sent_at = time.monotonic()
        self.updates += 1
        return self._frame()

    def _frame(self) -> str:
        sensors: list[dict[str, Any]] = []
        for name in sorted(self._latest):
            m = self._latest[name]
            age = max(0.0, self._now - m.time_s)
            entry = json.loads(to_json(m))
            del entry["type"]
            sensors.append({**entry, "age_s": age, "stale": age > self.stale_s})
        return json.dumps(
            {
                "ui": "readings",
                "now_s": self._now,
                "stale_s": self.stale_s,
                "received": self.received,
                "sensors": sensors,
            }
        )
