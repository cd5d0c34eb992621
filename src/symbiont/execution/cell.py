"""The simulated cell: a discrete-event scheduler, the true world, and simulated resources.

The hardware stands behind small interfaces with a simulator beside them (STYLE): a
``Resource`` performs a dispatched subtask and reports on the bus; ``SimulatedResource``
draws each attempt's duration from the resource's capability parameters -- Normal(mean_s,
spread_s²), clipped at a tenth of the mean, the family capability learning estimates
(``allocation/posterior.py``) -- and its success from the probability of success, seeded,
and retries a failed attempt, as the DTA's expected times assume. ``SimulatedWorld`` holds
the true state of the cell -- what later fault injection changes and simulated sensors
read; it is not the world model, which the modules keep from what they are told.

Time is virtual by default: ``Scheduler`` runs timed events in order, jumping the clock from
one to the next, so a whole job takes milliseconds; with a ``RealClock`` it waits for each.
"""

from __future__ import annotations

import heapq
import queue
import random
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import partial
from typing import Protocol

from symbiont.allocation.resources import Capability, Resource
from symbiont.bus.bus import Bus, Transport
from symbiont.bus.clock import Clock
from symbiont.bus.messages import Dispatch, SubtaskCompleted, SubtaskInterrupted, SubtaskStarted
from symbiont.language.terms import Condition
from symbiont.planning.steps import apply_lists
from symbiont.planning.world import WorldModel


class Inbox:
    """What comes into a run from outside it (a person's Done at a web page, their answer):
    callbacks posted from any thread, run on the run's own thread by the ``Scheduler`` or by
    whoever waits for an answer there. The bus stays single-threaded."""

    def __init__(self) -> None:
        self._queue: queue.SimpleQueue[Callable[[], None]] = queue.SimpleQueue()

    def post(self, callback: Callable[[], None]) -> None:
        """Run ``callback`` on the run's thread (safe from any thread)."""
        self._queue.put(callback)

    def wait(self, timeout: float | None) -> Callable[[], None] | None:
        """The next posted callback, waiting up to ``timeout`` seconds (None: for ever)."""
        try:
            if timeout is None:
                while True:  # in slices, so that a signal is handled while nothing comes
                    try:
                        return self._queue.get(timeout=0.5)
                    except queue.Empty:
                        continue
            return self._queue.get(timeout=max(0.0, timeout)) if timeout > 0 else None
        except queue.Empty:
            return None

    def drain(self) -> int:
        """Run every callback posted so far; how many ran."""
        n = 0
        while True:
            try:
                callback = self._queue.get_nowait()
            except queue.Empty:
                return n
            callback()
            n += 1


def _nothing() -> None:
    """No deadline to act on."""


