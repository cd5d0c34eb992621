"""Matching and instantiation, with the report's own examples.

Sections 2.2.1 (NOTE), 2.3.1, 2.3.2, 2.3.5 and 2.3.7.
"""

from __future__ import annotations

import pytest

from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal, parse_rules, parse_state, parse_types
from symbiont.language.terms import Condition, ObjectTypes, Variable, VarRef, Wildcard
from symbiont.planning.steps import apply_lists, deleted_by, instantiate, use_of
from symbiont.planning.unify import Unifier, resolve_condition
from symbiont.planning.world import WorldModel, satisfy

TYPES = parse_types(
    Source("types.txt", "Small_pin_1 S_pin\nSmall_pin_2 S_pin\nLarge_pin_1 L_pin\n")
)


def cond(text: str, types: ObjectTypes = TYPES) -> Condition:
    return parse_goal(Source("c", text), types)


def world(text: str) -> WorldModel:
    return WorldModel(parse_state(Source("state.txt", text)))


def bound(c: Condition, extra: dict[Variable, object] | None) -> str:
    assert extra is not None
    return str(resolve_condition(c, {}, extra))  # type: ignore[arg-type]


# 2.3.1 -- when the top goal is true


def test_exact_goal_is_true() -> None:
    w = world("Handempty\nAt(Hand, Starting_Loc)")
    assert satisfy(w, cond("At(Hand,Starting_Loc)"), Unifier(TYPES), {}) == {}
    assert satisfy(w, cond("At(Hand,Elsewhere)"), Unifier(TYPES), {}) is None


def test_star_variable_binds_to_world_parameter() -> None:
    # 2.3.1 b: "At(Hand,*curr_loc)" matches "At(Hand,Pin1:Grasp_pos)"
    goal = cond("At(Hand,*curr_loc)")
    extra = satisfy(world("At(Hand,Pin1:Grasp_pos)"), goal, Unifier(TYPES), {})
    assert bound(goal, extra) == "At(Hand,Pin1:Grasp_pos)"


def test_typed_variable_binds_only_to_object_of_its_type() -> None:
    # 2.3.1 c: "Grasped(#S_pin)" matches "Grasped(Small_pin_1)", not "Grasped(Lever)"
    goal = cond("Grasped(#S_pin)")
    u = Unifier(TYPES)
    assert bound(goal, satisfy(world("Grasped(Small_pin_1)"), goal, u, {})) == (
        "Grasped(Small_pin_1)"
    )
    assert satisfy(world("Grasped(Lever)"), goal, u, {}) is None
    assert satisfy(world("Grasped(Large_pin_1)"), goal, u, {}) is None


def test_wildcard_goal_matches_anything() -> None:
    goal = cond("At(Hand,-)")
    assert satisfy(world("At(Hand,Lever:Hover_pos)"), goal, Unifier(TYPES), {}) == {}


def test_first_world_condition_decides() -> None:
    goal = cond("Found(*x)")
    extra = satisfy(world("Found(A)\nFound(B)"), goal, Unifier(TYPES), {})
    assert bound(goal, extra) == "Found(A)"


# 2.3.2 -- applying ADD and DELETE lists


def test_delete_with_placeholder_matches_any_parameter() -> None:
    # 2.3.2: "At(Hand,-)" matches "At(Hand,S_pin_1:Hover_pos)", which is deleted
    w = world("At(Hand,S_pin_1:Hover_pos)\nAt(Arm,Home)\nHandempty")
    assert deleted_by(cond("At(Hand,-)"), w) == [cond("At(Hand,S_pin_1:Hover_pos)")]
    apply_lists([cond("At(Hand,-)")], [cond("At(Hand,Lever:Hover_pos)")], w)
    assert set(map(str, w)) == {"At(Hand,Lever:Hover_pos)", "At(Arm,Home)", "Handempty"}


def test_delete_exact_and_missing() -> None:
    w = world("Handempty\nInserted(Peg,Peg_home)\nInserted(Peg2,Peg_home)")
    apply_lists([cond("Handempty"), cond("Inserted(Peg,-)"), cond("Grasped(Peg)")], [], w)
    assert list(map(str, w)) == ["Inserted(Peg2,Peg_home)"]


def test_delete_then_add_keeps_the_added_condition() -> None:
    w = world("At(Hand,A)")
    apply_lists([cond("At(Hand,-)")], [cond("At(Hand,B)")], w)
    assert list(map(str, w)) == ["At(Hand,B)"]


# 2.3.5 -- operators whose ADD list matches the goal


def unify(goal: str, add: str) -> dict[Variable, object] | None:
    return Unifier(TYPES).unify(cond(goal), cond(add), {})  # type: ignore[return-value]


def test_add_list_exact_match() -> None:
    assert unify("Handempty", "Handempty") == {}
    assert unify("Handempty", "Grasped(*object)") is None


def test_add_list_star_parameter_matches_goal() -> None:
    # 2.3.5 b: "Grasped(Casing1)" matches "Grasped(*object)" with *object = Casing1
    add = cond("Grasped(*object)")
    assert bound(add, unify("Grasped(Casing1)", "Grasped(*object)")) == "Grasped(Casing1)"


def test_add_list_typed_parameter_matches_object_of_type() -> None:
    # 2.3.5 c
    assert unify("Grasped(Small_pin_1)", "Grasped(#S_pin)") is not None
    assert unify("Grasped(Large_pin_1)", "Grasped(#S_pin)") is None
    assert unify("Grasped(Casing1)", "Grasped(#S_pin)") is None


