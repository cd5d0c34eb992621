"""Reading problem events and plan fixes (3.3): the Cranfield file, instantiation as 2.3.7
does it, and one placed error for each mistake."""

from __future__ import annotations

from pathlib import Path

import pytest
from recovery_examples import CRANFIELD, FIXES, cond

from symbiont.errors import InputError, RecoveryFileError
from symbiont.language.lexer import Source
from symbiont.language.terms import Variable, VarRef
from symbiont.planning.unify import Unifier
from symbiont.recovery.fixes import (
    ALL_CHECKS,
    ConditionCheck,
    PlanFix,
    ProblemEvent,
    parse_plan_fixes,
    read_plan_fixes,
)

FIXTURES = Path(__file__).resolve().parent / "fixtures"
UNIFIER = Unifier(CRANFIELD.types)


def test_the_cranfield_events() -> None:
    assert [str(e.name) for e in FIXES] == ["dropped(*object)", "missed(*object)", "stuck(*object)"]
    dropped, missed, stuck = FIXES.events
    assert str(dropped.when) == "Grasped(*object)" and dropped.during is None
    assert dropped.checks == {ConditionCheck.CONTINUING, ConditionCheck.PRECONDITION}
    assert str(dropped.fix) == "Find(*object), Move_Arm(Curr_Loc,*object:Hover_pos), Grasp(*object)"
    assert missed.checks == {ConditionCheck.ADD_LIST} and str(missed.during) == "Grasp(*object)"
    assert str(stuck.when) == "Handempty" and str(stuck.during) == "Release(*object)"
    assert FIXES.source.endswith("recovery.toml")
    assert dropped.place is not None and (dropped.place.line, dropped.place.col) == (10, 1)


def test_a_variable_followed_by_text_is_the_events_variable() -> None:
    """``*object:Hover_pos`` is ``*object`` + ``:Hover_pos`` because the event names
    ``*object`` (2.3.7), although the parser reads each string on its own."""
    move = FIXES.events[0].fix.actions[1]
    obj = Variable("object", None, 0, "object")
    assert move.args == ("Curr_Loc", VarRef(obj, ":Hover_pos"))


def test_recognising_the_dropped_lever_instantiates_its_fix() -> None:
    found = list(
        FIXES.recognise(
            cond("Grasped(Lever)"),
            ConditionCheck.CONTINUING,
            cond("Move_Arm(Curr_Loc,Jig_axis>Hover_pos)"),
            UNIFIER,
        )
    )
    assert len(found) == 1
    (event,) = found
    assert str(event.name) == "dropped(Lever)" and event.ground
    assert [str(a) for a in event.fix] == [
        "Find(Lever)",
        "Move_Arm(Curr_Loc,Lever:Hover_pos)",
        "Grasp(Lever)",
    ]


def test_what_recognises_an_event() -> None:
    grasped, handempty = cond("Grasped(Peg)"), cond("Handempty")
    grasp, release = cond("Grasp(Peg)"), cond("Release(Peg)")

    def names(violated: object, check: ConditionCheck, subtask: object) -> list[str]:
        return [str(r.name) for r in FIXES.recognise(violated, check, subtask, UNIFIER)]  # type: ignore[arg-type]

    assert names(grasped, ConditionCheck.PRECONDITION, cond("Insert(Peg,X)")) == ["dropped(Peg)"]
    assert names(grasped, ConditionCheck.ADD_LIST, grasp) == ["missed(Peg)"]
    assert names(grasped, ConditionCheck.ADD_LIST, release) == []  # not during a Grasp
    assert names(handempty, ConditionCheck.ADD_LIST, release) == ["stuck(Peg)"]
    assert names(handempty, ConditionCheck.ADD_LIST, None) == []
    assert names(handempty, ConditionCheck.CONTINUING, release) == []
    assert names(cond("Found(Peg)"), ConditionCheck.CONTINUING, grasp) == []


def test_a_dash_in_the_violated_condition_leaves_the_fix_unground() -> None:
    text = '[[events]]\nname = "gone(*o)"\nwhen = "Positioned(*o,*at)"\nfix = ["Find(*at)"]\n'
    fixes = parse_plan_fixes(Source("r.toml", text))
    (found,) = fixes.recognise(
        cond("Positioned(Lever,-)"), ConditionCheck.CONTINUING, None, UNIFIER
    )
    assert str(found.name) == "gone(Lever)" and not found.ground


