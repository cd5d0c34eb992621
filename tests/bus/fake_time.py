"""A time source for the real-time clocks' tests: ``monotonic`` reads it, ``sleep`` moves it."""

from __future__ import annotations


class FakeTime:
    def __init__(self) -> None:
        self.t = 100.0
        self.slept: list[float] = []

    def monotonic(self) -> float:
        return self.t

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.t += seconds
