"""Fast Downward as a Job Planner, through the PDDL export.

Program flow of ``FastDownwardPlanner.plan``: ground the job (``grounding.ground``), export the
ground task (``export.export_task``) into a temporary folder, run Fast Downward's driver on it as
a subprocess in that folder with ``Limits.max_seconds`` as its timeout (the whole process group
is killed when it runs out), then read the plan file back through the export's names into the
ground actions' ``PlanStep``s -- so the EMT and the task tree are built as for any planner.
Fast Downward's exit code becomes the result's status and reason.

Fast Downward comes with the ``up-fast-downward`` wheel (the ``fd`` extra). Its driver script is
found with ``importlib.util.find_spec``; the package itself is not imported (it needs
unified-planning). Without it, ``plan`` returns ``no-plan`` with the reason saying how to install.

Fast Downward plans with unit costs here: the export is STRIPS, without the job's durations.
``Limits.max_iterations`` and ``max_depth`` do not apply.
"""

from __future__ import annotations

import importlib.util
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from symbiont.language.lexer import Source
from symbiont.pddl.errors import PddlError
from symbiont.planning.grounding import OUTSIDE, GroundingError, ground
from symbiont.planning.problem import (
    Limits,
    PlanningProblem,
    PlanResult,
    PlanStatus,
    SearchProgress,
)

if TYPE_CHECKING:
    from symbiont.pddl.export import PddlExport

NOT_INSTALLED = "Fast Downward is not installed: pip install 'symbiont[fd]'"
PLAN_FILE = "plan"

_FAILURES: dict[int, tuple[PlanStatus, str]] = {
    10: (PlanStatus.UNSOLVABLE, "Fast Downward's translator proved the task unsolvable"),
    11: (PlanStatus.UNSOLVABLE, "Fast Downward's search proved the task unsolvable"),
    12: (PlanStatus.NO_PLAN, "Fast Downward's incomplete search ended without a plan"),
    13: (PlanStatus.NO_PLAN, "Fast Downward found no plan within its cost bound"),
    20: (PlanStatus.LIMIT, "Fast Downward's translator ran out of memory"),
    21: (PlanStatus.LIMIT, "Fast Downward's translator ran out of time"),
    22: (PlanStatus.LIMIT, "Fast Downward's search ran out of memory"),
    23: (PlanStatus.LIMIT, "Fast Downward's search ran out of time"),
    24: (PlanStatus.LIMIT, "Fast Downward's search ran out of memory and time"),
}
"""Fast Downward's exit codes (driver/returncodes.py) that mean "no plan"; 1-3 are a plan found
before running out of memory or time, 30-37 errors."""


def fast_downward_script() -> Path | None:
    """The ``fast-downward.py`` driver of the installed ``up-fast-downward``, or ``None``."""
    spec = importlib.util.find_spec("up_fast_downward")
    for location in (spec.submodule_search_locations or []) if spec else []:
        script = Path(location) / "downward" / "fast-downward.py"
        if script.is_file():
            return script
    return None


def fast_downward_available() -> bool:
    return fast_downward_script() is not None


