"""The ``symbiont`` command, run as a user runs it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from symbiont.interface.cli import main

from conftest import CRANFIELD_SEED, EXAMPLES, REPO

CRANFIELD = str(EXAMPLES / "cranfield")


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "symbiont", *args], capture_output=True, text=True, cwd=REPO
    )


def test_plan_json_is_one_object_with_plan_emt_and_tree() -> None:
    proc = run("plan", "examples/cranfield", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert set(out) == {"goal", "planner", "plan", "emt", "continuing_spans", "task_tree"}
    assert out["goal"] == "Assembled(Benchmark)" and out["planner"] == "goalstack"
    assert out["plan"] == (CRANFIELD_SEED / "expected-plan-assembled.txt").read_text().split()
    assert len(out["emt"]) == 119
    assert out["emt"][2] == {
        "subtask": "Grasp(Casing1)",
        "preconditions": ["Handempty", "Found(Casing1)", "At(Hand,Casing1:Hover_pos)"],
        "add": ["Grasped(Casing1)"],
        "delete": ["Handempty", "Inserted(Casing1,-)", "Positioned(Casing1,-)"],
    }
    assert out["task_tree"]["job"] == "Cranfield Benchmark assembly"
    assert out["task_tree"]["subtasks"][0] == {
        "id": 1,
        "name": "Find(Casing1) + Move_Arm(Curr_Loc,Casing1:Hover_pos)",
        "elements": ["Find(Casing1)", "Move_Arm(Curr_Loc,Casing1:Hover_pos)"],
    }


def _rows_from_spans(spans: list[dict[str, object]], n: int) -> list[list[object]]:
    """Each row's continuing conditions from the spans: those covering it, newest first."""
    rows: list[list[tuple[int, int, object]]] = [[] for _ in range(n)]
    for order, s in enumerate(spans):
        for k in range(int(s["from"]) - 1, int(s["to"])):  # type: ignore[call-overload]
            rows[k].append((-int(s["from"]), order, s["condition"]))  # type: ignore[call-overload]
    return [[c for _, _, c in sorted(r)] for r in rows]


@pytest.mark.parametrize("example", ["cranfield", "pin-kitting"])
def test_continuing_spans_give_every_row_of_the_emt(example: str) -> None:
    """The JSON EMT names each continuing condition once, with the plan numbers of its first
    and last row; the per-row lists --emt-rows adds (and Appendix C shows) follow from them."""
    spans = run("plan", f"examples/{example}", "--format", "json")
    rows = run("plan", f"examples/{example}", "--format", "json", "--emt-rows")
    assert spans.returncode == rows.returncode == 0, spans.stderr + rows.stderr
    compact, full = json.loads(spans.stdout), json.loads(rows.stdout)
    assert compact["continuing_spans"] == full["continuing_spans"]
    assert all("continuing" not in r for r in compact["emt"])
    derived = _rows_from_spans(compact["continuing_spans"], len(compact["emt"]))
    assert derived == [r["continuing"] for r in full["emt"]]
    assert [{k: v for k, v in r.items() if k != "continuing"} for r in full["emt"]] == (
        compact["emt"]
    )
    conditions = [s["condition"] for s in compact["continuing_spans"]]
    total = sum(len(r["continuing"]) for r in full["emt"])
    assert len(conditions) < total  # once each, not once per row


