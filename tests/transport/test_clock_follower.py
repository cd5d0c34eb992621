"""A follower of the executive's clock across processes (``execution.sync``, issue 11).

An advance runs the events due that were set before it reached the follower; an event set
since for the same instant (``after(0.0, ...)``, "once the instant's messages are in") waits
for the next advance, which the master sends only once every process is quiescent again.
Run at once, the Monitor's ADD-list check took a sensor reading pushed before the cell's
``CellChanged`` (a false Discrepancy). Two real Zenoh sessions on loopback.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from symbiont.bus.clock import VirtualClock
from symbiont.bus.messages import CellChanged, Message
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.cell import Scheduler
from symbiont.execution.sync import ClockFollower


@pytest.fixture
def pair() -> Iterator[tuple[ZenohBus, ZenohBus]]:
    endpoint = free_endpoint()
    master = ZenohBus("t", listen=[endpoint])
    follower = ZenohBus("t", listen=[], connect=[endpoint])
    try:
        yield master, follower
    finally:
        follower.close()
        master.close()


def arrive(bus: ZenohBus, follower: ClockFollower, messages: int) -> None:
    """Take in what arrives until the follower holds an advance and the bus has had
    ``messages`` samples (bounded by rounds, not by time); nothing is run yet."""
    for _ in range(400):
        advances = [c for c in follower.controls if c[0] == "advance"]
        if advances and bus.arrived >= messages:
            return
        bus.wait(0.05)
    raise AssertionError("the master's messages did not arrive")


def changed(t: float) -> CellChanged:
    return CellChanged(time_s=t, sender="simulated_cell", added=("Found(Spacer)",), deleted=())


def test_an_event_set_after_an_advance_arrived_waits_for_the_next_one(
    pair: tuple[ZenohBus, ZenohBus],
) -> None:
    master, bus = pair
    clock = VirtualClock()
    scheduler = Scheduler(clock, bus)
    ran: list[str] = []
    scheduler.at(5.0, lambda: ran.append("set before"))

    def follow(m: Message) -> None:  # as a served module's clock does (serve._follow)
        clock.advance_to(max(m.time_s, clock.now()))

    def on_change(m: Message) -> None:
        scheduler.after(0.0, lambda: ran.append("set by the change"))

    bus.subscribe(Message, follow)
    bus.subscribe(CellChanged, on_change)
    follower = ClockFollower(bus, scheduler, ("sensors",))
    for _ in range(400):  # the follower's subscriptions reach the master's session
        master.put_control("over", {})
        bus.wait(0.05)
        if follower.controls:
            break
    for _ in range(20):  # the repeats still on their way
        bus.wait(0.05)
    follower.controls.clear()

    master.put_control("advance", {"t": 5.0})
    arrive(bus, follower, messages=0)
    master.publish(changed(5.0))
    arrive(bus, follower, messages=1)
    follower.step(timeout=0.0)  # the change is delivered, then the advance followed
    assert ran == ["set before"]
    assert scheduler.next_time() == 5.0  # what the barrier's reply says is due next

    master.put_control("advance", {"t": 5.0})  # every process quiescent again
    arrive(bus, follower, messages=1)
    follower.step(timeout=0.0)
    assert ran == ["set before", "set by the change"]
    assert clock.now() == 5.0


def test_what_a_bus_has_seen_of_another_moves_on_only_over_an_unbroken_run() -> None:
    """A bus's messages of two types travel on two keys, two Zenoh publishers, ordered apart:
    the cell's SubtaskCompleted (its 3rd message) may arrive before its 2nd CellChanged. The
    barrier must not count the 3rd seen while the 2nd is on its way (the false Discrepancy of
    test_served_planner[six] came back from that, 1 run in 10 under load)."""
    from symbiont.bus.messages import to_json
    from symbiont.bus.zenoh import _Arrival, message_key

    with ZenohBus("t", listen=[free_endpoint()]) as bus:
        seen = []
        for n in (1, 3, 2, 5, 4):
            m = changed(float(n))
            bus._take(
                _Arrival(message_key("t", type(m).__name__), to_json(m).encode(), f"cell:{n}")
            )
            seen.append(bus.last_seq["cell"])
        assert seen == [1, 1, 3, 3, 5]
        bus.run_until_idle()
