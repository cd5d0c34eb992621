"""The message bus: how the symbiont's modules reach one another (Section 4).

A module knows only the ``Bus`` it was given -- never another module -- and talks in the
messages of ``symbiont.bus.messages``: it ``publish``es events, ``subscribe``s to the types
it waits for, sends a ``request`` to whichever module ``respond``s to that type. The report
ran its modules as OS-9 processes joined by pipes; ``InProcessBus`` is the embedded default,
and a networked transport is another implementation of the same protocol, since every
message has a JSON form.

Delivery rules of ``InProcessBus``:

* **FIFO, single-threaded, deterministic.** ``publish`` only enqueues. ``step`` delivers the
  oldest queued message to every handler subscribed to its type (or to a base of it:
  ``subscribe(Message, h)`` receives everything), in the order they subscribed;
  ``run_until_idle`` steps until the queue is empty. A handler that publishes adds to the
  end of the queue: its messages are delivered after the current one has reached every
  handler. ``step`` and ``run_until_idle`` refuse to run from inside a handler, so no
  delivery ever interrupts another.
* **Subscriptions** made or cancelled while a message is being delivered take effect from
  the next message.
* **Request/reply.** ``request`` calls the one responder registered for the request's exact
  type, at once, and returns its reply -- no queued message is delivered meanwhile. A
  request with an empty ``correlation_id`` is given one (``sender#n``, counted per bus);
  the reply must carry the same id and be of a type ``REPLY_TYPES`` allows. No responder,
  a second responder for a type, a wrong reply, or a request already being answered further
  up the call chain (a cycle) is a ``BusError``.
* **Requests and replies are events too.** Both are queued for subscribers like published
  messages, the request before the reply, so observers (the Monitor keeping the EMT of a
  PlanReady, the interface, the log) see whole conversations. Requests and replies cannot
  be ``publish``ed on their own.
* **Sinks** see every message -- published, request, reply -- when it is sent, in the order
  sent, which is also the order of delivery. The event log is a sink.
* A handler, responder or sink that raises stops the bus call it happened in; a message
  being delivered does not reach the handlers after the one that raised, and the rest of
  the queue stays queued.

There is no global bus: each run builds its own and passes it to its modules.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any, Protocol, TypeVar, cast

import msgspec

from symbiont.bus.errors import BusError, NoResponderError
from symbiont.bus.messages import REPLY_TYPES, Message, Reply, Request

M = TypeVar("M", bound=Message)
Q = TypeVar("Q", bound=Request)

Handler = Callable[[M], None]
"""A subscriber: called with each message of the type it subscribed to."""

Responder = Callable[[Q], Reply]
"""Answers a request with its reply."""

Sink = Callable[[Message], None]
"""Sees every message when it is sent (an event log writer, a trace)."""

Unsubscribe = Callable[[], None]


class Bus(Protocol):
    """What a module of the symbiont may do with the bus it is given."""

    def publish(self, message: Message) -> None:
        """Send an event to every subscriber of its type."""
        ...

    def subscribe(self, kind: type[M], handler: Handler[M]) -> Unsubscribe:
        """Call ``handler`` with every message of ``kind`` (``Message``: all of them)."""
        ...

    def request(self, message: Request) -> Reply:
        """Send a request to the responder of its type and return the reply."""
        ...

    def respond(self, kind: type[Q], responder: Responder[Q]) -> None:
        """Make ``responder`` the one that answers requests of type ``kind``."""
        ...

    def add_sink(self, sink: Sink) -> None:
        """Pass every message sent from now on to ``sink`` as well."""
        ...


class Transport(Bus, Protocol):
    """A bus as the run loop drives it: deliver what has been sent, then say so.

    ``InProcessBus`` and ``symbiont.bus.zenoh.ZenohBus`` are transports; a module sees only
    the ``Bus`` part.
    """

    def run_until_idle(self, limit: int | None = None) -> int:
        """Deliver every message sent so far (and what handlers send meanwhile)."""
        ...

    def wait(self, timeout: float) -> bool:
        """Wait up to ``timeout`` seconds for a message from elsewhere; whether one came."""
        ...

    def describe(self) -> str:
        """The transport in a line, for the run's header (``RunStarted.transport``)."""
        ...