class Scheduler:
    """Timed callbacks over one clock; the bus is drained before each next event.

    With an ``Inbox`` the run also takes what comes from outside: while a resource ``hold``s
    the run (a person performing a subtask), it waits for the inbox rather than ending, and
    it wakes for the inbox while it waits for the next timed event on the wall clock.

    An event of the cell itself (``cell=True``: a resource finishing, a fault) is told
    from the modules' timers: when the process that runs the modules dies, the cell goes
    on (``run_cell``) and their timers die with it.
    """

    def __init__(self, clock: Clock, bus: Transport, inbox: Inbox | None = None) -> None:
        self.clock = clock
        self.bus = bus
        self.inbox = inbox
        self.holds = 0
        self._queue: list[tuple[float, int, bool, Callable[[], None]]] = []
        self._order = 0
        """Events due at one time run in the order they were set (a plain int: it pickles)."""
        self.stopped = False
        self.deadline: float | None = None
        """Simulated time past which ``on_deadline`` is called, once (issue 15)."""
        self.on_deadline: Callable[[], None] = _nothing

    def at(self, t: float, callback: Callable[[], None], cell: bool = False) -> None:
        if not self.stopped:
            self._push(t, cell, callback)

    def _push(self, t: float, cell: bool, callback: Callable[[], None]) -> None:
        self._order += 1
        heapq.heappush(self._queue, (t, self._order, cell, callback))

    def stop(self) -> None:
        """End the run: every event still waiting is dropped, no new one is kept, nothing
        outside is waited for (the job was aborted: nothing may go on running, issue 15)."""
        self.stopped = True
        self.holds = 0
        self._queue.clear()

    def after(self, delay: float, callback: Callable[[], None], cell: bool = False) -> None:
        self.at(self.clock.now() + delay, callback, cell)

    def hold(self) -> None:
        """Something outside the run will post to the inbox: do not end before it does."""
        self.holds += 1

    def release(self) -> None:
        self.holds = max(0, self.holds - 1)

    def next_time(self) -> float | None:
        """When the next timed event is due; ``None`` if there is none."""
        return self._queue[0][0] if self._queue else None

    def run_next(self) -> None:
        """Advance the clock to the next event and run it."""
        t, _, cell, callback = heapq.heappop(self._queue)
        if self.deadline is not None and t > self.deadline:
            self.clock.advance_to(max(self.deadline, self.clock.now()))
            self.deadline = None
            self._push(t, cell, callback)
            self.on_deadline()
            return
        self.clock.advance_to(max(t, self.clock.now()))
        callback()

    @property
    def events_set(self) -> int:
        """How many events have been set so far (each event's number is its order)."""
        return self._order

    def run_due(self, t: float, set_by: int | None = None) -> None:
        """Advance the clock to ``t``, running every event due by then (and its messages);
        with ``set_by``, only the events among the first ``set_by`` set (``events_set``).

        A follower of the clock across processes (``execution.sync``) passes the count at
        the moment the master's advance reached it: an event set since for the same
        instant (``after(0.0, ...)``: "once the instant's messages are in") waits for the
        next advance, which comes only when every process is quiescent again. Run now, it
        would see only what had reached this process so far -- a sensor reading taken
        before the cell changed, not the one taken after (issue 11).
        """
        last = self._order if set_by is None else set_by
        later = []
        while self._queue and self._queue[0][0] <= t:
            if self._queue[0][1] > last:
                later.append(heapq.heappop(self._queue))
                continue
            self.run_next()
            self.bus.run_until_idle()
        for event in later:
            heapq.heappush(self._queue, event)
        self.clock.advance_to(max(t, self.clock.now()))

    def step(self, stop: Callable[[], bool] | None = None) -> bool:
        """Run the next event (after waiting for its time); ``False`` when there is none.

        With a real clock the wait is in slices of at most 0.1 s of wall time, and
        ``stop()`` returning true ends it early (the event stays queued): a second Ctrl-C
        does not wait for the subtask to end."""
        if not self._queue:
            return False
        t = self._queue[0][0]
        if stop is not None and not getattr(self.clock, "virtual", False):
            speed = getattr(self.clock, "speed", 1.0)
            while self.clock.now() < t:
                if stop():
                    return True
                self.clock.advance_to(min(t, self.clock.now() + 0.1 * speed))
        self.run_next()
        return True

    def run(
        self,
        limit: int = 10_000_000,
        sync: Barrier | None = None,
        stop: Callable[[], bool] | None = None,
        safe_point: Callable[[], None] | None = None,
    ) -> None:
        """Deliver messages and run events until nothing is left to do, or ``stop()``
        (checked before each event, with the bus drained: a safe point, where
        ``safe_point()`` is called too -- a checkpoint may be taken there).

        With ``sync`` (modules in other processes, ``symbiont.execution.sync``) the clock
        moves only past instants at which every process is quiescent, to the earliest next
        event of any of them, and the run goes on until ``sync`` says it is over.
        """
        for _ in range(limit):
            self.bus.run_until_idle()
            if self.stopped or (stop is not None and stop()):
                return
            if safe_point is not None:
                safe_point()
            if self.inbox is not None and self._from_outside():
                continue
            if sync is None:
                if not self._queue:
                    return
                self.step(stop)
                continue
            if sync.over():
                return
            quiescent, remote = sync.round()
            if not quiescent:
                continue
            local = self.next_time()
            if remote is not None and (local is None or remote <= local):
                sync.advance(remote)
                self.clock.advance_to(max(remote, self.clock.now()))
            elif local is not None:
                self.run_next()
            else:
                self.bus.wait(0.05)  # nothing due anywhere: a module is gone, or a person asked
        raise RuntimeError(f"the simulation did not settle in {limit} events")

    def _from_outside(self) -> bool:
        """Run what came in; else wait for it until the next timed event is due. Whether
        anything ran (the caller then delivers its messages first)."""
        assert self.inbox is not None
        if self.inbox.drain():
            return True
        if not self._queue:
            if not self.holds:
                return False
            callback = self.inbox.wait(None)
        else:
            until = getattr(self.clock, "wall_seconds_until", None)
            delay = until(self._queue[0][0]) if until is not None else 0.0
            callback = self.inbox.wait(min(delay, 3600.0)) if delay > 0 else None
        if callback is None:
            return False
        callback()
        return True

    def run_cell(self, until: float) -> None:
        """The modules are gone: run the cell's own events due by ``until`` and drop the
        modules' timers due by then (nothing of theirs runs while they are down)."""
        while self._queue and self._queue[0][0] <= until:
            t, _, cell, callback = heapq.heappop(self._queue)
            if cell:
                self.clock.advance_to(max(t, self.clock.now()))
                callback()
        self.clock.advance_to(max(until, self.clock.now()))


class Barrier(Protocol):
    """The clock barrier across processes, as the executive's scheduler uses it."""

    def over(self) -> bool:
        """Whether the run has ended."""
        ...

    def round(self) -> tuple[bool, float | None]:
        """Whether every process is quiescent now, and the earliest next event elsewhere."""
        ...

    def advance(self, t: float) -> None:
        """Tell the other processes to run their events due by ``t``."""
        ...


Changed = Callable[[tuple[str, ...], tuple[str, ...], str], None]
"""Told ``(added, deleted, cause)`` of each change of the true world (``CellChanged``)."""


