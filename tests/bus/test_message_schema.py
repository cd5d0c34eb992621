"""The JSON Schema of the messages: generated, checked in current, and true of real messages."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from bus_examples import EXAMPLES

from symbiont.bus.messages import MESSAGE_TYPES, schema, schema_json, to_json

CHECKED_IN = Path(__file__).parents[2] / "docs" / "messages.schema.json"


def test_the_checked_in_schema_is_current() -> None:
    assert CHECKED_IN.read_text(encoding="utf-8") == schema_json(), (
        "docs/messages.schema.json is out of date: run `symbiont schema -o "
        "docs/messages.schema.json`"
    )


def test_symbiont_schema_prints_it() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "symbiont.interface.cli", "schema"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert done.stdout == schema_json()


def test_the_schema_names_every_type_by_its_type_field() -> None:
    generated = schema()
    assert generated["discriminator"]["propertyName"] == "type"
    assert set(generated["discriminator"]["mapping"]) == set(MESSAGE_TYPES)
    for name in MESSAGE_TYPES:
        definition = generated["$defs"][name]
        assert definition["properties"]["type"] == {"enum": [name]}
        assert definition["additionalProperties"] is False


def test_every_example_has_the_fields_its_schema_requires_and_no_others() -> None:
    defs = schema()["$defs"]
    for message in EXAMPLES:
        data = json.loads(to_json(message))
        definition = defs[data["type"]]
        assert set(definition["required"]) <= set(data) <= set(definition["properties"])
