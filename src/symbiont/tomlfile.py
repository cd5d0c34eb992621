"""Reading a TOML input file so that every error in it has a place (FILE:LINE:COL).

The job, resources, sensors, recovery and learned-capabilities files are TOML. ``TomlFile``
reads one: its data (a syntax error placed where ``tomllib`` found it), where each of its
keys and values is written, and errors of the reader's kind placed at them; ``toml_kind``
names a value's TOML type for the messages.

``tomllib`` reads a file's values but not where they are. ``TomlPlaces`` scans the text once
-- after ``tomllib`` has accepted it, so the scan may assume valid TOML -- and records, for
every key path, the offset of its key and of its value: table headers, array-of-tables
entries, dotted keys, keys of inline tables and the elements of arrays. A path is a tuple of
keys and 0-based array indexes, as the value is reached in the parsed data, so::

    [conditions]
    Handempty = [{ tactile = "0" }, { gripper_width = "0" }]

places the value ``"0"`` of ``gripper_width`` at ``("conditions", "Handempty", 1,
"gripper_width")``.

A path that was not written (a default, or a key the scan could not see) is placed at the
longest prefix of it that was.
"""

from __future__ import annotations

from symbiont import plaintoml
from symbiont.errors import InputError
from symbiont.limits import limits, too_deep

TYPE_CHECKING = False  # not typing's: ``tomllib`` and ``typing`` are imported only when needed
if TYPE_CHECKING:
    import tomllib
    from collections.abc import Mapping
    from typing import Any, TypeVar
    from typing import Generic as _Generic

    from symbiont.language.lexer import Source

    E = TypeVar("E", bound=InputError)
else:

    class _Generic:
        """``TomlFile[JobFileError]`` in annotations, without ``typing.Generic``."""

        def __class_getitem__(cls, item: object) -> object:
            return cls

    E = InputError

Path = tuple[str | int, ...]

_BARE_KEY = plaintoml.BARE
_SPACE = " \t"
_SCALAR_END = ",]}\r\n#"
# compiled when first needed (start-up, issue 9): only bad input needs these
_LONG_DIGITS = r"[0-9_]{4300,}"
_DECODE_PLACE = r"\(at line (\d+), column (\d+)\)$"
_DECODE_WHERE = r"\s*\(at (line \d+, column \d+|end of document)\)$"


def toml_kind(value: object) -> str:
    """How an error message names the TOML type of ``value``."""
    kinds = {bool: "a boolean", int: "an integer", float: "a float", str: "a string"}
    kinds |= {list: "an array", dict: "a table"}
    return kinds.get(type(value), "a date or time")


class TomlFile(_Generic[E]):
    """One TOML input file, read: its data, the places of its parts, and its kind of error."""

    def __init__(self, source: Source, error: type[E]) -> None:
        self.source = source
        self.error_kind = error
        depth = limits().max_nesting
        deep = too_deep(source.text, "toml", depth)
        if deep is not None:
            line, col = source.place(deep)
            raise error(
                source.name,
                line,
                col,
                f"expected arrays and tables nested at most {depth} deep, found deeper"
                " (SYMBIONT_MAX_NESTING sets the limit)",
            )
        plain = plaintoml.loads(source.text)  # what tomllib would read, faster (issue 9)
        self.data: dict[str, Any] = plain if plain is not None else self._tomllib(source, error)
        self.places = TomlPlaces(source)

    @classmethod
    def _tomllib(cls, source: Source, error: type[E]) -> dict[str, Any]:
        import re
        import tomllib

        try:
            return tomllib.loads(source.text)
        except ValueError as e:  # a number past Python's limits: not a TOMLDecodeError
            if isinstance(e, tomllib.TOMLDecodeError):
                raise cls._decode_error(e, source, error) from None
            digits = re.search(_LONG_DIGITS, source.text)
            line, col = source.place(digits.start() if digits else 0)
            raise error(
                source.name, line, col, "expected a number of at most 4300 digits, found more"
            ) from None

    @staticmethod
    def _decode_error(e: tomllib.TOMLDecodeError, source: Source, error: type[E]) -> E:
        import re

        m = re.search(_DECODE_PLACE, str(e))
        line, col = (int(m.group(1)), int(m.group(2))) if m else source.place(len(source.text))
        msg = re.sub(_DECODE_WHERE, "", str(e))
        return error(source.name, line, col, f"expected valid TOML: {msg}")

    def error_at(self, offset: int, message: str) -> E:
        line, col = self.source.place(offset)
        return self.error_kind(self.source.name, line, col, message)

    def error(self, path: Path, message: str, at_value: bool = True) -> E:
        """An error placed at the value of ``path`` (or at its key)."""
        places = self.places
        return self.error_at(places.value(path) if at_value else places.key(path), message)

    def known_keys(self, table: Mapping[str, object], path: Path, known: tuple[str, ...]) -> None:
        """Raise the error of the first key of ``table`` (at ``path``) not in ``known``."""
        for key in table:
            if key not in known:
                raise self.error(
                    (*path, key),
                    f"expected one of {', '.join(known)}, found the key {key!r}",
                    at_value=False,
                )


