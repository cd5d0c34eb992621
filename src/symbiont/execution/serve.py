"""One module of the cell in a process of its own: ``symbiont serve robot JOB --bus zenoh``.

The run's process (``symbiont run JOB --bus zenoh --external robot``) leaves the named
resource out of its simulated cell; this process plays it: it answers the ``Dispatch``es
for its resource with ``SubtaskStarted`` and ``SubtaskCompleted`` (``SimulatedResource``),
drawing each attempt from the same seed it would have had in the run's process
(``resource_seeds``), and follows the executive's clock (``ClockFollower``). The effects of
its subtasks on the true world happen in the cell, which stays in the run's process.
"""

from __future__ import annotations

import random
from collections.abc import Callable

from symbiont.allocation.resources import Resources
from symbiont.bus.clock import VirtualClock
from symbiont.bus.errors import BusError
from symbiont.bus.messages import JobAborted, JobCompleted, Message
from symbiont.bus.zenoh import ZenohBus
from symbiont.execution.cell import Scheduler, SimulatedResource
from symbiont.execution.run import resource_seeds
from symbiont.execution.sync import ClockFollower


def serve_resource(
    bus: ZenohBus,
    resources: Resources,
    name: str,
    seed: int = 0,
    *,
    say: Callable[[str], None] = lambda _: None,
    idle_rounds: int | None = None,
) -> str:
    """Play resource ``name`` on ``bus`` until the job ends; how it ended, in a line.

    ``idle_rounds`` stops after that many 50 ms waits with nothing arriving (for tests);
    ``None`` serves until the job ends.
    """
    chosen = [r for r in resources if r.name == name]
    if not chosen:
        raise BusError(f"no resource {name!r} in the job (resources: {', '.join(resources.names)})")
    clock = VirtualClock()
    scheduler = Scheduler(clock, bus)
    seeds = resource_seeds(resources, random.Random(seed))
    ended: list[Message] = []

    def follow(m: Message) -> None:  # the executive's clock: its messages say what time it is
        if m.time_s > clock.now():
            clock.advance_to(m.time_s)
        if isinstance(m, JobCompleted | JobAborted):
            ended.append(m)

    bus.subscribe(Message, follow)
    SimulatedResource(chosen[0], bus, scheduler, random.Random(seeds[name]), lambda _: None)
    follower = ClockFollower(bus, scheduler, (name,))
    bus.announce(name)
    say(f"{name}: serving on {bus.describe()}")
    quiet = 0
    while not ended and not follower.ended:
        before = bus.arrived + len(follower.controls)
        follower.step()
        quiet = 0 if bus.arrived + len(follower.controls) != before else quiet + 1
        if idle_rounds is not None and quiet >= idle_rounds:
            return f"{name}: nothing arrived for a while; stopping"
    for _ in range(40):  # "over" may overtake the last messages (another key): take them in
        if ended:
            break
        bus.wait(0.05)
        bus.run_until_idle()
    end = ended[0] if ended else None
    if isinstance(end, JobCompleted):
        return f"{name}: job completed at {end.time_s:.1f} s"
    if isinstance(end, JobAborted):
        return f"{name}: job aborted: {end.reason}"
    return f"{name}: the run ended"
