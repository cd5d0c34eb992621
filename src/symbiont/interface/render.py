"""Printing plans, Execution Monitoring Tables and task trees, as text and as JSON.

The text forms follow the report: the numbered plan of Appendix B, the table of Appendix C
(with the ADD and DELETE lists its excerpt leaves out) and the tree of Fig. 2; the monitoring
coverage of an EMT (3.2.1) is a table per row or per condition type, and a total line.
"""

from __future__ import annotations

import io
from collections.abc import Callable, Iterable, Sequence

from symbiont.language.terms import Condition
from symbiont.planning.emt import EmtRow, ExecutionMonitoringTable
from symbiont.planning.problem import PlanResult
from symbiont.planning.task_tree import Subtask, TaskTree

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from typing import Any

    from symbiont.monitoring.coverage import MonitoringCoverage


def plan_text(result: PlanResult) -> str:
    """Appendix B: 'Plan Number  Task Description', one action per line."""
    lines = ["Plan Number  Task Description"]
    lines += [f"{i:>11}  {step}" for i, step in enumerate(result.steps, 1)]
    return "\n".join(lines) + "\n"


def _block(label: str, conditions: Iterable[Condition]) -> list[str]:
    items = [str(c) for c in conditions]
    if not items:
        return [label]
    pad = " " * (len(label) + 1)
    return [f"{label} {items[0]}", *(pad + c for c in items[1:])]


def emt_row_text(row: EmtRow) -> str:
    lines = [f"Subtask: {row.subtask}"]
    lines += _block("Preconditions:", row.preconditions)
    lines += _block("Continuing Conditions:", row.continuing)
    lines += _block("ADD List:", row.add_list)
    lines += _block("DELETE List:", row.delete_list)
    return "\n".join(lines)


def emt_text(emt: ExecutionMonitoringTable) -> str:
    """Appendix C: one block per subtask."""
    return "\n\n".join(emt_row_text(r) for r in emt) + "\n"


def tree_text(tree: TaskTree, width: int = 100) -> str:
    """Fig. 2: the job, its subtasks and their elemental sub-subtasks."""
    root = (f"Job: {tree.job}", [_subtask_branch(s) for s in tree.subtasks])
    lines = _tree_lines(root)
    if all(len(line) <= width and line.count(":") < 2 for line in lines):
        return "".join(line + "\n" for line in lines)
    return _rich_tree_text(root, width)  # a line rich would wrap, or an :emoji: it would draw


if TYPE_CHECKING:
    _Branch = tuple[str, list[Any]]
    """A label and its children, each a branch."""


def _subtask_branch(s: Subtask) -> _Branch:
    if len(s.elements) == 1:
        return (f"{s.id}. {s.elements[0]}", [])
    label = f"{s.id}. " + " + ".join(e.name.name for e in s.elements)
    return (label, [(str(e), []) for e in s.elements])


def _tree_lines(branch: _Branch) -> list[str]:
    """The lines rich's ``Tree`` draws for ``branch`` where no line is wrapped (start-up: no
    ``rich`` for ``plan --tree``, issue 9; ``tests/interface/test_render.py`` compares them)."""
    return [branch[0], *_children_lines(branch[1], "")]


def _children_lines(children: list[_Branch], guides: str) -> list[str]:
    lines = []
    for i, (label, grandchildren) in enumerate(children):
        last = i == len(children) - 1
        lines.append(f"{guides}{'└── ' if last else '├── '}{label}")
        lines += _children_lines(grandchildren, guides + ("    " if last else "│   "))
    return lines


def _rich_tree_text(branch: _Branch, width: int) -> str:
    from rich.console import Console  # rich loads only for what it draws
    from rich.tree import Tree

    def add(node: Tree, children: list[_Branch]) -> None:
        for label, grandchildren in children:
            add(node.add(label), grandchildren)

    root = Tree(branch[0])
    add(root, branch[1])
    buf = io.StringIO()
    Console(file=buf, width=width, color_system=None, highlight=False).print(root, markup=False)
    return buf.getvalue()


