"""The clock a run keeps time by: virtual by default, real (scaled) to watch a run.

Every message's ``time_s`` is read from the run's ``Clock``: seconds of job time since the
run began. The executive waits for a subtask to end with ``advance_to(its end)``: a
``VirtualClock`` jumps there at once, so a whole job runs in a fraction of a second; a
``RealClock`` sleeps until the wall clock, scaled by ``speed``, reaches it. The clock is
passed explicitly, like the bus.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Protocol

from symbiont.bus.errors import ClockError


class Clock(Protocol):
    """Job time in seconds since the run began."""

    def now(self) -> float:
        """The current job time."""
        ...

    def advance_to(self, t: float) -> None:
        """Return once the job time is at least ``t``."""
        ...


class VirtualClock:
    """Time that moves only when told to: the simulator's clock, reproducible."""

    virtual = True

    def __init__(self, start: float = 0.0) -> None:
        _check_time(start)
        self._now = float(start)

    def now(self) -> float:
        return self._now

    def advance_to(self, t: float) -> None:
        """Jump to ``t``; going backwards is a ``ClockError``."""
        _check_time(t)
        if t < self._now:
            raise ClockError(f"virtual clock at {self._now} s cannot go back to {t} s")
        self._now = float(t)


class RealClock:
    """Wall-clock time since construction, times ``speed`` (2.0 runs a job twice as fast).

    ``monotonic`` and ``sleep`` are the time sources, replaceable in tests.
    """

    virtual = False

    def __init__(
        self,
        speed: float = 1.0,
        *,
        monotonic: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        if not (math.isfinite(speed) and speed > 0):
            raise ClockError(f"a real clock's speed must be a number > 0, not {speed!r}")
        self.speed = speed
        self._monotonic = monotonic
        self._sleep = sleep
        self._start = monotonic()

    def now(self) -> float:
        return (self._monotonic() - self._start) * self.speed

    def advance_to(self, t: float) -> None:
        """Sleep until job time ``t``; at once if it has passed (real time never waits)."""
        _check_time(t)
        delay = (t - self.now()) / self.speed
        if delay > 0:
            self._sleep(delay)


class PacedClock(RealClock):
    """Job time for a run on the wall clock that a person takes part in.

    Two paces. Simulated (``live`` false): time moves only to the next event, as the
    ``VirtualClock``'s, but each step takes its length divided by ``speed`` on the wall
    clock -- the simulated resources' durations scaled, as ``RealClock(speed)``, without
    the computing in between counting as job time; and while the run waits for an answer,
    job time stands still. Live (``live`` true): job time is wall time, one second a second,
    while a person performs a subtask or is asked (their time is real, and so are the
    Monitor's overrun checks on it). ``set_live`` switches from now on.
    """

    def __init__(
        self,
        speed: float = 1.0,
        *,
        monotonic: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ) -> None:
        super().__init__(speed, monotonic=monotonic, sleep=sleep)
        self.live = False
        self._now = 0.0
        self._wall = self._start
        """The wall time at which the job time was ``_now``."""

    def now(self) -> float:
        if self.live:
            return self._now + (self._monotonic() - self._wall)
        return self._now

    def set_live(self, live: bool) -> None:
        self._now = self.now()
        self._wall = self._monotonic()
        self.live = live

    def wall_seconds_until(self, t: float) -> float:
        """How long, on the wall clock, until job time ``t`` is due at the current pace."""
        if self.live:
            return max(0.0, t - self.now())
        return max(0.0, self._wall + (t - self._now) / self.speed - self._monotonic())

    def advance_to(self, t: float) -> None:
        """Sleep until job time ``t`` is due, then (simulated) step there."""
        _check_time(t)
        delay = self.wall_seconds_until(t)
        if delay > 0:
            self._sleep(delay)
        if not self.live and t > self._now:
            self._now = float(t)
            self._wall = self._monotonic()


def _check_time(t: float) -> None:
    if not math.isfinite(t):
        raise ClockError(f"a clock time must be a finite number of seconds, not {t!r}")


class ReplayClock:
    """A resumed run's clock: virtual while the journal is replayed, then virtual or real
    (``go_live(speed)``) from where the journal left off."""

    def __init__(self) -> None:
        self._virtual = VirtualClock()
        self._real: RealClock | None = None
        self._offset = 0.0

    @property
    def virtual(self) -> bool:
        return self._real is None

    @property
    def speed(self) -> float:
        return self._real.speed if self._real is not None else 1.0

    def go_live(self, speed: float | None) -> None:
        """From now on keep real time at ``speed`` (``None``: stay virtual)."""
        if speed is not None:
            self._offset = self._virtual.now()
            self._real = RealClock(speed)

    def now(self) -> float:
        if self._real is None:
            return self._virtual.now()
        return self._offset + self._real.now()

    def advance_to(self, t: float) -> None:
        if self._real is None:
            self._virtual.advance_to(t)
        else:
            self._real.advance_to(t - self._offset)
