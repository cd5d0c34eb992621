"""``ZenohBus``: the ``Bus`` protocol over Zenoh, so the modules can be processes (Section 4).

The report's modules were OS-9 processes joined by pipes; here they are joined by Zenoh
(``eclipse-zenoh``), the middleware ROS 2's ``rmw_zenoh`` uses. Every message travels as its
JSON form (``symbiont.bus.messages.encode``) on the key expression of its type::

    symbiont/<cell>/<MessageType>            every message, e.g. symbiont/cranfield/Dispatch
    symbiont/<cell>/@module/<module>         liveliness token: the module is up
    symbiont/<cell>/@responder/<Request>     liveliness token: someone answers this request

``<cell>`` keeps cells apart: two cells on one Zenoh network never see each other's messages.
``@`` chunks are verbatim in Zenoh: ``symbiont/<cell>/*`` does not match them.

Delivery, where it differs from ``InProcessBus`` (docs/bus.md):

* **Order.** Messages from one bus (one Zenoh session) arrive everywhere in the order they
  were sent; messages from two processes may interleave differently at two receivers. Within
  one process the run is exactly the in-process run: every message a bus sends comes back to
  it through Zenoh, and ``run_until_idle`` waits until all of them have.
* **No handler runs in a Zenoh callback.** The callbacks only queue what arrives; handlers,
  responders and sinks run on the thread that calls ``run_until_idle``, ``wait`` or
  ``request``.
* **Commands are never dropped** (Zenoh's blocking congestion control, reliable links). A
  subscriber that is down misses what is sent meanwhile: there is no history.
* **Requests** go to whichever bus announced a responder for the type (a liveliness token);
  the reply is a message like any other, matched by ``correlation_id`` -- no Zenoh query with
  a timeout, since some requests wait on a person. While a request waits, requests from
  elsewhere that this bus answers are answered (no deadlock between two processes), and
  other messages wait their turn. If the responder goes away the request waits for it and
  is sent again when it is back.
* **Bad payloads.** Text on a Symbiont key that is not a message, or a message on another
  type's key, is logged with its key (logger ``symbiont.bus.zenoh``) and dropped.
* **Sinks** see every message of the cell -- from any process: this bus's own as it sends
  them (before they go out, so an event log written by a sink holds a Dispatch before any
  reply to it can arrive: the journal's write-ahead rule), the others' as they arrive.

Only loopback by default: a bus listens on ``tcp/127.0.0.1:7447`` (``listen``) or connects to
given endpoints (``connect``); multicast and gossip scouting are off.
"""

from __future__ import annotations

import itertools
import json
import logging
import os
import queue
import re
import uuid
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from types import TracebackType
from typing import Any, TypeVar

import msgspec
import zenoh

from symbiont.bus.bus import Responder, Sink, Subscribers, check_publishable, check_reply
from symbiont.bus.errors import BusError, MessageDecodeError, NoResponderError
from symbiont.bus.messages import (
    REPLY_TYPES,
    Message,
    Reply,
    Request,
    encode,
    from_json,
)

M = TypeVar("M", bound=Message)
Q = TypeVar("Q", bound=Request)

LOG = logging.getLogger("symbiont.bus.zenoh")

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
"""Where a bus listens unless told otherwise: loopback only."""

_CELL = re.compile(r"[A-Za-z0-9_.-]+")

Control = Callable[[str, dict[str, Any]], None]
"""Told ``(name, data)`` of each control message (the clock barrier of ``execution.sync``)."""

Presence = Callable[[str, bool], None]
"""Told ``(module, True)`` when a module announces itself, ``(module, False)`` when it goes."""


def message_key(cell: str, type_name: str) -> str:
    """The key expression of one message type in one cell."""
    return f"symbiont/{cell}/{type_name}"


def module_key(cell: str, module: str) -> str:
    """The liveliness key expression of one module of one cell."""
    return f"symbiont/{cell}/@module/{module}"