class SimulatedWorld:
    """The true state of the cell, which the subtasks change as they are done.

    ``on_change``, when set, is told each change (``symbiont.execution.cell_module``: the
    sensor suites of other processes read the world from it)."""

    def __init__(self, state: Iterable[Condition]) -> None:
        self.true_state = WorldModel(state)
        self.on_change: Changed | None = None

    def perform(
        self,
        delete_list: Iterable[Condition],
        add_list: Iterable[Condition],
        cause: str = "effects",
    ) -> None:
        """A subtask succeeded: its effects happen in the world (2.3.2's semantics)."""
        before = self.conditions() if self.on_change is not None else frozenset()
        apply_lists(delete_list, add_list, self.true_state)
        if self.on_change is not None:
            after = self.conditions()
            if after != before:
                self.on_change(tuple(sorted(after - before)), tuple(sorted(before - after)), cause)

    def conditions(self) -> frozenset[str]:
        return frozenset(str(c) for c in self.true_state)

    def drop(self) -> str | None:
        """The grasped object falls: it is no longer grasped and the hand is empty."""
        held = [c for c in self.true_state if c.name == "Grasped" and len(c.args) == 1]
        if not held:
            return None
        self.perform(held, (Condition("Handempty"),), "drop")
        return str(held[0].args[0])


@dataclass(frozen=True, slots=True)
class Drawn:
    """What a resource will do with the subtask it is doing: when it ends, and how."""

    dispatch: Dispatch
    end_s: float
    seconds: float
    success: bool
    outcome: str


@dataclass(frozen=True, slots=True)
class Attempt:
    seconds: float
    success: bool


def draw_attempts(
    capabilities: Iterable[Capability], rng: random.Random, max_attempts: int = 50
) -> list[list[Attempt]]:
    """For each element, its attempts until one succeeds (at most ``max_attempts``)."""
    out = []
    for c in capabilities:
        attempts = []
        for _ in range(max_attempts):
            seconds = max(0.1 * c.mean_s, rng.gauss(c.mean_s, c.spread_s))
            ok = rng.random() < c.p_success
            attempts.append(Attempt(seconds, ok))
            if ok:
                break
        out.append(attempts)
    return out


class SimulatedResource:
    """A human or robot of the simulated cell, answering Dispatch messages for its name.

    It starts at once, takes the drawn time of every attempt of every element, and reports
    SubtaskCompleted; the world changes when the subtask is done (``on_done``).
    """

    def __init__(
        self,
        resource: Resource,
        bus: Bus,
        scheduler: Scheduler,
        rng: random.Random,
        on_done: Callable[[Dispatch], None],
    ) -> None:
        self.resource = resource
        self.bus = bus
        self.scheduler = scheduler
        self.rng = rng
        self.on_done = on_done
        self.slowness = 1.0
        self.current: Dispatch | None = None
        self.drawn: Drawn | None = None
        bus.subscribe(Dispatch, self.handle)
        bus.subscribe(SubtaskInterrupted, self.interrupt)

    def interrupt(self, m: SubtaskInterrupted) -> None:
        if self.current is not None and m.resource == self.name:
            self.current = None  # the scheduled completion is dropped

    @property
    def name(self) -> str:
        return self.resource.name

    def handle(self, d: Dispatch) -> None:
        if d.resource != self.name:
            return
        now = self.scheduler.clock.now()
        self.bus.publish(SubtaskStarted(time_s=now, sender=self.name, subtask_id=d.subtask_id,
                                        resource=self.name))  # fmt: skip
        actions = [action_name(e) for e in d.elements]
        attempts = draw_attempts((self.resource.capability(a) for a in actions), self.rng)
        seconds = self.slowness * sum(a.seconds for element in attempts for a in element)
        tries = sum(len(element) for element in attempts)
        success = all(element[-1].success for element in attempts)
        outcome = "success" if tries == len(actions) else f"success after {tries} attempts"
        if not success:
            outcome = "failure"

        self.current = d
        self.drawn = Drawn(d, now + seconds, seconds, success, outcome)

        self.scheduler.after(seconds, partial(self._done, d, success, seconds, outcome), cell=True)

    def _done(self, d: Dispatch, success: bool, seconds: float, outcome: str) -> None:
        if self.current is not d:
            return
        self.current = None
        if success:
            self.on_done(d)
        self.bus.publish(
            SubtaskCompleted(
                time_s=self.scheduler.clock.now(),
                sender=self.name,
                subtask_id=d.subtask_id,
                resource=self.name,
                actual_s=seconds,
                outcome=outcome,
            )
        )

    def finish_unreported(self) -> Drawn | None:
        """The modules died while this resource was doing its subtask: it finishes it all
        the same (its effects happen in the world at its drawn end), and its report is
        lost. What it did, or ``None`` if it was doing nothing."""
        drawn, d = self.drawn, self.current
        if drawn is None or d is None or drawn.dispatch is not d:
            return None
        self.current = None  # its own report (the ``done`` event) is not sent
        self.scheduler.run_cell(drawn.end_s)
        if drawn.success:
            self.on_done(d)
        return drawn


def action_name(action: str) -> str:
    """The operator name of an action string: ``Find`` of ``Find(Casing1)``."""
    return action.split("(", 1)[0]
