"""Each kind of expected reading v_ij (3.2.1): how it is written, checked and printed."""

from __future__ import annotations

import pytest

from symbiont.monitoring.expectations import (
    Compare,
    DontCare,
    Equal,
    InRange,
    Parameter,
    PoseEqual,
    SensorKind,
    compile_check,
    grounded,
    parse_expectation,
    parse_reading_value,
)
from symbiont.monitoring.geometry import Geometry

SCALAR, BINARY, POSE = SensorKind.SCALAR, SensorKind.BINARY, SensorKind.POSE
TOL = 0.01


def check(written: object, reading: object, kind: SensorKind = SCALAR, tol: float = TOL) -> bool:
    e = parse_expectation(written, kind, "s")
    assert not isinstance(e, Parameter)
    f = compile_check(e, 0.0 if kind is BINARY else tol)
    return True if f is None else f(reading)


@pytest.mark.parametrize(
    ("written", "yes", "no"),
    [
        ("2.5", [2.5, 2.509, 2.491], [2.52, 2.48, 0.0]),
        (2.5, [2.5, 2.509], [2.52]),
        (0, [0.0, 0.009, -0.009], [0.011]),
        ("=2", [2.0, 2.005], [2.02]),
        ("==2", [2.0], [2.02]),
        (">0", [0.011, 2.5], [0.0, 0.009, -1.0]),
        (">=1", [1.0, 0.991, 7.0], [0.98]),
        ("<3", [2.98, -5.0], [2.995, 3.0]),
        ("<=5", [5.0, 5.009], [5.02]),
        ("!=0", [0.011, -0.02, 8.0], [0.0, 0.009]),
        ("1..4", [1.0, 0.991, 2.5, 4.009], [0.98, 4.02]),
        (" 1 .. 4 ", [2.0], [5.0]),
        ("-1..-0.5", [-0.75], [0.0]),
        ("-3", [-3.0], [3.0]),
        ("2.5e1", [25.0], [2.5]),
        ("-", [0.0, 1e9, "anything"], []),
    ],
)
def test_scalar_expectations_within_the_tolerance(
    written: object, yes: list[object], no: list[object]
) -> None:
    for r in yes:
        assert check(written, r), (written, r)
    for r in no:
        assert not check(written, r), (written, r)


@pytest.mark.parametrize(
    ("written", "yes", "no"),
    [
        ("1", [1, True, 1.0], [0, False]),
        ("0", [0, False], [1]),
        (1, [1], [0]),
        (">0", [1], [0]),
        ("!=1", [0], [1]),
        ("0..1", [0, 1], [2]),
    ],
)
def test_binary_expectations_are_exact(
    written: object, yes: list[object], no: list[object]
) -> None:
    for r in yes:
        assert check(written, r, BINARY)
    for r in no:
        assert not check(written, r, BINARY)


def test_pose_expectations() -> None:
    assert check("(3,4,5,90,45,60)", (3.0, 4.0, 5.0, 90.0, 45.0, 60.0), POSE, 0.5)
    assert check("( 3, 4, 5, 90, 45, 60 )", (3.4, 3.6, 5.0, 90.4, 45.0, 420.0), POSE, 0.5)
    assert not check("(3,4,5,90,45,60)", (3.0, 4.0, 5.6, 90.0, 45.0, 60.0), POSE, 0.5)
    with pytest.raises(ValueError):  # the wrong shape raises; the model counts it as "no"
        check("(3,4,5,90,45,60)", (3.0, 4.0, 5.0), POSE, 0.5)


def test_parameters_are_replaced_by_the_value_they_stand_for() -> None:
    g = Geometry(locations={"A": (1.0, 2.0, 3.0, 0.0, 0.0, 0.0)}, widths={"Lever": 2.5})
    loc = parse_expectation("*Loc", POSE, "position")
    assert loc == Parameter("pose", "loc", True) and str(loc) == "*Loc"
    assert grounded(loc, {"loc": "A"}, g) == PoseEqual((1.0, 2.0, 3.0, 0.0, 0.0, 0.0))
    assert grounded(loc, {"loc": "A:Hover_pos"}, g) == PoseEqual((1.0, 2.0, 13.0, 0.0, 0.0, 0.0))
    assert grounded(loc, {}, g) is None  # the condition leaves it open
    assert grounded(parse_expectation("pose(*loc)", POSE, "p"), {"loc": "A"}, g) == grounded(
        loc, {"loc": "A"}, g
    )
    assert grounded(parse_expectation("pose(A)", POSE, "p"), {}, g) == PoseEqual(
        (1.0, 2.0, 3.0, 0.0, 0.0, 0.0)
    )
    width = parse_expectation("width(*object)", SCALAR, "gripper_width")
    assert grounded(width, {"object": "Lever"}, g) == Equal(2.5)
    assert grounded(width, {"object": "Peg"}, g) == Equal(2.0)  # the default width
    assert grounded(parse_expectation("width(Lever)", SCALAR, "w"), {}, g) == Equal(2.5)


