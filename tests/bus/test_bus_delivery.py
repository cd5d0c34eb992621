"""The in-process bus: FIFO delivery without re-entrancy, request/reply, sinks."""

from __future__ import annotations

import pytest
from bus_examples import EXAMPLES, PLAN, TREE

from symbiont.bus.bus import Bus, InProcessBus
from symbiont.bus.errors import BusError, NoResponderError
from symbiont.bus.messages import (
    AllocationProposed,
    AllocationRequested,
    GoalGiven,
    HumanDecision,
    HumanDecisionRequested,
    JobAborted,
    Message,
    PlanFailed,
    PlanReady,
    PlanRequested,
    Reply,
    Request,
    SubtaskCompleted,
    SubtaskStarted,
)


def started(n: int) -> SubtaskStarted:
    return SubtaskStarted(time_s=float(n), sender="robot", subtask_id=n, resource="robot")


def goal(correlation_id: str = "") -> GoalGiven:
    return GoalGiven(
        time_s=0.0, sender="human_interface", correlation_id=correlation_id, job="j", goal=("G",)
    )


def plan_ready(request: Request) -> PlanReady:
    return PlanReady(
        time_s=request.time_s,
        sender="job_planner",
        correlation_id=request.correlation_id,
        plan=PLAN,
        emt=(),
        task_tree=TREE,
    )


def test_the_in_process_bus_is_a_bus() -> None:
    bus: Bus = InProcessBus()
    assert bus is not None


def test_publish_only_enqueues_and_delivery_is_in_order() -> None:
    bus = InProcessBus()
    seen: list[tuple[str, int]] = []
    bus.subscribe(SubtaskStarted, lambda m: seen.append(("first", m.subtask_id)))
    bus.subscribe(SubtaskStarted, lambda m: seen.append(("second", m.subtask_id)))
    for n in (1, 2, 3):
        bus.publish(started(n))
    assert seen == [] and bus.pending == 3
    assert bus.run_until_idle() == 3
    assert seen == [(h, n) for n in (1, 2, 3) for h in ("first", "second")]
    assert bus.pending == 0 and bus.step() is False


def test_a_handlers_messages_come_after_the_current_one_reaches_every_handler() -> None:
    bus = InProcessBus()
    seen: list[str] = []

    def first(m: SubtaskStarted) -> None:
        seen.append(f"first {m.subtask_id}")
        if m.subtask_id == 1:
            bus.publish(started(3))
            seen.append("published 3")

    bus.subscribe(SubtaskStarted, first)
    bus.subscribe(SubtaskStarted, lambda m: seen.append(f"second {m.subtask_id}"))
    bus.publish(started(1))
    bus.publish(started(2))
    bus.run_until_idle()
    assert seen == [
        "first 1",
        "published 3",
        "second 1",
        "first 2",
        "second 2",
        "first 3",
        "second 3",
    ]


def test_delivery_does_not_nest() -> None:
    bus = InProcessBus()
    errors: list[str] = []

    def pump(m: Message) -> None:
        for call in (bus.step, bus.run_until_idle):
            with pytest.raises(BusError, match="deliveries do not nest") as caught:
                call()
            errors.append(str(caught.value))

    bus.subscribe(SubtaskStarted, pump)
    bus.publish(started(1))
    bus.publish(started(2))
    bus.run_until_idle()
    assert len(errors) == 4 and bus.pending == 0


def test_subscribing_to_a_base_type_receives_its_subtypes() -> None:
    bus = InProcessBus()
    everything: list[str] = []
    requests: list[str] = []
    bus.subscribe(Message, lambda m: everything.append(type(m).__name__))
    bus.subscribe(Request, lambda m: requests.append(type(m).__name__))
    bus.respond(GoalGiven, plan_ready)
    bus.publish(started(1))
    bus.request(goal())
    bus.run_until_idle()
    assert everything == ["SubtaskStarted", "GoalGiven", "PlanReady"]
    assert requests == ["GoalGiven"]


