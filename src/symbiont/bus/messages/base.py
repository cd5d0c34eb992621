"""What every message carries, and the checks messages make when they are built (Section 4).

Messages are ``msgspec`` structs: frozen, keyword-only, tagged with their class name in a
``"type"`` field, and refusing unknown fields when decoded. The records carried inside them
(an EMT row, a subtask, a sensor reading) are untagged structs of the same kind.
"""

from __future__ import annotations

import math
from typing import Annotated

import msgspec

from symbiont.bus.errors import BusError

# The modules of the symbiont (Fig. 1), as they sign their messages.
JOB_PLANNER = "job_planner"
DYNAMIC_TASK_ALLOCATOR = "dynamic_task_allocator"
AUTOMATED_MONITOR = "automated_monitor"
EXECUTIVE = "executive"
HUMAN_INTERFACE = "human_interface"
SIMULATED_CELL = "simulated_cell"

Seconds = Annotated[float, msgspec.Meta(ge=0)]
"""A duration or a clock time in seconds; the schema says ``minimum: 0``."""


def require(ok: bool, what: str) -> None:
    """A ``BusError`` saying ``what`` unless ``ok``."""
    if not ok:
        raise BusError(what)


def check_seconds(owner: msgspec.Struct, name: str) -> None:
    """``owner.name`` is a finite number of seconds >= 0; stored as a float from now on."""
    value = getattr(owner, name)
    if type(value) is float and 0 <= value < math.inf:  # the usual case, without the message
        return
    require(
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(value)
        and value >= 0,
        f"{type(owner).__name__}.{name}: expected seconds >= 0, found {value!r}",
    )
    if type(value) is not float:  # 5 and 5.0 are one time, and one JSON text
        msgspec.structs.force_setattr(owner, name, float(value))


class Record(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    """A record carried inside messages: plain data, no ``"type"`` of its own."""


class Message(
    msgspec.Struct,
    frozen=True,
    kw_only=True,
    tag_field="type",
    tag=True,
    forbid_unknown_fields=True,
):
    """What every message carries: when it was sent, and by which module."""

    time_s: Seconds
    """The virtual or real clock time, in seconds, at which it was sent."""
    sender: str

    def __post_init__(self) -> None:
        check_seconds(self, "time_s")
        if type(self.sender) is str and self.sender:  # the usual case, without the message
            return
        require(
            isinstance(self.sender, str) and self.sender != "",
            f"{type(self).__name__}.sender: expected a module name, found {self.sender!r}",
        )


class Request(Message, frozen=True, kw_only=True):
    """A message that one responder answers with a ``Reply``."""

    correlation_id: str = ""
    """Names the conversation; empty asks the bus to assign one when it sends the request."""


class Reply(Message, frozen=True, kw_only=True):
    """The answer to a ``Request``, carrying the request's ``correlation_id``."""

    correlation_id: str

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        require(
            isinstance(self.correlation_id, str) and self.correlation_id != "",
            f"{type(self).__name__}.correlation_id: a reply names the request it answers",
        )
