"""Bad input of every kind ends in one placed line and exit status 2 (issue 15).

One test per kind of input the issue found crashing, hanging or silently accepted; each
failed on the main before the fix (a traceback, a hang or a silent run).
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from symbiont.interface.cli import main
from symbiont.job import load_job, read_job_file
from symbiont.planners import PLANNERS
from symbiont.planning.problem import Limits, PlanStatus

REPO = Path(__file__).resolve().parents[2]
CRANFIELD = REPO / "examples" / "cranfield"
INFO = "capabilities: "
PLACED = re.compile(r"^[^\n]+:\d+:\d+: \S")


def one_placed_line(capsys: pytest.CaptureFixture[str], code: int) -> str:
    out = capsys.readouterr()
    # "capabilities: ..." says which capabilities a run uses (issue 14), once every input has
    # loaded: a scenario step past the plan is found after it, when the plan is made
    lines = [line for line in out.err.splitlines() if line.strip() and not line.startswith(INFO)]
    assert code == 2, out
    assert len(lines) == 1 and PLACED.match(lines[0]), out.err
    assert "Traceback" not in out.err
    return lines[0]


def run(argv: list[str]) -> int:
    return main(argv)


SCENARIOS = {
    # wrong types: a traceback on the old main
    "faults-a-string": ('faults = "x"\n', "1:10", "expected an array of tables for faults"),
    "faults-floats": ("faults = [1.5]\n", "1:10", "expected an array of tables for faults"),
    "kind-an-integer": ("[[faults]]\nkind = 1\nstep = 3\n", "2:8", "expected one of 'drop'"),
    "step-a-string": ('[[faults]]\nkind = "drop"\nstep = "12"\n', "3:8", "integer >= 1 for step"),
    "at-a-table": ('[[faults]]\nkind = "drop"\nstep = 12\nat = {}\n', "4:6", "for at, found a"),
    "human-a-number": ("human = 3\n", "1:9", "expected a table for human, found 3"),
    "answers-a-number": ("[human]\nanswers = 5\n", "2:11", "array of strings for answers"),
    # values that parse but mean nothing: silently accepted on the old main
    "step-0": ('[[faults]]\nkind = "drop"\nstep = 0\n', "3:8", "integer >= 1 for step, found 0"),
    "step-minus-3": ('[[faults]]\nkind = "drop"\nstep = -3\n', "3:8", "found -3"),
    "step-12.5": ('[[faults]]\nkind = "drop"\nstep = 12.5\n', "3:8", "found 12.5"),
    "step-500": ('[[faults]]\nkind = "drop"\nstep = 500\n', "3:8", "in [1, 119] for step"),
    "at-1.5": ('[[faults]]\nkind = "drop"\nstep = 12\nat = 1.5\n', "4:6", "in [0, 1] for at"),
    "at-minus-1": ('[[faults]]\nkind = "drop"\nstep = 12\nat = -1\n', "4:6", "in [0, 1] for at"),
    "probability-1.5": (
        '[[faults]]\nkind = "drop"\naction = "Move_Arm"\nprobability = 1.5\n',
        "4:15",
        "in (0, 1] for probability",
    ),
    "probability-minus-1": (
        '[[faults]]\nkind = "drop"\naction = "Move_Arm"\nprobability = -1\n',
        "4:15",
        "in (0, 1] for probability, found -1",
    ),
    "unknown-sensor": (
        '[[faults]]\nkind = "stuck"\nsensor = "tactle"\nstep = 3\n',
        "3:10",
        "unknown sensor 'tactle' (did you mean 'tactile'?)",
    ),
    "unknown-action": (
        '[[faults]]\nkind = "drop"\naction = "Move_arm"\nprobability = 0.5\n',
        "3:10",
        "unknown action 'Move_arm' (did you mean 'Move_Arm'?)",
    ),
    "line-of-a-million-bytes": (
        "# " + "x" * (1 << 20) + "\n",
        "1:1048577",
        "expected a line of at most 1048576 bytes",
    ),
}


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_a_bad_scenario_is_one_placed_line(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text, place, message = SCENARIOS[name]
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(text)
    code = run(
        [
            "run",
            str(CRANFIELD),
            "--approve",
            "--runs",
            str(tmp_path / "runs"),
            "--scenario",
            str(scenario),
        ]
    )
    line = one_placed_line(capsys, code)
    assert line.startswith(f"{scenario}:{place}: "), line
    assert message in line


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["run", str(CRANFIELD), "--approve", "--realtime", "0"], "--realtime:1:1: expected a"),
        (["run", str(CRANFIELD), "--approve", "--realtime", "-5"], "--realtime:1:1: "),
        (["plan", str(CRANFIELD), "--max-iterations", "0"], "--max-iterations:1:1: expected a"),
        (["plan", str(CRANFIELD), "--max-iterations", "-5"], "--max-iterations:1:1: "),
        (["plan", str(CRANFIELD), "--time-limit", "-1"], "--time-limit:1:1: expected a number"),
        (["plan", str(CRANFIELD), "--time-limit", "nan"], "--time-limit:1:1: "),
        (
            ["plan", str(CRANFIELD), "--max-iterations", "-1" + "0" * 400],
            "--max-iterations:1:1: expected a count >= 1 for --max-iterations, found a negative"
            " number of 401 digits",
        ),
    ],
)
def test_a_command_line_value_out_of_range_is_placed_at_its_flag(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    if argv[0] == "run":
        argv = [*argv, "--runs", str(tmp_path)]
    line = one_placed_line(capsys, run(argv))
    assert line.startswith(message), line


def test_a_count_past_a_floats_range_is_a_count(capsys: pytest.CaptureFixture[str]) -> None:
    """``--max-iterations 1e400`` written out: a valid count (no limit in effect), not the
    OverflowError traceback that float() of it raised."""
    assert run(["plan", str(CRANFIELD), "--max-iterations", "1" + "0" * 400]) == 0
    assert "Complete_Assembly(Benchmark)" in capsys.readouterr().out


def test_an_argparse_error_prints_the_usage_line_then_one_error(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit) as e:
        run(["plan", str(CRANFIELD), "--max-iterations", "x"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: symbiont plan ")
    assert err.splitlines()[-1].startswith("symbiont plan: error: argument --max-iterations")


def _cranfield_copy(tmp_path: Path) -> Path:
    job = tmp_path / "job"
    shutil.copytree(CRANFIELD, job)
    return job


def test_a_number_of_5000_digits_is_placed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    job = _cranfield_copy(tmp_path)
    resources = job / "resources.toml"
    resources.write_text(
        resources.read_text().replace("handover_s = 4.0", "handover_s = " + "9" * 5000)
    )
    line = one_placed_line(capsys, run(["allocate", str(job)]))
    assert line.startswith(f"{resources}:"), line
    assert "expected a number of at most 4300 digits" in line


def test_a_duration_of_1e308_is_placed_not_an_overflow(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    job = _cranfield_copy(tmp_path)
    resources = job / "resources.toml"
    text = resources.read_text()
    resources.write_text(text.replace("Find = { mean_s = 4.0", "Find = { mean_s = 1e308", 1))
    line = one_placed_line(capsys, run(["allocate", str(job)]))
    assert "up to 1e9 for mean_s, found 1e+308" in line


def test_a_nine_mib_one_line_rules_file_is_rejected_at_the_line_limit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rules = tmp_path / "rules.txt"
    rules.write_bytes(b"Grasp(" + b"A" * (9 << 20) + b")\n")
    code = run(["plan", "--rules", str(rules), "--state", str(rules), "--goal", "A"])
    line = one_placed_line(capsys, code)
    assert line.startswith(f"{rules}:1:1048577: expected a line of at most 1048576 bytes")


def test_the_line_limit_is_overridable(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("SYMBIONT_MAX_LINE_BYTES", "10")
    state = tmp_path / "state.txt"
    state.write_text("At(Hand,Starting_Loc)\n")
    code = run(
        [
            "plan",
            "--rules",
            str(CRANFIELD / "rules.txt"),
            "--state",
            str(state),
            "--goal",
            "Handempty",
        ]
    )
    line = one_placed_line(capsys, code)
    assert "expected a line of at most 10 bytes" in line


@pytest.mark.parametrize(
    ("name", "text", "place"),
    [
        ("resources.toml", "handover_s = " + "[" * 70 + "]" * 70 + "\n", "1:78"),
        ("resources.toml", "x = " + "{a = " * 70 + "1" + "}" * 70 + "\n", "1:325"),
    ],
)
def test_toml_nested_deeper_than_64_is_placed(
    name: str, text: str, place: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / name
    path.write_text(text)
    line = one_placed_line(capsys, run(["allocate", str(CRANFIELD), "--resources", str(path)]))
    assert line.startswith(f"{path}:{place}: expected arrays and tables nested at most 64 deep")


def test_pddl_nested_deeper_than_64_is_placed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    domain = tmp_path / "domain.pddl"
    domain.write_text("(define (domain d) " + "(" * 80 + ")" * 80 + ")\n")
    code = run(["import-pddl", str(domain), str(domain), str(tmp_path / "out")])
    line = one_placed_line(capsys, code)
    assert line.startswith(f"{domain}:1:83: expected lists nested at most 64 deep")


def test_a_pipe_in_place_of_a_file_is_placed_not_a_hang(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import os

    fifo = tmp_path / "resources.toml"
    os.mkfifo(fifo)
    line = one_placed_line(capsys, run(["allocate", str(CRANFIELD), "--resources", str(fifo)]))
    assert line == f"{fifo}:1:1: expected a regular file, found a pipe or a device"


def test_a_regress_through_fresh_variables_is_found_not_walked_for_ever() -> None:
    """A typo in the state (``Att_robby``) leaves ``At_robby(*from)`` never true: Move needs
    it, and Move achieves it with a fresh variable, for ever. The goal stack names the
    regress within a few cycles; on the old main it grew to the iteration limit, each cycle
    walking the whole stack (quadratic: hours at the default limit)."""
    job = load_job(read_job_file(REPO / "examples" / "gripper"))
    state = tuple(c for c in job.problem.state if c.name != "At_robby")
    from dataclasses import replace

    from symbiont.language.terms import Condition

    problem = replace(job.problem, state=(*state, Condition("Att_robby", ("Rooma",))))
    result = PLANNERS["goalstack"].plan(problem, Limits(max_iterations=2000))
    assert result.status is PlanStatus.NEEDS_BACKTRACKING, result.reason
    assert "At_robby(*from) recurs on its own goal stack" in result.reason
    assert result.iterations < 100
