"""The progress line: one rewritten line on a terminal, cleared at the end, nothing elsewhere."""

from __future__ import annotations

import io

from symbiont.interface.progress import ProgressLine
from symbiont.planning.problem import SearchProgress


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_off_a_terminal_there_is_no_progress_line() -> None:
    assert ProgressLine.for_stream(io.StringIO()) is None


def test_the_line_is_rewritten_in_place_and_cleared() -> None:
    out = _Terminal()
    line = ProgressLine.for_stream(out)
    assert line is not None
    line(SearchProgress("optimal", 12345, 17.0, 3.2))
    line(SearchProgress("optimal", 23456, 18.0, 4.4))
    line.close()
    text = out.getvalue()
    assert "\roptimal: 12,345 expansions, f-bound 17, 3 s" in text
    assert "\roptimal: 23,456 expansions, f-bound 18, 4 s" in text
    assert text.endswith("\r")
    assert text.split("\r")[-2].strip() == ""  # the last line written is blank
