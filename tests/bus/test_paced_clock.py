"""The paced clock of a run a person takes part in: simulated steps scaled, live wall time."""

from __future__ import annotations

import pytest

from symbiont.bus.clock import PacedClock
from symbiont.bus.errors import ClockError

from fake_time import FakeTime


def clock(speed: float) -> tuple[PacedClock, FakeTime]:
    ft = FakeTime()
    return PacedClock(speed, monotonic=ft.monotonic, sleep=ft.sleep), ft


def test_simulated_steps_take_their_length_over_speed_and_computing_is_not_job_time() -> None:
    c, ft = clock(10.0)
    ft.t += 3.0  # the machine computes: job time stands still
    assert c.now() == 0.0
    c.advance_to(50.0)
    assert c.now() == 50.0
    assert ft.slept == [pytest.approx(2.0)]  # 5 s of wall time were due; 3 s had passed


def test_live_time_is_wall_time_and_the_pace_switches_from_now_on() -> None:
    c, ft = clock(100.0)
    c.advance_to(10.0)
    c.set_live(True)
    ft.t += 4.0
    assert c.now() == pytest.approx(14.0)
    assert c.wall_seconds_until(20.0) == pytest.approx(6.0)
    c.set_live(False)
    ft.t += 4.0  # a question waits, the human simulated: time stands still
    assert c.now() == pytest.approx(14.0)
    assert c.wall_seconds_until(24.0) == 0.0  # the wait took longer than the step's 0.1 s


def test_a_speed_must_be_positive() -> None:
    with pytest.raises(ClockError, match="speed"):
        PacedClock(0.0)
