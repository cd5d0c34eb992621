"""Fault scenarios: what goes wrong in the simulated cell, and what the human answers.

A scenario file (TOML) injects faults into the simulated world and scripts the human::

    [[faults]]
    kind = "drop"          # drop the grasped object ...
    step = 12              # ... during plan step 12 (Appendix B numbering) ...
    at = 0.5               # ... halfway through the subtask that holds it (default 0.5)

    [[faults]]
    kind = "drop"
    action = "Move_Arm"    # or: during any Move_Arm, with this probability
    probability = 0.05

    [[faults]]
    kind = "miss"          # a Grasp that reports success but holds nothing
    step = 24              # (or action = "Grasp", probability = ...)

    [[faults]]
    kind = "slow"          # a resource runs slow by a factor
    resource = "robot"
    factor = 3.0

    [[faults]]
    kind = "stuck"         # a sensor that sticks at its value from plan step 30 on
    sensor = "tactile"     # kind = "noise" adds Gaussian noise of sigma instead
    step = 30

    [human]
    answers = ["replan"]   # the human's answers to problems, in order (3.2.1)
    default = "replan"     # once the answers run out

Plan steps count the actions of the plan as first made (the faults of a replanned remainder
are drawn by ``action`` and ``probability``).
"""

from __future__ import annotations

import random
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

from symbiont.bus.bus import Bus
from symbiont.bus.messages import (
    DECISIONS,
    SIMULATED_CELL,
    Dispatch,
    FaultInjected,
    HumanDecisionRequested,
    PlanReady,
    SubtaskCompleted,
    SubtaskInterrupted,
)
from symbiont.errors import JobFileError
from symbiont.execution.cell import Scheduler, SimulatedResource, SimulatedWorld
from symbiont.language.lexer import Source
from symbiont.schema import (
    FRACTION,
    NON_NEGATIVE,
    POSITIVE,
    PROBABILITY,
    Key,
    Range,
    read_table,
    unknown_name,
)
from symbiont.tomlfile import TomlFile

FAULT_KINDS = ("drop", "miss", "slow", "stuck", "noise")


@dataclass(frozen=True, slots=True)
class Fault:
    """One fault to inject."""

    kind: str
    step: int | None = None
    """Plan step (1-based, the first plan's numbering) during which it happens."""
    action: str | None = None
    """Or any subtask holding this action, with ``probability``."""
    probability: float = 1.0
    at: float = 0.5
    """When in the subtask, as a fraction of its duration."""
    resource: str | None = None
    factor: float = 1.0
    sensor: str | None = None
    sigma: float = 0.0


@dataclass(frozen=True, slots=True)
class Scenario:
    faults: tuple[Fault, ...] = ()
    answers: tuple[str, ...] = ()
    default_answer: str = "replan"
    source: str = ""
    notes: tuple[str, ...] = field(default=())
    places: tuple[Mapping[str, tuple[str, int, int]], ...] = ()
    """Where each key of each fault is written, for ``check_scenario``."""


# The keys of a scenario file, declared once (symbiont.schema; docs/input-checks.md).
FAULT_KEYS = (
    Key("kind", "string", "what goes wrong", required=True, choices=FAULT_KINDS),
    Key("step", "integer", "the plan step (1-based) during which it happens", range=Range(1)),
    Key("action", "string", "or: during any subtask holding this action"),
    Key("probability", "number", "the chance per such subtask", default=1.0, range=PROBABILITY),
    Key("at", "number", "when in the subtask, a fraction of it", default=0.5, range=FRACTION),
    Key("resource", "string", "the resource that runs slow"),
    Key("factor", "number", "how many times slower", default=1.0, range=POSITIVE),
    Key("sensor", "string", "the sensor that sticks or is noisy"),
    Key("sigma", "number", "the noise's standard deviation", default=0.0, range=NON_NEGATIVE),
)
TOP_KEYS = (
    Key("faults", "tables", "the faults to inject", default=[]),
    Key("human", "table", "the human's scripted answers", default={}),
)
HUMAN_KEYS = (
    Key("answers", "strings", "the human's answers to problems, in order", default=[]),
    Key("default", "string", "the answer once they run out", default="replan", choices=DECISIONS),
)
_NEEDS = {"slow": "resource", "stuck": "sensor", "noise": "sensor"}


def read_scenario(path: Path) -> Scenario:
    """Read a scenario file; a malformed one is a placed one-line ``JobFileError``."""
    return parse_scenario(Source.read(path, JobFileError))