def test_subscriptions_change_from_the_next_message() -> None:
    bus = InProcessBus()
    seen: list[str] = []
    cancel: list[object] = []

    def late(m: SubtaskStarted) -> None:
        seen.append(f"late {m.subtask_id}")

    def first(m: SubtaskStarted) -> None:
        seen.append(f"first {m.subtask_id}")
        if m.subtask_id == 1:
            cancel.append(bus.subscribe(SubtaskStarted, late))

    stop_first = bus.subscribe(SubtaskStarted, first)
    bus.publish(started(1))
    bus.publish(started(2))
    bus.run_until_idle()
    assert seen == ["first 1", "first 2", "late 2"]
    stop_first()
    bus.publish(started(3))
    bus.run_until_idle()
    assert seen[-1] == "late 3" and "first 3" not in seen


def test_a_request_gets_its_reply_by_correlation_id() -> None:
    bus = InProcessBus()
    bus.respond(GoalGiven, plan_ready)
    first = bus.request(goal())
    second = bus.request(goal())
    own = bus.request(goal("mine"))
    assert isinstance(first, PlanReady)
    assert (first.correlation_id, second.correlation_id) == (
        "human_interface#1",
        "human_interface#2",
    )
    assert own.correlation_id == "mine"


def test_the_responder_answers_at_once_without_delivering_the_queue() -> None:
    bus = InProcessBus()
    seen: list[str] = []
    bus.subscribe(SubtaskStarted, lambda m: seen.append("delivered"))

    def responder(request: GoalGiven) -> PlanReady:
        seen.append("answered")
        return plan_ready(request)

    bus.respond(GoalGiven, responder)
    bus.publish(started(1))
    bus.request(goal())
    assert seen == ["answered"]
    bus.run_until_idle()
    assert seen == ["answered", "delivered"]


def test_a_handler_may_request_and_the_responder_may_publish() -> None:
    bus = InProcessBus()
    order: list[str] = []
    bus.subscribe(Message, lambda m: order.append(type(m).__name__))

    def responder(request: GoalGiven) -> PlanReady:
        bus.publish(started(9))
        return plan_ready(request)

    bus.respond(GoalGiven, responder)
    bus.subscribe(SubtaskCompleted, lambda m: bus.request(goal()) and None)
    bus.publish(
        SubtaskCompleted(time_s=1, sender="robot", subtask_id=1, resource="robot", actual_s=1)
    )
    bus.run_until_idle()
    assert order == ["SubtaskCompleted", "GoalGiven", "SubtaskStarted", "PlanReady"]


def test_no_responder_is_a_clear_error() -> None:
    bus = InProcessBus()
    bus.respond(GoalGiven, plan_ready)
    with pytest.raises(
        NoResponderError,
        match=r"no responder for PlanRequested \(requests answered on this bus: GoalGiven\)",
    ):
        bus.request(PlanRequested(time_s=0, sender="executive", job="j", goal=("G",), state=()))


def test_a_request_type_has_exactly_one_responder() -> None:
    bus = InProcessBus()
    bus.respond(GoalGiven, plan_ready)
    with pytest.raises(BusError, match="GoalGiven already has a responder"):
        bus.respond(GoalGiven, plan_ready)
    with pytest.raises(BusError, match="JobAborted is not a request type"):
        bus.respond(JobAborted, plan_ready)  # type: ignore[type-var]


def test_a_reply_must_answer_the_request() -> None:
    bus = InProcessBus()
    bus.respond(
        GoalGiven,
        lambda r: PlanFailed(time_s=0, sender="job_planner", correlation_id="other", reason="x"),
    )
    with pytest.raises(BusError, match="answers correlation id 'other', not the request's"):
        bus.request(goal())
    bus.respond(
        AllocationRequested,
        lambda r: HumanDecision(
            time_s=0, sender="dta", correlation_id=r.correlation_id, decision="ignore"
        ),
    )
    with pytest.raises(BusError, match="returned HumanDecision, not AllocationProposed"):
        bus.request(AllocationRequested(time_s=0, sender="executive", task_tree=TREE))


