"""The human's answers to the Automated Monitor, asked in the terminal (3.2.1).

On every discrepancy or overrun the Monitor asks the human whether it is a problem and what
to do. ``TerminalHuman`` is the ``Decider`` that puts the question to a person:

    waits for a HumanDecisionRequested (through the HumanInterface module)
      shows the simulated time, the subtask, its resource, the problem and the condition
      asks "ignore, reallocate or replan?" until the answer is one of those (any case)
      returns it; an empty line (or the end of the input) takes the default, replan

It is the terminal's counterpart of the scenario's ``ScriptedHuman``
(``symbiont.execution.scenario``); ``symbiont run --decide ask`` uses it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, TextIO

from rich.markup import escape
from rich.prompt import Prompt

if TYPE_CHECKING:
    from rich.console import Console

    from symbiont.bus.messages import HumanDecisionRequested


class TerminalHuman:
    """Asks the human on ``console``, reading the answers from ``stream``.

    ``stream=None`` reads from the console's terminal (with line editing); tests and piped
    runs pass a text stream, one answer a line.
    """

    def __init__(
        self, console: Console, stream: TextIO | None = None, default: str = "replan"
    ) -> None:
        self.console, self.stream, self.default = console, stream, default

    def __call__(self, request: HumanDecisionRequested) -> str:
        self.console.print(
            f"[bold]Automated Monitor[/] at {request.time_s:.1f} s, subtask"
            f" {request.subtask_id} ({escape(request.resource)}): {escape(request.problem)}"
        )
        if request.condition:
            self.console.print(f"  condition: {escape(request.condition)}")
        prompt = Prompt(
            "What now?", console=self.console, choices=list(request.options), case_sensitive=False
        )
        try:
            return prompt(default=self.default, stream=self.stream)
        except EOFError:
            self.console.print(f"no answer: {self.default}")
            return self.default