def parse_scenario(source: Source) -> Scenario:
    """A scenario from its text; every key checked against its declaration."""
    toml = TomlFile(source, JobFileError)
    top = read_table(toml, (), toml.data, TOP_KEYS)
    faults: list[Fault] = []
    places: list[dict[str, tuple[str, int, int]]] = []
    for i, entry in enumerate(top["faults"]):
        path = ("faults", i)
        values = read_table(toml, path, entry, FAULT_KEYS, "[[faults]]")
        kind = values["kind"]
        needs = _NEEDS.get(kind, "step or action")
        if kind in _NEEDS and values[_NEEDS[kind]] is None:
            raise toml.error(path, f"expected {needs} in a {kind!r} fault, found none")
        if kind in ("drop", "miss") and values["step"] is None and values["action"] is None:
            raise toml.error(path, f"expected step or action in a {kind!r} fault, found neither")
        places.append(
            {k: (source.name, *source.place(toml.places.value((*path, k)))) for k in entry}
        )
        faults.append(Fault(**{k: v for k, v in values.items() if v is not None}))
    human = read_table(toml, ("human",), top["human"], HUMAN_KEYS, "[human]")
    for j, a in enumerate(human["answers"]):
        if a not in DECISIONS:
            raise toml.error(
                ("human", "answers", j),
                f"expected one of {', '.join(map(repr, DECISIONS))} for answers, found {a!r}",
            )
    return Scenario(
        tuple(faults), tuple(human["answers"]), human["default"], source.name, (), tuple(places)
    )


def check_scenario(
    scenario: Scenario,
    plan_steps: int,
    sensors: Iterable[str] = (),
    resources: Iterable[str] = (),
    actions: Iterable[str] = (),
) -> None:
    """Every fault's ``step`` within the plan of ``plan_steps`` actions, and its sensor,
    resource and action names known; else the error at the key's place. A scenario belongs
    to one run, so an unknown name is an error (``symbiont.schema.unknown_name``)."""
    known = {"sensor": set(sensors), "resource": set(resources), "action": set(actions)}
    for fault, places in zip(scenario.faults, scenario.places, strict=False):
        if fault.step is not None and fault.step > plan_steps:
            name, line, col = places["step"]
            raise JobFileError(
                name,
                line,
                col,
                f"expected a plan step in [1, {plan_steps}] for step, found {fault.step}"
                f" (the plan has {plan_steps} actions)",
            )
        for key, names in known.items():
            value = getattr(fault, key)
            if value is not None and names and value not in names:
                name, line, col = places[key]
                raise JobFileError(name, line, col, unknown_name(value, names, key))


@dataclass(slots=True)
class FaultEvent:
    """A fault as it happened: when, in which subtask, what."""

    time_s: float
    kind: str
    subtask_id: int
    detail: str


