"""Names between the report's language and PDDL, in both directions.

A report identifier is any printable ASCII but space ``,`` ``#`` ``(`` ``)`` ``*`` (2.2.1), and
is case-sensitive; a PDDL name is ``[A-Za-z][-_A-Za-z0-9]*``, compared ignoring case, and may not
be a keyword. ``PddlNames`` gives every report name a readable legal PDDL name -- each run of
other characters becomes ``-`` (``Casing1:Hover_pos`` is ``Casing1-Hover_pos``) -- and makes it
unique by a ``-2``, ``-3``, ... suffix, so ``Lever`` and ``lever``, or ``A:B`` and ``A>B``, get
two names. The map is kept both ways, to read plans back.

The other direction needs no mangling: every character of a PDDL name is legal in a report
identifier. ``ReportNames`` only fixes one spelling per name (PDDL's ``ON`` and ``on`` are one
predicate, the report's are two) and keeps invented names (``Is_block``) apart from PDDL's.
"""

from __future__ import annotations

import re
from collections.abc import Hashable, Iterable

PDDL_NAME = re.compile(r"[A-Za-z][-_A-Za-z0-9]*\Z")
"""A legal PDDL name (the ``pddl`` package's ``name`` type uses the same expression)."""

PDDL_KEYWORDS = frozenset(
    """define domain problem and or not imply exists forall when either object number
    oneof assign increase decrease scale-up scale-down minimize maximize total-cost""".split()
)
"""Words that may not be used as names (compared case-folded)."""

_OTHER = re.compile(r"[^-_A-Za-z0-9]+")


def pddl_spelling(text: str) -> str:
    """A readable legal PDDL spelling of ``text``, not yet made unique."""
    spelt = _OTHER.sub("-", text)
    if not spelt[:1].isalpha():
        spelt = "x" + spelt
    return spelt


class PddlNames:
    """Unique legal PDDL names for report names, and the way back.

    ``name(key, text)`` gives the PDDL name of ``key`` (a report name, or any value that a
    PDDL name stands for), spelt after ``text``; the same key always gets the same name, and
    two keys never get names equal ignoring case.
    """

    def __init__(self, reserved: Iterable[str] = PDDL_KEYWORDS) -> None:
        self._taken: set[str] = {r.casefold() for r in reserved}
        self._of: dict[Hashable, str] = {}
        self._back: dict[str, Hashable] = {}

    def name(self, key: Hashable, text: str | None = None) -> str:
        known = self._of.get(key)
        if known is not None:
            return known
        base = pddl_spelling(str(key) if text is None else text)
        spelt, n = base, 1
        while spelt.casefold() in self._taken:
            n += 1
            spelt = f"{base}-{n}"
        self._taken.add(spelt.casefold())
        self._of[key] = spelt
        self._back[spelt.casefold()] = key
        return spelt

    def key(self, pddl_name: str) -> Hashable | None:
        """What ``pddl_name`` (in any case) stands for, or ``None``."""
        return self._back.get(pddl_name.casefold())

    def __contains__(self, key: object) -> bool:
        return key in self._of

    def items(self) -> list[tuple[Hashable, str]]:
        return list(self._of.items())


REPORT_KEYWORDS = frozenset({"END"})
"""A PDDL name that would read as a keyword of the rules (2.2.1); the others hold ``:``."""


class ReportNames:
    """One report spelling for each PDDL name (case-folded), and fresh names beside them."""

    def __init__(self) -> None:
        self._spelling: dict[str, str] = {}
        self._taken: set[str] = set()

    def of(self, pddl_name: str) -> str:
        """The report spelling of ``pddl_name``: as first seen, ``END`` as ``End``."""
        folded = pddl_name.casefold()
        spelt = self._spelling.get(folded)
        if spelt is None:
            spelt = "End" if pddl_name in REPORT_KEYWORDS else str(pddl_name)
            self._spelling[folded] = spelt
            self._taken.add(folded)
        return spelt

    def fresh(self, wanted: str) -> str:
        """A report name spelt ``wanted`` (or ``wanted_2``, ...) that no PDDL name folds to.

        Call it after every PDDL name has been seen with ``of``.
        """
        spelt, n = wanted, 1
        while spelt.casefold() in self._taken:
            n += 1
            spelt = f"{wanted}_{n}"
        self._taken.add(spelt.casefold())
        return spelt
