"""Malformed sensors files: one placed, one-line error for each mistake (FILE:LINE:COL)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from symbiont.errors import InputError, SensorModelError
from symbiont.language.lexer import Source
from symbiont.monitoring.sensors import parse_sensor_model, read_sensor_model
from symbiont.tomlfile import TomlPlaces

SUITE = """[sensors.tactile]
kind = "binary"
[sensors.gripper_width]
kind = "scalar"
[sensors.position]
kind = "pose"
"""

# (case, text, line, col, message fragment); the line of SUITE's end is 7
CASES = [
    ("invalid TOML", "x = [\n", 2, 1, "expected valid TOML: "),
    (
        "unknown top-level key",
        "colour = 1\n" + SUITE,
        1,
        1,
        "expected one of sensors, conditions, locations, derived_poses, objects,"
        " found the key 'colour'",
    ),
    ("no sensors", "[conditions]\n", 1, 1, "expected [sensors.NAME] tables, found none"),
    ("no sensor", "sensors = {}\n", 1, 11, "expected at least one sensor, found none"),
    (
        "sensors not a table",
        "sensors = 1\n",
        1,
        11,
        "expected [sensors.NAME] tables, found an integer",
    ),
    (
        "no kind",
        "[sensors.a]\nnoise = 0.1\n",
        1,
        10,
        "expected kind = binary | scalar | pose for a, found none",
    ),
    (
        "unknown kind",
        '[sensors.a]\nkind = "vision"\n',
        2,
        8,
        "expected a kind binary | scalar | pose, found 'vision'",
    ),
    (
        "tolerance of a binary sensor",
        '[sensors.a]\nkind = "binary"\ntolerance = 0.1\n',
        3,
        13,
        "expected no tolerance for a binary sensor",
    ),
    (
        "negative tolerance",
        '[sensors.a]\nkind = "scalar"\ntolerance = -1\n',
        3,
        13,
        "expected a non-negative number for tolerance, found -1",
    ),
    (
        "bad noise",
        '[sensors.a]\nkind = "scalar"\nnoise = "loud"\n',
        3,
        9,
        "expected a non-negative number for noise, found 'loud'",
    ),
    (
        "unknown sensor key",
        '[sensors.a]\nkind = "scalar"\ncolor = 1\n',
        3,
        1,
        "expected one of kind, tolerance, noise, simulate, found the key 'color'",
    ),
    (
        "bad sensor name",
        '[sensors."a b"]\nkind = "scalar"\n',
        1,
        10,
        "expected a sensor name of letters, digits and '_', found 'a b'",
    ),
    (
        "unknown sensor in a set",
        SUITE + '[conditions]\n"Grasped(*object)" = [{ tactile = "1", vision = ">0" }]\n',
        8,
        40,
        "expected a sensor of S (tactile, gripper_width, position), found 'vision'",
    ),
    (
        "bad comparison",
        SUITE + '[conditions]\n"Grasped(*object)" = [{ tactile = "1", gripper_width = ">>0" }]\n',
        8,
        56,
        "for the scalar sensor gripper_width, found '>>0'",
    ),
    (
        "bad value in the second set",
        SUITE
        + '[conditions]\nHandempty = [\n  { tactile = "0" },\n'
        + '  { gripper_width = "0", tactile = "0 1" },\n]\n',
        10,
        36,
        "for the binary sensor tactile, found '0 1'",
    ),
    (
        "bad value in the report's notation",
        SUITE
        + '[conditions]\n"Grasped(*object)" = [\n  [\n    "1",   # tactile\n'
        + '    ">0x",\n    "-",\n  ],\n]\n',
        11,
        5,
        "found '>0x'",
    ),
    (
        "pattern does not parse",
        SUITE + '[conditions]\n"Grasped(*object" = [{ tactile = "1" }]\n',
        8,
        17,
        "expected ',' or ')' in the parameters of Grasped, found the end of the pattern",
    ),
    (
        "two conditions in a pattern",
        SUITE + '[conditions]\n"Grasped(a) Handempty" = []\n',
        8,
        13,
        "expected the end of a condition pattern (one condition), found 'Handempty'",
    ),
    (
        "empty pattern",
        SUITE + '[conditions]\n"" = []\n',
        8,
        2,
        "expected a condition pattern, found the end of the pattern",
    ),
    ("'#' in a pattern", SUITE + '[conditions]\n"Grasped(#Pin)" = []\n', 8, 10, "found '#Pin'"),
    (
        "pattern in a literal key",
        SUITE + "[conditions]\n'Grasped(*a,' = []\n",
        8,
        13,
        "expected a parameter of Grasped",
    ),
    (
        "a set that is not a set",
        SUITE + '[conditions]\nHandempty = ["0"]\n',
        8,
        14,
        "expected a set of expectations",
    ),
    (
        "a set of the wrong length",
        SUITE + '[conditions]\nHandempty = [["0", "-"]]\n',
        8,
        14,
        "expected 3 expectations, one per sensor (tactile, gripper_width, position), found 2",
    ),
    (
        "sets not an array",
        SUITE + '[conditions]\nHandempty = { tactile = "0" }\n',
        8,
        13,
        "expected an array of sets V (possibly empty), found a table",
    ),
    (
        "conditions not a table",
        "conditions = 3\n" + SUITE,
        1,
        14,
        "expected a [conditions] table, found an integer",
    ),
    (
        "a variable not in the pattern",
        SUITE + '[conditions]\n"At(Hand,*loc)" = [{ position = "*place" }]\n',
        8,
        33,
        "expected a variable of At(Hand,*loc), found *place",
    ),
    (
        "a condition type never used",
        SUITE + '[conditions]\n"At(*x,*y)" = []\n"At(Hand,*loc)" = [{ position = "*loc" }]\n',
        9,
        1,
        "found At(Hand,*loc), which At(*x,*y) (written before it) already matches",
    ),
    (
        "a type written twice",
        SUITE + '[conditions]\nHandempty = []\n"Handempty " = []\n',
        9,
        1,
        "found Handempty, which Handempty (written before it) already matches",
    ),
    (
        "a pose of three numbers",
        SUITE + "[locations]\nA = [1, 2, 3]\n",
        8,
        5,
        "expected a pose [x, y, z, roll, pitch, yaw] (six numbers) for A, found [1, 2, 3]",
    ),
    (
        "a pose with a boolean",
        SUITE + "[locations]\nA = [1, 2, 3, 4, 5, true]\n",
        8,
        5,
        "(six numbers) for A",
    ),
    (
        "an alias to nowhere",
        SUITE + '[locations]\nA = [1, 2, 3, 0, 0, 0]\nB = "C"\n',
        9,
        5,
        "expected a pose or the name of a location of [locations], found 'C'",
    ),
    (
        "a cycle of aliases",
        SUITE + '[locations]\nA = "B"\nB = "A"\n',
        8,
        5,
        "expected a pose, found a cycle of names A -> B -> A",
    ),
    (
        "unknown derived_poses key",
        SUITE + "[derived_poses]\nhover = 1\n",
        8,
        1,
        "expected one of offsets, default_offset, found the key 'hover'",
    ),
    (
        "bad offset",
        SUITE + '[derived_poses]\noffsets = { Hover_pos = [0, 0, "10", 0, 0, 0] }\n',
        8,
        25,
        "for the offset Hover_pos",
    ),
    (
        "bad default offset",
        SUITE + "[derived_poses]\ndefault_offset = 10\n",
        8,
        18,
        "for default_offset, found 10",
    ),
    (
        "a zero width",
        SUITE + "[objects]\nwidths = { Lever = 0 }\n",
        8,
        20,
        "expected a positive number for the width of Lever, found 0",
    ),
    (
        "a negative width",
        SUITE + "[objects.widths]\nLever = 2.5\nPeg = -1\n",
        9,
        7,
        "expected a positive number for the width of Peg, found -1",
    ),
    (
        "a bad default width",
        SUITE + '[objects]\ndefault_width = "2"\n',
        8,
        17,
        "for default_width, found '2'",
    ),
    (
        "unknown objects key",
        SUITE + "[objects]\nwidth = 1\n",
        8,
        1,
        "expected one of default_width, widths, found the key 'width'",
    ),
    (
        "a rule without when",
        '[sensors.a]\nkind = "binary"\nsimulate = { value = 1 }\n',
        3,
        12,
        "expected when in the simulation rule of a, found none",
    ),
    (
        "a rule with a bad when",
        '[sensors.a]\nkind = "binary"\nsimulate = { when = "Grasped(", value = 1 }\n',
        3,
        30,
        "expected a parameter of Grasped",
    ),
    (
        "a when that is not a string",
        '[sensors.a]\nkind = "binary"\nsimulate = { when = 1, value = 1 }\n',
        3,
        21,
        "expected a condition pattern, found an integer",
    ),
    (
        "a value of the wrong kind",
        '[sensors.a]\nkind = "binary"\nsimulate = { when = "Grasped(-)", value = 2 }\n',
        3,
        43,
        "expected 0 or 1 for the binary sensor a, found 2",
    ),
    (
        "a value naming another variable",
        '[sensors.a]\nkind = "pose"\nsimulate = { when = "At(Hand,*loc)", value = "pose(*to)" }\n',
        3,
        46,
        "expected a variable of At(Hand,*loc), found *to",
    ),
    (
        "an otherwise naming a variable",
        '[sensors.a]\nkind = "pose"\n'
        'simulate = { when = "At(Hand,*loc)", value = "*loc", otherwise = "*loc" }\n',
        3,
        66,
        "expected a constant for otherwise",
    ),
    (
        "unknown rule key",
        '[sensors.a]\nkind = "binary"\nsimulate = { when = "Grasped(-)", value = 1, else = 0 }\n',
        3,
        46,
        "expected one of when, value, otherwise, found the key 'else'",
    ),
    (
        "a rule that is not a table",
        '[sensors.a]\nkind = "binary"\nsimulate = 1\n',
        3,
        12,
        "expected simulate = { when = ..., value = ..., otherwise = ... }, found an integer",
    ),
]


@pytest.mark.parametrize(
    ("text", "line", "col", "message"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_a_placed_one_line_error(text: str, line: int, col: int, message: str) -> None:
    with pytest.raises(SensorModelError) as info:
        parse_sensor_model(Source("sensors.toml", text))
    e = info.value
    assert isinstance(e, InputError)
    assert "\n" not in str(e)
    assert re.match(r"sensors\.toml:\d+:\d+: expected ", str(e)), str(e)
    assert (e.line, e.col) == (line, col), str(e)
    assert message in e.message, str(e)


def test_a_missing_file(tmp_path: Path) -> None:
    with pytest.raises(SensorModelError, match=r"sensors\.toml:1:1: expected a file, found none"):
        read_sensor_model(tmp_path / "sensors.toml")


def test_a_file_that_is_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "sensors.toml"
    path.write_bytes(b'[sensors.a]\nkind = "sc\xe9lar"\n')
    with pytest.raises(SensorModelError, match=r"sensors\.toml:2:11: expected UTF-8 text"):
        read_sensor_model(path)


# -- where TOML keys and values are -----------------------------------------------------------


def test_the_places_of_keys_and_values() -> None:
    text = (
        "# a comment [not.a.table]\n"  # 1
        "top = 'x' # trailing\n"  # 2
        "[a.b]\n"  # 3
        'c = { d = [1, "],}", { e = 2 }], "f g".h = 3 }\n'  # 4
        "multi = [\n"  # 5
        "  '''one\n"  # 6
        "]''',  # no\n"  # 7
        '  """two\\""" """,\n'  # 8
        "  3,\n"  # 9
        "]\n"  # 10
        "[[list]]\n"  # 11
        "k = 1\n"  # 12
        "[[list]]\n"  # 13
        "k = 2\n"  # 14
        "[list.sub]\n"  # 15
        "z = 3\n"  # 16
        "dotted . key = 4\n"  # 17
    )
    places = TomlPlaces(Source("t.toml", text))

    def at(offset: int) -> tuple[int, int]:
        return places.source.place(offset)

    assert at(places.value(("top",))) == (2, 7)
    assert at(places.key(("a", "b"))) == (3, 4)
    assert at(places.value(("a", "b", "c", "d", 1))) == (4, 15)
    assert at(places.value(("a", "b", "c", "d", 2, "e"))) == (4, 28)
    assert at(places.key(("a", "b", "c", "f g"))) == (4, 34)
    assert at(places.key(("a", "b", "c", "f g", "h"))) == (4, 40)
    assert at(places.value(("a", "b", "c", "f g", "h"))) == (4, 44)
    assert at(places.value(("a", "b", "multi", 1))) == (8, 3)
    assert at(places.value(("a", "b", "multi", 2))) == (9, 3)
    assert at(places.value(("list", 0, "k"))) == (12, 5)
    assert at(places.value(("list", 1, "k"))) == (14, 5)
    assert at(places.value(("list", 1, "sub", "z"))) == (16, 5)
    assert at(places.key(("list", 1, "sub", "dotted", "key"))) == (17, 10)
    assert at(places.value(("list", 1, "sub", "dotted", "key"))) == (17, 16)
    # a path not written is placed at its longest written prefix
    assert at(places.value(("a", "b", "c", "missing"))) == (4, 5)
    assert places.value(("nothing",)) == 0
