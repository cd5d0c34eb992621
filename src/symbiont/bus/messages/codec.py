"""The JSON form of every message, by ``msgspec``, and the JSON Schema that describes it.

A message is one JSON object, its class named by a ``"type"`` field first, then its fields
in the order the class declares them (a base class's first). Decoding is strict (no string
for a number, no number for a boolean), refuses unknown fields and accepts a missing field
only where the class gives it a default -- so a log written before a field existed still
reads. Errors name the place: ``JobAborted.reason: expected str, found a number``; malformed
JSON gives the character offset of the problem as ``MessageDecodeError.pos``.
"""

from __future__ import annotations

import json
import math
import re
import typing
from typing import Any, Union

import msgspec

from symbiont.bus.errors import BusError, MessageDecodeError
from symbiont.bus.messages.allocation import (
    AllocationApproved,
    AllocationOverridden,
    AllocationProposed,
    AllocationRejected,
    AllocationRequested,
    ApprovalRequested,
    ReallocateRequested,
)
from symbiont.bus.messages.base import Message, Reply, Request
from symbiont.bus.messages.cell import CellChanged, CellState, CellStateRequested
from symbiont.bus.messages.execution import (
    Dispatch,
    FaultInjected,
    JobAborted,
    JobCompleted,
    ModuleStatus,
    SubtaskCompleted,
    SubtaskFailed,
    SubtaskInterrupted,
    SubtaskStarted,
    WorldModelUpdated,
)
from symbiont.bus.messages.interface import OperatorAction
from symbiont.bus.messages.monitoring import (
    Discrepancy,
    GoalChecked,
    GoalCheckRequested,
    HumanDecision,
    HumanDecisionRequested,
    Overrun,
    PlanRevised,
    SensorReading,
)
from symbiont.bus.messages.planning import (
    GoalGiven,
    PlanFailed,
    PlanReady,
    PlanRequested,
    ReplanRequested,
)
from symbiont.bus.messages.run import Checkpoint, RunInterrupted, RunResumed, RunStarted

_ALL: tuple[type[Message], ...] = (
    RunStarted,
    GoalGiven,
    PlanRequested,
    PlanReady,
    PlanFailed,
    ReplanRequested,
    AllocationRequested,
    AllocationProposed,
    ApprovalRequested,
    AllocationApproved,
    AllocationRejected,
    AllocationOverridden,
    ReallocateRequested,
    Dispatch,
    SubtaskStarted,
    SubtaskCompleted,
    SubtaskFailed,
    WorldModelUpdated,
    SensorReading,
    Discrepancy,
    Overrun,
    HumanDecisionRequested,
    HumanDecision,
    OperatorAction,
    GoalCheckRequested,
    GoalChecked,
    SubtaskInterrupted,
    PlanRevised,
    FaultInjected,
    CellChanged,
    CellStateRequested,
    CellState,
    JobCompleted,
    JobAborted,
    ModuleStatus,
    RunInterrupted,
    RunResumed,
    Checkpoint,
)

MESSAGE_TYPES: dict[str, type[Message]] = {cls.__name__: cls for cls in _ALL}
"""Every message type by its ``"type"`` name in JSON."""

REPLY_TYPES: dict[type[Request], tuple[type[Reply], ...]] = {
    GoalGiven: (PlanReady, PlanFailed),
    PlanRequested: (PlanReady, PlanFailed),
    ReplanRequested: (PlanReady, PlanFailed),
    AllocationRequested: (AllocationProposed,),
    AllocationOverridden: (AllocationProposed,),
    ReallocateRequested: (AllocationProposed,),
    ApprovalRequested: (AllocationApproved, AllocationRejected),
    HumanDecisionRequested: (HumanDecision,),
    GoalCheckRequested: (GoalChecked,),
    CellStateRequested: (CellState,),
}
"""The replies each request type may be answered with."""

AnyMessage = Union[_ALL]  # type: ignore[valid-type]  # noqa: UP007 (built from a tuple)
"""The tagged union of every message type, which ``from_json`` decodes."""

