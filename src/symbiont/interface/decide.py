"""The human's answers to the Automated Monitor, asked in the terminal (3.2.1).

On every discrepancy or overrun the Monitor asks the human whether it is a problem and what
to do. ``TerminalHuman`` is the ``Decider`` that puts the question to a person:

    waits for a HumanDecisionRequested (through the HumanInterface module)
      shows the simulated time, the subtask, its resource, the problem and the condition
      shows each sensor's expected and actual reading, the time, what each choice will do
      asks for one of the choices that can act until the answer is one (any case)
      returns it; an empty line takes the default, replan; the end of the input aborts
      the job (``NoAnswer``: "the answers on standard input ran out")

It is the terminal's counterpart of the scenario's ``ScriptedHuman``
(``symbiont.execution.scenario``); ``symbiont run --decide ask`` uses it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, TextIO

from rich.markup import escape
from rich.prompt import Prompt

from symbiont.execution.modules import NoAnswer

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
        for line in question_lines(request):
            self.console.print(escape(line))
        prompt = Prompt(
            "What now?", console=self.console, choices=list(request.options), case_sensitive=False
        )
        try:
            default = self.default if self.default in request.options else request.options[0]
            return prompt(default=default, stream=self.stream)
        except EOFError:
            raise NoAnswer("the answers on standard input ran out") from None


def question_lines(request: HumanDecisionRequested) -> list[str]:
    """The Monitor's question in words: the subtask, the condition, each sensor's expected
    and actual reading, the time, and what each choice will do."""
    label = request.label or str(request.subtask_id)
    who = f" ({request.resource})" if request.resource else ""
    name = f" {request.name}" if request.name else ""
    at = f"Automated Monitor at {request.time_s:.1f} s, subtask {label}{name}{who}"
    lines = [f"{at}: {request.problem}"]
    if request.condition and not request.readings:  # nothing more to say of it than its name
        lines.append(f"  condition: {request.condition}")
    for r in request.readings:
        mark = "ok" if r.agrees else "differs"
        lines.append(f"  {r.sensor}: expected {r.expected}, read {r.actual} ({mark})")
    if request.expected_s:
        lines.append(
            f"  time: {request.elapsed_s:.1f} s elapsed of {request.expected_s:.1f} s expected"
        )
    for c in request.choices:
        lines.append(f"  {c.decision}: {c.effect}")
        lines.extend(f"      {step}" for step in c.steps[:8])
        if len(c.steps) > 8:
            lines.append(f"      ... and {len(c.steps) - 8} more steps")
    return lines
