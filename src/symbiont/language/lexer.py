"""Reading the report's input files into tokens, with places for error messages.

Identifiers are "any printable character except 'space', 'comma', #, (, ), *" (2.2.1);
``*`` and ``#`` may only begin a parameter. Whitespace (space, tab, newlines) is free
between tokens, so ``At(Hand, Starting_Loc)`` reads as ``At(Hand,Starting_Loc)``.
"""

from __future__ import annotations

import enum
import os
import stat
from itertools import repeat  # imported already, by collections

from symbiont.errors import InputError
from symbiont.limits import limits, long_line
from symbiont.paths import file_path

_TOKEN = r"[(),]|[^ \t\r\n\f\v(),]+"
"""A token, as a regular expression: what ``Source.tokens`` reads without one (start-up)."""
_NOT_SPACE_HERE = "\x1c\x1d\x1e\x1f"
"""What ``str.split()`` takes for whitespace in ASCII text and ``_TOKEN`` does not."""
_NOT_SPACE_HERE_UNICODE = _NOT_SPACE_HERE + "\x85\xa0\u1680\u2000\u2001\u2002\u2003\u2004"
_NOT_SPACE_HERE_UNICODE += "\u2005\u2006\u2007\u2008\u2009\u200a\u2028\u2029\u202f\u205f\u3000"
"""The same in any text: each character ``str.isspace`` but the six of ``_TOKEN``."""
_FORBIDDEN = r"[^!-~]|[,#()*]"
"""What 2.2.1's alphachar is not: printable ASCII except space, comma, '#', '(', ')', '*'
(compiled only for a text that has one: start-up, issue 9)."""


class TokenKind(enum.Enum):
    WORD = "word"
    """An identifier, keyword or parameter: a run of anything but whitespace and ``(),``."""
    LPAREN = "("
    RPAREN = ")"
    COMMA = ","
    EOF = "end of file"


TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from typing import NamedTuple

    class _Token(NamedTuple):
        kind: TokenKind
        text: str
        offset: int
else:
    from collections import namedtuple

    _Token = namedtuple("Token", ("kind", "text", "offset"))


class Token(_Token):  # immutable like the dataclasses, and cheaper to make by the hundred
    __slots__ = ()

    def describe(self) -> str:
        """How an error message names this token."""
        if self.kind is TokenKind.EOF:
            return "end of file"
        return repr(self.text)


_PUNCTUATION = {"(": TokenKind.LPAREN, ")": TokenKind.RPAREN, ",": TokenKind.COMMA}


_STDIN_READ: list[bool] = []


def read_stdin(limit: int, error: type[InputError] = InputError) -> bytes:
    """Standard input's bytes, at most ``limit``, for a file named ``-`` (once per process)."""
    import sys

    if _STDIN_READ:
        raise error("-", 1, 1, "expected standard input once, found '-' for a second file")
    _STDIN_READ.append(True)
    data = sys.stdin.buffer.read(limit + 1)
    if len(data) > limit:
        raise error("-", 1, 1, f"expected a file of at most {limit} bytes, found more")
    return data


