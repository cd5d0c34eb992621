"""``symbiont schema``: the JSON Schema of every message on the bus (Section 4).

    symbiont schema [-o FILE]

Prints the schema that ``docs/messages.schema.json`` holds: what a robot or sensor driver
written in any language must send and may receive.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any


def add_schema_command(sub: Any, arguments: bool = True) -> None:
    """Add ``schema``; its arguments only if asked (``symbiont.interface.cli.build_parser``)."""
    schema = sub.add_parser(
        "schema", help="print the JSON Schema of every message the modules exchange"
    )
    if arguments:
        schema.add_argument("-o", "--output", help="write the schema to this file instead")


def run_schema(args: argparse.Namespace) -> int:
    from symbiont.bus.messages import schema_json

    text = schema_json()
    if args.output is None:
        sys.stdout.write(text)
    else:
        with open(args.output, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    return 0
