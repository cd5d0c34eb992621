"""One clock across processes: the executive's barrier (issue 11, settled; Section 4).

In virtual time the clock belongs to the executive. Before it moves, every process must be
quiescent at the current instant: the executive's process (``ClockMaster``) sends a barrier,
and every other process (``ClockFollower``) answers it once it has delivered all it received
and sent, with what it has seen and when its next timed event is due. When they agree --
every process has received every message any process sent -- the master moves the clock to
the earliest next event of any process, telling the others to run theirs (``advance``). A
run is thus the same whatever the transport: nothing happens at an instant until everything
of the instant before has been seen everywhere. While a module the run needs is gone, the
clock stands still.

Control messages travel on ``symbiont/<cell>/@clock/{barrier,quiescent,advance,over}`` as
JSON: ``{"round": N}``, ``{"round": N, "bus": ID, "modules": [...], "sent": S, "seen": {ID:
SEQ}, "next": T|null}``, ``{"t": T}``, ``{}``: each bus numbers the messages it sends (the
sample's attachment ``ID:SEQ``), and the instant is over when every process has seen the
latest message of every other.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from symbiont.bus.zenoh import ZenohBus
from symbiont.execution.cell import Scheduler


class ClockMaster:
    """The executive's side of the barrier, for ``Scheduler.run(sync=...)``."""

    def __init__(
        self,
        bus: ZenohBus,
        external: frozenset[str],
        over: Callable[[], bool],
        rounds: int = 400,
    ) -> None:
        self.bus = bus
        self.external = external
        self._over = over
        self.rounds = rounds
        self.number = 0
        self.replies: dict[str, dict[str, Any]] = {}
        bus.on_control(self._control)

    def _control(self, name: str, data: dict[str, Any]) -> None:
        if name == "quiescent" and data.get("round") == self.number:
            self.replies[str(data.get("bus"))] = data

    def over(self) -> bool:
        if self._over():
            self.bus.put_control("over", {})
            return True
        return False

    def missing(self) -> frozenset[str]:
        return self.external - self.bus.present()

    def round(self) -> tuple[bool, float | None]:
        if self.missing():
            self.bus.wait(0.05)
            return False, None
        self.number += 1
        self.replies = {}
        self.bus.put_control("barrier", {"round": self.number})
        for _ in range(self.rounds):
            covered = {m for r in self.replies.values() for m in r.get("modules", ())}
            if covered >= self.external or self.missing():
                break
            self.bus.wait(0.005)
        covered = {m for r in self.replies.values() for m in r.get("modules", ())}
        if not covered >= self.external or self.bus.pending:
            return False, None
        if not self._everything_seen():
            return False, None  # messages still on their way somewhere: ask again
        times = [float(r["next"]) for r in self.replies.values() if r.get("next") is not None]
        return True, min(times) if times else None

    def advance(self, t: float) -> None:
        self.bus.put_control("advance", {"t": t})

    def _everything_seen(self) -> bool:
        """Every process has seen the latest message of every other (by sequence numbers).

        A process that joined late (a restarted robot) has not seen what was sent before it
        came: a sender it has heard nothing from yet is not waited for.
        """
        sent = {
            self.bus.id: self.bus.sent,
            **{r["bus"]: int(r["sent"]) for r in self.replies.values()},
        }
        views = {
            self.bus.id: self.bus.last_seq,
            **{r["bus"]: r["seen"] for r in self.replies.values()},
        }
        for viewer, seen in views.items():
            for sender, count in sent.items():
                if sender == viewer or count == 0:
                    continue
                got = seen.get(sender)
                if got is not None and int(got) != count:
                    return False
                if got is None and viewer == self.bus.id:
                    return False  # the master hears every process from its start
        return True


class ClockFollower:
    """A module process's side: answer barriers when quiescent, run events when told."""

    def __init__(self, bus: ZenohBus, scheduler: Scheduler, modules: tuple[str, ...]) -> None:
        self.bus = bus
        self.scheduler = scheduler
        self.modules = modules
        self.controls: list[tuple[str, dict[str, Any], int]] = []
        """The master's control messages not yet followed, each with the count of events
        set when it arrived (an advance runs only those: ``Scheduler.run_due``)."""
        self.ended = False
        bus.on_control(lambda name, data: self.controls.append((name, data, scheduler.events_set)))

    def step(self, timeout: float = 0.05) -> None:
        """Take in what arrived, deliver it, and follow the master's control messages."""
        self.bus.wait(timeout)
        self.bus.run_until_idle()
        while self.controls:
            name, data, set_by = self.controls.pop(0)
            if name == "advance":
                self.scheduler.run_due(float(data["t"]), set_by)
            elif name == "barrier":
                self.bus.run_until_idle()
                self.bus.put_control(
                    "quiescent",
                    {
                        "round": data["round"],
                        "bus": self.bus.id,
                        "modules": list(self.modules),
                        "sent": self.bus.sent,
                        "seen": self.bus.last_seq,
                        "next": self.scheduler.next_time(),
                    },
                )
            elif name == "over":
                self.ended = True