class Subscribers:
    """What every transport keeps alike: subscribers, responders, sinks, and their rules."""

    def __init__(self, sinks: tuple[Sink, ...] = ()) -> None:
        self._subscriptions: list[tuple[type[Message], Callable[[Any], None]]] = []
        self._responders: dict[type[Request], Callable[[Any], Reply]] = {}
        self._sinks: list[Sink] = list(sinks)

    def add_sink(self, sink: Sink) -> None:
        self._sinks.append(sink)

    def subscribe(self, kind: type[M], handler: Handler[M]) -> Unsubscribe:
        if not (isinstance(kind, type) and issubclass(kind, Message)):
            raise BusError(f"can only subscribe to message types, not {kind!r}")
        entry: tuple[type[Message], Callable[[Any], None]] = (kind, handler)
        self._subscriptions = [*self._subscriptions, entry]

        def unsubscribe() -> None:
            self._subscriptions = [s for s in self._subscriptions if s is not entry]

        return unsubscribe

    def respond(self, kind: type[Q], responder: Responder[Q]) -> None:
        if kind not in REPLY_TYPES:
            raise BusError(f"{getattr(kind, '__name__', kind)} is not a request type")
        if kind in self._responders:
            raise BusError(f"{kind.__name__} already has a responder; a request has exactly one")
        self._responders[kind] = responder


def check_publishable(message: Message) -> None:
    """Requests and replies are sent by ``request`` and by responders, not published."""
    if isinstance(message, Request | Reply):
        raise BusError(
            f"{type(message).__name__} is a request or reply: send it with request(), "
            "or return it from a responder"
        )


def check_reply(message: Request, reply: object) -> None:
    """A reply of a type ``REPLY_TYPES`` allows for the request, with its correlation id."""
    kind = type(message)
    allowed = REPLY_TYPES[kind]
    if type(reply) not in allowed:
        names = " or ".join(t.__name__ for t in allowed)
        raise BusError(
            f"the responder to {kind.__name__} returned {type(reply).__name__}, not {names}"
        )
    if cast(Reply, reply).correlation_id != message.correlation_id:
        raise BusError(
            f"{type(reply).__name__} answers correlation id "
            f"{cast(Reply, reply).correlation_id!r}, not the request's {message.correlation_id!r}"
        )


class InProcessBus(Subscribers):
    """The embedded bus: one queue, delivered in order on the caller's thread."""

    def __init__(self, sinks: tuple[Sink, ...] = ()) -> None:
        super().__init__(sinks)
        self._queue: deque[Message] = deque()
        self._delivering = False
        self._answering: list[type[Request]] = []
        self._requests = 0

    def queued(self) -> tuple[Message, ...]:
        """The messages sent and not yet delivered, oldest first."""
        return tuple(self._queue)

    @property
    def pending(self) -> int:
        """How many messages are queued and not yet delivered."""
        return len(self._queue)

    def publish(self, message: Message) -> None:
        check_publishable(message)
        self._send(message)

    def request(self, message: Request) -> Reply:
        kind = type(message)
        if not isinstance(message, Request) or kind not in REPLY_TYPES:
            raise BusError(f"{kind.__name__} is not a request type")
        responder = self._responders.get(kind)
        if responder is None:
            answered = ", ".join(sorted(k.__name__ for k in self._responders)) or "none"
            raise NoResponderError(
                f"no responder for {kind.__name__} (requests answered on this bus: {answered})"
            )
        if kind in self._answering:
            raise BusError(f"request cycle: {kind.__name__} is already being answered")
        if not message.correlation_id:
            self._requests += 1
            message = _with_correlation_id(message, f"{message.sender}#{self._requests}")
        self._send(message)
        self._answering.append(kind)
        try:
            reply = responder(message)
        finally:
            self._answering.pop()
        check_reply(message, reply)
        self._send(reply)
        return reply

    def step(self) -> bool:
        """Deliver the oldest queued message; ``False`` if there was none."""
        if self._delivering:
            raise BusError("step() called from a handler: deliveries do not nest")
        if not self._queue:
            return False
        message = self._queue.popleft()
        self._delivering = True
        try:
            for kind, handler in self._subscriptions:
                if isinstance(message, kind):
                    handler(message)
        finally:
            self._delivering = False
        return True

    def run_until_idle(self, limit: int | None = None) -> int:
        """Deliver until the queue is empty; the number of messages delivered.

        ``limit`` bounds the deliveries: more than that is a ``BusError`` (modules that
        keep answering each other), with the rest left queued.
        """
        if self._delivering:
            raise BusError("run_until_idle() called from a handler: deliveries do not nest")
        delivered = 0
        while self._queue:
            if limit is not None and delivered >= limit:
                raise BusError(f"still {len(self._queue)} messages queued after delivering {limit}")
            self.step()
            delivered += 1
        return delivered

    def wait(self, timeout: float) -> bool:
        """Nothing comes from elsewhere to an in-process bus: ``False`` at once."""
        return bool(self._queue)

    def describe(self) -> str:
        return "in-process"

    def close(self) -> None:
        """Nothing to release; here so that every transport closes alike."""

    def __enter__(self) -> InProcessBus:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _send(self, message: Message) -> None:
        for sink in self._sinks:
            sink(message)
        self._queue.append(message)


def _with_correlation_id(message: Q, correlation_id: str) -> Q:
    return cast(Q, msgspec.structs.replace(message, correlation_id=correlation_id))
