"""Import of PDDL as a job: the IPC corpus plans and validates; unsupported PDDL is one line.

Plans of an imported job are checked twice: by ``validate_plan`` against the job, and by a
replay against the original PDDL, read with the ``pddl`` package -- an oracle that does not
go through the translation.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest
from pddl.logic import Constant, Predicate

from symbiont.job import load_job, read_job_file
from symbiont.language.lexer import Source
from symbiont.language.terms import Condition
from symbiont.pddl.errors import PddlError
from symbiont.pddl.importer import import_pddl, read_pddl
from symbiont.pddl.reading import parse_domain, parse_problem
from symbiont.planning.problem import Limits
from symbiont.planning.search import SearchPlanner
from symbiont.planning.validate import validate_plan

from conftest import REPO

FIXTURES = REPO / "tests" / "fixtures"
IPC = sorted((FIXTURES / "ipc").glob("*/task*.pddl"))
QUIRKS = FIXTURES / "pddl" / "quirks"
UNSUPPORTED = FIXTURES / "pddl" / "unsupported"


def _key(p: Any) -> tuple[str, ...]:
    return (str(p.name).casefold(), *(str(t.name).casefold() for t in p.terms))


def _conjuncts(f: Any) -> list[Any]:
    if f is None:
        return []
    return [g for o in f.operands for g in _conjuncts(o)] if type(f).__name__ == "And" else [f]


def replay_on_pddl(domain_file: Path, problem_file: Path, plan: Sequence[Condition]) -> str:
    """Why ``plan`` (report headers) is not a plan of the PDDL task, or ``''``."""
    domain = parse_domain(Source.read(domain_file))
    problem = parse_problem(Source.read(problem_file))
    parents = {str(t).casefold(): p for t, p in domain.types.items()}

    def types(t: Any) -> set[str]:
        out = {"object"}
        while t is not None and str(t).casefold() not in out:
            out.add(str(t).casefold())
            t = parents.get(str(t).casefold())
        return out

    type_of = {
        str(c.name).casefold(): types(c.type_tag) for c in (*domain.constants, *problem.objects)
    }
    actions = {str(a.name).casefold(): a for a in domain.actions}
    state = {_key(f) for f in problem.init if isinstance(f, Predicate)}
    for k, step in enumerate(plan, 1):
        action = actions.get(step.name.casefold())
        if action is None:
            if k == len(plan) and step.name.startswith("Reach_goal"):
                break  # the goal operator of a conjunctive goal
            return f"step {k}: {step} is no action of the domain"
        args = [str(a) for a in step.args]
        for param, arg in zip(action.parameters, args, strict=True):
            wanted = {str(t).casefold() for t in param.type_tags} or {"object"}
            if not wanted & type_of.get(arg.casefold(), {"object"}):
                return f"step {k}: {arg} is not of type {wanted}"
        ground = action.instantiate([Constant(a) for a in args])
        missing = [p for p in _conjuncts(ground.precondition) if _key(p) not in state]
        if missing:
            return f"step {k}: {step} needs {missing[0]}"
        effects = _conjuncts(ground.effect)
        state -= {_key(e.argument) for e in effects if type(e).__name__ == "Not"}
        state |= {_key(e) for e in effects if isinstance(e, Predicate)}
    unmet = [g for g in _conjuncts(problem.goal) if _key(g) not in state]
    return f"the goal {unmet[0]} does not hold" if unmet else ""


def _plan_imported(domain: Path, problem: Path, folder: Path) -> list[Condition]:
    import_pddl(domain, problem, folder)
    job = load_job(read_job_file(folder))
    result = SearchPlanner().plan(job.problem, Limits(max_seconds=120))
    assert result.solved, result.reason
    plan = [s.name for s in result.steps]
    replay = validate_plan(job.problem, plan)
    assert replay.ok, replay.reason
    return plan


@pytest.mark.parametrize("task", IPC, ids=lambda p: f"{p.parent.name}-{p.stem}")
def test_every_ipc_task_imports_plans_and_validates(task: Path, tmp_path: Path) -> None:
    domain = task.with_name("domain.pddl")
    plan = _plan_imported(domain, task, tmp_path / "job")
    assert replay_on_pddl(domain, task, plan) == ""


def test_typed_pddl_writes_the_object_types_and_untyped_does_not(tmp_path: Path) -> None:
    logistics = FIXTURES / "ipc" / "logistics"
    import_pddl(logistics / "domain.pddl", logistics / "task01.pddl", tmp_path / "typed")
    types = (tmp_path / "typed" / "types.txt").read_text().split("\n")
    assert ["tru1", "truck"] in [line.split() for line in types]
    assert ["tru1", "vehicle"] in [line.split() for line in types]  # supertypes too
    gripper = FIXTURES / "ipc" / "gripper"
    import_pddl(gripper / "domain.pddl", gripper / "task01.pddl", tmp_path / "untyped")
    assert not (tmp_path / "untyped" / "types.txt").exists()
    assert "types" not in (tmp_path / "untyped" / "job.toml").read_text()


def test_lifted_rules_read_like_the_report() -> None:
    logistics = FIXTURES / "ipc" / "logistics"
    job = read_pddl(logistics / "domain.pddl", logistics / "task01.pddl")
    drive = next(op for op in job.rules if op.name == "DRIVE-TRUCK")
    assert str(drive) == (
        "DRIVE-TRUCK(*truck,*loc-from,*loc-to,*city) PRECONDITIONS:"
        " in-city(*loc-from,*city) in-city(*loc-to,*city) at(*truck,*loc-from)"
        " Is_truck(*truck) Is_place(*loc-from) Is_place(*loc-to) Is_city(*city) END"
        " DELETE_LIST: at(*truck,*loc-from) END ADD_LIST: at(*truck,*loc-to) END"
    )
    assert str(job.rules[-1].header) == "Reach_goal(logistics-4-0)"
    assert str(job.goal) == "Goal_reached(logistics-4-0)"


def test_a_one_atom_goal_stays_the_goal() -> None:
    miconic = FIXTURES / "ipc" / "miconic"
    job = read_pddl(miconic / "domain.pddl", miconic / "task01.pddl")
    assert str(job.goal) == "served(p0)"
    assert not any(op.name.startswith("Reach_goal") for op in job.rules)


def test_legal_pddl_quirks(tmp_path: Path) -> None:
    """Upper-case keywords, :types without :typing, ?f beside ?f1, either, constants, END."""
    domain, problem = QUIRKS / "domain.pddl", QUIRKS / "problem.pddl"
    job = read_pddl(domain, problem)
    push = next(op for op in job.rules if op.name == "push")
    assert str(push.header) == "push(*c,*f',*f1)"
    assert "Is_floor_or_room(*f1)" in map(str, push.preconditions)
    mark = next(op for op in job.rules if op.name == "mark")
    assert "Is_object(*x)" in map(str, mark.preconditions)  # ?x ranges over every object
    assert "at(End,hall)" in map(str, job.state)
    plan = _plan_imported(domain, problem, tmp_path / "job")
    assert replay_on_pddl(domain, problem, plan) == ""


UNSUPPORTED_CASES = [
    ("negative-precondition.pddl", "problem.pddl", "5:32: unsupported PDDL: negative precond"),
    ("equality.pddl", "problem.pddl", "5:32: unsupported PDDL: equality"),
    ("equality-undeclared.pddl", "problem.pddl", "6:25: unsupported PDDL: equality"),
    ("conditional-effect.pddl", "problem.pddl", "7:19: unsupported PDDL: conditional effects"),
    ("disjunctive-precondition.pddl", "problem.pddl", "5:20: unsupported PDDL: disjunctive"),
    ("universal-effect.pddl", "problem.pddl", "6:14: unsupported PDDL: universal effects"),
    ("numeric-fluents.pddl", "problem.pddl", "4:3: unsupported PDDL: numeric fluents"),
    ("action-costs.pddl", "problem.pddl", "5:3: unsupported PDDL: action costs"),
    ("syntax-error.pddl", "problem.pddl", "6:6: expected one of '\\(', '\\)', found ':effect'"),
    ("domain-ok.pddl", "negative-goal.pddl", "5:21: unsupported PDDL: negative goals"),
    ("domain-ok.pddl", "metric.pddl", "6:3: unsupported PDDL: action costs or a metric"),
    ("domain-ok.pddl", "other-domain.pddl", "2:12: expected the domain d of .*, found elsewhere"),
]


@pytest.mark.parametrize(("domain", "problem", "message"), UNSUPPORTED_CASES)
def test_unsupported_pddl_is_a_placed_error(domain: str, problem: str, message: str) -> None:
    file = domain if problem == "problem.pddl" else problem
    with pytest.raises(PddlError, match=f"^{UNSUPPORTED / file}:{message}"):
        read_pddl(UNSUPPORTED / domain, UNSUPPORTED / problem)


@pytest.mark.parametrize(("domain", "problem", "message"), UNSUPPORTED_CASES[::4])
def test_the_cli_prints_one_line_and_exits_2(
    domain: str, problem: str, message: str, tmp_path: Path
) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "symbiont", "import-pddl"]
        + [str(UNSUPPORTED / domain), str(UNSUPPORTED / problem), str(tmp_path / "job")],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.splitlines()) == 1
    assert proc.stdout == ""


def test_a_failed_parse_leaves_no_traceback_limit_behind() -> None:
    before = getattr(sys, "tracebacklimit", "unset")
    with pytest.raises(PddlError):
        read_pddl(UNSUPPORTED / "syntax-error.pddl", UNSUPPORTED / "problem.pddl")
    assert getattr(sys, "tracebacklimit", "unset") == before
