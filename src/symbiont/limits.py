"""The size limits of every input file, so that no input is read for ever (issue 15).

Every reader is linear in the size of its input, and an input past one of these limits is
bad input with its place, not a long wait:

========================  ==========  ==================================================
limit                     default     environment variable that overrides it
========================  ==========  ==================================================
bytes in a file           64 MiB      ``SYMBIONT_MAX_FILE_BYTES``
bytes in a line           1 MiB       ``SYMBIONT_MAX_LINE_BYTES``
nesting depth             64          ``SYMBIONT_MAX_NESTING`` (TOML arrays and tables,
                                      PDDL lists)
========================  ==========  ==================================================

Event logs (journals) are exempt: they are written by Symbiont and grow with the run.
The checks run in C-level string scans (``bytes.find``), so rejecting a 9 MiB one-line file
takes milliseconds (``benchmarks/README.md``).
"""

from __future__ import annotations

import os

from symbiont.values import frozen

MIB = 1024 * 1024
MAX_SECONDS = 1e9
"""The longest duration an input file may give (about 32 years): no attempt at an action
takes longer, and past it the allocator's estimates (squares of durations) overflow."""


def _env(name: str, default: int) -> int:
    value = os.environ.get(name, "")
    try:
        n = int(value)
    except ValueError:
        return default
    return n if n > 0 else default


@frozen
class InputLimits:
    max_file_bytes: int = 64 * MIB
    max_line_bytes: int = 1 * MIB
    max_nesting: int = 64

    @classmethod
    def from_environment(cls) -> InputLimits:
        return cls(
            _env("SYMBIONT_MAX_FILE_BYTES", 64 * MIB),
            _env("SYMBIONT_MAX_LINE_BYTES", 1 * MIB),
            _env("SYMBIONT_MAX_NESTING", 64),
        )


def limits() -> InputLimits:
    """The limits in force (the environment is read each time: tests may change it)."""
    return InputLimits.from_environment()


def long_line(data: bytes, max_line: int) -> tuple[int, int] | None:
    """``(line, byte offset of the line's start)`` of the first line longer than
    ``max_line`` bytes, or ``None``. Linear, in C: one ``find`` per line."""
    if len(data) <= max_line:
        return None
    start, line = 0, 1
    n = len(data)
    while start < n:
        end = data.find(b"\n", start)
        if end < 0:
            end = n
        if end - start > max_line:
            return line, start
        start, line = end + 1, line + 1
    return None


_BRACKETS = {"toml": r"""[\[\]{}"'#\n\\]""", "pddl": r"[()\n;]"}
"""The scanned characters of each kind, compiled when first used (start-up, issue 9)."""


_OPENING = {"toml": "[{", "pddl": "("}


def too_deep(text: str, kind: str, max_depth: int) -> int | None:
    """The offset of the bracket that opens one level deeper than ``max_depth`` in a TOML
    (``[ ] { }``) or PDDL (``( )``) text, outside strings and comments; ``None`` if none.
    Linear: one regular-expression scan over the brackets, quotes and comment marks, made
    only when the text has more opening brackets than ``max_depth`` (start-up, issue 9)."""
    if sum(text.count(b) for b in _OPENING[kind]) <= max_depth:
        return None  # no bracket can open deeper than the number of opening brackets
    import re  # only past the count above (start-up, issue 9)

    depth = 0
    quote = ""
    comment = False
    escaped_at = -2
    for m in re.finditer(_BRACKETS[kind], text):
        ch, at = m.group(), m.start()
        if comment:
            if ch == "\n":
                comment = False
            continue
        if quote:
            if ch == "\\" and quote == '"':
                escaped_at = at
            elif ch == quote and escaped_at != at - 1:
                quote = ""
            continue
        if ch in "#;":
            comment = True
        elif ch in "\"'":
            quote = ch
        elif ch in "[{(":
            depth += 1
            if depth > max_depth:
                return at
        elif ch in "]})":
            depth = max(0, depth - 1)
    return None
