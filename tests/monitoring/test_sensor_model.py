"""The sensor model of 3.2.1: the report's example, expectations, poses and coverage."""

from __future__ import annotations

import math

import pytest

from symbiont.bus.messages import ExpectedReading
from symbiont.language.lexer import Source
from symbiont.language.parser import parse_goal
from symbiont.language.terms import Condition
from symbiont.monitoring.expectations import SensorKind
from symbiont.monitoring.geometry import HASHED_AREA, hashed_pose
from symbiont.monitoring.sensors import SensorModel, parse_sensor_model, read_sensor_model

from conftest import EXAMPLES

CRANFIELD = EXAMPLES / "cranfield" / "sensors.toml"

# The readings R of the report's example (3.2.1).
R = {"tactile": 1, "gripper_width": 2.5, "position": (3.0, 4.0, 5.0, 90.0, 45.0, 60.0)}


def c(text: str) -> Condition:
    return parse_goal(Source("test", text))


@pytest.fixture(scope="module")
def model() -> SensorModel:
    return read_sensor_model(CRANFIELD)


def model_of(text: str) -> SensorModel:
    return parse_sensor_model(Source("sensors.toml", text))


SUITE = """
[sensors.tactile]
kind = "binary"
[sensors.gripper_width]
kind = "scalar"
[sensors.position]
kind = "pose"
"""


# -- the report's example ----------------------------------------------------------------------


def test_the_cranfield_file_is_the_reports_example(model: SensorModel) -> None:
    assert [(s.name, s.kind) for s in model.sensors] == [
        ("tactile", SensorKind.BINARY),
        ("gripper_width", SensorKind.SCALAR),
        ("position", SensorKind.POSE),
    ]
    assert [s.tolerance for s in model.sensors] == [0.0, 0.01, 0.5]
    sets = {
        str(t.pattern): [[str(v.get(s.name)) for s in model] for v in t.sets]
        for t in model.condition_types
    }
    assert sets == {
        "Grasped(*object)": [["1", ">0", "-"]],
        "Handempty": [["0", "-", "-"], ["-", "0", "-"]],
        "At(Hand,*loc)": [["-", "-", "*loc"]],
        "Found(*object)": [],
        "Positioned(*object,*loc)": [],
        "Inserted(*object,*loc)": [],
        "Assembled(*object)": [],
        "Disassembled(*object)": [],
    }


def test_the_reports_readings_show_grasped(model: SensorModel) -> None:
    """1 = 1 (tactile) and 2.5 > 0 (gripper_width): "the Grasped condition appears to be true"."""
    assert model.holds(c("Grasped(Lever)"), R)
    assert model.holds(c("Grasped(Peg)"), R)  # V_1^1 does not tell which object
    assert not model.holds(c("Grasped(Lever)"), R | {"tactile": 0})
    assert not model.holds(c("Grasped(Lever)"), R | {"gripper_width": 0.0})


def test_handempty_has_two_alternative_sets(model: SensorModel) -> None:
    """V_2^1 = (0,-,-): nothing sensed, whatever the width; V_2^2 = (-,0,-): the gripper closed."""
    handempty = c("Handempty")
    assert model.holds(handempty, R | {"tactile": 0, "gripper_width": 8.0})  # open, empty
    assert model.holds(handempty, R | {"tactile": 1, "gripper_width": 0.0})  # closed
    assert model.holds(handempty, R | {"tactile": 0, "gripper_width": 0.0})  # both
    assert not model.holds(handempty, R)  # something is held
    assert model.expected_sets(handempty) == (
        (
            ExpectedReading("tactile", "0"),
            ExpectedReading("gripper_width", "-"),
            ExpectedReading("position", "-"),
        ),
        (
            ExpectedReading("tactile", "-"),
            ExpectedReading("gripper_width", "0"),
            ExpectedReading("position", "-"),
        ),
    )