def coverage_total_line(coverage: MonitoringCoverage) -> str:
    """'217 of 1306 conditions monitorable (At, Handempty, Grasped); unmonitorable types: ...'"""
    total = coverage.total
    line = f"{total.monitorable} of {total.total} conditions monitorable"
    if coverage.monitored_types:
        line += f" ({', '.join(coverage.monitored_types)})"
    if coverage.partly_monitored_types:
        line += f"; partly monitorable types: {', '.join(coverage.partly_monitored_types)}"
    if coverage.unmonitorable_types:
        line += f"; unmonitorable types: {', '.join(coverage.unmonitorable_types)}"
    return line


def coverage_text(coverage: MonitoringCoverage, per_row: bool = False, width: int = 200) -> str:
    """A table of the coverage per condition type, or with ``per_row`` per EMT row (plan
    numbers), each list's conditions as monitorable/total; then the total line."""
    from rich import box  # rich loads only for what it draws
    from rich.console import Console
    from rich.table import Table

    table = Table(
        title="Monitoring coverage (3.2.1)",
        title_justify="left",
        box=box.SIMPLE_HEAD,
        show_edge=False,
    )
    if per_row:
        table.add_column("#", justify="right")
        table.add_column("subtask")
    else:
        table.add_column("condition type")
    for heading in ("preconditions", "continuing", "add"):
        table.add_column(heading, justify="right")
    if per_row:
        table.add_column("unmonitorable condition types")
        order = {t.name: i for i, t in enumerate(coverage.types)}
        for r in coverage.rows:
            names = ", ".join(sorted({c.name for c in r.unmonitorable}, key=order.__getitem__))
            table.add_row(
                str(r.number),
                str(r.subtask),
                *(str(n) for n in (r.preconditions, r.continuing, r.add_list)),
                names,
            )
    else:
        table.add_column("monitorable")
        for t in coverage.types:
            if t.total.monitorable == t.total.total:
                verdict = "yes"
            else:
                verdict = "no" if t.total.monitorable == 0 else "partly"
                verdict += ": " + ", ".join(why.value for why in t.reasons)
            table.add_row(
                t.name, *(str(n) for n in (t.preconditions, t.continuing, t.add_list)), verdict
            )
    buf = io.StringIO()
    console = Console(
        file=buf, width=width, color_system=None, highlight=False, markup=False, emoji=False
    )
    console.print(table)
    lines = [line.rstrip() for line in buf.getvalue().splitlines()]
    return "\n".join([*lines, coverage_total_line(coverage)]) + "\n"


def emt_json(
    emt: ExecutionMonitoringTable, rows: bool = False, names: dict[int, str] | None = None
) -> list[dict[str, Any]]:
    """One object per row; the continuing conditions are in ``continuing_spans_json``, and
    also in each row with ``rows`` (``--emt-rows``: quadratic in plan length).

    ``names``: the text of each step's name already made, by the step's ``id``."""
    if rows:
        return [
            {
                "subtask": str(r.subtask),
                "preconditions": list(map(str, r.preconditions)),
                "continuing": list(map(str, r.continuing)),
                "add": list(map(str, r.add_list)),
                "delete": list(map(str, r.delete_list)),
            }
            for r in emt
        ]
    names = names or {}
    return [
        {
            "subtask": names.get(id(s)) or str(s.name),
            "preconditions": list(map(str, s.preconditions)),
            "add": list(map(str, s.add_list)),
            "delete": list(map(str, s.delete_list)),
        }
        for s in emt.steps
    ]


