"""The bus over Zenoh: real sessions on loopback, each test on ports of its own (issue 11)."""

from __future__ import annotations

import logging
import threading
from collections.abc import Iterator

import pytest
import zenoh

from symbiont.bus.errors import BusError, NoResponderError
from symbiont.bus.messages import (
    GoalGiven,
    JobAborted,
    Message,
    PlanFailed,
    SubtaskStarted,
    to_json,
)
from symbiont.bus.zenoh import ZenohBus, free_endpoint, message_key, zenoh_config


@pytest.fixture
def endpoint() -> str:
    return free_endpoint()


@pytest.fixture
def pair(endpoint: str) -> Iterator[tuple[ZenohBus, ZenohBus]]:
    a = ZenohBus("t", listen=[endpoint])
    b = ZenohBus("t", listen=[], connect=[endpoint])
    try:
        yield a, b
    finally:
        b.close()
        a.close()


def aborted(reason: str, t: float = 0.0) -> JobAborted:
    return JobAborted(time_s=t, sender="executive", job="j", reason=reason)


def wait_for(bus: ZenohBus, seen: list[Message], n: int, rounds: int = 100) -> None:
    """Deliver what arrives until ``n`` messages have been seen (bounded by rounds, not time)."""
    for _ in range(rounds):
        bus.run_until_idle()
        if len(seen) >= n:
            return
        bus.wait(0.1)
    raise AssertionError(f"saw {len(seen)} of {n} messages: {seen}")


def connected(a: ZenohBus, b: ZenohBus) -> None:
    """Both sessions see each other (a probe message round trip)."""
    seen: list[Message] = []
    unsubscribe = a.subscribe(SubtaskStarted, seen.append)
    for i in range(100):
        b.publish(SubtaskStarted(time_s=0, sender="probe", subtask_id=i, resource="r"))
        b.run_until_idle()
        if a.wait(0.1):
            a.run_until_idle()
            if seen:
                break
    unsubscribe()
    assert seen, "the two sessions never connected"


def test_one_bus_delivers_its_own_messages_in_order(endpoint: str) -> None:
    with ZenohBus("t", listen=[endpoint]) as bus:
        seen: list[Message] = []
        logged: list[Message] = []
        bus.add_sink(logged.append)
        bus.subscribe(JobAborted, seen.append)
        for i in range(50):
            bus.publish(aborted(f"r{i}"))
        assert bus.run_until_idle() == 50
        assert [m.reason for m in seen] == [f"r{i}" for i in range(50)]  # type: ignore[attr-defined]
        assert logged == seen
        assert bus.pending == 0


def test_messages_cross_between_two_sessions_in_the_order_sent(
    pair: tuple[ZenohBus, ZenohBus],
) -> None:
    a, b = pair
    connected(a, b)
    seen: list[Message] = []
    a.subscribe(JobAborted, seen.append)
    for i in range(20):
        b.publish(aborted(f"r{i}", float(i)))
    b.run_until_idle()
    wait_for(a, seen, 20)
    assert [m.time_s for m in seen] == [float(i) for i in range(20)]


def test_a_request_is_answered_by_the_responder_in_another_session(
    pair: tuple[ZenohBus, ZenohBus],
) -> None:
    a, b = pair
    asked: list[GoalGiven] = []

    def answer(m: GoalGiven) -> PlanFailed:
        asked.append(m)
        return PlanFailed(time_s=1, sender="planner", correlation_id=m.correlation_id, reason="no")

    b.respond(GoalGiven, answer)
    stop = threading.Event()

    def serve() -> None:  # b's own thread drives b, as its own process would
        while not stop.is_set():
            b.wait(0.05)
            b.run_until_idle()

    server = threading.Thread(target=serve)
    server.start()
    try:
        observed: list[Message] = []
        a.subscribe(Message, observed.append)
        for _ in range(400):  # b's link and its responder's token reach a (rounds, not time)
            if a.responding(GoalGiven):
                break
            a.wait(0.05)
        reply = a.request(GoalGiven(time_s=0, sender="human", job="j", goal=("G",)))
        assert isinstance(reply, PlanFailed) and reply.correlation_id == "human#1"
        assert [m.correlation_id for m in asked] == ["human#1"]
        wait_for(a, observed, 2)
        assert [type(m).__name__ for m in observed] == ["GoalGiven", "PlanFailed"]
    finally:
        stop.set()
        server.join()


def test_a_request_nobody_answers_is_refused(endpoint: str) -> None:
    with ZenohBus("t", listen=[endpoint]) as bus:
        with pytest.raises(NoResponderError, match="no responder for GoalGiven in cell 't'"):
            bus.request(GoalGiven(time_s=0, sender="human", job="j", goal=()))


