"""The Presenter/Interpreter in the terminal (Section 4): the live view and the approval.

``Progress`` watches the bus messages (PlanReady, Dispatch, SubtaskCompleted) and draws the
current subtask, who does it and elapsed against expected; ``terminal_approver`` shows the
DTA's proposed allocation and asks for approval, with overrides like ``3=robot``. The
Monitor's questions are asked by ``symbiont.interface.decide.TerminalHuman``. The web page
(``symbiont.interface.web``) is the other Presenter/Interpreter over the same messages;
neither knows the other.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from rich.console import Console

    from symbiont.bus.messages import ApprovalRequested, Message, Override

Question = TypeVar("Question")
Answer = TypeVar("Answer")


class Progress:
    """The live view: the current subtask, who does it, elapsed against expected, a bar."""

    def __init__(self, console: Console, live: bool) -> None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn

        self.progress = Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[who]}"),
            console=console,
            disable=not console.is_terminal,
            transient=not live,
        )
        self.task = self.progress.add_task("planning", total=None, who="")
        self.expected = 0.0

    def __enter__(self) -> Progress:
        self.progress.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.__exit__(None, None, None)

    def paused(self, human: Callable[[Question], Answer]) -> Callable[[Question], Answer]:
        """``human`` with the live view stopped while they answer (it draws over prompts)."""

        def ask(request: Question) -> Answer:
            if not self.progress.live.is_started:
                return human(request)
            self.progress.stop()
            try:
                return human(request)
            finally:
                self.progress.start()

        return ask

    def watch(self, m: Message) -> None:
        from symbiont.bus.messages import Dispatch, PlanReady, SubtaskCompleted

        if isinstance(m, PlanReady):
            self.progress.update(self.task, total=len(m.task_tree.subtasks), description="run")
        elif isinstance(m, Dispatch):
            self.expected = m.expected_s
            name = " + ".join(m.elements)
            self.progress.update(
                self.task,
                description=f"{m.subtask_id}. {name[:60]}",
                who=f"{m.resource}, expected {m.expected_s:.1f} s",
            )
        elif isinstance(m, SubtaskCompleted):
            self.progress.update(
                self.task,
                advance=1,
                who=f"{m.resource}, took {m.actual_s:.1f} s of {self.expected:.1f} s expected",
            )


def terminal_approver(console: Console) -> Any:
    """The Presenter/Interpreter in the terminal: show the allocation, ask for approval."""

    def approver(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        from rich.table import Table

        from symbiont.bus.messages import Override

        table = Table(title="Proposed allocation", title_justify="left")
        for col in ("id", "resource", "expected s", "alternative", "why"):
            table.add_column(col)
        for a in request.assignments:
            alt = f"{a.alternative} {a.alternative_s:.1f}" if a.alternative else ""
            who = f"{a.resource} (to learn)" if a.learning else a.resource
            table.add_row(str(a.subtask_id), who, f"{a.expected_s:.1f}", alt, a.reason)
        console.print(table)
        console.print(f"expected makespan {request.expected_makespan_s:.1f} s")
        learning = sum(a.learning for a in request.assignments)
        if learning:
            console.print(
                f"{learning} subtask{'s' if learning != 1 else ''} given to a resource to learn"
                " what it can do (--explore)"
            )
        while True:
            answer = console.input(
                "Approve? [bold]y[/] yes, [bold]n[/] no,"
                " or overrides like [bold]3=robot 7=human[/]: "
            ).strip()
            if answer.lower() in ("", "y", "yes"):
                return True, ()
            if answer.lower() in ("n", "no"):
                return False, ()
            try:
                overrides = tuple(
                    Override(subtask_id=int(i), resource=r)
                    for i, r in (part.split("=", 1) for part in answer.split())
                )
            except ValueError:
                console.print("expected y, n or ID=RESOURCE pairs")
                continue
            return True, overrides

    return approver