class FaultInjector:
    """Changes the simulated world (and sensors, and resources) as the scenario says.

    It watches Dispatch: a fault whose ``step`` the subtask covers (in the first plan's
    numbering) or whose ``action`` the subtask holds (drawn with ``probability``) happens
    ``at`` of the subtask's expected time, if the subtask is still running then.
    """

    def __init__(
        self,
        scenario: Scenario,
        bus: Bus,
        scheduler: Scheduler,
        world: SimulatedWorld,
        sensors: object,
        resources: Mapping[str, SimulatedResource],
        rng: random.Random,
        actions: Iterable[str] = (),
    ) -> None:
        self.scenario, self.bus, self.scheduler = scenario, bus, scheduler
        self.actions = tuple(actions)
        self.resource_names = tuple(resources)
        self.world, self.sensors, self.rng = world, sensors, rng
        self.steps: dict[int, range] = {}
        self.running: int | None = None
        self.dispatch: Dispatch | None = None
        self.misses: set[int] = set()
        self.events: list[FaultEvent] = []
        self.failed_to_happen: list[str] = []
        """The scenario's faults that were due and did not happen, each with why (a drop
        with nothing held, a subtask that ended first): a run never lets a user think a
        fault was handled that never was (issue 10)."""
        self._published = 0
        self.done_once: set[int] = set()
        for i, f in enumerate(scenario.faults):
            if f.kind == "slow" and f.resource is not None and f.resource in resources:
                resources[f.resource].slowness = f.factor
                self.events.append(FaultEvent(0.0, "slow", 0, f"{f.resource} x{f.factor:g}"))
            if f.kind in ("stuck", "noise") and f.step is None:
                self._sensor_fault(f, 0)
                self.done_once.add(i)
        bus.subscribe(PlanReady, self.plan_ready)
        bus.subscribe(Dispatch, self.dispatched)
        bus.subscribe(SubtaskCompleted, self.completed)
        bus.subscribe(SubtaskInterrupted, self.completed_or_stopped)

    def plan_ready(self, m: PlanReady) -> None:
        """The first plan: the steps each subtask covers (``step = 12``); a fault placed at
        a step the plan does not have is bad input, found when the run starts."""
        if self.steps:
            return
        first = 1
        for s in m.task_tree.subtasks:
            self.steps[s.id] = range(first, first + len(s.elements))
            first += len(s.elements)
        model = getattr(self.sensors, "model", None)
        sensors = [s.name for s in model.sensors] if model is not None else []
        check_scenario(self.scenario, first - 1, sensors, self.resource_names, self.actions)

    def _applies(self, i: int, f: Fault, d: Dispatch) -> bool:
        if f.step is not None:
            return i not in self.done_once and f.step in self.steps.get(d.subtask_id, ())
        if f.action is not None:
            holds = any(e.split("(", 1)[0] == f.action for e in d.elements)
            return holds and self.rng.random() < f.probability
        return False

    def publish(self) -> None:
        """Tell everyone of the faults that happened since the last call (the log's record)."""
        for e in self.events[self._published :]:
            self.bus.publish(
                FaultInjected(
                    time_s=e.time_s,
                    sender=SIMULATED_CELL,
                    kind=e.kind,
                    subtask_id=e.subtask_id,
                    detail=e.detail,
                )
            )
        self._published = len(self.events)

    def dispatched(self, d: Dispatch) -> None:
        self.publish()  # a slow resource, from the start
        self.running = d.subtask_id
        self.dispatch = d
        for i, f in enumerate(self.scenario.faults):
            if f.kind in ("slow",) or not self._applies(i, f, d):
                continue
            if f.step is not None:
                self.done_once.add(i)
            if f.kind == "miss":
                self.misses.add(d.subtask_id)
                self.events.append(FaultEvent(self.scheduler.clock.now(), "miss", d.subtask_id, ""))
            elif f.kind == "drop":
                self._drop_later(d, f)
            else:
                self._sensor_fault(f, d.subtask_id)
        self.publish()

    def _drop_later(self, d: Dispatch, f: Fault) -> None:
        what = f"the drop at {f.at:g} of subtask {d.subtask_id}" + (
            f" (step {f.step})" if f.step is not None else ""
        )

        self.scheduler.after(max(0.0, f.at) * d.expected_s, partial(self._drop, d, what))

    def _drop(self, d: Dispatch, what: str) -> None:
        if self.running != d.subtask_id:
            self.failed_to_happen.append(f"{what} did not happen: the subtask ended first")
            return
        held = self.world.drop()
        if held is None:
            self.failed_to_happen.append(f"{what} did not happen: nothing was held")
            return
        now = self.scheduler.clock.now()
        self.events.append(FaultEvent(now, "drop", d.subtask_id, f"dropped({held})"))
        self.publish()

    def not_happened(self) -> list[str]:
        """The faults due that did not happen, and the step faults never reached (the plan
        was revised, or the run ended, before their step)."""
        out = list(self.failed_to_happen)
        for i, f in enumerate(self.scenario.faults):
            if f.step is not None and i not in self.done_once:
                out.append(f"the {f.kind} at step {f.step} did not happen: its step never ran")
        return out

    def _sensor_fault(self, f: Fault, subtask_id: int) -> None:
        now = self.scheduler.clock.now()
        if f.kind == "stuck":
            self.sensors.stick(f.sensor)  # type: ignore[attr-defined]
        else:
            self.sensors.add_noise(f.sensor, f.sigma)  # type: ignore[attr-defined]
        self.events.append(FaultEvent(now, f.kind, subtask_id, str(f.sensor)))

    def completed(self, m: SubtaskCompleted) -> None:
        if self.running == m.subtask_id:
            self.running = None

    def completed_or_stopped(self, m: SubtaskInterrupted) -> None:
        if self.running == m.subtask_id:
            self.running = None

    def missed(self, subtask_id: int) -> bool:
        """Whether this subtask's grasp misses (its effects on grasping do not happen)."""
        if subtask_id in self.misses:
            self.misses.discard(subtask_id)
            return True
        return False


class ScriptedHuman:
    """The human's answers from the scenario, in order, then the default (3.2.1)."""

    def __init__(self, scenario: Scenario) -> None:
        self.answers = list(scenario.answers)
        self.default = scenario.default_answer

    def __call__(self, request: HumanDecisionRequested) -> str:
        return self.answers.pop(0) if self.answers else self.default
