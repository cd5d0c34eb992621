"""Report names to PDDL names and back: legal, readable, unique ignoring case, reversible."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
from pddl.custom_types import parse_name

from symbiont.pddl.names import PDDL_KEYWORDS, PDDL_NAME, PddlNames, ReportNames, pddl_spelling

# 2.2.1: any printable ASCII except space, comma, '#', '(', ')', '*'.
REPORT_CHARS = "".join(chr(c) for c in range(0x21, 0x7F) if chr(c) not in ",#()*")
report_identifiers = st.text(alphabet=REPORT_CHARS, min_size=1, max_size=12)


@given(st.lists(report_identifiers, min_size=1, max_size=40, unique=True))
def test_names_are_legal_unique_ignoring_case_and_reversible(idents: list[str]) -> None:
    names = PddlNames()
    given_names = [names.name(i) for i in idents]
    for n in given_names:
        assert PDDL_NAME.match(n), n
        assert n.casefold() not in PDDL_KEYWORDS
        assert parse_name(n) == n  # the pddl package takes it
    assert len({n.casefold() for n in given_names}) == len(idents)
    for ident, n in zip(idents, given_names, strict=True):
        assert names.key(n) == ident
        assert names.key(n.upper()) == ident  # planners print names in any case
        assert names.name(ident) == n  # the same report name keeps its PDDL name


@given(report_identifiers)
def test_a_legal_pddl_name_is_kept_as_it_is(ident: str) -> None:
    if PDDL_NAME.match(ident) and ident.casefold() not in PDDL_KEYWORDS:
        assert PddlNames().name(ident) == ident


def test_string_built_names_read_well() -> None:
    names = PddlNames()
    assert names.name("Casing1:Hover_pos") == "Casing1-Hover_pos"
    assert names.name("Jig_axis>Hover_pos") == "Jig_axis-Hover_pos"
    assert names.name("Jig_axis:Hover_pos") == "Jig_axis-Hover_pos-2"  # differs by punctuation


def test_names_that_differ_only_by_case_get_two_names() -> None:
    names = PddlNames()
    assert (names.name("Lever"), names.name("lever"), names.name("LEVER")) == (
        "Lever",
        "lever-2",
        "LEVER-3",
    )


def test_keywords_and_names_not_starting_with_a_letter() -> None:
    names = PddlNames()
    assert names.name("and") == "and-2"
    assert names.name("Object") == "Object-2"
    assert pddl_spelling("1st") == "x1st"
    assert pddl_spelling("_pos") == "x_pos"
    assert pddl_spelling("!!") == "x-"


def test_keys_other_than_names_are_spelt_after_their_text() -> None:
    names = PddlNames()
    assert names.name(("action", 0), "Find--Casing1") == "Find--Casing1"
    assert names.name(("action", 1), "Find--Casing1") == "Find--Casing1-2"
    assert names.key("find--casing1-2") == ("action", 1)


def test_report_names_keep_one_spelling_per_pddl_name() -> None:
    names = ReportNames()
    assert names.of("on") == "on"
    assert names.of("ON") == "on"
    assert names.of("END") == "End"  # not the report's keyword
    assert names.of("end") == "End"
    assert names.fresh("On") == "On_2"
    assert names.fresh("Is_block") == "Is_block"
    assert names.fresh("Is_block") == "Is_block_2"