def test_at_takes_the_pose_of_the_location_it_names(model: SensorModel) -> None:
    at = c("At(Hand,Lever:Hover_pos)")
    lever = model.geometry.pose("Lever_home")
    hover = (lever[0], lever[1], lever[2] + 10.0, *lever[3:])
    assert hover == (-20.0, -30.0, 11.0, 180.0, 0.0, 90.0)
    assert model.expected_sets(at) == (
        (
            ExpectedReading("tactile", "-"),
            ExpectedReading("gripper_width", "-"),
            ExpectedReading("position", "(-20,-30,11,180,0,90)"),
        ),
    )
    assert model.holds(at, R | {"position": hover})
    assert not model.holds(at, R)
    assert not model.holds(c("At(Hand,Lever_home)"), R | {"position": hover})
    assert not model.holds(c("At(Robot,Lever:Hover_pos)"), R | {"position": hover})


def test_pose_tolerance_per_component_and_angles_modulo_360(model: SensorModel) -> None:
    at = c("At(Hand,Starting_Loc)")
    home = model.geometry.pose("Starting_Loc")
    assert home == (0.0, -20.0, 40.0, 180.0, 0.0, 0.0)

    def moved(i: int, by: float) -> tuple[float, ...]:
        return tuple(x + by if k == i else x for k, x in enumerate(home))

    for i in range(6):
        assert model.holds(at, {"position": moved(i, 0.49)})
        assert model.holds(at, {"position": moved(i, -0.49)})
        assert not model.holds(at, {"position": moved(i, 0.51)})
    assert model.holds(at, {"position": (0.0, -20.0, 40.0, -180.0, 360.0, -359.8)})


def test_scalar_tolerance(model: SensorModel) -> None:
    handempty = c("Handempty")
    assert model.holds(handempty, {"tactile": 1, "gripper_width": 0.009})
    assert not model.holds(handempty, {"tactile": 1, "gripper_width": 0.011})
    grasped = c("Grasped(Lever)")
    assert not model.holds(grasped, {"tactile": 1, "gripper_width": 0.009})  # within 0 +- tol
    assert model.holds(grasped, {"tactile": 1, "gripper_width": 0.011})


def test_the_suggested_refinement_checks_the_object_width() -> None:
    """3.2.1: "make the expected gripper_width equal the actual width of the object"."""
    m = model_of(
        SUITE
        + '[conditions]\n"Grasped(*object)" = '
        + '[{ tactile = "1", gripper_width = "width(*object)" }]\n'
        + "[objects]\ndefault_width = 3.0\nwidths = { Lever = 2.5 }\n"
    )
    assert m.holds(c("Grasped(Lever)"), R)
    assert not m.holds(c("Grasped(Peg)"), R)  # Peg has the default width, 3.0
    assert m.holds(c("Grasped(Peg)"), R | {"gripper_width": 3.005})
    sets = m.expected_sets(c("Grasped(Lever)"))
    assert sets is not None and sets[0][1] == ExpectedReading("gripper_width", "2.5")


def test_the_reports_notation_for_sets_is_read_too() -> None:
    """A set may be an array with one expectation per sensor in S order, as the report writes."""
    table = model_of(
        SUITE
        + '[conditions]\n"Grasped(*object)" = [{ tactile = "1", gripper_width = ">0" }]\n'
        + 'Handempty = [{ tactile = "0" }, { gripper_width = "0" }]\n'
    )
    report = model_of(
        SUITE
        + '[conditions]\n"Grasped(*object)" = [["1", ">0", "-"]]\n'
        + 'Handempty = [["0", "-", "-"], ["-", 0, "-"]]\n'
    )
    assert table.condition_types == report.condition_types


# -- readings that do not fit ------------------------------------------------------------------


