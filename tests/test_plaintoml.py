"""``symbiont.plaintoml`` reads what ``tomllib`` reads, or leaves the text to it."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont import plaintoml

ROOT = Path(__file__).resolve().parent.parent

KEYS = st.sampled_from(["a", "b", "rules", "task_tree", "groups", "x-1", "9", "a b", '"q"', ""])
SCALARS = st.sampled_from(
    [
        '"rules.txt"',
        '""',
        "'lit\\eral'",
        '"a#b"',
        '"tab\there"',
        '"esc\\n"',
        '"ctl\x01"',
        '"""multi"""',
        "'''x'''",
        '"unclosed',
        "0",
        "-0",
        "+7",
        "007",
        "12345678901234567890",
        "1_000",
        "1.5",
        "true",
        "false",
        "True",
        "1979-05-27",
        "{ a = 1 }",
        "",
        "inf",
    ]
)
VALUES = st.one_of(
    SCALARS,
    st.lists(SCALARS, max_size=4).map(lambda xs: "[" + ", ".join(xs) + "]"),
    st.lists(SCALARS, max_size=3).map(lambda xs: "[" + ",".join(xs) + ",]"),
    st.just("[[1], 2]"),
    st.just("[1 2]"),
)
HEADERS = st.lists(KEYS, min_size=1, max_size=3).map(".".join)
COMMENT = st.sampled_from(["", " # note", "# x\x7f", "\t#\tc", " x"])
LINES = st.one_of(
    st.tuples(KEYS, st.sampled_from([" = ", "=", " =\t", " "]), VALUES, COMMENT).map("".join),
    st.tuples(
        st.sampled_from(["[", "[[", "[ "]), HEADERS, st.sampled_from(["]", "]]", " ]"]), COMMENT
    ).map("".join),
    st.sampled_from(["", "   ", "# comment", "#\x00", "\t"]),
)
TEXTS = st.tuples(st.lists(LINES, max_size=8), st.sampled_from(["\n", "\r\n", "\r"])).map(
    lambda t: t[1].join(t[0])
)


def _tomllib(text: str) -> object:
    try:
        return tomllib.loads(text)
    except ValueError as e:  # TOMLDecodeError, or a number past Python's limits
        return type(e)


@settings(max_examples=1500, deadline=None)
@given(TEXTS)
def test_plain_toml_is_read_as_tomllib_reads_it(text: str) -> None:
    plain = plaintoml.loads(text)
    if plain is not None:
        assert plain == _tomllib(text)


@pytest.mark.parametrize(
    "path", sorted(ROOT.glob("examples/**/*.toml")), ids=lambda p: str(p.relative_to(ROOT))
)
def test_every_example_file_is_plain_or_left_to_tomllib(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    plain = plaintoml.loads(text)
    assert plain is None or plain == tomllib.loads(text)


def test_the_job_files_are_read_without_tomllib() -> None:
    """The fast path is taken where start-up matters: every example's job.toml."""
    jobs = sorted(ROOT.glob("examples/*/job.toml"))
    assert jobs
    for job in jobs:
        text = job.read_text(encoding="utf-8")
        assert plaintoml.loads(text) == tomllib.loads(text), job


@pytest.mark.parametrize(
    "text",
    [
        "a = 1\na = 2",  # a duplicate key
        "[t]\n[t]",  # a table defined twice
        "[t.u]\n[t]",  # defined after it was made implicitly: valid TOML, left to tomllib
        "[[t]]\n[t]",
        "t = 1\n[t.u]",
        "a = 'x'\r",  # a lone CR
        'a = "\\u00e9"',  # escapes
        "a = 1.0",
        "a.b = 1",  # dotted keys
    ],
)
def test_what_is_left_to_tomllib(text: str) -> None:
    assert plaintoml.loads(text) is None


def test_arrays_of_tables() -> None:
    text = "[[task_tree.groups]]\nactions = ['Find', \"Move_Arm\"]\n[[task_tree.groups]]\n"
    text += "actions = []\n[task_tree.groups.more]\nk = -3 # c\n"
    assert plaintoml.loads(text) == tomllib.loads(text)
