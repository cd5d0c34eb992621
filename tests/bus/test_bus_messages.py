"""Messages: every registered type round-trips through JSON exactly; bad text says why."""

from __future__ import annotations

import json
import math
import types
import typing
from typing import Any

import msgspec
import pytest
from bus_examples import EXAMPLES
from hypothesis import given
from hypothesis import strategies as st

from symbiont.bus import messages
from symbiont.bus.errors import BusError, MessageDecodeError
from symbiont.bus.messages import (
    CHECKS,
    DECIDED_BY,
    DECISIONS,
    GOAL_VERDICTS,
    MESSAGE_TYPES,
    OPERATOR_ACTIONS,
    REPLY_TYPES,
    ActualReading,
    Discrepancy,
    Dispatch,
    HumanDecision,
    JobAborted,
    Message,
    PlanReady,
    Reply,
    Request,
    SubtaskCompleted,
    encode,
    from_json,
    to_json,
)
from symbiont.errors import SymbiontError

# -- strategies from the fields' annotations ----------------------------------------------

SECONDS = st.floats(min_value=0, max_value=1e9, allow_nan=False)
CONSTRAINED: dict[str, st.SearchStrategy[Any]] = {
    "time_s": SECONDS,
    "expected_s": SECONDS,
    "actual_s": SECONDS,
    "expected_makespan_s": SECONDS,
    "sender": st.text(min_size=1, max_size=12),
    "decision": st.sampled_from(DECISIONS),
    "check": st.sampled_from(CHECKS),
    "action": st.sampled_from(OPERATOR_ACTIONS),
    "verdict": st.sampled_from(GOAL_VERDICTS),
    "decided_by": st.sampled_from(DECIDED_BY),
}


def strategy(hint: object) -> st.SearchStrategy[Any]:
    if isinstance(hint, types.UnionType):
        return st.one_of(*(strategy(a) for a in typing.get_args(hint)))
    if hint is str:
        return st.text(max_size=12)
    if hint is bool:
        return st.booleans()
    if hint is int:
        return st.integers()
    if hint is float:
        return st.floats(allow_nan=False, allow_infinity=False)
    if hint is type(None):
        return st.none()
    if typing.get_origin(hint) is tuple:
        return st.lists(strategy(typing.get_args(hint)[0]), max_size=3).map(tuple)
    assert isinstance(hint, type) and issubclass(hint, msgspec.Struct), hint
    return record(hint)


def record(cls: type) -> st.SearchStrategy[Any]:
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for f in msgspec.structs.fields(cls):
        if f.name in CONSTRAINED:
            kwargs[f.name] = CONSTRAINED[f.name]
        elif f.name == "correlation_id" and issubclass(cls, Reply):
            kwargs[f.name] = st.text(min_size=1, max_size=12)
        else:
            kwargs[f.name] = strategy(hints[f.name])
    return st.builds(cls, **kwargs)


# -- the registry ---------------------------------------------------------------------------


def defined_message_types() -> set[type]:
    return {
        v
        for v in vars(messages).values()
        if isinstance(v, type) and issubclass(v, Message) and v not in (Message, Request, Reply)
    }


def test_the_registry_holds_every_message_type_by_its_name() -> None:
    assert set(MESSAGE_TYPES.values()) == defined_message_types()
    assert all(name == cls.__name__ for name, cls in MESSAGE_TYPES.items())
    assert all(
        "type" not in {f.name for f in msgspec.structs.fields(c)} for c in MESSAGE_TYPES.values()
    )


def test_every_request_has_replies_and_every_reply_answers_a_request() -> None:
    requests = {c for c in MESSAGE_TYPES.values() if issubclass(c, Request)}
    replies = {c for c in MESSAGE_TYPES.values() if issubclass(c, Reply)}
    assert set(REPLY_TYPES) == requests
    assert {r for rs in REPLY_TYPES.values() for r in rs} == replies


def test_the_examples_cover_every_registered_type_once() -> None:
    assert sorted(type(m).__name__ for m in EXAMPLES) == sorted(MESSAGE_TYPES)


def test_every_message_type_has_a_docstring_of_its_own() -> None:
    for cls in MESSAGE_TYPES.values():
        assert cls.__doc__ and "->" in cls.__doc__, cls.__name__  # who sends it to whom