def test_other_layouts_and_defaults() -> None:
    text = (
        "events = [\n"
        '  { name = "dropped(*object)", when = "Grasped(*object)", fix = ["Find(*object)"] },\n'
        "  { name = 'slipped(*o)', when = 'Grasped(*o)', check = 'continuing',"
        " fix = ['Find(*o)'] },\n"
        "]\n"
    )
    fixes = parse_plan_fixes(Source("inline.toml", text))
    assert [e.checks for e in fixes] == [ALL_CHECKS, {ConditionCheck.CONTINUING}]
    assert len(parse_plan_fixes(Source("empty.toml", ""))) == 0  # P may be empty


def test_an_event_built_in_code_checks_its_variables() -> None:
    with pytest.raises(RecoveryFileError, match=r"<ProblemEvent>:1:1: expected \*thing"):
        ProblemEvent(
            cond("dropped(*object)"), cond("Grasped(*object)"), PlanFix((cond("Find(*thing)"),))
        )
    with pytest.raises(RecoveryFileError, match="at least one subtask"):
        ProblemEvent(cond("dropped(*object)"), cond("Grasped(*object)"), PlanFix(()))


BROKEN = {
    "broken-invalid-toml.toml": "2:25: expected valid TOML: Illegal character",
    "broken-unknown-top-key.toml": "1:1: expected [[events]] tables, found the key 'fixes'",
    "broken-events-not-tables.toml": "1:1: expected [[events]] tables, found a string",
    "broken-unknown-event-key.toml": "4:1: expected one of name, when, check, during, fix in an"
    " event, found the key 'fixes'",
    "broken-missing-name.toml": "1:1: expected 'name' in the event, found none",
    "broken-missing-fix.toml": "1:1: expected 'fix' in the event, found none",
    "broken-empty-fix.toml": "4:7: expected at least one subtask in the plan fix, found none",
    "broken-inline-empty-fix.toml": "1:1: expected at least one subtask in the plan fix",
    "broken-fix-not-an-array.toml": '4:7: expected fix = ["Action(...)", ...], found a string',
    "broken-fix-entry-not-a-string.toml": "4:25: expected an action string in the plan fix,"
    " found an integer",
    "broken-when-not-a-string.toml": "3:8: expected a condition string for 'when', found an"
    " integer",
    "broken-when-syntax.toml": "3:24: expected ',' or ')' in the parameters of Grasped, found"
    " end of file",
    "broken-fix-syntax.toml": "5:22: expected ',' or ')' in the parameters of Grasp",
    "broken-escaped-string.toml": "4:8: expected ',' or ')' in the parameters of Find, found end"
    " of file (at 1:13 of the string)",
    "broken-fix-unbound-variable.toml": "4:32: expected *thing in Grasp(*thing) to occur in"
    " 'when', from which it is bound, found it only here",
    "broken-name-unbound-variable.toml": "2:14: expected *part in lost(*part) to occur in 'when'",
    "broken-fix-wildcard.toml": "4:27: expected a ground action in the plan fix, found '-' in"
    " Move_Arm(Curr_Loc,-)",
    "broken-unknown-check.toml": "4:24: expected a check among 'precondition', 'continuing',"
    " 'add', found 'during'",
    "broken-duplicate-event.toml": "7:8: expected each event once, found dropped(*object) again"
    " (first at line 1)",
    # with the rules: the report's own one-parameter Move_Arm (seed README item 5)
    "broken-report-move-arm.toml": "5:25: expected 2 parameters as in the rule"
    " Move_Arm(Curr_Loc,*to_loc), found 1 in Move_Arm(*object:Hover_pos)",
    "broken-unknown-action.toml": "4:8: expected an action of the rules, found"
    " Regrasp(*object): no rule is named Regrasp",
    "broken-during-arity.toml": "5:10: expected 1 parameter as in the rule Release(*object),"
    " found 2 in Release(*object,-)",
}


def test_every_broken_fixture_is_listed() -> None:
    assert sorted(p.name for p in FIXTURES.glob("broken-*.toml")) == sorted(BROKEN)


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_a_broken_file_gives_one_placed_error(name: str) -> None:
    path = FIXTURES / name
    with pytest.raises(RecoveryFileError) as info:
        read_plan_fixes(path, CRANFIELD.types, CRANFIELD.rules)
    assert str(info.value).startswith(f"{path}:{BROKEN[name]}")
    assert isinstance(info.value, InputError) and "\n" not in str(info.value)


def test_without_the_rules_actions_are_not_checked() -> None:
    fixes = read_plan_fixes(FIXTURES / "broken-report-move-arm.toml")
    assert str(fixes.events[0].fix.actions[1]) == "Move_Arm(*object:Hover_pos)"


def test_a_missing_file_is_placed_at_its_start() -> None:
    with pytest.raises(RecoveryFileError, match=r"no-such\.toml:1:1: expected a file"):
        read_plan_fixes(FIXTURES / "no-such.toml")
