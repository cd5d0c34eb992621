"""What comes into a run from outside it: the scheduler waits for the inbox while held."""

from __future__ import annotations

import threading

from symbiont.bus.bus import InProcessBus
from symbiont.bus.clock import PacedClock, VirtualClock
from symbiont.execution.cell import Inbox, Scheduler


def test_a_held_run_waits_for_what_another_thread_posts() -> None:
    inbox = Inbox()
    scheduler = Scheduler(VirtualClock(), InProcessBus(), inbox)
    seen: list[str] = []
    scheduler.hold()

    def done() -> None:
        seen.append("done")
        scheduler.release()

    threading.Timer(0.05, lambda: inbox.post(done)).start()
    scheduler.after(1.0, lambda: seen.append("timed"))
    scheduler.run()
    assert seen == ["timed", "done"]  # virtual time does not wait; the hold does


def test_the_inbox_wakes_a_wait_for_the_next_timed_event() -> None:
    inbox = Inbox()
    clock = PacedClock(1.0)
    scheduler = Scheduler(clock, InProcessBus(), inbox)
    seen: list[str] = []
    scheduler.after(30.0, lambda: seen.append("timed"))  # 30 s on the wall at speed 1
    threading.Timer(0.05, lambda: inbox.post(lambda: seen.append("posted"))).start()
    assert scheduler._from_outside()  # it waited for the inbox, not for the 30 s
    assert seen == ["posted"]
    assert clock.now() < 30.0