# -- round trips ------------------------------------------------------------------------------


@pytest.mark.parametrize("message", EXAMPLES, ids=lambda m: type(m).__name__)
def test_example_round_trips_exactly(message: Message) -> None:
    text = to_json(message)
    back = from_json(text)
    assert back == message
    assert type(back) is type(message)
    assert hash(back) == hash(message)
    assert "\n" not in text
    assert json.loads(text)["type"] == type(message).__name__


@pytest.mark.parametrize("name", sorted(MESSAGE_TYPES))
def test_every_type_round_trips_for_any_values(name: str) -> None:
    @given(record(MESSAGE_TYPES[name]))
    def round_trip(message: Message) -> None:
        back = from_json(to_json(message))
        assert back == message
        assert to_json(back) == to_json(message)

    round_trip()


def test_tuples_come_back_tuples_and_records_their_class() -> None:
    message = next(m for m in EXAMPLES if isinstance(m, Discrepancy))
    back = from_json(to_json(message))
    assert isinstance(back, Discrepancy)
    assert isinstance(back.expected, tuple) and isinstance(back.expected[0], tuple)
    pose = next(r for r in back.actual if r.sensor == "position")
    assert isinstance(pose, ActualReading) and isinstance(pose.value, tuple)
    flags = {r.sensor: r.value for r in back.actual}
    assert flags["stuck"] is False and type(flags["tactile"]) is int


def test_an_int_given_for_seconds_comes_back_equal() -> None:
    message = Dispatch(
        time_s=3, sender="executive", subtask_id=1, elements=(), resource="robot", expected_s=5
    )
    back = from_json(to_json(message))
    assert back == message and isinstance(back, Dispatch) and type(back.expected_s) is float


# -- what cannot be encoded ----------------------------------------------------------------


def test_a_list_where_a_tuple_belongs_is_refused() -> None:
    bad = JobAborted(time_s=0, sender="executive", job="j", reason="r")
    bad = msgspec.structs.replace(bad, reason=["not", "a", "str"])  # type: ignore[arg-type]
    with pytest.raises(BusError, match=r"JobAborted\.reason: expected str, found list"):
        to_json(bad)
    plan = next(m for m in EXAMPLES if isinstance(m, PlanReady))
    with pytest.raises(BusError, match=r"PlanReady\.plan: expected tuple, found list"):
        to_json(msgspec.structs.replace(plan, plan=list(plan.plan)))  # type: ignore[arg-type]


def test_a_domain_object_or_a_non_finite_number_is_refused() -> None:
    message = next(m for m in EXAMPLES if isinstance(m, Discrepancy))
    odd = msgspec.structs.replace(message, actual=(ActualReading("x", object()),))  # type: ignore[arg-type]
    with pytest.raises(BusError, match=r"Discrepancy\.actual\[0\]\.value: expected"):
        to_json(odd)
    nan = msgspec.structs.replace(message, actual=(ActualReading("x", math.nan),))
    with pytest.raises(BusError, match="no JSON form"):
        to_json(nan)


def test_an_unregistered_message_class_is_refused() -> None:
    class Gossip(Message, frozen=True, kw_only=True):
        text: str

    with pytest.raises(BusError, match="Gossip is not a registered message type"):
        to_json(Gossip(time_s=0, sender="x", text="hi"))


# -- invariants where messages are built ------------------------------------------------------


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (
            lambda: JobAborted(time_s=-1, sender="x", job="j", reason="r"),
            r"time_s: expected seconds",
        ),
        (lambda: JobAborted(time_s=math.inf, sender="x", job="j", reason="r"), "time_s"),
        (lambda: JobAborted(time_s=0, sender="", job="j", reason="r"), "sender: expected a module"),
        (
            lambda: HumanDecision(time_s=0, sender="h", correlation_id="", decision="ignore"),
            "names the request",
        ),
        (
            lambda: HumanDecision(time_s=0, sender="h", correlation_id="c", decision="panic"),
            "ignore, reallocate, replan",
        ),
        (
            lambda: Discrepancy(
                time_s=0,
                sender="m",
                subtask_id=1,
                resource="r",
                check="later",
                condition="c",
                expected=(),
                actual=(),
            ),
            "precondition, continuing, add",
        ),
        (
            lambda: Dispatch(
                time_s=0, sender="e", subtask_id=1, elements=(), resource="r", expected_s=-2.0
            ),
            "expected_s",
        ),
    ],
)
def test_invariants_are_checked_when_a_message_is_built(build: Any, match: str) -> None:
    with pytest.raises(BusError, match=match):
        build()