@pytest.mark.parametrize(
    ("written", "kind", "parsed", "printed"),
    [
        ("-", SCALAR, DontCare(), "-"),
        ("1", BINARY, Equal(1.0), "1"),
        ("2.50", SCALAR, Equal(2.5), "2.5"),
        (">0", SCALAR, Compare(">", 0.0), ">0"),
        ("<= 5", SCALAR, Compare("<=", 5.0), "<=5"),
        ("!=0", SCALAR, Compare("!=", 0.0), "!=0"),
        ("1..4", SCALAR, InRange(1.0, 4.0), "1..4"),
        (
            "(3,4,5,90,45,60.5)",
            POSE,
            PoseEqual((3.0, 4.0, 5.0, 90.0, 45.0, 60.5)),
            "(3,4,5,90,45,60.5)",
        ),
    ],
)
def test_ground_expectations_print_as_they_read(
    written: str, kind: SensorKind, parsed: object, printed: str
) -> None:
    e = parse_expectation(written, kind, "s")
    assert e == parsed and str(e) == printed
    assert parse_expectation(printed, kind, "s") == e


@pytest.mark.parametrize(
    ("written", "kind", "message"),
    [
        (">>0", SCALAR, "expected a value (2.5), a comparison (>0, <=5, >=1, <3, !=0), a range"),
        ("=>1", SCALAR, "found '=>1'"),
        ("> 0 0", SCALAR, "found '> 0 0'"),
        ("4..1", SCALAR, "expected a range low..high with low <= high, found '4..1'"),
        ("1...4", SCALAR, "found '1...4'"),
        ("2.", SCALAR, "found '2.'"),
        ("", SCALAR, "found ''"),
        ("nan", SCALAR, "found 'nan'"),
        ("*loc", SCALAR, "for the scalar sensor s, found '*loc'"),
        ("pose(*loc)", SCALAR, "found 'pose(*loc)'"),
        ("width(*x)", POSE, "for the pose sensor s, found 'width(*x)'"),
        ("size(*x)", SCALAR, "found the function 'size' in 'size(*x)'"),
        ("2", BINARY, "expected 0, 1, a comparison (>0, !=1), a range (0..1) or '-'"),
        ("0.5", BINARY, "found '0.5'"),
        ("width(*x)", BINARY, "found 'width(*x)'"),
        ("1", POSE, "for the pose sensor s, found '1'"),
        ("(1,2,3)", POSE, "expected a pose of six numbers (x,y,z,roll,pitch,yaw), found '(1,2,3)'"),
        ("(1,2,3,4,5,x)", POSE, "found '(1,2,3,4,5,x)'"),
        (True, BINARY, "found True"),
        (float("inf"), SCALAR, "found inf"),
        (["1"], SCALAR, "found ['1']"),
    ],
)
def test_malformed_expectations(written: object, kind: SensorKind, message: str) -> None:
    with pytest.raises(ValueError, match="^expected") as info:
        parse_expectation(written, kind, "s")
    assert message in str(info.value)


def test_simulation_values() -> None:
    assert parse_reading_value(1, BINARY, "t") == Equal(1.0)
    assert parse_reading_value(8.0, SCALAR, "w") == Equal(8.0)
    assert parse_reading_value("width(*object)", SCALAR, "w") == Parameter("width", "object", True)
    assert parse_reading_value([0, 0, 1, 0, 0, 0], POSE, "p") == PoseEqual((0, 0, 1, 0, 0, 0))
    assert parse_reading_value("pose(*loc)", POSE, "p") == Parameter("pose", "loc", True)
    for bad, kind in (
        ("1", BINARY),
        (True, BINARY),
        (2, BINARY),
        (">0", SCALAR),
        ("-", SCALAR),
        ([1, 2, 3], POSE),
        ("width(*o)", POSE),
    ):
        with pytest.raises(ValueError, match="^expected"):
            parse_reading_value(bad, kind, "s")