@pytest.mark.parametrize(
    "readings",
    [
        {},
        {"tactile": 1},
        {"tactile": "1", "gripper_width": 2.5},
        {"tactile": 1, "gripper_width": "wide"},
        {"tactile": 1, "gripper_width": (2.5,)},
        {"tactile": 1, "gripper_width": math.nan},
        {"tactile": None, "gripper_width": 2.5},
    ],
)
def test_a_missing_or_malformed_reading_never_matches(
    model: SensorModel, readings: dict[str, object]
) -> None:
    assert not model.holds(c("Grasped(Lever)"), readings)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "position",
    [
        (0.0, -20.0, 40.0),
        (0.0, -20.0, 40.0, 180.0, 0.0, 0.0, 1.0),
        3.0,
        "home",
        None,
        (0.0, -20.0, math.nan, 180.0, 0.0, 0.0),
        (0.0, -20.0, 40.0, math.inf, 0.0, 0.0),
    ],
)
def test_a_malformed_pose_never_matches(model: SensorModel, position: object) -> None:
    assert not model.holds(c("At(Hand,Starting_Loc)"), {"position": position})  # type: ignore[dict-item]


def test_a_true_binary_reading_counts_as_1(model: SensorModel) -> None:
    assert model.holds(c("Grasped(Lever)"), R | {"tactile": True})
    assert model.holds(c("Handempty"), R | {"tactile": False})


# -- unmonitorable conditions ------------------------------------------------------------------


@pytest.mark.parametrize(
    "text",
    [
        "Found(Lever)",  # a type with no sets
        "Positioned(Lever,Jig_axis)",
        "Inserted(Peg,Casing_1_center_hole)",
        "Assembled(Benchmark)",
        "On(Box1,Box2)",  # no type at all
        "Grasped(Lever,Peg)",  # another arity
        "Handempty(Left)",
    ],
)
def test_unmonitorable_conditions(model: SensorModel, text: str) -> None:
    condition = c(text)
    assert model.expected_sets(condition) is None
    assert not model.monitorable(condition)
    assert not model.holds(condition, R)  # no set V exists, so none matches


def test_coverage_splits_in_order(model: SensorModel) -> None:
    conditions = [
        c(t)
        for t in (
            "Found(Lever)",
            "Grasped(Lever)",
            "Positioned(Lever,Jig_axis)",
            "Handempty",
            "At(Hand,Jig_axis>Hover_pos)",
        )
    ]
    yes, no = model.coverage(conditions)
    assert [str(x) for x in yes] == ["Grasped(Lever)", "Handempty", "At(Hand,Jig_axis>Hover_pos)"]
    assert [str(x) for x in no] == ["Found(Lever)", "Positioned(Lever,Jig_axis)"]
    assert model.violated(conditions, R) == (c("Handempty"), c("At(Hand,Jig_axis>Hover_pos)"))


def test_a_condition_with_a_placeholder_is_monitorable_only_if_no_expectation_needs_it(
    model: SensorModel,
) -> None:
    assert model.holds(c("Grasped(-)"), R)
    assert model.expected_sets(c("At(Hand,-)")) is None  # which pose?


def test_readings_alone_can_assert_only_conditions_that_name_nothing(model: SensorModel) -> None:
    assert model.ground_conditions() == (c("Handempty"),)


def test_the_first_condition_type_that_matches_decides() -> None:
    m = model_of(
        SUITE
        + '[conditions]\n"At(Hand,*loc)" = [{ position = "*loc" }]\n'
        + '"At(*thing,*loc)" = [{ tactile = "1" }]\n'
        + "[locations]\nA = [1, 2, 3, 0, 0, 0]\n"
    )
    found = m.condition_type(c("At(Hand,A)"))
    assert (
        found is not None and str(found[0].pattern) == "At(Hand,*loc)" and found[1] == {"loc": "A"}
    )
    assert m.holds(c("At(Hand,A)"), {"position": (1.0, 2.0, 3.0, 0.0, 0.0, 0.0), "tactile": 0})
    assert m.holds(c("At(Tool,A)"), {"tactile": 1})


def test_a_repeated_variable_must_match_the_same_constant() -> None:
    m = model_of(SUITE + '[conditions]\n"Same(*x,*x)" = [{ tactile = "1" }]\n')
    assert m.holds(c("Same(A,A)"), {"tactile": 1})
    assert not m.monitorable(c("Same(A,B)"))