def test_messages_are_immutable() -> None:
    message = EXAMPLES[0]
    with pytest.raises(AttributeError, match="immutable"):
        message.time_s = 5.0  # type: ignore[misc]


# -- decoding errors ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ('{"type":"JobAborted",', "malformed JSON"),
        ("[1, 2]", "expected a JSON object, found an array"),
        ('{"time_s":0}', 'expected a "type" field'),
        ('{"type":"Gossip"}', "unknown message type 'Gossip'"),
        (
            '{"type":"JobAborted","time_s":0,"sender":"x","job":"j"}',
            "JobAborted: missing field 'reason'",
        ),
        (
            '{"type":"JobAborted","time_s":0,"sender":"x","job":"j","reason":"r","extra":1}',
            "unknown field 'extra'",
        ),
        (
            '{"type":"JobAborted","time_s":"0","sender":"x","job":"j","reason":"r"}',
            "time_s: expected float",
        ),
        (
            '{"type":"JobAborted","time_s":NaN,"sender":"x","job":"j","reason":"r"}',
            "malformed JSON: invalid character",
        ),
        (
            '{"type":"PlanReady","time_s":0,"sender":"p","correlation_id":"c","plan":[],'
            '"emt":[],"task_tree":{"job":"j","subtasks":[{"id":1,"name":7,"elements":[]}]}}',
            r"PlanReady\.task_tree\.subtasks\[0\]\.name: expected str, found a number",
        ),
        (
            '{"type":"Dispatch","time_s":0,"sender":"e","subtask_id":1,"elements":[],'
            '"resource":"r","expected_s":-1}',
            r"Dispatch\.expected_s: expected `float` >= 0",
        ),
        (
            '{"type":"SubtaskStarted","time_s":0,"sender":"x","subtask_id":true,"resource":"r"}',
            "subtask_id: expected int, found a boolean",
        ),
        (
            '{"type":"HumanDecision","time_s":0,"sender":"h","correlation_id":"c",'
            '"decision":"panic","to_resource":""}',
            "HumanDecision.decision",
        ),
    ],
)
def test_text_that_is_not_a_message_says_why(text: str, match: str) -> None:
    with pytest.raises(MessageDecodeError, match=match) as caught:
        from_json(text)
    assert isinstance(caught.value, BusError) and isinstance(caught.value, SymbiontError)


def test_malformed_json_says_where() -> None:
    with pytest.raises(MessageDecodeError) as caught:
        from_json('{"type": "JobAborted" "time_s": 0}')
    assert caught.value.pos == 22
    with pytest.raises(MessageDecodeError) as caught:  # a character offset, not a byte's
        from_json('{"sender": "Jöbé" "time_s": 0}')
    assert caught.value.pos == 18
    with pytest.raises(MessageDecodeError, match="ends before") as caught:
        from_json('{"type":"JobAborted",')
    assert caught.value.pos == 21


def test_a_duplicated_field_keeps_its_last_value() -> None:
    # msgspec, like JSON.parse, keeps the last of a repeated name (docs/decisions.md)
    text = '{"type":"JobAborted","time_s":0,"sender":"x","job":"j","reason":"r","reason":"s"}'
    assert from_json(text) == JobAborted(time_s=0, sender="x", job="j", reason="s")


def test_a_field_with_a_default_may_be_missing() -> None:
    # a log written before a field existed still reads
    text = '{"type":"SubtaskCompleted","time_s":1,"sender":"r","subtask_id":1,"resource":"r",'
    assert from_json(text + '"actual_s":2}') == SubtaskCompleted(
        time_s=1, sender="r", subtask_id=1, resource="r", actual_s=2, outcome="success"
    )


def test_bytes_decode_like_text() -> None:
    for message in EXAMPLES:
        assert from_json(encode(message)) == message
