"""The exception for PDDL that Symbiont cannot read or translate.

``PddlError`` is an ``InputError`` (``symbiont.errors``): ``FILE:LINE:COL: message``, the place
of the construct when it can be found in the file, else ``FILE:1:1``.
"""

from __future__ import annotations

from symbiont.errors import InputError


class PddlError(InputError):
    """A PDDL file is malformed, or uses what the report's language cannot express."""
