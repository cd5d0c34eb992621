"""Where things are written in a PDDL file: its parenthesised lists, with their offsets.

The ``pddl`` package parses the PDDL but keeps no places, and keeps sets where the file has an
order. ``PddlText`` reads the same text as nested lists of words so that an error can name the
line and column of the construct it is about, and the importer can keep the file's order of
actions, objects and initial facts. ``;`` starts a comment to the end of the line.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field

from symbiont.language.lexer import Source
from symbiont.pddl.errors import PddlError

_TOKEN = re.compile(r";[^\n]*|[()]|[^\s();]+")


@dataclass(frozen=True, slots=True)
class Word:
    text: str
    offset: int


@dataclass(slots=True)
class SList:
    """A parenthesised list: where it starts and ends, and its words and lists in order."""

    start: int
    end: int = -1
    items: list[Word | SList] = field(default_factory=list)

    @property
    def head(self) -> str:
        """The first word, case-folded; ``''`` when the list starts with a list or is empty."""
        first = self.items[0] if self.items else None
        return first.text.casefold() if isinstance(first, Word) else ""

    def lists(self) -> Iterator[SList]:
        """The lists directly inside this one."""
        return (i for i in self.items if isinstance(i, SList))

    def words(self) -> list[Word]:
        """The words directly inside this one."""
        return [i for i in self.items if isinstance(i, Word)]

    def walk(self) -> Iterator[SList]:
        """This list and every list inside it, in the order they start."""
        yield self
        for i in self.lists():
            yield from i.walk()


class PddlText:
    """The lists of one PDDL file; ``root`` holds the top-level ones (``(define ...)``)."""

    def __init__(self, source: Source) -> None:
        self.source = source
        self.root = SList(0, len(source.text))
        stack = [self.root]
        for m in _TOKEN.finditer(source.text):
            tok = m.group()
            if tok[0] == ";":
                continue
            if tok == "(":
                new = SList(m.start())
                stack[-1].items.append(new)
                stack.append(new)
            elif tok == ")":
                if len(stack) > 1:
                    stack.pop().end = m.end()
            else:
                stack[-1].items.append(Word(tok, m.start()))
        for unclosed in stack[1:]:
            unclosed.end = len(source.text)

    def sections(self) -> Iterator[SList]:
        """The sections of the ``define``: ``(:requirements ...)``, ``(:action ...)``, ..."""
        for top in self.root.lists():
            if top.head == "define":
                yield from top.lists()

    def section(self, head: str) -> SList | None:
        return next((s for s in self.sections() if s.head == head), None)

    def action(self, name: str) -> SList | None:
        """The ``(:action NAME ...)`` list."""
        for s in self.sections():
            words = s.words()
            if (
                s.head == ":action"
                and len(words) > 1
                and words[1].text.casefold() == name.casefold()
            ):
                return s
        return None

    def part(self, action: SList, keyword: str) -> tuple[int, int]:
        """Offsets of the part of ``action`` from ``keyword`` (``:effect``) to the next one."""
        start, end = action.start, action.end
        for item in action.items:
            if isinstance(item, Word) and item.text.startswith(":"):
                if item.text.casefold() == keyword:
                    start = item.offset
                elif start != action.start and item.offset > start:
                    end = item.offset
                    break
        return start, end

    def find(self, heads: tuple[str, ...], within: SList, start: int = 0, end: int = -1) -> int:
        """Offset of the first list headed by one of ``heads`` in ``within`` and in
        ``[start, end)``; else the start of ``within``."""
        end = within.end if end < 0 else end
        for lst in within.walk():
            if lst.head in heads and start <= lst.start < end:
                return lst.start
        return within.start

    def word(self, text: str, within: SList) -> int:
        """Offset of the first word ``text`` (ignoring case) in ``within``, else its start."""
        folded = text.casefold()
        for lst in within.walk():
            for w in lst.words():
                if w.text.casefold() == folded:
                    return w.offset
        return within.start

    def error(self, offset: int, message: str) -> PddlError:
        line, col = self.source.place(offset)
        return PddlError(self.source.name, line, col, message)