def test_typed_goal_never_matches_other_type() -> None:
    # a #S_pin goal must not match a #L_pin effect
    assert unify("Grasped(#S_pin)", "Grasped(#L_pin)") is None
    assert unify("Grasped(#S_pin)", "Grasped(#S_pin)") is not None


def test_typed_goal_matches_star_effect_and_keeps_its_type() -> None:
    extra = unify("Grasped(#S_pin)", "Grasped(*object)")
    assert extra is not None
    (value,) = extra.values()
    assert isinstance(value, VarRef) and value.variable.type == "S_pin"


def test_template_parameter_matches_by_suffix() -> None:
    # *loc>Hover_pos against Site_1>Hover_pos binds *loc to Site_1; another suffix fails
    rule = (
        "Insert(*object,*loc) PRECONDITIONS: END DELETE_LIST: END"
        " ADD_LIST: At(Hand,*loc>Hover_pos) END"
    )
    add = parse_rules(Source("r", rule)).operators[0].add_list[0]
    u = Unifier(TYPES)
    extra = u.unify(cond("At(Hand,Site_1>Hover_pos)"), add, {})
    assert extra is not None and list(extra.values()) == ["Site_1"]
    assert u.unify(cond("At(Hand,Site_1:Hover_pos)"), add, {}) is None
    assert u.unify(cond("At(Hand,>Hover_pos)"), add, {}) is None


def test_variables_with_suffixes_unify_with_each_other() -> None:
    u = Unifier(TYPES)
    a = cond("At(Hand,*g)")
    rule = "R(*loc) PRECONDITIONS: END DELETE_LIST: END ADD_LIST: At(Hand,*loc>Hover_pos) END"
    add = parse_rules(Source("r", rule)).operators[0].add_list[0]
    extra = u.unify(a, add, {})
    assert extra is not None
    loc = add.args[1].variable  # type: ignore[union-attr]
    assert str(resolve_condition(a, {**extra, loc: "Site_1"})) == "At(Hand,Site_1>Hover_pos)"


# 2.3.7 -- partial instantiation, all occurrences at once

PLACE = """
Place(*object,*loc):  PRECONDITIONS:  Grasped(*object)
                               Found(*loc)
                               At(Hand,*loc>hover_pos)
                               END
                        DELETE_LIST:  END
                        ADD_LIST:    Positioned(*object,*loc)
                               END
"""


def test_partial_instantiation_replaces_the_variable_as_a_substring() -> None:
    # 2.3.7's own example, with its ':' after the header and lower-case 'hover_pos'
    op = parse_rules(Source("rules.txt", PLACE)).operators[0]
    loc = op.header.args[1].variable  # type: ignore[union-attr]
    obj = op.header.args[0].variable  # type: ignore[union-attr]
    half = use_of(op, {loc: "Site_1"})
    assert str(half.header) == "Place(*object,Site_1)"
    assert list(map(str, half.preconditions)) == [
        "Grasped(*object)",
        "Found(Site_1)",
        "At(Hand,Site_1>hover_pos)",
    ]
    assert list(map(str, half.add_list)) == ["Positioned(*object,Site_1)"]
    step, _ = instantiate(use_of(op, {loc: "Site_1", obj: "Lever"}), {}, ObjectTypes())
    assert str(step) == "Place(Lever,Site_1)"
    assert list(map(str, step.preconditions))[2] == "At(Hand,Site_1>hover_pos)"


def test_variable_names_match_case_insensitively() -> None:
    # Appendix A's Grasp adds Grasped(*Object) for its variable *object
    rule = (
        "Grasp(*object) PRECONDITIONS: Handempty END DELETE_LIST: Handempty END"
        " ADD_LIST: Grasped(*Object) END"
    )
    op = parse_rules(Source("rules.txt", rule)).operators[0]
    (v,) = op.variables()
    step, _ = instantiate(use_of(op, {v: "Casing1"}), {}, ObjectTypes())
    assert list(map(str, step.add_list)) == ["Grasped(Casing1)"]
    assert str(op.add_list[0]) == "Grasped(*Object)"  # the spelling is kept for messages


def test_unbound_typed_variable_takes_an_object_of_its_type() -> None:
    rule = "Find(#S_pin) PRECONDITIONS: END DELETE_LIST: END ADD_LIST: Found(#S_pin) END"
    op = parse_rules(Source("rules.txt", rule), TYPES).operators[0]
    step, chosen = instantiate(use_of(op, {}), {}, TYPES)
    assert str(step) == "Find(Small_pin_1)"
    assert list(chosen.values()) == ["Small_pin_1"]


def test_placeholder_is_a_wildcard_and_constants_are_case_sensitive() -> None:
    c = cond("At(Hand,-)")
    assert c.args[1] is Wildcard.ANY
    assert satisfy(world("At(hand,X)"), c, Unifier(TYPES), {}) is None


@pytest.mark.parametrize(
    ("text", "canonical"),
    [
        ("At(Hand, Starting_Loc)", "At(Hand,Starting_Loc)"),
        ("At ( Hand ,Starting_Loc )", "At(Hand,Starting_Loc)"),
        ("Handempty", "Handempty"),
    ],
)
def test_whitespace_is_free_and_printing_is_canonical(text: str, canonical: str) -> None:
    assert str(cond(text)) == canonical
