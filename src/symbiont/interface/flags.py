"""Command-line numbers checked at the edge (issue 15): finite and in range, else bad input
placed at the flag, ``--realtime:1:1: expected a speed > 0 for --realtime, found 0``.

argparse checks the type (``--max-iterations x``: the subcommand's usage line, then its one
error line); this checks the range, which argparse cannot say with a place.
"""

from __future__ import annotations

from symbiont.errors import InputError

TYPE_CHECKING = False  # not typing's: ``symbiont plan`` imports neither it nor argparse
if TYPE_CHECKING:
    import argparse

_INF = float("inf")  # no ``math`` (a shared library to load) for it: start-up, issue 9

# flag, attribute, lowest value, whether the lowest is excluded, what the number is
NUMBER_FLAGS = (
    ("--time-limit", "time_limit", 0.0, False, "a number of seconds (0: no limit)"),
    ("--max-iterations", "max_iterations", 1, False, "a count"),
    ("--realtime", "realtime", 0.0, True, "a speed"),
)


def check_flags(args: argparse.Namespace) -> None:
    """Raise the ``--flag:1:1:`` error of the first numeric flag out of its range."""
    for flag, attr, low, low_open, what in NUMBER_FLAGS:
        value = getattr(args, attr, None)
        if value is None:
            continue
        # an int is finite however large (float() of one past a float's range would raise)
        finite = isinstance(value, int) or (value == value and value not in (_INF, -_INF))
        ok = finite and (value > low if low_open else value >= low)
        if not ok:
            bound = f"> {low:g}" if low_open else f">= {low:g}"
            raise InputError(
                flag, 1, 1, f"expected {what} {bound} for {flag}, found {_shown(value)}"
            )


def _shown(value: float) -> str:
    """The number as the error line says it; an int too long to read (or to make a float of)
    by its sign and number of digits."""
    if isinstance(value, int) and len(str(abs(value))) > 18:
        return f"a {'negative ' if value < 0 else ''}number of {len(str(abs(value)))} digits"
    return f"{value:g}"
