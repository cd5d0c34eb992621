"""``symbiont check``'s monitoring coverage (3.2.1, issue 5), run as a user runs it.

The Cranfield sensors see Grasped, Handempty and At(Hand,*loc); Found, Positioned, Inserted
and Assembled have no set V, so check says they are unmonitorable rather than pretending to
check them.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from symbiont.interface.cli import main

from conftest import EXAMPLES, REPO

CRANFIELD = str(EXAMPLES / "cranfield")
TOTAL_LINE = (
    "217 of 1306 conditions monitorable (At, Handempty, Grasped);"
    " unmonitorable types: Found, Positioned, Inserted, Assembled"
)


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "symbiont", *args], capture_output=True, text=True, cwd=REPO
    )


def table(out: str, first: str) -> dict[str, list[str]]:
    """The rows of the coverage table, by their first cell."""
    lines = out.splitlines()
    start = lines.index("Monitoring coverage (3.2.1)")
    assert lines[start + 1].split()[0] == first
    rows = {}
    for line in lines[start + 3 : -1]:
        cells = line.split(maxsplit=4 if first == "condition" else 5)
        rows[cells[0]] = cells[1:]
    return rows


def test_check_summarises_coverage_per_condition_type() -> None:
    proc = run("check", "examples/cranfield")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[1].endswith("; 1 warning")  # the lint comes first, unchanged
    assert lines[2].startswith("also read: ")  # every file the job names
    assert lines[-1] == TOTAL_LINE
    rows = table(proc.stdout, "condition")
    assert list(rows) == [
        "Found", "At", "Handempty", "Grasped", "Positioned", "Inserted", "Assembled"
    ]  # fmt: skip
    for monitored in ("Grasped", "Handempty", "At"):
        assert rows[monitored][-1] == "yes"
    for unmonitorable in ("Found", "Positioned", "Inserted", "Assembled"):
        assert rows[unmonitorable][-1] == "no: no V sets"
    assert rows["Grasped"][:3] == ["33/33", "34/34", "17/17"]
    assert rows["Found"][:3] == ["0/34", "0/34", "0/34"]  # one Find per object the plan uses
    # The types' counts add up to the total line.
    counts = [n.split("/") for r in rows.values() for n in r[:3]]
    assert sum(int(m) for m, _ in counts) == 217
    assert sum(int(n) for _, n in counts) == 1306


def test_check_rows_counts_each_emt_row(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", CRANFIELD, "--coverage", "rows"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[-1] == TOTAL_LINE
    rows = table(out, "#")
    assert list(rows) == [str(k) for k in range(1, 120)]  # plan numbers, Appendix B
    # Appendix C, row 1: Find(Casing1) has no preconditions and no continuing conditions;
    # its ADD LIST (Appendix A's Find rule) is Found(Casing1), which no sensor can see.
    assert rows["1"] == ["Find(Casing1)", "0/0", "0/0", "0/1", "Found"]
    # Row 3, Grasp(Casing1): preconditions Handempty, Found(Casing1),
    # At(Hand,Casing1:Hover_pos) -- two of three monitorable; no continuing conditions;
    # ADD Grasped(Casing1), monitorable.
    assert rows["3"] == ["Grasp(Casing1)", "2/3", "0/0", "1/1", "Found"]
    assert rows["119"] == [
        "Complete_Assembly(Benchmark)", "0/17", "0/0", "0/1", "Positioned, Inserted, Assembled"
    ]  # fmt: skip


def test_check_without_a_sensor_model_says_nothing_is_monitored() -> None:
    proc = run("check", "examples/sussman")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "no sensor model: nothing is monitored"
    assert "Monitoring coverage" not in proc.stdout


def test_check_without_a_plan_still_lints_and_says_why_no_coverage(tmp_path: Path) -> None:
    (tmp_path / "state.txt").write_text("At(Hand,Starting_Loc)\n")
    proc = run(
        "check", "examples/cranfield", "--state", str(tmp_path / "state.txt"),
        "--goal", "Grasped(Lever)",
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert "goal Grasped(Lever) cannot be reached from the state" in lines[1]  # relaxed
    assert lines[1].startswith("--goal:1:1: warning: ")  # placed, and counted
    assert lines[2].endswith("goal Grasped(Lever); 2 warnings")
    assert lines[4].startswith(
        "monitoring coverage not computed: no plan for Grasped(Lever) (goalstack): step 1:"
    )


def test_check_coverage_none_is_the_lint_alone(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", CRANFIELD, "--coverage", "none"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3 and lines[1].endswith("; 1 warning")
    assert lines[2].startswith("also read: ")


def test_check_rejects_a_malformed_sensors_file_with_its_place(tmp_path: Path) -> None:
    job = tmp_path / "cranfield"
    shutil.copytree(EXAMPLES / "cranfield", job)
    (job / "sensors.toml").write_text('[sensors.tactile]\nkind = "binary"\n[conditions]\nX = 1\n')
    proc = run("check", str(job))
    assert proc.returncode == 2
    assert proc.stderr == (
        f"{job / 'sensors.toml'}:4:5: expected an array of sets V (possibly empty), found an"
        " integer\n"
    )
    assert "Traceback" not in proc.stderr