class FastDownwardPlanner:
    """A ``Planner`` that runs Fast Downward with an alias or a search configuration."""

    def __init__(self, name: str, alias: str | None = None, search: str | None = None) -> None:
        self.name = name
        self.driver_options = ("--alias", alias) if alias else ()
        self.search_options = ("--search", search) if search else ()

    def plan(self, problem: PlanningProblem, limits: Limits | None = None) -> PlanResult:
        from symbiont.pddl.export import export_task  # the pddl package loads only when run
        from symbiont.pddl.files import write_pddl

        limits = limits or Limits()
        start = time.perf_counter()
        script = fast_downward_script()
        if script is None:
            return self._result(problem, PlanStatus.NO_PLAN, NOT_INSTALLED)
        try:
            task = ground(problem, costs=problem.cost_of())
        except GroundingError as e:
            return self._result(problem, PlanStatus.LIMIT, str(e))
        export = export_task(task, problem)
        with tempfile.TemporaryDirectory(prefix="symbiont-fd-") as tmp:
            folder = Path(tmp)
            domain, pddl_problem, _ = write_pddl(export, folder)
            command = [
                sys.executable,
                str(script),
                "--plan-file",
                PLAN_FILE,
                *self.driver_options,
                domain.name,
                pddl_problem.name,
                *self.search_options,
            ]
            timeout = None
            if limits.max_seconds is not None:
                timeout = limits.max_seconds - (time.perf_counter() - start)
                if timeout <= 0:
                    return self._timeout(problem, limits.max_seconds)
            run = _run(command, folder, timeout, self._progress(limits, start))
            if run is None:
                return self._timeout(problem, limits.max_seconds or 0.0)
            code, output = run
            if code in (0, 1, 2, 3):
                return self._read(problem, export, folder)
            if code in _FAILURES:
                status, why = _FAILURES[code]
                if status is PlanStatus.UNSOLVABLE and not task.complete:
                    status = PlanStatus.NO_PLAN
                    why += f" over its universe of {task.universe} terms ({OUTSIDE})"
                return self._result(problem, status, f"{why} (exit {code})")
            last = next((ln for ln in reversed(output.splitlines()) if ln.strip()), "")
            how = f"was stopped by signal {-code}" if code < 0 else f"failed (exit {code})"
            return self._result(problem, PlanStatus.NO_PLAN, f"Fast Downward {how}: {last}")

    def _read(self, problem: PlanningProblem, export: PddlExport, folder: Path) -> PlanResult:
        from symbiont.pddl.plans import read_plan

        numbered = sorted(
            (p for p in folder.glob(f"{PLAN_FILE}.*") if p.suffix[1:].isdigit()),
            key=lambda p: int(p.suffix[1:]),
        )
        plans = [p for p in (folder / PLAN_FILE, *numbered) if p.is_file()]
        if not plans:
            return self._result(problem, PlanStatus.NO_PLAN, "Fast Downward wrote no plan file")
        try:
            actions = read_plan(Source.read(plans[-1], PddlError), export.names)
        except PddlError as e:
            return self._result(
                problem, PlanStatus.NO_PLAN, f"cannot read Fast Downward's plan: {e}"
            )
        steps = tuple(a.step for a in actions if a.step is not None)
        return PlanResult(PlanStatus.SOLVED, self.name, problem.goal, steps)

    def _progress(self, limits: Limits, start: float) -> Callable[[float, int], None] | None:
        report = limits.progress
        if report is None:
            return None
        name = self.name

        def progress(f_bound: float, expanded: int) -> None:
            report(SearchProgress(name, expanded, f_bound, time.perf_counter() - start))

        return progress

    def _timeout(self, problem: PlanningProblem, seconds: float) -> PlanResult:
        return self._result(problem, PlanStatus.LIMIT, f"gave up after {seconds:g} s (timeout)")

    def _result(self, problem: PlanningProblem, status: PlanStatus, reason: str) -> PlanResult:
        return PlanResult(status, self.name, problem.goal, (), reason)


_F_LINE = re.compile(r"^\[?.*?f = (\d+(?:\.\d+)?)\b.*?(\d+) expanded", re.MULTILINE)
"""Fast Downward's A* line on each new f-bound: ``f = 12, 345 evaluated, 234 expanded, ...``."""


def _run(
    command: list[str],
    folder: Path,
    timeout: float | None,
    progress: Callable[[float, int], None] | None = None,
) -> tuple[int, str] | None:
    """Exit code and output of ``command`` run in ``folder``; ``None`` when it timed out.

    Fast Downward runs in a process group of its own (the driver, translator and search), which
    is killed whatever ends the wait: the timeout, Ctrl-C, SIGTERM or an exception -- no
    ``downward`` process outlives the call. ``progress(f_bound, expanded)`` is called about
    once a second from the search's output.
    """
    with tempfile.TemporaryFile(mode="w+", encoding="utf-8", errors="replace") as out:
        proc = subprocess.Popen(
            command,
            cwd=folder,
            stdout=out,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,  # its own process group: Ctrl-C in a terminal reaches us
        )
        restore = _raise_on_sigterm()
        try:
            deadline = None if timeout is None else time.monotonic() + timeout
            while True:
                wait = 1.0 if deadline is None else min(1.0, deadline - time.monotonic())
                try:
                    code = proc.wait(timeout=max(wait, 0.0))
                    break
                except subprocess.TimeoutExpired:
                    if deadline is not None and time.monotonic() >= deadline:
                        return None
                    if progress is not None:
                        out.seek(0)
                        found = _F_LINE.findall(out.read())
                        if found:
                            progress(float(found[-1][0]), int(found[-1][1]))
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            restore()
        out.seek(0)
        return code, out.read()


def _raise_on_sigterm() -> Callable[[], None]:
    """While Fast Downward runs, SIGTERM (by default fatal at once, without ``finally``)
    raises ``SystemExit(143)`` so its process group is killed first; returns the undo."""
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    if signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL:
        return lambda: None  # someone else handles it (and raises, or not)

    def stop(signum: int, frame: object) -> None:
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, stop)

    def undo() -> None:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)

    return undo


FD_PLANNERS: dict[str, FastDownwardPlanner] = {
    "fd": FastDownwardPlanner("fd", alias="lama-first"),
    "fd-optimal": FastDownwardPlanner("fd-optimal", search="astar(lmcut())"),
}