def control_key(cell: str, name: str) -> str:
    """The key expression of one kind of control message (not a message of the report)."""
    return f"symbiont/{cell}/@clock/{name}"


def responder_key(cell: str, type_name: str) -> str:
    """The liveliness key expression of the responder to one request type."""
    return f"symbiont/{cell}/@responder/{type_name}"


def check_cell(cell: str) -> str:
    """A cell name is one key chunk: letters, digits, ``_.-``."""
    if not _CELL.fullmatch(cell):
        raise BusError(f"cell name {cell!r}: expected letters, digits, '_', '.' or '-'")
    return cell


CONFIG_ENV = "SYMBIONT_ZENOH_CONFIG"
"""A Zenoh configuration file (JSON5) to start from: TLS certificates, access control."""


def zenoh_config(
    listen: Sequence[str] = (), connect: Sequence[str] = (), client: bool = False
) -> zenoh.Config:
    """A peer that listens and connects only where told; no multicast or gossip scouting.

    ``client``: a Zenoh client instead, which the peer it connects to routes for: a process
    that must hear what other processes connected to the run send (``serve sensors`` hears
    the robot's completions) is a client, since two peers connected to a third do not hear
    each other without gossip scouting.

    With ``$SYMBIONT_ZENOH_CONFIG`` naming a Zenoh configuration file, that file is the
    start (its TLS and access-control sections apply); the endpoints and scouting are set
    here all the same."""
    path = os.environ.get(CONFIG_ENV)
    config = zenoh.Config.from_file(path) if path else zenoh.Config()
    config.insert_json5("mode", '"client"' if client else '"peer"')
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("scouting/gossip/enabled", "false")
    config.insert_json5("listen/endpoints", json.dumps(list(listen)))
    config.insert_json5("connect/endpoints", json.dumps(list(connect)))
    if connect:  # keep trying a peer that is not up yet, or that went away
        config.insert_json5("connect/timeout_ms", "-1")
        config.insert_json5("connect/exit_on_failure", "false")
    return config


class _Arrival(msgspec.Struct, frozen=True):
    """Something a Zenoh callback queued: a sample of a message key, or a liveliness change."""

    key: str
    payload: bytes = b""
    origin: str = ""
    alive: bool | None = None
    control: bool = False


