"""The Presenter/Interpreter in the terminal (Section 4): the live view and the approval.

``Progress`` watches the bus messages (PlanReady, PlanRevised, Dispatch, WorldModelUpdated)
and draws the current subtask as shown (``8.1``), who does it and its expected time, and the
subtasks done of the plan's (revised when a recovery changes the remainder);
``terminal_approver`` shows the DTA's proposed allocation with each subtask's name and asks
for approval, with overrides like ``3=robot`` (shown revised and asked again; a typo is
asked again). The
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
        self.done = 0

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
        """Follow the run: the plan's subtasks as the total, revised when a recovery changes
        the remainder; a subtask counts as done when its ADD LIST is recorded."""
        from symbiont.bus.messages import Dispatch, PlanReady, PlanRevised, WorldModelUpdated

        if isinstance(m, PlanReady):
            self.done = 0
            self.progress.update(self.task, total=len(m.task_tree.subtasks), description="run")
        elif isinstance(m, PlanRevised):
            self.progress.update(self.task, total=self.done + len(m.task_tree.subtasks))
        elif isinstance(m, Dispatch):
            self.expected = m.expected_s
            name = " + ".join(m.elements)
            again = f", attempt {m.attempt}" if m.attempt > 1 else ""
            self.progress.update(
                self.task,
                description=f"{m.label or m.subtask_id}. {name[:60]}",
                who=f"{m.resource}, expected {m.expected_s:.1f} s{again}",
            )
        elif isinstance(m, WorldModelUpdated) and m.subtask_id is not None:
            self.done += 1
            self.progress.update(self.task, completed=self.done)


def parse_overrides(
    answer: str, ids: dict[str, int], resources: tuple[str, ...]
) -> tuple[Override, ...] | str:
    """``3=robot 8.1=human`` as overrides, or what is wrong with it (a typo is asked again).
    ``ids`` maps each subtask as shown (``8``, ``8.1``) to its id."""
    from symbiont.bus.messages import Override

    out = []
    for part in answer.split():
        shown, eq, resource = part.partition("=")
        if not eq:
            return f"expected ID=RESOURCE, found {part!r}"
        if shown not in ids:
            return f"no subtask {shown!r} in the allocation"
        if resources and resource not in resources:
            return f"no resource {resource!r}: expected one of {', '.join(resources)}"
        out.append(Override(subtask_id=ids[shown], resource=resource))
    return tuple(out)


def allocation_table(request: ApprovalRequested) -> Any:
    """The proposed allocation as the human approves it: each subtask by id and name, its
    resource and expected seconds, the alternative and why this resource."""
    from rich.table import Table

    title = "Proposed allocation" + (f" ({request.note})" if request.note else "")
    table = Table(title=title, title_justify="left")
    for col in ("id", "subtask", "resource", "expected s", "alternative", "why"):
        table.add_column(col, justify="right" if col in ("id", "expected s") else "left")
    for a in request.assignments:
        alt = f"{a.alternative} {a.alternative_s:.1f}" if a.alternative else ""
        table.add_row(
            a.label or str(a.subtask_id),
            a.name,
            f"{a.resource} (to learn)" if a.learning else a.resource,
            f"{a.expected_s:.1f}",
            alt,
            a.reason,
        )
    return table


def terminal_approver(console: Console) -> Any:
    """The Presenter/Interpreter in the terminal: show the allocation, ask for approval;
    overrides come back revised (the executive asks again), a typo is asked again."""

    def approver(request: ApprovalRequested) -> tuple[bool, tuple[Override, ...]]:
        console.print(allocation_table(request))
        console.print(f"expected makespan {request.expected_makespan_s:.1f} s")
        learning = sum(a.learning for a in request.assignments)
        if learning:
            console.print(
                f"{learning} subtask{'s' if learning != 1 else ''} given to a resource to learn"
                " what it can do (--explore)"
            )
        ids = {a.label or str(a.subtask_id): a.subtask_id for a in request.assignments}
        while True:
            answer = console.input(
                "Approve? [bold]y[/] yes, [bold]n[/] no,"
                " or overrides like [bold]3=robot 7=human[/]: "
            ).strip()
            if answer.lower() in ("", "y", "yes"):
                return True, ()
            if answer.lower() in ("n", "no"):
                return False, ()
            parsed = parse_overrides(answer, ids, request.resources)
            if isinstance(parsed, str):
                console.print(f"{parsed}; expected y, n or ID=RESOURCE pairs")
                continue
            return True, parsed

    return approver
