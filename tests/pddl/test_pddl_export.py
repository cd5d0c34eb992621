"""Export of a job's ground task as PDDL, built and read back with the ``pddl`` package."""

from __future__ import annotations

from pathlib import Path

import pddl
import pytest

from symbiont.job import load_job, override, read_job_file
from symbiont.language.lexer import Source
from symbiont.pddl.errors import PddlError
from symbiont.pddl.export import export_pddl, export_task
from symbiont.pddl.files import read_names, write_pddl
from symbiont.pddl.plans import read_plan
from symbiont.planning.grounding import ground
from symbiont.planning.validate import validate_plan

from conftest import load_example

EXAMPLES = ("cranfield", "pin-kitting")


@pytest.mark.parametrize("example", EXAMPLES)
def test_export_parses_back_with_the_pddl_package(example: str, tmp_path: Path) -> None:
    job = load_example(example)
    export = export_pddl(job.problem, job.name)
    domain_file, problem_file, names_file = write_pddl(export, tmp_path)
    domain = pddl.parse_domain(domain_file)
    problem = pddl.parse_problem(problem_file)
    task = ground(job.problem)
    assert len(domain.actions) == len(task.actions)
    assert all(not a.parameters for a in domain.actions)
    assert problem.domain_name == domain.name
    assert len(problem.init) == len(task.init)
    assert read_names(names_file).to_json() == export.names.to_json()


def test_cranfield_export_names_and_goal() -> None:
    job = load_example("cranfield")
    domain, problem, names = export_pddl(job.problem, job.name)
    assert "(define (domain Cranfield-Benchmark-assembly)" in domain
    assert "(:goal (Assembled Benchmark))" in problem
    assert names.objects["Casing1-Hover_pos"] == "Casing1:Hover_pos"
    assert names.objects["Jig_axis-Hover_pos"] == "Jig_axis>Hover_pos"
    assert names.predicates["At"] == ("At", 2)
    move = names.action("MOVE_ARM--CURR_LOC--CASING1-HOVER_POS")
    assert move is not None and str(move.header) == "Move_Arm(Curr_Loc,Casing1:Hover_pos)"


def test_two_names_of_one_pddl_spelling_get_two_pddl_names() -> None:
    # Jig_axis:Hover_pos and Jig_axis>Hover_pos are both names of the unpruned ground task
    job = load_example("cranfield")
    _, _, names = export_task(ground(job.problem, pruned=False), job.problem, job.name)
    assert names.objects["Jig_axis-Hover_pos"] == "Jig_axis:Hover_pos"
    assert names.objects["Jig_axis-Hover_pos-2"] == "Jig_axis>Hover_pos"


def test_a_wildcard_delete_becomes_every_atom_it_matches() -> None:
    job = load_example("cranfield")
    task = ground(job.problem)
    at_hand = [a for a in task.atoms if a.name == "At"]
    domain_text, _, _ = export_pddl(job.problem, job.name)
    start = domain_text.index("(:action Move_Arm--Curr_Loc--Casing1-Hover_pos\n")
    action = domain_text[start : domain_text.index("\n    )", start)]
    assert "(At Hand Casing1-Hover_pos)" in action
    assert action.count("(not (At Hand ") == len(at_hand) - 1  # At(Hand,-), 2.3.2


def test_a_goal_with_several_alternatives_gets_a_goal_action_each() -> None:
    job = load_job(override(read_job_file(Path("examples/pin-kitting")), goal="Grasped(#S_pin)"))
    domain, problem, names = export_pddl(job.problem)
    assert "(:goal (Goal_reached))" in problem
    goal_actions = [k for k, a in names.actions.items() if a.header is None]
    assert sorted(goal_actions) == ["Reach_goal-1", "Reach_goal-2", "Reach_goal-3"]
    assert "(:action Reach_goal-1" in domain


def test_a_plan_reads_back_through_the_names() -> None:
    job = load_example("pin-kitting")
    _, _, names = export_pddl(job.problem, job.name)
    text = (
        "(move_arm--curr_loc--feeder-hover_pos)\n(PICK_FROM_FEEDER--SMALL_PIN_2 )\n"
        "; cost = 2 (unit cost)\n"
    )
    actions = read_plan(Source("plan", text), names)
    assert [str(a.header) for a in actions] == [
        "Move_Arm(Curr_Loc,Feeder:Hover_pos)",
        "Pick_from_feeder(Small_pin_2)",
    ]
    replay = validate_plan(job.problem, [a.header for a in actions if a.header])
    assert len(replay.steps) == 2  # both apply; the goal is not reached yet


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("(calibrate--gauge_1)\n (nope)\n", "plan:2:3: expected an action of the export, found"),
        ("(calibrate--gauge_1 a b)", "plan:1:21: expected '\\)' after calibrate--gauge_1"),
        ("(calibrate--gauge_1) stray", "plan:1:22: expected '\\(action\\)', found 'stray'"),
    ],
)
def test_a_bad_plan_file_is_one_placed_error(text: str, message: str) -> None:
    job = load_example("pin-kitting")
    _, _, names = export_pddl(job.problem, job.name)
    with pytest.raises(PddlError, match=message):
        read_plan(Source("plan", text), names)
