"""The argparse classes the ``symbiont`` parser is made of (``symbiont.interface.cli``).

``Parser`` exits with status 2 (bad input, ``symbiont.exitcodes``) on a bad command line, after
its usage line. ``Formatter`` lays help out as argparse's ``HelpFormatter`` does,
to the terminal's width as ``shutil.get_terminal_size`` finds it, without importing ``shutil``
(with ``bz2``, ``lzma``...) for it: every ``add_argument`` makes a formatter (start-up, issue 9).
"""

from __future__ import annotations

import argparse
import os
import sys

TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any


class Formatter(argparse.HelpFormatter):
    def __init__(
        self,
        prog: str,
        indent_increment: int = 2,
        max_help_position: int = 24,
        width: int | None = None,
    ) -> None:
        if width is None:  # argparse's own default, as shutil would find it
            width = terminal_columns() - 2
        super().__init__(prog, indent_increment, max_help_position, width)


class RawDescriptionFormatter(Formatter, argparse.RawDescriptionHelpFormatter):
    """``Formatter`` keeping the description's and the epilog's own lines."""


class Parser(argparse.ArgumentParser):
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        from symbiont.exitcodes import ExitCode

        self.print_usage(sys.stderr)
        self.exit(ExitCode.BAD_INPUT, f"{self.prog}: error: {message}\n")


def terminal_columns() -> int:
    """``shutil.get_terminal_size().columns``: ``$COLUMNS``, else standard output's terminal,
    else 80."""
    try:
        columns = int(os.environ["COLUMNS"])
    except (KeyError, ValueError):
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns  # type: ignore[union-attr]
        except (AttributeError, ValueError, OSError):
            columns = 0
    return columns or 80