_ENCODER = msgspec.json.Encoder()
_DECODER: msgspec.json.Decoder[Message] = msgspec.json.Decoder(AnyMessage, strict=True)


def encode(message: Message) -> bytes:
    """The message as one line of UTF-8 JSON (the payload on a networked bus).

    A value its field's annotation does not allow (a list for a tuple, NaN, a domain object)
    is a ``BusError`` naming the field: what is encoded is what ``from_json`` gives back.
    """
    cls = type(message)
    name = cls.__name__
    if MESSAGE_TYPES.get(name) is not cls:
        raise BusError(f"{name} is not a registered message type")
    try:
        data = _ENCODER.encode(message)
    except (TypeError, msgspec.EncodeError):
        raise BusError(_unencodable(message, name) or f"{name}: cannot be encoded") from None
    try:
        back = _DECODER.decode(data)
    except msgspec.ValidationError as e:
        _, path = split_error(str(e))
        raise BusError(_difference(message, None, name, path) or f"{name}: {e}") from None
    if back != message:
        raise BusError(_difference(message, back, name, None) or f"{name}: does not round-trip")
    return data


def to_json(message: Message) -> str:
    """The message as one line of JSON, its class named by ``"type"`` (see ``encode``)."""
    return encode(message).decode()


def from_json(text: str | bytes) -> Message:
    """The message ``to_json`` wrote; a ``MessageDecodeError`` saying what is wrong if none."""
    try:
        return _DECODER.decode(text)
    except msgspec.ValidationError as e:
        raise MessageDecodeError(_validation(text, str(e))) from None
    except msgspec.DecodeError as e:
        raise malformed(text, str(e)) from None
    except MessageDecodeError:
        raise
    except BusError as e:  # an invariant a message checks when it is built
        raise MessageDecodeError(str(e)) from None


# -- error texts ----------------------------------------------------------------------------

_AT = re.compile(r"^(?P<what>.*?)(?: - at `(?P<path>\$[^`]*)`)?$", re.DOTALL)
_BYTE = re.compile(r"\s*\(byte (\d+)\)$")
_STEP = re.compile(r"\.([A-Za-z_]\w*)|\[(\d+)\]")
_KINDS = {
    "null": "null",
    "bool": "a boolean",
    "int": "a number",
    "float": "a number",
    "str": "a string",
    "array": "an array",
    "object": "an object",
}


def split_error(error: str) -> tuple[str, str]:
    """A msgspec error's text and JSON path (``$`` when it names none)."""
    match = _AT.match(error)
    assert match is not None  # the pattern matches any text
    return match["what"], match["path"] or "$"


def malformed(text: str | bytes, error: str) -> MessageDecodeError:
    """msgspec's malformed-JSON error in our words, with its character place."""
    data = text.encode() if isinstance(text, str) else text
    found = _BYTE.search(error)
    byte = int(found[1]) if found else len(data)
    what = _BYTE.sub("", error).removeprefix("JSON is malformed: ")
    if what == "Input data was truncated":
        what = "the text ends before the JSON does"
    pos = len(data[:byte].decode("utf-8", errors="ignore"))
    return MessageDecodeError(f"malformed JSON: {what}", pos)


def _validation(text: str | bytes, error: str) -> str:
    what, path = split_error(error)
    kind = re.fullmatch(r"Expected `object`, got `(\w+)`", what)
    if path == "$" and kind:
        return f"expected a JSON object, found {_KINDS.get(kind[1], kind[1])}"
    if path == "$.type" or (path == "$" and what == "Object missing required field `type`"):
        tag = re.fullmatch(r"Invalid value '(.*)'", what)
        if tag:
            return f"unknown message type {tag[1]!r}"
        return 'expected a "type" field naming the message type'
    name = _type_name(text)
    where = name + path[1:]
    if m := re.fullmatch(r"Object missing required field `(.*)`", what):
        return f"{where}: missing field {m[1]!r}"
    if m := re.fullmatch(r"Object contains unknown field `(.*)`", what):
        return f"{where}: unknown field {m[1]!r}"
    if m := re.fullmatch(r"Expected `(.*)`, got `(\w+)`", what):
        return f"{where}: expected {m[1]}, found {_KINDS.get(m[2], m[2])}"
    return f"{where}: {what[:1].lower()}{what[1:]}"


