"""Plain TOML read without ``tomllib``: the subset the job and input files are written in.

``tomllib`` costs ``symbiont plan`` more at start-up than the whole planning of the report's
job (issue 9): it imports ``typing``, ``datetime`` and ``string`` and compiles its regular
expressions. ``loads`` reads the plain part of TOML 1.0 --

* comments, blank lines, LF or CRLF line ends;
* ``key = value`` with a bare key (``A-Za-z0-9_-``);
* ``[a.b]`` and ``[[a.b]]`` headers of bare keys, no spaces inside the brackets;
* values on one line: basic strings without escapes, literal strings, decimal integers of at
  most 18 digits, ``true``, ``false``, and arrays of these

-- and returns exactly what ``tomllib.loads`` returns for such a text. For anything else (any
other construct, any text it is not sure is valid TOML: a duplicate key, a table defined
twice, a control character) it returns ``None``, and ``TomlFile`` reads the text with
``tomllib``, which also makes every error message. So a text is never read differently, only
faster; ``tests/test_plaintoml.py`` checks both readers agree on generated texts.
"""

from __future__ import annotations

TYPE_CHECKING = False  # not typing's (start-up, issue 9)
if TYPE_CHECKING:
    from typing import Any

BARE = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-")
_SCALAR_END = " \t,]#"


def _bare(key: str) -> bool:
    return bool(key) and all(c in BARE for c in key)


def _printable(text: str) -> bool:
    """No control character (a tab is allowed): what TOML allows in comments and strings,
    and less (``str.isprintable`` also refuses some non-ASCII spaces: then ``tomllib``)."""
    return text.replace("\t", " ").isprintable()


def _rest_is_comment(line: str, i: int) -> bool:
    rest = line[i:].lstrip(" \t")
    return not rest or (rest[0] == "#" and _printable(rest))


def _value(line: str, i: int) -> tuple[Any, int] | None:
    """The value that begins at ``line[i]`` and the offset after it, or ``None``."""
    if i >= len(line):
        return None
    ch = line[i]
    if ch in "\"'":
        if line.startswith(ch * 3, i):
            return None  # multi-line strings: tomllib's
        end = line.find(ch, i + 1)
        if end < 0:
            return None
        text = line[i + 1 : end]
        if (ch == '"' and "\\" in text) or not _printable(text):
            return None
        return text, end + 1
    if ch == "[":
        items: list[Any] = []
        i += 1
        while True:
            while i < len(line) and line[i] in " \t":
                i += 1
            if i < len(line) and line[i] == "]":
                return items, i + 1
            item = _value(line, i)
            if item is None or isinstance(item[0], list):
                return None  # nested arrays: tomllib's
            items.append(item[0])
            i = item[1]
            while i < len(line) and line[i] in " \t":
                i += 1
            if i < len(line) and line[i] == ",":
                i += 1
            elif i >= len(line) or line[i] != "]":
                return None
    end = i
    while end < len(line) and line[end] not in _SCALAR_END:
        end += 1
    token = line[i:end]
    if token == "true":
        return True, end
    if token == "false":
        return False, end
    digits = token[1:] if token[:1] in "+-" else token
    if not (digits.isascii() and digits.isdigit()) or len(digits) > 18:
        return None
    if len(digits) > 1 and digits[0] == "0":
        return None  # a leading zero is not TOML
    return int(token), end


def loads(text: str) -> dict[str, Any] | None:
    """What ``tomllib.loads(text)`` returns, if ``text`` is plain TOML (above); else ``None``."""
    root: dict[str, Any] = {}
    table = root
    headed: set[int] = set()  # ids of the tables made by headers (implicitly or not)
    arrays: set[int] = set()  # ids of the arrays of tables
    if "\r" in text:
        if text.count("\r") != text.count("\r\n"):
            return None  # a CR not ending a line
        text = text.replace("\r\n", "\n")
    for line in text.split("\n"):
        start = len(line) - len(line.lstrip(" \t"))
        if start == len(line):
            continue
        if line[start] == "#":
            if not _printable(line):
                return None
            continue
        if line[start] == "[":
            double = line.startswith("[[", start)
            close = line.find("]]" if double else "]", start)
            if close < 0:
                return None
            keys = line[start + (2 if double else 1) : close].split(".")
            if not all(_bare(k) for k in keys):
                return None
            if not _rest_is_comment(line, close + (2 if double else 1)):
                return None
            node = root
            for k in keys[:-1]:
                child = node.get(k)
                if child is None:
                    child = node[k] = {}
                    headed.add(id(child))
                elif id(child) in arrays:
                    child = child[-1]
                elif id(child) not in headed:
                    return None
                node = child
            last = keys[-1]
            table = {}
            headed.add(id(table))
            if not double:
                if last in node:
                    return None  # defined before, maybe implicitly: tomllib decides
                node[last] = table
            elif last not in node:
                entries = node[last] = [table]
                arrays.add(id(entries))
            elif id(node[last]) in arrays:
                node[last].append(table)
            else:
                return None
            continue
        eq = line.find("=", start)
        if eq < 0:
            return None
        key = line[start:eq].rstrip(" \t")
        if not _bare(key) or key in table:
            return None
        i = eq + 1
        while i < len(line) and line[i] in " \t":
            i += 1
        found = _value(line, i)
        if found is None or not _rest_is_comment(line, found[1]):
            return None
        table[key] = found[0]
    return root