def test_plan_text_like_appendix_b(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", CRANFIELD]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "Plan Number  Task Description"
    assert lines[1].split() == ["1", "Find(Casing1)"]
    assert lines[119].split() == ["119", "Complete_Assembly(Benchmark)"]
    assert len(lines) == 120


def test_plan_text_with_emt_and_tree(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", CRANFIELD, "--emt", "--tree"]) == 0
    out = capsys.readouterr().out
    assert "Subtask: Release(Lever)\nPreconditions: Grasped(Lever)\n" in out
    assert (
        "Continuing Conditions: Positioned(Lever,Jig_axis)\n"
        "                       Positioned(Casing1,Jig_lower_center)\n"
    ) in out
    assert "Job: Cranfield Benchmark assembly" in out
    assert "1. Find + Move_Arm" in out


def test_inputs_as_flags_equal_the_job_folder(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", CRANFIELD, "--format", "json"]) == 0
    from_folder = json.loads(capsys.readouterr().out)
    args = [
        "plan",
        "--rules", str(CRANFIELD_SEED / "rules.txt"),
        "--state", str(CRANFIELD_SEED / "initial-disassembled.txt"),
        "--goal", "Assembled(Benchmark)",
        "--format", "json",
    ]  # fmt: skip
    assert main(args) == 0
    from_flags = json.loads(capsys.readouterr().out)
    assert from_flags["plan"] == from_folder["plan"]
    assert from_flags["emt"] == from_folder["emt"]


def test_flags_override_the_job(capsys: pytest.CaptureFixture[str]) -> None:
    state = EXAMPLES / "cranfield-disassembly" / "assembled.txt"
    code = main(["plan", CRANFIELD, "--state", str(state), "--goal", "Disassembled(Benchmark)"])
    assert code == 0
    assert "Complete_Disassembly(Benchmark)" in capsys.readouterr().out


def test_output_file(tmp_path: Path) -> None:
    out = tmp_path / "plan.json"
    assert main(["plan", CRANFIELD, "--format", "json", "-o", str(out)]) == 0
    assert len(json.loads(out.read_text())["plan"]) == 119


def test_no_plan_exits_1_with_the_reason(tmp_path: Path) -> None:
    (tmp_path / "state.txt").write_text("At(Hand,Starting_Loc)\n")
    proc = run(
        "plan",
        "--rules", str(CRANFIELD_SEED / "rules.txt"),
        "--state", str(tmp_path / "state.txt"),
        "--goal", "Grasped(Lever)",
    )  # fmt: skip
    assert proc.returncode == 1
    assert proc.stdout == ""
    assert proc.stderr.startswith("symbiont: no plan for Grasped(Lever): step 1:")
    assert "recurs on its own goal stack" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_check_warns_about_the_capitalised_variable() -> None:
    proc = run("check", "examples/cranfield")
    assert proc.returncode == 0
    lines = proc.stdout.splitlines()
    assert lines[0] == (
        "examples/cranfield/rules.txt:69:48: warning: Grasp(*object): *Object (line 69) and"
        " *object (line 61) are one variable: names are compared ignoring case"
    )
    assert lines[1].endswith("; 1 warning")


def test_check_warns_about_single_use_variables_and_uninstantiable_effects(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rules = tmp_path / "rules.txt"
    rules.write_text(
        "Look(*obj) PRECONDITIONS: At(Hand,*where) END\n"
        "  DELETE_LIST: END\n"
        "  ADD_LIST: Seen(*obj) Known(*other) Near(-) END\n"
        "Noop PRECONDITIONS: END DELETE_LIST: END ADD_LIST: END\n"
    )
    (tmp_path / "state.txt").write_text("At(Hand,Home)\n")
    code = main(
        [
            "check",
            "--rules",
            str(rules),
            "--state",
            str(tmp_path / "state.txt"),
            "--goal",
            "Seen(X)",
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert f"{rules}:1:35: warning: Look(*obj): *where appears in one place only" in out
    assert "*other appears in one place only" in out
    assert (
        f"{rules}:3:30: warning: Look(*obj): chosen for a goal matching Seen(*obj), *other is"
        " bound by neither the goal nor a precondition, so Known(*other) can never be"
        " instantiated"
    ) in out
    assert (
        "chosen for a goal matching Known(*other), *obj is bound by neither the goal nor a"
        " precondition, so Look(*obj), Seen(*obj) can never be instantiated"
    ) in out
    assert "the ADD LIST condition Near(-) can never be instantiated" in out
    assert f"{rules}:4:1: warning: Noop: the ADD_LIST is empty" in out
    *lint, coverage = out.splitlines()
    assert lint[-1].endswith("; 6 warnings")  # nothing else to read: no "also read" line
    assert coverage == "no sensor model: nothing is monitored"


@pytest.mark.parametrize("planner", ["goalstack", "search"])
def test_every_plan_output_validates(planner: str, tmp_path: Path) -> None:
    for fmt in ("text", "json"):
        out = tmp_path / f"plan.{fmt}"
        code = main(["plan", CRANFIELD, "--planner", planner, "--format", fmt, "-o", str(out)])
        assert code == 0
        proc = run("validate", "examples/cranfield", str(out))
        assert proc.returncode == 0, proc.stdout + proc.stderr
        assert proc.stdout.startswith("ok: 119 actions reach Assembled(Benchmark)")


def test_validate_names_the_first_failing_step_and_condition(tmp_path: Path) -> None:
    lines = (CRANFIELD_SEED / "expected-plan-assembled.txt").read_text().splitlines()
    del lines[2]  # no Grasp(Casing1): Place(Casing1,...) at step 5 lacks Grasped(Casing1)
    plan = tmp_path / "plan.txt"
    plan.write_text("\n".join(lines) + "\n")
    proc = run("validate", "examples/cranfield", str(plan))
    assert proc.returncode == 1
    assert proc.stdout == (
        "step 5: precondition Grasped(Casing1) of Place(Casing1,Jig_lower_center) does not hold\n"
    )


def test_validate_rejects_a_malformed_plan_with_its_place(tmp_path: Path) -> None:
    plan = tmp_path / "plan.txt"
    plan.write_text("Find(Casing1)\n  Grasp(Casing1\n")
    proc = run("validate", "examples/cranfield", str(plan))
    assert proc.returncode == 2
    assert (
        proc.stderr
        == f"{plan}:2:16: expected ',' or ')' in the parameters of Grasp, found end of file\n"
    )


def test_time_limit_ends_planning_with_a_reason(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["plan", CRANFIELD, "--planner", "optimal", "--time-limit", "0.5"])
    assert code == 1
    assert "gave up after 0.5 s" in capsys.readouterr().err
