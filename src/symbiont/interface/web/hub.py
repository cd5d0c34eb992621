"""The web page's side of a run: every bus message to every browser, and who controls.

``Hub`` lives between two threads: the run's (a bus sink, ``sink``, gives it each message as
it is sent) and the web server's (each browser's websocket ``connect``s, and its actions come
in through ``act``). It keeps the whole conversation so that a browser that connects late,
or reloads, is shown everything from the start; it knows nothing of the terminal. Sensor
readings are the exception (issue 11): they are neither forwarded nor kept one by one, but
given to a ``ReadingsView`` that sends the latest of each sensor at most 4 times a second
(``symbiont.interface.web.readings``), and to a browser when it connects.

Control (Section 4's one human at the cell): the first browser session to connect controls
the run; the same session (a reload: the cookie is kept) still does; another browser is
read-only with a notice until it takes control explicitly, and then every browser is told.
Only the controlling session's actions reach the run, through the ``Inbox`` of the run's
thread; what they do there is ``WebHuman``'s.
"""

from __future__ import annotations

import asyncio
import json
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from symbiont.bus.messages import Message, SensorReading, to_json
from symbiont.interface.web.readings import ReadingsView
from symbiont.monitoring.intake import DEFAULT_STALE_S

Action = dict[str, Any]


@dataclass(slots=True)
class _Client:
    session: str
    loop: asyncio.AbstractEventLoop
    queue: asyncio.Queue[str]


class Hub:
    """The messages of one run and the browsers watching it (see the module docstring)."""

    def __init__(self, config: dict[str, Any], bench: bool = False) -> None:
        self.config = config
        """What the page needs to know of the run beside its messages (job, --human web)."""
        self._lock = threading.Lock()
        self._frames: list[str] = []
        self._clients: dict[int, _Client] = {}
        self._next = 0
        self.controller: str | None = None
        self.on_action: Callable[[str, Action], None] | None = None
        """Called (on the server's thread) with the controlling session's actions."""
        self.closed = threading.Event()
        """Set when the controlling browser closes the finished run."""
        self.finished = False
        self.files: dict[str, str] = {}
        """The run's files the page links to, by kind (report, gantt, log): their paths."""
        self.bench = bench
        self.acks: dict[int, float] = {}
        """With ``bench``: when each message's ``_ack`` came back (``time.perf_counter``)."""
        self.readings = ReadingsView(self._send_all, config.get("stale_s") or DEFAULT_STALE_S)
        """The sensors' latest readings, sent throttled (not kept among the frames)."""

    # -- from the run's thread ---------------------------------------------------------------

    def sink(self, message: Message) -> None:
        """A bus sink: pass every message to every browser; a reading to the readings view."""
        if isinstance(message, SensorReading):
            self.readings.take(message)
            return
        self.readings.seen(message.time_s)
        self.broadcast(to_json(message))

    def broadcast(self, frame: str, keep: bool = True) -> None:
        """Send ``frame`` to every browser, and keep it for those that connect later (not
        with ``keep=False``: to the browsers connected now only)."""
        with self._lock:
            if keep:
                self._frames.append(frame)
            clients = list(self._clients.values())
        for c in clients:
            c.loop.call_soon_threadsafe(c.queue.put_nowait, frame)

    def _send_all(self, frame: str) -> None:
        """Send ``frame`` to the browsers connected now, without keeping it."""
        self.broadcast(frame, keep=False)

    def finish(self, summary: dict[str, Any]) -> None:
        """The run ended: show its last readings, its summary (and the links to its files)."""
        self.finished = True
        self.readings.flush()
        self.broadcast(json.dumps({"ui": "summary", "summary": summary, "files": self.files}))

    def stop(self) -> None:
        """The page is no longer served: the readings view's thread ends."""
        self.readings.stop()

    # -- from the server's thread ------------------------------------------------------------

    def connect(
        self, session: str, loop: asyncio.AbstractEventLoop
    ) -> tuple[int, asyncio.Queue[str]]:
        """A browser's websocket opened: its id and the queue of frames to send it, starting
        with a hello and everything sent so far."""
        q: asyncio.Queue[str] = asyncio.Queue()
        with self._lock:
            if self.controller is None:
                self.controller = session
            cid = self._next
            self._next += 1
            q.put_nowait(self._hello(session))
            for f in self._frames:
                q.put_nowait(f)
            readings = self.readings.frame()
            if readings is not None:
                q.put_nowait(readings)
            self._clients[cid] = _Client(session, loop, q)
        return cid, q

    def disconnect(self, cid: int) -> None:
        with self._lock:
            self._clients.pop(cid, None)

    def _hello(self, session: str) -> str:
        return json.dumps(
            {
                "ui": "hello",
                "config": self.config,
                "control": self._control_for(session),
                "files": self.files if self.finished else {},
            }
        )

    def _control_for(self, session: str) -> dict[str, Any]:
        return {"you": self.controller == session, "session": session[:8]}

    def take_control(self, session: str) -> bool:
        """``session`` takes control from whoever had it; every browser is told."""
        with self._lock:
            if self.controller == session:
                return False
            self.controller = session
            clients = list(self._clients.values())
        for c in clients:
            frame = json.dumps({"ui": "control", "control": self._control_for(c.session)})
            c.loop.call_soon_threadsafe(c.queue.put_nowait, frame)
        return True

    def notify(self, session: str, text: str) -> None:
        """Tell one session's browsers something (an action refused)."""
        frame = json.dumps({"ui": "notice", "text": text})
        with self._lock:
            clients = [c for c in self._clients.values() if c.session == session]
        for c in clients:
            c.loop.call_soon_threadsafe(c.queue.put_nowait, frame)

    def act(self, session: str, action: Action) -> None:
        """An action from a browser: only the controlling session's go on to the run."""
        kind = action.get("action")
        if kind == "_ack":  # the page rendered these (benchmarks/web.py)
            if self.bench:
                now = time.perf_counter()
                for seq in action.get("seqs", ()):
                    self.acks.setdefault(int(seq), now)
            return
        if kind == "take-control":
            if self.take_control(session) and self.on_action is not None:
                self.on_action(session, action)
            return
        if self.controller != session:
            self.notify(session, "this browser is read-only: another one controls the run")
            return
        if kind == "close":
            if self.finished:
                self.closed.set()
            else:
                self.notify(session, "the run has not ended yet")
            return
        if self.on_action is not None:
            self.on_action(session, action)
