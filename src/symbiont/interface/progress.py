"""The progress line of a long search on a terminal: expansions, f-bound, elapsed time.

``ProgressLine`` is the ``Limits.progress`` callback of ``symbiont plan`` for the optimal
planners: about once a second it rewrites one line of standard error, and ``close`` clears it,
so the plan printed afterwards (or piped elsewhere) is untouched. Off a terminal it prints
nothing (``for_stream`` returns ``None``).
"""

from __future__ import annotations

_INF = float("inf")  # no ``math`` (a shared library to load) for it: start-up, issue 9
TYPE_CHECKING = False  # not typing's: ``symbiont plan`` does not import typing (issue 9)
if TYPE_CHECKING:
    from typing import TextIO

    from symbiont.planning.problem import SearchProgress


class ProgressLine:
    def __init__(self, stream: TextIO) -> None:
        self.stream = stream
        self.width = 0

    @classmethod
    def for_stream(cls, stream: TextIO) -> ProgressLine | None:
        return cls(stream) if stream.isatty() else None

    def __call__(self, p: SearchProgress) -> None:
        bound = "-" if p.f_bound in (_INF, -_INF) else f"{p.f_bound:g}"
        text = f"{p.planner}: {p.expansions:,} expansions, f-bound {bound}, {p.elapsed_s:.0f} s"
        self.stream.write("\r" + text.ljust(self.width))
        self.stream.flush()
        self.width = len(text)

    def close(self) -> None:
        if self.width:
            self.stream.write("\r" + " " * self.width + "\r")
            self.stream.flush()
            self.width = 0