class TomlPlaces:
    """The offsets of every key and value of one (valid) TOML text."""

    def __init__(self, source: Source) -> None:
        self.source = source
        self._keys: dict[Path, int] = {}
        self._values: dict[Path, int] = {}
        self._named: dict[Path, int] = {}  # a table named only inside a longer header
        self._headers: dict[Path, int] = {}  # a table -> the start of its header's line
        self._entries: dict[Path, int] = {}  # array of tables -> index of its last entry
        self._text = source.text
        self._scan()

    # -- lookup ---------------------------------------------------------------------------

    def _find(self, table: dict[Path, int], path: Path) -> int:
        for n in range(len(path), 0, -1):
            at = table.get(path[:n])
            if at is not None:
                return at
        return 0

    def key(self, path: Path) -> int:
        """Offset of the key that names ``path`` (for an array element, of the element)."""
        return self._find(self._keys, path)

    def value(self, path: Path) -> int:
        """Offset of the value of ``path``."""
        return self._find(self._values, path)

    def name(self, path: Path) -> int:
        """Offset of the key that names ``path``, also where only a longer table header
        names it (``[resources.crane.actions]`` names ``resources.crane``)."""
        at = self._keys.get(path, self._named.get(path))
        return self.key(path) if at is None else at

    def written(self, path: Path) -> bool:
        """Whether ``path`` itself is written (not only a prefix of it)."""
        return path in self._values

    def header(self, path: Path) -> int | None:
        """Offset of the line of the header that opens the table at ``path``, if one does."""
        return self._headers.get(path)

    def key_is_quoted(self, path: Path) -> bool:
        at = self._keys.get(path)
        return at is not None and self._text[at : at + 1] in ('"', "'")

    def raw_string(self, path: Path) -> str | None:
        """The text between the quotes of the value of ``path``, escapes as written, if it
        is a one-line string; else ``None``."""
        at = self._values.get(path)
        text = self._text
        if at is None or text[at : at + 1] not in ('"', "'") or text.startswith(text[at] * 3, at):
            return None
        return text[at + 1 : self._string_end(at) - 1]

    # -- the scan -------------------------------------------------------------------------

    def _record(self, path: Path, key_at: int, value_at: int) -> None:
        self._keys.setdefault(path, key_at)
        self._values.setdefault(path, value_at)

    def _skip(self, i: int, newlines: bool) -> int:
        """Past spaces, tabs and comments, and newlines too when ``newlines``."""
        text, n = self._text, len(self._text)
        while i < n:
            ch = text[i]
            if ch in _SPACE or (newlines and ch in "\r\n"):
                i += 1
            elif ch == "#":
                end = text.find("\n", i)
                i = n if end < 0 else end
            else:
                break
        return i

    def _scan(self) -> None:
        text, n = self._text, len(self._text)
        table: Path = ()
        i = self._skip(0, True)
        while i < n:
            if text.startswith("[[", i):
                line = i
                keys, i = self._key(i + 2)
                path = self._resolve(keys)
                index = self._entries.get(path, -1) + 1
                self._entries[path] = index
                self._record(path, keys[-1][1], keys[-1][1])
                table = (*path, index)
                self._record(table, keys[-1][1], keys[-1][1])
                self._headers.setdefault(table, text.rfind("\n", 0, line) + 1)
                i = self._skip(i, False) + 2  # ']]'
            elif text[i] == "[":
                line = i
                keys, i = self._key(i + 1)
                table = self._resolve(keys)
                self._record(table, keys[-1][1], keys[-1][1])
                self._headers.setdefault(table, text.rfind("\n", 0, line) + 1)
                i = self._skip(i, False) + 1  # ']'
            else:
                i = self._assignment(i, table)
            i = self._skip(i, True)

    def _resolve(self, keys: list[tuple[str, int]]) -> Path:
        """A header's path, with the current entry of every array of tables it passes."""
        path: Path = ()
        for k, at in keys[:-1]:
            path = (*path, k)
            self._named.setdefault(path, at)
            if path in self._entries:
                path = (*path, self._entries[path])
        return (*path, keys[-1][0])

    def _key(self, i: int) -> tuple[list[tuple[str, int]], int]:
        """A (dotted) key at ``i``: its parts with their offsets, and the offset after it."""
        text = self._text
        parts: list[tuple[str, int]] = []
        while True:
            i = self._skip(i, False)
            start = i
            if text[i] in "\"'":
                import tomllib

                end = self._string_end(i)
                parts.append((tomllib.loads(f"k = {text[i:end]}")["k"], start))
                i = end
            else:
                end = i
                while end < len(text) and text[end] in _BARE_KEY:
                    end += 1
                end = max(end, i + 1)
                parts.append((text[i:end], start))
                i = end
            i = self._skip(i, False)
            if i < len(text) and text[i] == ".":
                i += 1
                continue
            return parts, i

    def _assignment(self, i: int, table: Path) -> int:
        """``key = value`` at ``i`` in ``table``; the offset after the value."""
        keys, i = self._key(i)
        i = self._skip(i, False) + 1  # '='
        i = self._skip(i, False)
        path = table
        for k, at in keys:
            path = (*path, k)
            self._record(path, at, i)
        return self._value(i, path)

    def _value(self, i: int, path: Path) -> int:
        text, n = self._text, len(self._text)
        self._values.setdefault(path, i)
        ch = text[i]
        if ch in "\"'":
            return self._string_end(i)
        if ch == "[":
            i, index = self._skip(i + 1, True), 0
            while i < n and text[i] != "]":
                element = (*path, index)
                self._record(element, i, i)
                i = self._skip(self._value(i, element), True)
                if i < n and text[i] == ",":
                    i = self._skip(i + 1, True)
                index += 1
            return i + 1
        if ch == "{":
            i = self._skip(i + 1, False)
            while i < n and text[i] != "}":
                i = self._skip(self._assignment(i, path), False)
                if i < n and text[i] == ",":
                    i = self._skip(i + 1, False)
            return i + 1
        end = i
        while end < n and text[end] not in _SCALAR_END:
            end += 1
        while end > i and text[end - 1] in _SPACE:
            end -= 1
        return end

    def _string_end(self, i: int) -> int:
        """The offset after the string (basic, literal, multi-line) that begins at ``i``."""
        text = self._text
        quote = text[i]
        if text.startswith(quote * 3, i):
            j = i + 3
            while True:
                if quote == '"' and text[j] == "\\":
                    j += 2
                elif text.startswith(quote * 3, j):
                    run = 3
                    while run < 5 and text[j + run : j + run + 1] == quote:
                        run += 1
                    return j + run
                else:
                    j += 1
        j = i + 1
        while text[j] != quote:
            j += 2 if quote == '"' and text[j] == "\\" else 1
        return j + 1