def test_requests_and_replies_are_not_published_alone() -> None:
    bus = InProcessBus()
    for message in EXAMPLES:
        if isinstance(message, Request | Reply):
            with pytest.raises(BusError, match="send it with request"):
                bus.publish(message)
    assert bus.pending == 0


def test_a_request_cycle_is_an_error_not_a_hang() -> None:
    bus = InProcessBus()
    bus.respond(GoalGiven, lambda r: bus.request(goal()))  # type: ignore[arg-type,return-value]
    with pytest.raises(BusError, match="request cycle: GoalGiven is already being answered"):
        bus.request(goal())
    bus.respond(
        HumanDecisionRequested,
        lambda r: HumanDecision(
            time_s=0, sender="h", correlation_id=r.correlation_id, decision="ignore"
        ),
    )
    assert isinstance(
        bus.request(
            HumanDecisionRequested(time_s=0, sender="m", subtask_id=1, resource="r", problem="p")
        ),
        HumanDecision,
    )


def test_sinks_see_every_message_when_sent_in_delivery_order() -> None:
    sunk: list[Message] = []
    bus = InProcessBus(sinks=(sunk.append,))
    late: list[Message] = []
    delivered: list[Message] = []
    bus.subscribe(Message, delivered.append)
    bus.respond(GoalGiven, plan_ready)
    bus.respond(
        AllocationRequested,
        lambda r: AllocationProposed(
            time_s=0,
            sender="dta",
            correlation_id=r.correlation_id,
            assignments=(),
            expected_makespan_s=0,
            policy="p",
        ),
    )
    bus.publish(started(1))
    assert len(sunk) == 1 and delivered == []
    bus.add_sink(late.append)
    bus.request(goal())
    bus.request(AllocationRequested(time_s=0, sender="executive", task_tree=TREE))
    bus.publish(started(2))
    bus.run_until_idle()
    assert [type(m).__name__ for m in sunk] == [
        "SubtaskStarted",
        "GoalGiven",
        "PlanReady",
        "AllocationRequested",
        "AllocationProposed",
        "SubtaskStarted",
    ]
    assert delivered == sunk
    assert late == sunk[1:]
    assert sunk[1].correlation_id == sunk[2].correlation_id  # type: ignore[attr-defined]


def test_a_handler_that_raises_leaves_the_rest_queued() -> None:
    bus = InProcessBus()
    seen: list[int] = []

    def fussy(m: SubtaskStarted) -> None:
        if m.subtask_id == 2:
            raise RuntimeError("fault in a module")
        seen.append(m.subtask_id)

    bus.subscribe(SubtaskStarted, fussy)
    bus.subscribe(SubtaskStarted, lambda m: seen.append(-m.subtask_id))
    for n in (1, 2, 3):
        bus.publish(started(n))
    with pytest.raises(RuntimeError):
        bus.run_until_idle()
    assert seen == [1, -1] and bus.pending == 1
    bus.run_until_idle()
    assert seen == [1, -1, 3, -3]


def test_modules_that_keep_answering_each_other_hit_the_limit() -> None:
    bus = InProcessBus()
    bus.subscribe(SubtaskStarted, lambda m: bus.publish(started(m.subtask_id + 1)))
    bus.publish(started(0))
    with pytest.raises(BusError, match="still 1 messages queued after delivering 50"):
        bus.run_until_idle(limit=50)


def test_each_bus_is_its_own() -> None:
    one, two = InProcessBus(), InProcessBus()
    seen: list[Message] = []
    one.subscribe(Message, seen.append)
    one.respond(GoalGiven, plan_ready)
    two.publish(started(1))
    two.run_until_idle()
    with pytest.raises(NoResponderError):
        two.request(goal())
    assert seen == [] and one.request(goal()).correlation_id == "human_interface#1"