class ZenohBus(Subscribers):
    """The ``Bus`` protocol (and ``run_until_idle``) over one Zenoh session; see the module."""

    def __init__(
        self,
        cell: str = "cell",
        *,
        listen: Sequence[str] = (DEFAULT_ENDPOINT,),
        connect: Sequence[str] = (),
        sinks: Iterable[Sink] = (),
        settle_s: float = 30.0,
        client: bool = False,
    ) -> None:
        super().__init__(tuple(sinks))
        self.cell = check_cell(cell)
        self.listen = tuple(listen)
        self.connect = tuple(connect)
        self.settle_s = settle_s
        self.id = uuid.uuid4().hex[:12]
        try:
            self.session = zenoh.open(zenoh_config(self.listen, self.connect, client))
        except zenoh.ZError as e:
            where = ", ".join(self.listen + self.connect)
            raise BusError(f"zenoh: cannot open a session on {where}: {e}") from None
        self._inbox: queue.SimpleQueue[_Arrival] = queue.SimpleQueue()
        self._pending: deque[tuple[Message, bool]] = deque()
        self._presence: list[Presence] = []
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._tokens: list[zenoh.LivelinessToken] = []
        self._answered: set[str] = set()
        self._answering: list[type[Request]] = []
        self._present: dict[str, int] = {}
        self._responding: dict[str, int] = {}
        self._requests = 0
        self._seq = itertools.count(1)
        self._sent = 0
        self._returned = 0
        self._delivering = False
        self.received = 0
        self.dropped = 0
        self.arrived = 0
        """Samples that came on message keys, good or bad: what the clock barrier counts."""
        self._controls: list[Control] = []
        self.last_seq: dict[str, int] = {}
        """For each bus (by its id), the sequence number up to which every message it sent has
        been seen here, from the first seen: each message type has a key, and so a publisher,
        of its own, and Zenoh keeps the order per publisher only -- a bus's messages of two
        types may arrive in another order than sent (``_saw``)."""
        self._early: dict[str, set[int]] = {}
        """Sequence numbers seen ahead of a gap, by bus: counted once the gap is filled."""
        inbox = self._inbox

        def on_sample(sample: zenoh.Sample) -> None:  # a Zenoh thread: queue it, nothing more
            attachment = sample.attachment
            origin = attachment.to_bytes().decode("utf-8", "replace") if attachment else ""
            inbox.put(_Arrival(str(sample.key_expr), sample.payload.to_bytes(), origin))

        def on_token(sample: zenoh.Sample) -> None:
            alive = sample.kind == zenoh.SampleKind.PUT
            inbox.put(_Arrival(str(sample.key_expr), alive=alive))

        def on_control(sample: zenoh.Sample) -> None:
            inbox.put(_Arrival(str(sample.key_expr), sample.payload.to_bytes(), control=True))

        self._subscriber = self.session.declare_subscriber(f"symbiont/{cell}/*", on_sample)
        self._control = self.session.declare_subscriber(f"symbiont/{cell}/@clock/*", on_control)
        live = self.session.liveliness()
        self._modules = live.declare_subscriber(
            f"symbiont/{cell}/@module/*", on_token, history=True
        )
        self._answerers = live.declare_subscriber(
            f"symbiont/{cell}/@responder/*", on_token, history=True
        )

    # -- the Bus protocol -------------------------------------------------------------------

    def publish(self, message: Message) -> None:
        check_publishable(message)
        self._put(message)

    def respond(self, kind: type[Q], responder: Responder[Q]) -> None:
        super().respond(kind, responder)
        token = self.session.liveliness().declare_token(responder_key(self.cell, kind.__name__))
        self._tokens.append(token)

    def request(self, message: Request) -> Reply:
        kind = type(message)
        if not isinstance(message, Request) or kind not in REPLY_TYPES:
            raise BusError(f"{kind.__name__} is not a request type")
        if kind in self._answering:
            raise BusError(f"request cycle: {kind.__name__} is already being answered")
        if not message.correlation_id:
            self._requests += 1
            cid = f"{message.sender}#{self._requests}"
            message = msgspec.structs.replace(message, correlation_id=cid)
        local = self._responders.get(kind)
        if local is None:
            if not self._responder_known(kind.__name__):
                raise NoResponderError(f"no responder for {kind.__name__} in cell {self.cell!r}")
            self._put(message)
            return self._await_reply(message)
        self._put(message)  # answered here and now, as on the in-process bus
        reply = self._call(local, message)
        self._put(reply)
        return reply

    # -- driving it -----------------------------------------------------------------------------

    @property
    def pending(self) -> int:
        """Messages received and not yet delivered, and own messages still on the way."""
        return len(self._pending) + self._sent - self._returned

    def run_until_idle(self, limit: int | None = None) -> int:
        """Deliver until everything this bus sent has come back and been delivered.

        Messages from other processes are delivered as they arrive; to wait for them, use
        ``wait``. ``limit`` bounds the deliveries, as on ``InProcessBus``.
        """
        if self._delivering:
            raise BusError("run_until_idle() called from a handler: deliveries do not nest")
        delivered = 0
        while True:
            self._drain()
            if self._pending:
                if limit is not None and delivered >= limit:
                    raise BusError(
                        f"still {len(self._pending)} messages queued after delivering {limit}"
                    )
                self._deliver(*self._pending.popleft())
                delivered += 1
            elif self._sent > self._returned:
                if not self._drain(timeout=self.settle_s):
                    raise BusError(
                        f"{self._sent - self._returned} messages sent on {self.cell!r} did not"
                        f" come back within {self.settle_s:g} s"
                    )
            else:
                return delivered

    def wait(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for something to arrive; whether anything did."""
        return self._drain(timeout=timeout)

    def describe(self) -> str:
        where = [f"listen {e}" for e in self.listen] + [f"connect {e}" for e in self.connect]
        return f"zenoh cell {self.cell} ({', '.join(where) or 'no endpoint'})"

    def announce(self, module: str) -> None:
        """Declare that ``module`` runs on this bus (a liveliness token, gone when it is)."""
        self._tokens.append(self.session.liveliness().declare_token(module_key(self.cell, module)))

    def on_presence(self, listener: Presence) -> None:
        """Tell ``listener`` each time a module of the cell comes or goes."""
        self._presence.append(listener)

    def on_control(self, listener: Control) -> None:
        """Tell ``listener`` each control message, on the thread that drives the bus."""
        self._controls.append(listener)

    def put_control(self, name: str, data: dict[str, Any]) -> None:
        """Send a control message (JSON) to every bus of the cell, this one included."""
        self.session.put(
            control_key(self.cell, name),
            json.dumps(data).encode(),
            congestion_control=zenoh.CongestionControl.BLOCK,
        )

    @property
    def sent(self) -> int:
        """Messages this bus has put on message keys."""
        return self._sent

    def responding(self, kind: type[Request]) -> bool:
        """Whether some bus of the cell has announced a responder for ``kind`` (no waiting)."""
        self._drain()
        return kind in self._responders or self._responding.get(kind.__name__, 0) > 0

    def announced(self, timeout: float = 2.0) -> frozenset[str]:
        """The modules of the cell announced now, asked of the network (a liveliness query):
        unlike ``present``, which follows the tokens as they reach this bus, it answers with
        what the processes it is connected to know at once."""
        replies = self.session.liveliness().get(f"symbiont/{self.cell}/@module/*", timeout=timeout)
        names = {str(r.ok.key_expr).rsplit("/", 1)[-1] for r in replies if r.ok is not None}
        return frozenset(names) | self.present()

    def present(self) -> frozenset[str]:
        """The modules of the cell that have announced themselves and are still there."""
        self._drain()
        return frozenset(m for m, n in self._present.items() if n > 0)

    def close(self) -> None:
        for token in self._tokens:
            token.undeclare()
        self._tokens.clear()
        for publisher in self._publishers.values():
            publisher.undeclare()
        self._publishers.clear()
        self._subscriber.undeclare()
        self._control.undeclare()
        self._modules.undeclare()
        self._answerers.undeclare()
        self.session.close()

    def __enter__(self) -> ZenohBus:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # -- inside ---------------------------------------------------------------------------------

    def _put(self, message: Message) -> None:
        name = type(message).__name__
        payload = encode(message)
        publisher = self._publishers.get(name)
        if publisher is None:
            publisher = self.session.declare_publisher(
                message_key(self.cell, name),
                congestion_control=zenoh.CongestionControl.BLOCK,
                reliability=zenoh.Reliability.RELIABLE,
            )
            self._publishers[name] = publisher
        for sink in self._sinks:  # before it goes out: the journal's write-ahead rule (issue 12)
            sink(message)
        self._sent += 1
        publisher.put(payload, attachment=f"{self.id}:{next(self._seq)}".encode())

    def _saw(self, origin: str, n: int) -> None:
        """Message ``n`` of bus ``origin`` arrived: ``last_seq`` moves on only over an unbroken
        run of numbers, so that the clock barrier (``execution.sync``) never takes a message
        still on its way -- the cell's second ``CellChanged`` behind its ``SubtaskCompleted`` --
        for seen."""
        top = self.last_seq.get(origin)
        if top is not None and n > top + 1:
            self._early.setdefault(origin, set()).add(n)
            return
        if top is not None and n <= top:
            return
        early = self._early.get(origin, set())
        while n + 1 in early:
            early.discard(n + 1)
            n += 1
        self.last_seq[origin] = n

    def _drain(self, timeout: float = 0.0) -> bool:
        """Take in what has arrived (waiting up to ``timeout`` for the first); whether any."""
        got = False
        while True:
            try:
                if got or timeout <= 0:
                    arrival = self._inbox.get_nowait()
                else:
                    arrival = self._inbox.get(timeout=timeout)
            except queue.Empty:
                return got
            got = True
            self._take(arrival)

    def _take(self, arrival: _Arrival) -> None:
        if arrival.alive is not None:
            self._liveliness(arrival.key, arrival.alive)
            return
        if arrival.control:
            try:
                data = json.loads(arrival.payload)
            except ValueError:
                LOG.warning("%s: dropped a control payload that is not JSON", arrival.key)
                return
            for listener in self._controls:
                listener(arrival.key.rsplit("/", 1)[-1], data)
            return
        self.arrived += 1
        origin, _, seq = arrival.origin.partition(":")
        if seq.isdigit():
            self._saw(origin, int(seq))
        own = origin == self.id
        if own:
            self._returned += 1
        try:
            message = from_json(arrival.payload)
        except MessageDecodeError as e:
            self.dropped += 1
            LOG.warning("%s: dropped a payload that is not a message: %s", arrival.key, e)
            return
        name = type(message).__name__
        if arrival.key != message_key(self.cell, name):
            self.dropped += 1
            LOG.warning("%s: dropped a %s sent on another type's key", arrival.key, name)
            return
        self.received += 1
        if not own:  # own messages went to the sinks when they were sent
            for sink in self._sinks:
                sink(message)
        self._pending.append((message, own))

    def _liveliness(self, key: str, alive: bool) -> None:
        kind, name = key.rsplit("/", 2)[-2:]
        counts = self._present if kind == "@module" else self._responding
        before = counts.get(name, 0)
        counts[name] = max(0, before + (1 if alive else -1))
        if kind == "@module" and (before > 0) != (counts[name] > 0):
            for listener in self._presence:
                listener(name, alive)

    def _deliver(self, message: Message, own: bool) -> None:
        self._delivering = True
        try:
            if isinstance(message, Request) and not own:
                self._answer_remote(message)
            for kind, handler in self._subscriptions:
                if isinstance(message, kind):
                    handler(message)
        finally:
            self._delivering = False

    def _answer_remote(self, message: Request) -> None:
        responder = self._responders.get(type(message))
        if responder is None or message.correlation_id in self._answered:
            return
        self._answered.add(message.correlation_id)
        self._put(self._call(responder, message))

    def _call(self, responder: Callable[[Any], Reply], message: Request) -> Reply:
        kind = type(message)
        self._answering.append(kind)
        try:
            reply = responder(message)
        finally:
            self._answering.pop()
        check_reply(message, reply)
        return reply

    def _responder_known(self, type_name: str) -> bool:
        self._drain()
        if self._responding.get(type_name, 0) > 0:
            return True
        replies = self.session.liveliness().get(responder_key(self.cell, type_name), timeout=2.0)
        found = any(reply.ok is not None for reply in replies)
        if found:
            self._responding[type_name] = max(1, self._responding.get(type_name, 0))
        return found

    def _await_reply(self, message: Request) -> Reply:
        """Take in arrivals until the reply comes; answer requests for this bus meanwhile."""
        name = type(message).__name__
        cid = message.correlation_id
        while True:
            try:
                arrival = self._inbox.get(timeout=0.2)
            except queue.Empty:
                continue
            was = self._responding.get(name, 0)
            before = len(self._pending)
            self._take(arrival)
            if arrival.alive is not None:
                if arrival.alive and was == 0 and self._responding.get(name, 0) > 0:
                    LOG.warning("%s: the responder is back; sending %s again", name, cid)
                    self._put(message)
                continue
            if len(self._pending) == before:
                continue
            got, own = self._pending[-1]
            if isinstance(got, Reply) and got.correlation_id == cid and not own:
                check_reply(message, got)
                return got  # (and delivered to this bus's subscribers in its turn)
            if isinstance(got, Request) and not own and type(got) in self._responders:
                self._answer_remote(got)


def free_endpoint() -> str:
    """A loopback TCP endpoint on a port free now (for tests and parallel runs)."""
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"
