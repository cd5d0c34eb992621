"""Clocks: virtual time jumps and never goes back; real time sleeps, scaled by speed."""

from __future__ import annotations

import math

import pytest

from symbiont.bus.clock import Clock, RealClock, VirtualClock
from symbiont.bus.errors import ClockError

from fake_time import FakeTime


def test_virtual_clock_jumps_to_the_time_asked() -> None:
    clock: Clock = VirtualClock()
    assert clock.now() == 0.0
    clock.advance_to(12.5)
    clock.advance_to(12.5)
    assert clock.now() == 12.5
    assert VirtualClock(start=3).now() == 3.0


def test_virtual_clock_does_not_go_back() -> None:
    clock = VirtualClock(start=10)
    with pytest.raises(ClockError, match="cannot go back to 9.5 s"):
        clock.advance_to(9.5)
    with pytest.raises(ClockError, match="finite"):
        clock.advance_to(math.nan)


def test_real_clock_scales_wall_time_by_speed() -> None:
    fake = FakeTime()
    clock: Clock = RealClock(4.0, monotonic=fake.monotonic, sleep=fake.sleep)
    assert clock.now() == 0.0
    fake.t += 1.0
    assert clock.now() == 4.0
    clock.advance_to(10.0)  # 6 job seconds ahead: 1.5 wall seconds at speed 4
    assert fake.slept == [1.5] and clock.now() == 10.0
    clock.advance_to(2.0)  # already past: real time does not wait
    assert fake.slept == [1.5]


@pytest.mark.parametrize("speed", [0.0, -1.0, math.inf, math.nan])
def test_real_clock_speed_must_be_positive(speed: float) -> None:
    with pytest.raises(ClockError, match="speed must be a number > 0"):
        RealClock(speed)


def test_real_clock_runs_on_the_wall_clock() -> None:
    clock = RealClock(1000.0)
    clock.advance_to(5.0)  # 5 ms of wall time
    assert clock.now() >= 5.0