def continuing_spans_json(emt: ExecutionMonitoringTable) -> list[dict[str, Any]]:
    """Each CONTINUING CONDITION once with the plan numbers of its first and last row
    (1-based, inclusive), in the order of the step that added it: linear in plan length."""
    out = []
    for s in emt.continuing_spans():
        first, last = s.numbers
        out.append({"condition": str(s.condition), "from": first, "to": last})
    return out


def tree_json(tree: TaskTree, names: dict[int, str] | None = None) -> dict[str, Any]:
    """``names``: as ``emt_json``'s."""
    names = names or {}
    return {
        "job": tree.job,
        "subtasks": [
            {
                "id": s.id,
                "name": s.name,
                "elements": [names.get(id(e)) or str(e) for e in s.elements],
            }
            for s in tree.subtasks
        ],
    }


def plan_json(
    result: PlanResult, emt: ExecutionMonitoringTable, tree: TaskTree, emt_rows: bool = False
) -> dict[str, Any]:
    """The one JSON object of ``symbiont plan --format json`` (``emt_rows``: ``--emt-rows``).

    Each step's name is made text once (the plan, the EMT and the task tree show it)."""
    plan = list(result.plan)
    names = dict(zip(map(id, result.steps), plan, strict=True))
    return {
        "goal": str(result.goal),
        "planner": result.planner,
        "plan": plan,
        "emt": emt_json(emt, rows=emt_rows, names=names),
        "continuing_spans": continuing_spans_json(emt),
        "task_tree": tree_json(tree, names),
    }


class _NotPlain(Exception):
    """A value ``json_text`` leaves to ``json.dumps``."""


def json_text(value: object) -> str:
    """``json.dumps(value, indent=1)``, the same text, for JSON made of dicts with string keys,
    lists, strings, integers, booleans and None (anything else: ``json.dumps`` itself).

    ``symbiont plan --format json`` writes its plan so: ``json.dumps`` indents in pure Python,
    and importing the ``json`` package costs more than writing the Cranfield plan (issue 9).
    """
    out: list[str] = []
    try:
        from _json import encode_basestring_ascii as quote
    except ImportError:  # a Python without the accelerator: json's own
        from json.encoder import encode_basestring_ascii as quote
    try:
        _json_into(value, out, "\n", quote)
    except _NotPlain:
        import json

        return json.dumps(value, indent=1)
    return "".join(out)


_STRINGS = frozenset({str})


def _json_into(value: object, out: list[str], newline: str, quote: Callable[[str], str]) -> None:
    kind = type(value)
    if kind is str:
        out.append(quote(value))  # type: ignore[arg-type]
    elif kind is dict:
        if not value:
            out.append("{}")
            return
        inner = newline + " "
        sep = "{" + inner
        for k, v in value.items():  # type: ignore[attr-defined]
            if type(k) is not str:
                raise _NotPlain
            # a string or an integer at once, without a call (issue 9)
            t = type(v)
            if t is str:
                out.append(f"{sep}{quote(k)}: {quote(v)}")
            elif t is int:
                out.append(f"{sep}{quote(k)}: {int.__repr__(v)}")
            else:
                out.append(f"{sep}{quote(k)}: ")
                _json_into(v, out, inner, quote)
            sep = "," + inner
        out.append(newline + "}")
    elif kind is list or kind is tuple:
        if not value:
            out.append("[]")
            return
        inner = newline + " "
        items: Sequence[object] = value  # type: ignore[assignment]
        if set(map(type, items)) == _STRINGS:  # the EMT's lists of conditions: at once
            sep = "," + inner
            out.append(f"[{inner}{sep.join(map(quote, items))}{newline}]")  # type: ignore[arg-type]
            return
        sep = "[" + inner
        for v in items:
            out.append(sep)
            _json_into(v, out, inner, quote)
            sep = "," + inner
        out.append(newline + "]")
    elif value is None:
        out.append("null")
    elif kind is bool:
        out.append("true" if value else "false")
    elif kind is int:
        out.append(int.__repr__(value))
    else:
        raise _NotPlain