def test_a_set_of_dont_cares_always_holds() -> None:
    m = model_of(SUITE + '[conditions]\nAnything = [{ tactile = "-" }]\n')
    assert m.holds(c("Anything"), {})


def test_instantiated_sets_are_cached(model: SensorModel) -> None:
    condition = c("At(Hand,Peg:Hover_pos)")
    assert model.monitor(condition) is model.monitor(c("At(Hand,Peg:Hover_pos)"))


# -- poses of locations --------------------------------------------------------------------------


def test_listed_aliased_and_derived_poses(model: SensorModel) -> None:
    g = model.geometry
    assert g.pose("Lever") == g.pose("Lever_home")  # an alias
    assert g.pose("Casing_1_center_hole>Hover_pos") == (0.0, 3.0, 12.0, 180.0, 0.0, 0.0)
    assert g.pose("Lever:Hover_pos") == (-20.0, -30.0, 11.0, 180.0, 0.0, 90.0)
    assert g.pose("Lever:Hover_pos>Hover_pos") == (-20.0, -30.0, 21.0, 180.0, 0.0, 90.0)
    assert g.pose("Lever:Grip_pos") == g.pose("Lever:Hover_pos")  # the default offset
    assert "Lever's" not in g.derivation("Casing_1_center_hole>Hover_pos")
    assert g.derivation("Lever:Hover_pos") == (
        "the pose of Lever (the locations table) plus the Hover_pos offset"
    )


def test_a_table_entry_wins_over_the_derivation() -> None:
    m = model_of(
        SUITE
        + '[locations]\nA = [1, 2, 3, 0, 0, 0]\n"A:Hover_pos" = [9, 9, 9, 0, 0, 0]\n'
        + "[derived_poses]\noffsets = { Low = [0, 0, -1, 0, 0, 0] }\n"
        + "default_offset = [0, 0, 5, 0, 0, 0]\n"
    )
    g = m.geometry
    assert g.pose("A:Hover_pos") == (9.0, 9.0, 9.0, 0.0, 0.0, 0.0)
    assert g.pose("A>Low") == (1.0, 2.0, 2.0, 0.0, 0.0, 0.0)
    assert g.pose("A:Other") == (1.0, 2.0, 8.0, 0.0, 0.0, 0.0)
    assert g.pose(":Hover_pos") == hashed_pose(":Hover_pos")  # no base: not derived


def test_unknown_names_get_a_stable_hashed_pose(model: SensorModel) -> None:
    # the same in every process and on every machine (not Python's randomised hash)
    assert hashed_pose("Nowhere") == (-11.86, -6.68, 17.8, 0.0, 0.0, 0.0)
    assert model.geometry.pose("Nowhere") == hashed_pose("Nowhere")
    assert model.geometry.pose("Nowhere:Hover_pos") == (-11.86, -6.68, 27.8, 0.0, 0.0, 0.0)
    poses = {hashed_pose(f"Bin_{i}") for i in range(200)}
    assert len(poses) == 200
    for x, y, z, *angles in poses:
        (x0, x1), (y0, y1), (z0, z1) = HASHED_AREA
        assert x0 <= x < x1 and y0 <= y < y1 and z0 <= z < z1 and angles == [0, 0, 0]


def test_every_location_the_cranfield_plan_names_is_told_apart(model: SensorModel) -> None:
    """Distinct places of the plan are more than the tolerance apart, so At can tell them."""
    from symbiont.planning.goalstack import GoalStackPlanner

    from conftest import load_example

    result = GoalStackPlanner().plan(load_example("cranfield").problem)
    names = sorted({str(a.args[1]) for s in result.steps for a in s.add_list if a.name == "At"})
    names.append("Starting_Loc")
    assert len(names) == 35
    poses = [model.geometry.pose(n) for n in names]
    for i, p in enumerate(poses):
        for q in poses[i + 1 :]:
            assert max(abs(a - b) for a, b in zip(p, q, strict=True)) > 2 * 0.5
