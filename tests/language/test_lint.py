"""``symbiont check``'s rule warnings (``language/lint.py``) on rules written many times over:
the same warnings, each condition named once, in work that does not grow with the repeats
(a pasted line repeated thousands of times made ``check`` run for minutes; bad input, issue 15)."""

from __future__ import annotations

import sys
from collections.abc import Callable

from symbiont.language.lexer import Source
from symbiont.language.lint import LintWarning, lint_rules
from symbiont.language.parser import parse_rules


def _rules(add_lines: list[str]) -> str:
    return (
        "Look(*obj) PRECONDITIONS: Visible(*obj) END\n"
        "DELETE_LIST: END\n"
        f"ADD_LIST: {' '.join(add_lines)} END\n"
    )


def _lint(text: str) -> list[LintWarning]:
    return lint_rules(parse_rules(Source("rules.txt", text)))


def _calls(f: Callable[[], object]) -> int:
    """How many Python functions ``f`` calls (a count, not a time)."""
    count = 0

    def profile(frame: object, event: str, arg: object) -> None:
        nonlocal count
        if event == "call":
            count += 1

    sys.setprofile(profile)
    try:
        f()
    finally:
        sys.setprofile(None)
    return count


def test_a_repeated_add_line_gives_the_warnings_of_one() -> None:
    once = _lint(_rules(["Seen(*obj)", "Known(*other)", "Known(*other)"]))
    many = _lint(_rules(["Seen(*obj)", *["Known(*other)"] * 500]))
    assert [w.message for w in many] == [w.message for w in once]
    assert any("so Known(*other) can never be instantiated" in w.message for w in many)


def test_linting_grows_linearly_with_the_repeats() -> None:
    """Every ADD condition was checked against every effect: 27,000 repeated lines took
    minutes (twice the lines, four times the work). Parsed first: only the lint is counted."""

    def work(n: int) -> Callable[[], object]:
        rules = parse_rules(Source("rules.txt", _rules(["Seen(*obj)", *["Known(*other)"] * n])))
        return lambda: lint_rules(rules)

    small, large = _calls(work(1_000)), _calls(work(2_000))
    assert large <= 2.5 * small, (small, large)


def test_a_long_list_is_named_in_part() -> None:
    free = [f"Part{i}(*p{chr(97 + i)})" for i in range(12)]
    (warning,) = [w for w in _lint(_rules(["Seen(*obj)", *free])) if "matching Seen" in w.message]
    assert "chosen for a goal matching Seen(*obj), *pa, *pb," in warning.message
    assert "*ph and 4 more are bound by neither the goal nor a precondition" in warning.message
    assert "so Part0(*pa), Part1(*pb)," in warning.message
    assert "Part7(*ph) and 4 more can never be instantiated" in warning.message
