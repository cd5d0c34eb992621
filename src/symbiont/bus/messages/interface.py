"""The human interface's own record: what a person did at it (the web page), and from where."""

from __future__ import annotations

from symbiont.bus.messages.base import Message, require

OPERATOR_ACTIONS = (
    "approve", "reject", "override", "decide", "done", "failed", "take-control", "close",
)  # fmt: skip
"""What a person may do at a human interface (the web page): approve or reject the
allocation, override a subtask's resource, answer the Monitor, report a subtask done or
failed, take control of the run from another browser, close the finished run."""


class OperatorAction(Message, frozen=True, kw_only=True):
    """Human interface -> all: what a person did, and from where (the record of a page).

    ``source`` names the browser session that did it (``web:3f2a9c1e``); ``subtask_id`` the
    subtask it is about (0: none); ``detail`` the rest (``8=robot``, ``replan``). Every
    action from a page is one of these in the event log, before the message it leads to.
    """

    action: str
    source: str
    subtask_id: int = 0
    detail: str = ""

    def __post_init__(self) -> None:
        Message.__post_init__(self)
        require(
            self.action in OPERATOR_ACTIONS,
            f"OperatorAction.action: expected one of {', '.join(OPERATOR_ACTIONS)}, "
            f"found {self.action!r}",
        )
