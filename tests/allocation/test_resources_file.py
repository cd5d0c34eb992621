"""Reading resources files: the Cranfield figures, and one placed error for each mistake."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from symbiont.allocation.resources import (
    Capability,
    Resource,
    Resources,
    parse_resources,
    read_resources,
)
from symbiont.errors import CapabilityError, ResourcesError
from symbiont.language.lexer import Source

from conftest import EXAMPLES, REPO

FIXTURES = Path(__file__).resolve().parent / "fixtures"
APPENDIX_A_ACTIONS = {"Find", "Move_Arm", "Grasp", "Place", "Insert", "Release"}


def test_the_cranfield_resources() -> None:
    rs = read_resources(EXAMPLES / "cranfield" / "resources.toml")
    assert rs.names == ("human", "robot")
    human, robot = rs.resources
    assert (human.kind, robot.kind) == ("teleoperated", "autonomous")
    assert rs.handover_s == 4.0
    for r in rs:
        assert APPENDIX_A_ACTIONS | {"Complete_Assembly"} <= set(r.actions)
    assert human.must == {"Complete_Assembly", "Complete_Disassembly"}
    # the estimates' shape: the robot faster and steadier at moving and placing, the human
    # surer at inserting and better at finding
    for action in ("Move_Arm", "Place"):
        h, r = human.capability(action), robot.capability(action)
        assert r.mean_s < h.mean_s and r.spread_s < h.spread_s
    assert human.capability("Insert").p_success > robot.capability("Insert").p_success
    h, r = human.capability("Find"), robot.capability("Find")
    assert h.mean_s < r.mean_s and h.p_success > r.p_success


def test_a_well_formed_file_and_its_defaults() -> None:
    rs = read_resources(FIXTURES / "base.toml")
    robot = rs.get("robot")
    assert robot is not None and robot.cannot == frozenset() and robot.must == frozenset()
    assert robot.capability("Grasp") == robot.default == Capability(5.0, 1.0, 0.9)
    assert rs.source.endswith("base.toml")
    text = '[resources.r]\nkind = "autonomous"\n'
    text += "default = { mean_s = 1, spread_s = 0, p_success = 1 }\n"
    assert parse_resources(Source("r.toml", text)).handover_s == 0.0


def test_the_places_of_keys_in_other_layouts() -> None:
    """Inline tables and dotted keys are placed too."""
    text = (
        "[resources]\n"
        'human = { kind = "teleoperated", default = { mean_s = 1, spread_s = 0, p_success = 2 } }\n'
    )
    with pytest.raises(ResourcesError, match=r"^r\.toml:2:84: expected a probability"):
        parse_resources(Source("r.toml", text))
    text = '[resources]\nrobot.kind = "autonomous"\nrobot.default = 7\n'
    with pytest.raises(ResourcesError, match=r"^r\.toml:3:17: expected \{ mean_s"):
        parse_resources(Source("r.toml", text))


BROKEN = {
    "invalid-toml": ("2:14", "expected valid TOML: Invalid value"),
    "unknown-top-key": ("3:1", "expected one of handover_s, resources, found the key 'handover'"),
    "negative-handover": (
        "2:14",
        "expected a non-negative number of seconds up to 1e9 for handover_s",
    ),
    "no-resources": ("1:1", r"expected a \[resources.NAME\] table, found none"),
    "missing-kind": ("14:12", "expected kind = 'teleoperated' or 'autonomous'"),
    "kind-not-a-string": (
        "15:8",
        "expected a kind such as 'teleoperated' or 'autonomous', found 2",
    ),
    "missing-default": ("14:12", r"expected default = \{ mean_s = \.\.\."),
    "p-zero": ("20:54", r"expected a probability in \(0, 1\] for p_success, found 0.0"),
    "mean-a-string": (
        "20:21",
        "expected a positive number of seconds up to 1e9 for mean_s, found '6'",
    ),
    "missing-p": ("6:11", "expected p_success in the capability, found none"),
    "unknown-capability-key": ("11:24", "expected one of mean_s, spread_s, p_success"),
    "negative-spread": (
        "19:36",
        "expected a non-negative number of seconds up to 1e9 for spread_s",
    ),
    "cannot-not-an-array": ("7:10", r"expected an array of action names \[\"Name\", \.\.\.\]"),
    "must-and-cannot": ("8:9", "expected 'Complete_Assembly' in at most one of cannot and must"),
    "must-twice": ("17:19", "expected 'Complete_Assembly' in the must list of one resource"),
    "bad-name": ("14:12", "expected a resource name of letters, digits, '_' and '-'"),
    "actions-not-a-table": ("18:11", r"expected a \[resources.robot.actions\] table"),
    "unknown-resource-key": ("16:1", "expected one of kind, default, .*, found the key 'speed'"),
}


def test_every_broken_fixture_is_listed() -> None:
    on_disk = {p.stem.removeprefix("broken-") for p in FIXTURES.glob("broken-*.toml")}
    assert on_disk == set(BROKEN)


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_a_broken_file_is_one_placed_error(name: str) -> None:
    path = FIXTURES / f"broken-{name}.toml"
    place, message = BROKEN[name]
    with pytest.raises(ResourcesError, match=rf"^{path}:{place}: {message}") as e:
        read_resources(path)
    assert "\n" not in str(e.value)


def test_a_missing_file_is_a_resources_error() -> None:
    with pytest.raises(ResourcesError, match="nowhere.toml:1:1: expected a file"):
        read_resources(FIXTURES / "nowhere.toml")


@pytest.mark.parametrize("name", ["p-zero", "must-twice", "invalid-toml"])
def test_the_cli_prints_the_one_line_and_exits_2(name: str) -> None:
    path = FIXTURES / f"broken-{name}.toml"
    proc = subprocess.run(
        [sys.executable, "-m", "symbiont", "allocate", "examples/cranfield", "--resources", path],
        capture_output=True,
        text=True,
        cwd=REPO,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{path}:{BROKEN[name][0]}: expected")
    assert proc.stdout == ""


def test_values_built_in_code_are_checked_where_they_are_built() -> None:
    with pytest.raises(CapabilityError, match="p_success must be in"):
        Capability(1.0, 0.0, 0.0)
    with pytest.raises(CapabilityError, match="mean_s must be a positive"):
        Capability(0.0, 0.0, 1.0)
    ok = Capability(1.0, 0.0, 1.0)
    with pytest.raises(CapabilityError, match="both cannot and must do Insert"):
        Resource("r", "autonomous", ok, {}, frozenset({"Insert"}), frozenset({"Insert"}))
    with pytest.raises(CapabilityError, match="resource names repeat"):
        Resources((Resource("r", "autonomous", ok), Resource("r", "autonomous", ok)))
    with pytest.raises(ValueError):  # a CapabilityError is a ValueError too
        Resources(())


def test_resources_are_immutable_values() -> None:
    ok = Capability(1.0, 0.0, 1.0)
    r = Resource("r", "autonomous", ok, {"A": ok})
    assert hash(r) == hash(Resource("r", "autonomous", ok, {"A": ok}))
    with pytest.raises(TypeError):
        r.actions["B"] = ok  # type: ignore[index]
