"""``symbiont.interface.plainargs``: a plain ``plan`` command line read without argparse gives
what argparse gives; every other line is left to argparse."""

from __future__ import annotations

import argparse
import contextlib
import io

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.interface.cli import build_parser
from symbiont.interface.plainargs import DEFAULTS, OPTIONS, plain_plan_args
from symbiont.planners import PLANNERS


def _plan_parser() -> argparse.ArgumentParser:
    parser = build_parser("plan")
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return commands.choices["plan"]


def _argparse(argv: list[str]) -> dict[str, object] | None:
    """What argparse reads from ``argv`` (``None``: it refuses the line)."""
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        try:
            args, extra = build_parser("plan").parse_known_args(argv)
        except SystemExit:
            return None
    return None if extra else _shown(vars(args))


def _shown(values: dict[str, object]) -> dict[str, object]:
    """The values by their reprs (``nan`` is not equal to itself)."""
    return {k: repr(v) for k, v in values.items()}


def test_the_options_are_the_plan_parsers() -> None:
    """Every option of argparse's ``plan`` parser is in ``OPTIONS`` with its attribute, and
    takes a value exactly when it does; every attribute's default is argparse's."""
    actions = [a for a in _plan_parser()._actions if not isinstance(a, argparse._HelpAction)]
    strings = {s: a for a in actions for s in a.option_strings}
    assert set(strings) == set(OPTIONS)
    for string, action in strings.items():
        attribute, read = OPTIONS[string]
        assert attribute == action.dest
        assert (read is None) == (action.nargs == 0), string
        if action.choices is not None:  # read refuses what is not a choice
            for choice in action.choices:
                assert read is not None and read(choice) == choice
            with pytest.raises(ValueError):
                read("not-a-choice")  # type: ignore[misc]
        elif read is not None and action.type is not None:
            assert read is action.type, string
    dests = {a.dest for a in actions}
    assert dests | {"command"} == set(DEFAULTS)
    assert vars(build_parser("plan").parse_args(["plan"])) == DEFAULTS


VALUES = st.sampled_from(
    ["search", "goalstack", "optimal", "json", "text", "xml", "1", "0", "-1", "2.5", "1e400",
     "nan", "inf", "1_000", " 7 ", "x", "", "a/b/", "./a//b", "/", "-", "--", "-x", "A(b,c)",
     "A=b", "examples/cranfield", "plan", "--emt", "-o"]
)  # fmt: skip
WORDS = st.one_of(
    st.sampled_from(sorted(OPTIONS)),
    st.sampled_from(
        [
            "--plan",
            "--em",
            "-h",
            "--help",
            "--",
            "-",
            "-oout.txt",
            "-o=x",
            "--emt=",
            "--emt=1",
            "--goal=A=b",
            "--format=json",
            "--time-limit=-1",
            "--version",
            "--outpu",
            "--max-iterations=3",
            "---emt",
            "-5",
            "-1.5",
            "- x",
        ]
    ),  # fmt: skip
    VALUES,
    st.text(max_size=6),
)


@settings(max_examples=1500, deadline=None)
@given(st.lists(WORDS, max_size=7))
def test_what_plainargs_reads_argparse_reads_alike(words: list[str]) -> None:
    argv = ["plan", *words]
    read = plain_plan_args(argv)
    if read is not None:
        assert _argparse(argv) == _shown(vars(read))


def _plain_line() -> st.SearchStrategy[list[str]]:
    """A plain ``plan`` line: options in full with values argparse takes, one job at most."""
    value_of = {
        "--planner": st.sampled_from(sorted(PLANNERS)),
        "--format": st.sampled_from(["text", "json"]),
        "--time-limit": st.sampled_from(["0", "2.5", "60", "1e400", "nan"]),
        "--max-iterations": st.sampled_from(["1", "300", "10" * 30, "-4"]),
        "--goal": st.sampled_from(["Assembled(Benchmark)", "A(b, c)", ""]),
    }
    paths = st.sampled_from(["examples/cranfield", "a//b/", "/tmp/x", "x.txt", "."])

    @st.composite
    def line(draw: st.DrawFn) -> list[str]:
        groups: list[list[str]] = []  # an option with its value, or the job
        for flag in draw(st.lists(st.sampled_from(sorted(OPTIONS)), max_size=6)):
            attribute, read = OPTIONS[flag]
            if read is None:
                groups.append([flag])
                continue
            value = draw(value_of.get(flag, paths))
            if value.startswith("-") or draw(st.booleans()):
                groups.append([f"{flag}={value}" if flag != "-o" else f"--output={value}"])
            else:
                groups.append([flag, value])
        if draw(st.booleans()):
            groups.insert(draw(st.integers(0, len(groups))), [draw(paths)])
        words = [w for g in groups for w in g]
        return ["plan", *words]

    return line()


@settings(max_examples=500, deadline=None)
@given(_plain_line())
def test_a_plain_line_is_read_without_argparse(argv: list[str]) -> None:
    read = plain_plan_args(argv)
    assert read is not None, argv
    assert _argparse(argv) == _shown(vars(read))


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "--help"],
        ["plan", "a", "b"],
        ["plan", "--plan", "search"],
        ["plan", "--planner", "nope"],
        ["plan", "--time-limit", "x"],
        ["plan", "--emt=yes"],
        ["plan", "--goal"],
        ["plan", "--", "a"],
        ["run", "a"],
        [],
    ],
)
def test_anything_else_is_left_to_argparse(argv: list[str]) -> None:
    assert plain_plan_args(argv) is None
