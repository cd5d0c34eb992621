"""``symbiont allocate`` on the Cranfield jobs, end to end."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from symbiont.interface.cli import main

from conftest import EXAMPLES, REPO

CRANFIELD = str(EXAMPLES / "cranfield")


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "symbiont", *args], capture_output=True, text=True, cwd=REPO
    )


def allocation(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, Any]:
    assert main(["allocate", CRANFIELD, "--format", "json", *args]) == 0
    out: dict[str, Any] = json.loads(capsys.readouterr().out)
    return out


def test_the_cranfield_allocation_as_json() -> None:
    proc = run("allocate", "examples/cranfield", "--format", "json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["job"] == "Cranfield Benchmark assembly"
    assert out["policy"] == "min-time-handover"
    rows = out["assignments"]
    assert len(rows) == 85  # 119 steps, 34 Find + Move_Arm pairs allocated as one unit
    assert [r["id"] for r in rows] == list(range(1, 86))
    assert rows[0]["subtask"] == "Find(Casing1) + Move_Arm(Curr_Loc,Casing1:Hover_pos)"
    assert rows[-1]["subtask"] == "Complete_Assembly(Benchmark)"
    assert rows[-1]["resource"] == "human"  # a "must" of the human
    assert rows[-1]["finish_s"] == pytest.approx(out["expected_makespan_s"])
    work = sum(r["expected_s"] for r in rows)
    assert out["expected_makespan_s"] == pytest.approx(work + 4.0 * out["handovers"])
    counts = {name: v["subtasks"] for name, v in out["resources"].items()}
    assert sum(counts.values()) == 85 and counts["human"] > 0 and counts["robot"] > 0
    for r in rows:
        assert r["start_s"] <= r["finish_s"] and r["expected_s"] > 0 and r["reason"]
        assert r["alternative"] in ("human", "robot")  # both can do every subtask


def test_min_time_handover_has_the_shortest_makespan_of_the_policies(
    capsys: pytest.CaptureFixture[str],
) -> None:
    by_policy = {p: allocation(capsys, "--policy", p) for p in ("min-time", "max-success")}
    exact = allocation(capsys, "--policy", "min-time-handover")
    for other in by_policy.values():
        assert exact["expected_makespan_s"] < other["expected_makespan_s"]
        assert exact["handovers"] < other["handovers"]

    # min-time never does worse on expected work, the handovers aside
    def work(out: dict[str, Any]) -> float:
        return sum(r["expected_s"] for r in out["assignments"])

    assert work(by_policy["min-time"]) <= work(exact) <= work(by_policy["max-success"])


def test_overrides_from_the_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    out = allocation(capsys, "--override", "1=robot", "--override", "4=human")
    rows = out["assignments"]
    assert (rows[0]["resource"], rows[3]["resource"]) == ("robot", "human")
    assert rows[0]["reason"] == "override: the human chose robot"
    assert out["overrides"] == {"1": "robot", "4": "human"}


def test_the_table_is_one_line_per_subtask_when_piped(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["allocate", CRANFIELD]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "Cranfield Benchmark assembly: allocation by min-time-handover"
    header = lines[2].split()
    assert header[:3] == ["#", "subtask", "resource"] and header[-1] == "why"
    rows = [line for line in lines if line[:5].strip().isdigit()]
    assert len(rows) == 85
    first = ["1", "Find(Casing1)", "+", "Move_Arm(Curr_Loc,Casing1:Hover_pos)", "human"]
    assert rows[0].split()[:5] == first
    assert rows[-1].split()[1:3] == ["Complete_Assembly(Benchmark)", "human"]
    assert rows[-1].endswith("human must do Complete_Assembly")
    assert all(line == line.rstrip() for line in lines)
    assert lines[-3].startswith("expected makespan ") and "handovers of 4 s" in lines[-3]
    assert lines[-2].startswith("  human: ") and lines[-1].startswith("  robot: ")


def test_the_disassembly_shares_the_assemblys_resources(
    capsys: pytest.CaptureFixture[str],
) -> None:
    job = str(EXAMPLES / "cranfield-disassembly")
    assert main(["allocate", job, "--format", "json", "--policy", "min-time"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["resources_file"].endswith("cranfield/resources.toml")
    assert out["assignments"][-1]["subtask"] == "Complete_Disassembly(Benchmark)"
    assert out["assignments"][-1]["resource"] == "human"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--override", "1=crane"], "override 1=crane: expected a resource of human, robot"),
        (["--override", "200=human"], r"override 200=human: expected a subtask id \(1..85\)"),
        (["--override", "85=robot"], "override 85=robot: human must do Complete_Assembly"),
        (["--override", "2=robot", "--override", "2=human"], "expected one resource for"),
    ],
)
def test_a_bad_override_is_one_line_and_exit_2(args: list[str], message: str) -> None:
    proc = run("allocate", "examples/cranfield", *args)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.splitlines()) == 1
    assert re.search(message, proc.stderr)


def test_a_malformed_override_is_a_usage_error() -> None:
    proc = run("allocate", "examples/cranfield", "--override", "first=human")
    assert proc.returncode == 2 and "expected ID=RESOURCE" in proc.stderr


def test_a_job_without_resources(tmp_path: Path) -> None:
    (tmp_path / "job.toml").write_text(
        f'rules = "{EXAMPLES / "cranfield" / "rules.txt"}"\n'
        f'state = "{EXAMPLES / "cranfield" / "initial-disassembled.txt"}"\n'
        'goal = "Assembled(Benchmark)"\n'
    )
    proc = run("allocate", str(tmp_path))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip() == (
        f'{tmp_path / "job.toml"}:1:1: expected resources = "FILE" naming the resources file,'
        " found none"
    )
    resources = EXAMPLES / "cranfield" / "resources.toml"
    proc = run("allocate", str(tmp_path), "--resources", str(resources), "--format", "json")
    assert proc.returncode == 0, proc.stderr
    assert len(json.loads(proc.stdout)["assignments"]) == 119  # no groupings in this job


def test_no_plan_exits_1(tmp_path: Path) -> None:
    (tmp_path / "state.txt").write_text("At(Hand,Starting_Loc)\n")
    proc = run(
        "allocate",
        "--rules", str(EXAMPLES / "cranfield" / "rules.txt"),
        "--state", str(tmp_path / "state.txt"),
        "--goal", "Assembled(Benchmark)",
        "--resources", str(EXAMPLES / "cranfield" / "resources.toml"),
    )  # fmt: skip
    assert proc.returncode == 1 and "no plan for Assembled(Benchmark)" in proc.stderr


def test_a_p_success_so_small_its_square_underflows_is_refused_not_a_crash(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Found by the bad-input fuzzer (seed 17, case 3754): p_success = 1e-320 made the
    variance's p**2 zero (ZeroDivisionError, exit 70)."""
    text = (EXAMPLES / "cranfield" / "resources.toml").read_text()
    text = text.replace(
        "Release = { mean_s = 2.0, spread_s = 0.5, p_success = 0.99 }",
        "Release = { mean_s = 2.0, spread_s = 0.5, p_success = 1e-320 }",
        1,
    )
    assert "1e-320" in text
    (tmp_path / "resources.toml").write_text(text)
    out = allocation(capsys, "--resources", str(tmp_path / "resources.toml"))
    releases = [a for a in out["assignments"] if a["subtask"].startswith("Release")]
    assert releases and all(a["resource"] == "robot" for a in releases)
    assert all("more than 50" in a["reason"] for a in releases)