def _type_name(text: str | bytes) -> str:
    """The ``"type"`` of a message whose fields failed to decode (it named a known type)."""
    head = msgspec.json.decode(text)
    return str(head["type"]) if isinstance(head, dict) else "message"


def _value_at(message: object, path: str) -> object:
    value = message
    for name, index in _STEP.findall(path):
        value = getattr(value, name) if name else value[int(index)]  # type: ignore[index]
    return value


def _unencodable(value: object, where: str) -> str | None:
    """The first value inside a message that has no JSON form, as an error text."""
    if isinstance(value, msgspec.Struct):
        for name in value.__struct_fields__:
            found = _unencodable(getattr(value, name), f"{where}.{name}")
            if found:
                return found
        return None
    if isinstance(value, tuple | list):
        for i, item in enumerate(value):
            found = _unencodable(item, f"{where}[{i}]")
            if found:
                return found
        return None
    if value is None or isinstance(value, str | int | float):
        return None
    return f"{where}: expected a message field value, found {type(value).__name__}"


def _difference(sent: object, back: object, where: str, path: str | None) -> str | None:
    """Where ``sent`` and what decoding its JSON gave differ, as an error text.

    ``path`` is where decoding failed, if it did (``back`` is then ``None``).
    """
    if path is not None:
        value = _value_at(sent, path)
        where = where + path[1:]
        if isinstance(value, float) and not math.isfinite(value):
            return f"{where}: {value!r} has no JSON form"
        return f"{where}: expected {_annotation(sent, path)}, found {type(value).__name__}"
    if isinstance(sent, msgspec.Struct) and type(sent) is type(back):
        for name in sent.__struct_fields__:
            found = _difference(getattr(sent, name), getattr(back, name), f"{where}.{name}", None)
            if found:
                return found
        return None
    if type(sent) is tuple and type(back) is tuple and len(sent) == len(back):
        for i, (a, b) in enumerate(zip(sent, back, strict=True)):
            found = _difference(a, b, f"{where}[{i}]", None)
            if found:
                return found
        return None
    if sent == back and (type(sent) is type(back) or type(back) is float):
        return None
    if isinstance(sent, float) and not math.isfinite(sent):
        return f"{where}: {sent!r} has no JSON form"
    return f"{where}: expected {type(back).__name__}, found {type(sent).__name__}"


def _annotation(message: object, path: str) -> str:
    """The declared type of the field at ``path`` (its last named step)."""
    steps = _STEP.findall(path)
    while steps and not steps[-1][0]:  # an item of a tuple: the tuple's field
        steps = steps[:-1]
    if not steps:
        return "a JSON value"
    owner = _value_at(message, "".join(f".{n}" if n else f"[{i}]" for n, i in steps[:-1]))
    if not isinstance(owner, msgspec.Struct):
        return "a JSON value"
    hint = typing.get_type_hints(type(owner)).get(steps[-1][0])
    return _hint_name(hint)


def _hint_name(hint: object) -> str:
    if isinstance(hint, type):
        return hint.__name__
    return str(hint).replace("typing.", "")


# -- the JSON Schema --------------------------------------------------------------------------


def schema() -> dict[str, Any]:
    """The JSON Schema (2020-12) of every message: one of the ``MESSAGE_TYPES`` by ``"type"``."""
    generated = msgspec.json.schema(AnyMessage)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "Symbiont messages",
        "description": (
            "Every message the symbiont's modules send one another (Section 4 of the report), "
            "as it travels on a bus and is written to an event log: one JSON object, its "
            'class named by its "type" field. (An event log writes consecutive SensorReadings '
            'as one line, {"type":"SensorReadings","readings":[...]}, each reading without its '
            '"type": symbiont.bus.log.)'
        ),
        **generated,
    }


def schema_json() -> str:
    """``schema()`` as the text of ``docs/messages.schema.json``."""
    return json.dumps(schema(), indent=2, ensure_ascii=False) + "\n"
