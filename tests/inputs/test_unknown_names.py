"""Names the rules do not know (issue 15): an error in a file that belongs to one job, a
warning with "did you mean" in a cell's file that jobs may share; and a PDDL variable that is
not a parameter of its action. Each was silently ignored (or a KeyError) on the old main."""

from __future__ import annotations

from pathlib import Path

import pytest
from edited_jobs import edited_cranfield

from symbiont.interface.cli import main

REPO = Path(__file__).resolve().parents[2]
CRANFIELD = REPO / "examples" / "cranfield"
GRIPPER_PDDL = REPO / "tests" / "fixtures" / "ipc" / "gripper"


def test_an_unknown_action_in_a_task_tree_group_is_an_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    job = edited_cranfield(tmp_path, "job.toml", '"Move_Arm"]', '"Move_arm"]')
    assert main(["plan", str(job)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{job / 'job.toml'}:")
    assert err.endswith(": unknown action 'Move_arm' (did you mean 'Move_Arm'?)")


def test_an_unknown_action_in_durations_is_an_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    job = edited_cranfield(
        tmp_path,
        "job.toml",
        "[[task_tree.groups]]",
        "[durations]\nGraps = 2.0\n\n[[task_tree.groups]]",
    )
    assert main(["plan", str(job)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(": unknown action 'Graps' (did you mean 'Grasp'?)"), err


SHARED = {
    "resources": (
        "resources.toml",
        "\nInsert = {",
        "\nInsrt = {",
        "warning: unknown action 'Insrt' (did you mean 'Insert'?)",
    ),
    "sensors": (
        "sensors.toml",
        'when = "Grasped(-)"',
        'when = "Graspd(-)"',
        "warning: unknown condition 'Graspd' (did you mean 'Grasped'?)",
    ),
    "recovery": (
        "recovery.toml",
        'when = "Grasped(*object)"',
        'when = "Grapsed(*object)"',
        "warning: unknown condition 'Grapsed' (did you mean 'Grasped'?)",
    ),
    "recovery-fix": (
        "recovery.toml",
        '"Grasp(*object)"]',
        '"Grapz(*object)"]',
        "warning: unknown action 'Grapz' (did you mean 'Grasp'?)",
    ),
}


@pytest.mark.parametrize("name", sorted(SHARED))
def test_an_unknown_name_in_a_shared_file_is_a_placed_warning(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file, old, new, message = SHARED[name]
    job = edited_cranfield(tmp_path, file, old, new)
    code = main(["check", str(job), "--coverage", "none"])
    out = capsys.readouterr().out
    warnings = [line for line in out.splitlines() if line.startswith(str(job / file))]
    assert len(warnings) == 1, out
    assert warnings[0].endswith(message)
    if name == "recovery-fix":  # a fix of an unknown action does not parse: bad input,
        assert code == 2  # after the warnings (check reads every file the job names)
    else:
        assert "2 warnings" in out  # the rules' own lint warning, and this one
        assert code == 0


def test_the_cranfield_files_name_only_what_their_rules_know(
    capsys: pytest.CaptureFixture[str],
) -> None:
    for job in ("cranfield", "cranfield-disassembly"):
        assert main(["check", str(REPO / "examples" / job), "--coverage", "none"]) == 0
    assert "unknown" not in capsys.readouterr().out


def test_a_pddl_variable_that_is_not_a_parameter_is_placed_not_a_key_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    domain = tmp_path / "domain.pddl"
    text = (GRIPPER_PDDL / "domain.pddl").read_text()
    domain.write_text(text.replace("(at-robby ?to)", "(at-robby ?t" + "o" * 5000 + ")", 1))
    code = main(
        ["import-pddl", str(domain), str(GRIPPER_PDDL / "task01.pddl"), str(tmp_path / "out")]
    )
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert err.startswith(f"{domain}:10:")
    assert "expected a parameter of move for the variable ?tooooo" in err
    assert "found it undeclared" in err and len(err) < 300
