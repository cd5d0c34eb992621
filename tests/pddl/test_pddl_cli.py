"""``symbiont export-pddl`` and ``symbiont import-pddl``, as a user runs them."""

from __future__ import annotations

from pathlib import Path

import pytest

from symbiont.interface.cli import main

from conftest import EXAMPLES, REPO

GRIPPER = REPO / "tests" / "fixtures" / "ipc" / "gripper"


def test_export_pddl_writes_three_files_and_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["export-pddl", str(EXAMPLES / "cranfield"), str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == [
        f"{tmp_path / 'domain.pddl'}, {tmp_path / 'problem.pddl'}, {tmp_path / 'names.json'}:"
        " 120 ground actions, 7 predicates, 70 objects"
    ]
    assert (tmp_path / "domain.pddl").read_text().startswith("(define (domain Cranfield")


def test_export_pddl_takes_the_job_flags(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cranfield = EXAMPLES / "cranfield"
    args = ["--rules", str(cranfield / "rules.txt"), "--state"]
    args += [str(cranfield / "initial-disassembled.txt"), "--goal", "Found(Lever)"]
    assert main(["export-pddl", *args, str(tmp_path)]) == 0
    assert "1 ground actions" in capsys.readouterr().out
    assert "(:goal (Found Lever))" in (tmp_path / "problem.pddl").read_text()


def test_import_pddl_writes_a_job_that_plans(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "job"
    assert (
        main(
            ["import-pddl", str(GRIPPER / "domain.pddl"), str(GRIPPER / "task01.pddl"), str(folder)]
        )
        == 0
    )
    assert capsys.readouterr().out == (
        f"{folder / 'job.toml'}: 4 operator rules, 15 state conditions,"
        " goal Goal_reached(strips-gripper-x-1)\n"
    )
    assert main(["plan", str(folder), "--planner", "search"]) == 0
    assert "pick(" in capsys.readouterr().out


def test_a_missing_pddl_file_is_one_placed_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "none.pddl"
    assert main(["import-pddl", str(missing), str(GRIPPER / "task01.pddl"), str(tmp_path)]) == 2
    assert capsys.readouterr().err == f"{missing}:1:1: expected a file, found none at this path\n"
