"""The tokenizer reads without a regular expression what ``_TOKEN`` reads (start-up, issue 9).

``Source.tokens`` splits the text on whitespace once each of ``(),`` is a piece of its own;
``str.split()`` takes more characters for whitespace than the six of ``_TOKEN`` (``\\x1c``,
``\\xa0``, ``\\u2028``...), and a text with one of those is read with the regular expression.
"""

from __future__ import annotations

import re

from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.language.lexer import _TOKEN, Source, Token, TokenKind

_KINDS = {"(": TokenKind.LPAREN, ")": TokenKind.RPAREN, ",": TokenKind.COMMA}


def _by_the_regex(text: str) -> list[Token]:
    out = [Token(_KINDS.get(m.group(), TokenKind.WORD), m.group(), m.start()) for m in
           re.finditer(_TOKEN, text)]  # fmt: skip
    return [*out, Token(TokenKind.EOF, "", len(text))]


_EVERY_SPACE = "".join(chr(c) for c in range(0x3001) if chr(c).isspace())
_ALPHABET = st.sampled_from(f"(),*#:aZ_1-é{_EVERY_SPACE}") | st.characters()


@settings(max_examples=500)
@given(st.text(_ALPHABET, max_size=60))
def test_the_tokens_are_those_of_the_regular_expression(text: str) -> None:
    assert Source("t", text).tokens() == _by_the_regex(text)


def test_whitespace_only_str_split_knows_is_part_of_a_word() -> None:
    for space in _EVERY_SPACE:
        text = f"At(Hand,{space}Loc) x{space}y"
        assert Source("t", text).tokens() == _by_the_regex(text), repr(space)


def test_a_job_s_rules_read_as_by_the_regular_expression() -> None:
    from conftest import REPO

    for path in sorted((REPO / "examples").glob("*/*.txt")):
        source = Source.read(path)
        assert source.tokens() == _by_the_regex(source.text), path