class Source:
    """The text of one input file and the means to turn an offset into a place."""

    def __init__(self, name: str, text: str) -> None:
        self.name = name
        self.text = text
        starts = [0]
        at = text.find("\n")
        while at >= 0:
            starts.append(at + 1)
            at = text.find("\n", at + 1)
        self._line_starts = starts

    @classmethod
    def read(
        cls,
        path: str | os.PathLike[str],
        error: type[InputError] = InputError,
        unreadable: type[InputError] | None = None,
    ) -> Source:
        """Read a UTF-8 text file, an ``error`` with its place if it is not one.

        A missing or unreadable file is an ``unreadable`` error (by default ``error`` too).
        ``-`` is standard input (read once: a second ``-`` in one command is an error).
        """
        name = file_path(os.fspath(path))
        missing = unreadable or error
        limit = limits().max_file_bytes
        if name == "-":
            return cls.decode(name, read_stdin(limit, error), error)
        try:
            info = os.stat(name)
            if stat.S_ISDIR(info.st_mode):
                raise IsADirectoryError
            if not stat.S_ISREG(info.st_mode):  # a FIFO or a device would block or not end
                raise missing(name, 1, 1, "expected a regular file, found a pipe or a device")
            if info.st_size > limit:
                raise error(
                    name,
                    1,
                    1,
                    f"expected a file of at most {limit} bytes, found {info.st_size} bytes"
                    " (SYMBIONT_MAX_FILE_BYTES sets the limit)",
                )
            with open(name, "rb") as f:
                data = f.read(limit + 1)
            if len(data) > limit:
                raise error(name, 1, 1, f"expected a file of at most {limit} bytes, found more")
        except FileNotFoundError:
            raise missing(name, 1, 1, "expected a file, found none at this path") from None
        except IsADirectoryError:
            raise missing(name, 1, 1, "expected a file, found a directory") from None
        except OSError as e:
            reason = (e.strerror or str(e)).lower()
            raise missing(name, 1, 1, f"expected a readable file, found {reason}") from None
        return cls.decode(name, data, error)

    @classmethod
    def decode(cls, name: str, data: bytes, error: type[InputError] = InputError) -> Source:
        """The text of ``data``: UTF-8, a leading byte-order mark dropped.

        A NUL byte marks binary data; any other byte that is not UTF-8 marks text in
        another encoding. Either is an ``error`` at its place (columns count characters).
        """
        if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
            raise error(name, 1, 1, "expected UTF-8 text, found UTF-16 (a byte-order mark)")
        if data.startswith(b"\xef\xbb\xbf"):
            data = data[3:]
        max_line = limits().max_line_bytes
        long = long_line(data, max_line)
        if long is not None:
            line, start = long
            raise error(
                name,
                line,
                len(data[start : start + max_line].decode("utf-8", "replace")) + 1,
                f"expected a line of at most {max_line} bytes, found a longer one"
                " (SYMBIONT_MAX_LINE_BYTES sets the limit)",
            )
        nul = data.find(b"\x00")
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as e:
            bad = e.start if nul < 0 else min(nul, e.start)
        else:
            if nul < 0:
                return cls(name, text)
            bad = nul
        line_start = data.rfind(b"\n", 0, bad) + 1
        line = data.count(b"\n", 0, bad) + 1
        col = len(data[line_start:bad].decode("utf-8")) + 1
        found = "binary data" if nul >= 0 else "a byte that is not UTF-8"
        raise error(name, line, col, f"expected UTF-8 text, found {found} (byte 0x{data[bad]:02x})")

    def place(self, offset: int) -> tuple[int, int]:
        """1-based line and column of a character offset."""
        starts = self._line_starts
        lo, hi = 0, len(starts)
        while lo < hi:  # bisect_right, without the _bisect library to load (start-up)
            mid = (lo + hi) // 2
            if offset < starts[mid]:
                hi = mid
            else:
                lo = mid + 1
        return lo, offset - starts[lo - 1] + 1

    def error(self, kind: type[InputError], offset: int, message: str) -> InputError:
        line, col = self.place(offset)
        return kind(self.name, line, col, message)

    def tokens(self) -> list[Token]:
        """The tokens of the whole text, ending with an EOF token."""
        text = self.text
        kinds = _PUNCTUATION
        word = TokenKind.WORD
        extra = _NOT_SPACE_HERE if text.isascii() else _NOT_SPACE_HERE_UNICODE
        if any(c in text for c in extra):  # whitespace to str.split, not to _TOKEN: rare
            import re

            found = [(m.group(), m.start()) for m in re.finditer(_TOKEN, text)]
            pieces = [piece for piece, _ in found]
            offsets = [at for _, at in found]
        else:
            # Without the regular expression (start-up, issue 9): the same tokens, as the
            # pieces between whitespace once each of ``(),`` is a piece of its own, and each
            # found from the end of the one before (only whitespace lies between the two).
            pieces = text.replace("(", " ( ").replace(")", " ) ").replace(",", " , ").split()
            find = text.find
            offsets = []
            offset = offsets.append
            at = 0
            for piece in pieces:
                at = find(piece, at)
                offset(at)
                at += len(piece)
        # made by tuple.__new__, what Token(...) calls, without its Python frame per token
        kinds_of = map(kinds.get, pieces, repeat(word))
        out = list(map(tuple.__new__, repeat(Token), zip(kinds_of, pieces, offsets, strict=True)))
        out.append(Token(TokenKind.EOF, "", len(text)))
        return out


def forbidden_char(text: str, start: int = 0) -> int:
    """Index of the first character of ``text[start:]`` not allowed in an identifier, or -1."""
    rest = text[start:] if start else text
    if (
        rest.isascii()
        and rest.isprintable()
        and " " not in rest
        and "," not in rest
        and "#" not in rest
        and "(" not in rest
        and ")" not in rest
        and "*" not in rest
    ):
        return -1  # printable ASCII, and none of 2.2.1's exclusions
    import re  # for a text that has one: bad input (start-up, issue 9)

    m = re.compile(_FORBIDDEN).search(text, start)
    return -1 if m is None else m.start()


def forbidden_reason(ch: str, in_parameter: bool = False) -> str:
    """Why ``ch``, found by ``forbidden_char``, cannot be there: the hint of an error message."""
    if not "!" <= ch <= "~":
        return "identifiers are printable ASCII"
    if in_parameter and ch in "*#":
        return "'*' and '#' may only begin a parameter"
    return "identifiers exclude space, ',', '#', '(', ')', '*'"


def describe_char(ch: str) -> str:
    """How an error message names a character: ``'*'``, or ``U+00A0 (no-break space)``."""
    if ch.isprintable() and ch != " ":
        return repr(ch)
    import unicodedata  # a shared library, for bad input only (start-up, issue 9)

    name = unicodedata.name(ch, "")
    return f"U+{ord(ch):04X}" + (f" ({name.lower()})" if name else "")