def test_a_malformed_payload_is_logged_with_its_key_and_dropped(
    pair: tuple[ZenohBus, ZenohBus], caplog: pytest.LogCaptureFixture
) -> None:
    a, b = pair
    connected(a, b)
    seen: list[Message] = []
    a.subscribe(Message, seen.append)
    raw = b.session
    raw.put(message_key("t", "JobAborted"), b'{"type":"JobAborted","time_s":"soon"}')
    raw.put(message_key("t", "Dispatch"), b"not json")
    raw.put(message_key("t", "Dispatch"), to_json(aborted("on the wrong key")).encode())
    b.publish(aborted("fine"))
    b.run_until_idle()
    with caplog.at_level(logging.WARNING, logger="symbiont.bus.zenoh"):
        wait_for(a, seen, 1)
    assert [m.reason for m in seen] == ["fine"]  # type: ignore[attr-defined]
    assert a.dropped == 3
    texts = [r.getMessage() for r in caplog.records]
    assert texts[0].startswith("symbiont/t/JobAborted: dropped a payload that is not a message:")
    assert "JobAborted.time_s: expected float" in texts[0]
    assert texts[1].startswith("symbiont/t/Dispatch: dropped a payload that is not a message:")
    assert texts[2] == "symbiont/t/Dispatch: dropped a JobAborted sent on another type's key"


def test_two_cells_on_one_network_do_not_see_each_other(endpoint: str) -> None:
    with (
        ZenohBus("left", listen=[endpoint]) as left,
        ZenohBus("right", listen=[], connect=[endpoint]) as right,
        ZenohBus("left", listen=[], connect=[endpoint]) as left_too,
    ):
        connected(left, left_too)
        heard_right: list[Message] = []
        heard_left: list[Message] = []
        right.subscribe(Message, heard_right.append)
        left.subscribe(Message, heard_left.append)
        left_too.publish(aborted("for the left cell"))
        left_too.run_until_idle()
        wait_for(left, heard_left, 1)
        right.wait(0.3)
        right.run_until_idle()
        assert heard_right == []
        assert [m.reason for m in heard_left] == ["for the left cell"]  # type: ignore[attr-defined]


def test_a_module_that_goes_away_is_noticed_and_when_it_comes_back(
    pair: tuple[ZenohBus, ZenohBus], endpoint: str
) -> None:
    a, b = pair
    changes: list[tuple[str, bool]] = []
    a.on_presence(lambda module, alive: changes.append((module, alive)))
    b.announce("robot")
    for _ in range(100):
        if "robot" in a.present():
            break
        a.wait(0.05)
    assert a.present() >= {"robot"}
    b.close()
    for _ in range(100):
        if "robot" not in a.present():
            break
        a.wait(0.05)
    with ZenohBus("t", listen=[], connect=[endpoint]) as again:
        again.announce("robot")
        for _ in range(100):
            if "robot" in a.present():
                break
            a.wait(0.05)
    assert changes[:3] == [("robot", True), ("robot", False), ("robot", True)]
    b.close = lambda: None  # type: ignore[method-assign]  # closed above


def test_nothing_listens_beyond_loopback_by_default() -> None:
    config = zenoh_config(["tcp/127.0.0.1:7447"])
    text = config.get_json("listen/endpoints")
    assert "127.0.0.1" in text and "0.0.0.0" not in text
    assert config.get_json("scouting/multicast/enabled") == "false"


def test_a_bad_cell_name_is_refused() -> None:
    with pytest.raises(BusError, match="cell name 'a/b'"):
        ZenohBus("a/b", listen=[])


def test_a_raw_zenoh_session_reads_the_json_of_every_message(endpoint: str) -> None:
    """What an adapter in another language sees: plain JSON on symbiont/<cell>/<Type>."""
    got: list[tuple[str, bytes]] = []
    with ZenohBus("t", listen=[endpoint]) as bus:
        raw = zenoh.open(zenoh_config([], [endpoint]))
        try:
            sub = raw.declare_subscriber(
                "symbiont/t/*", lambda s: got.append((str(s.key_expr), s.payload.to_bytes()))
            )
            message = aborted("seen raw")
            for _ in range(100):
                bus.publish(message)
                bus.run_until_idle()
                bus.wait(0.05)
                if got:
                    break
            key, payload = got[0]
            assert key == "symbiont/t/JobAborted" and payload.decode() == to_json(message)
            sub.undeclare()
        finally:
            raw.close()
