"""CLI conventions (issue 10): --version, user-facing help, each command's usage on its
errors, - for standard input and output, --format json, help on every option, no wrapping
when piped, planner = "..." in job.toml, outputs checked before the run, check reads all."""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import pytest

from symbiont import __version__
from symbiont.interface.cli import build_parser, main

from conftest import REPO, symbiont

CRANFIELD = "examples/cranfield"


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out == f"symbiont {__version__}\n"


def test_top_level_help_is_for_users(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "thin argument parsing" not in out
    assert "exit status: 0 success" in out and "docs/exit-codes.md" in out


def test_every_option_has_help() -> None:
    parser = build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = [
        f"{name} {'/'.join(a.option_strings) or a.dest}"
        for name, sub in commands.choices.items()
        for a in sub._actions
        if not a.help and not isinstance(a, argparse._HelpAction)
    ]
    assert missing == []


def test_an_unknown_option_shows_the_commands_usage() -> None:
    done = symbiont("run", CRANFIELD, "--bogus")
    assert done.returncode == 2
    assert done.stderr.startswith("usage: symbiont run ")
    assert "symbiont run: error: unrecognized arguments: --bogus" in done.stderr


def test_dash_is_standard_input_and_output(tmp_path: Path) -> None:
    plan = symbiont("plan", CRANFIELD, "-o", "-")
    assert plan.returncode == 0 and "Complete_Assembly(Benchmark)" in plan.stdout
    assert not Path(REPO / "-").exists()
    done = symbiont("validate", CRANFIELD, "-", stdin=plan.stdout)
    assert done.returncode == 0 and done.stdout.startswith("ok: 119 actions")


def test_dash_is_standard_input_for_every_file_read(tmp_path: Path) -> None:
    state = (REPO / "examples" / "sussman" / "state.txt").read_text(encoding="utf-8")
    rules = str(REPO / "examples" / "sussman" / "rules.txt")
    done = symbiont("plan", "--rules", rules, "--state", "-", "--goal", "Tower(A,B,C)",
                    "--planner", "backtrack", stdin=state)  # fmt: skip
    assert done.returncode == 0 and "Achieve_tower(A,B,C)" in done.stdout, done.stderr
    broken = symbiont("plan", "--rules", rules, "--state", "-", "--goal", "Tower(A,B,C)",
                      stdin="On(C,A\n")  # fmt: skip
    assert broken.returncode == 2 and broken.stderr.startswith("-:2:1: expected"), broken.stderr
    twice = symbiont("plan", "--rules", "-", "--state", "-", "--goal", "Tower(A,B,C)",
                     stdin=Path(rules).read_text(encoding="utf-8"))  # fmt: skip
    assert twice.returncode == 2 and "standard input once" in twice.stderr, twice.stderr
    scenario = (REPO / CRANFIELD / "scenarios" / "drop-lever.toml").read_text(encoding="utf-8")
    run = symbiont("run", CRANFIELD, "--approve", "--scenario", "-", "--runs", str(tmp_path),
                   stdin=scenario)  # fmt: skip
    assert run.returncode == 2 and "'symbiont resume' can read it again" in run.stderr


def test_run_report_on_standard_output_and_the_rest_on_standard_error(tmp_path: Path) -> None:
    done = symbiont("run", CRANFIELD, "--approve", "--report", "-", "--runs", str(tmp_path))
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["outcome"] == "completed"
    assert "Cranfield Benchmark assembly: completed" in done.stderr
    as_json = symbiont("run", CRANFIELD, "--approve", "--format", "json", "--runs", str(tmp_path))
    assert json.loads(as_json.stdout)["outcome"] == "completed"


def test_format_json_on_check_and_validate(tmp_path: Path) -> None:
    check = symbiont("check", CRANFIELD, "--format", "json")
    data = json.loads(check.stdout)
    assert data["goal_reachable"] is True and data["rules"] == 8
    assert len(data["warnings"]) == 1 and "warning" in check.stderr
    plan = tmp_path / "plan.txt"
    plan.write_text("Find(Casing1)\nGrasp(Casing1)\n")
    done = symbiont("validate", CRANFIELD, str(plan), "--format", "json")
    assert done.returncode == 1
    assert json.loads(done.stdout)["ok"] is False


def test_piped_output_does_not_wrap(tmp_path: Path) -> None:
    done = symbiont("run", CRANFIELD, "--approve", "--runs", str(tmp_path), "--scenario",
                    "examples/cranfield/scenarios/drop-lever.toml")  # fmt: skip
    line = next(x for x in done.stdout.splitlines() if x.startswith("problem at"))
    assert "replays to Assembled(Benchmark)" in line  # one line, however long


def test_the_planner_in_job_toml(tmp_path: Path) -> None:
    job = tmp_path / "job"
    shutil.copytree(REPO / "examples" / "sussman", job)
    toml = job / "job.toml"
    toml.write_text(toml.read_text() + 'planner = "search"\n')
    done = symbiont("plan", str(job), "--format", "json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["planner"] == "search"
    toml.write_text(toml.read_text().replace('"search"', '"serch"'))
    bad = symbiont("plan", str(job))
    assert bad.returncode == 2
    assert bad.stderr.startswith(f"{toml}:") and "expected a planner of" in bad.stderr


def test_outputs_are_checked_before_the_run(tmp_path: Path) -> None:
    runs = tmp_path / "runs"
    done = symbiont("run", CRANFIELD, "--approve", "--runs", str(runs),
                    "--gantt", str(tmp_path / "no-such-folder" / "g.png"))  # fmt: skip
    assert done.returncode == 3
    assert done.stderr.startswith(f"{tmp_path / 'no-such-folder' / 'g.png'}:1:1: ")
    assert not runs.exists()  # nothing was run


def test_check_reads_every_file_and_warns_about_unknown_conditions(tmp_path: Path) -> None:
    job = tmp_path / "cranfield"
    shutil.copytree(REPO / CRANFIELD, job)
    state = job / "initial-disassembled.txt"
    state.write_text(state.read_text().replace("Handempty", "Handemtpy", 1))
    done = symbiont("check", str(job), "--coverage", "none")
    assert f"{state}:" in done.stdout
    assert "no rule mentions the condition Handemtpy" in done.stdout
    assert "did you mean Handempty?" in done.stdout
    assert "cannot be reached from the state" in done.stdout
    assert done.returncode == 0  # warnings are information
    assert "resources.toml (2 resources)" in done.stdout
    assert "scenarios/drop-lever.toml (1 fault)" in done.stdout
    (job / "resources.toml").write_text("[human\n")
    bad = symbiont("check", str(job))
    assert bad.returncode == 2
    assert bad.stderr.startswith(f"{job / 'resources.toml'}:1:")


def test_a_reader_that_goes_away_is_not_an_error_message() -> None:
    import subprocess
    import sys

    p = subprocess.Popen(
        [sys.executable, "-m", "symbiont", "plan", CRANFIELD, "--emt", "--tree"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=REPO,
    )  # fmt: skip
    assert p.stdout is not None and p.stderr is not None
    p.stdout.close()  # as `| head -0` does: nothing read, the pipe closed
    with p.stderr:
        err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 3  # the environment: its output went away
    assert err == ""  # no "symbiont:1:1: Broken pipe", no traceback


@pytest.mark.parametrize("command", ["run", "allocate", "capabilities"])
def test_a_job_without_a_resources_file_is_placed_at_its_job_toml(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    job = tmp_path / "cranfield"
    shutil.copytree(REPO / CRANFIELD, job)
    toml = job / "job.toml"
    toml.write_text("".join(x for x in toml.read_text().splitlines(True) if "resources" not in x))
    assert main([command, str(job)]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err == f'{toml}:1:1: expected resources = "FILE" naming the resources file, found none'


def test_gantt_on_standard_output_is_a_png_and_one_output_only(tmp_path: Path) -> None:
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "symbiont", "run", CRANFIELD, "--approve", "--gantt", "-",
         "--runs", str(tmp_path)],
        capture_output=True, cwd=REPO, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stdout[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"Cranfield Benchmark assembly: completed" in done.stderr
    assert not (REPO / "-.png").exists() and not (REPO / "-").exists()
    both = symbiont("run", CRANFIELD, "--approve", "--gantt", "-", "--report", "-")
    assert both.returncode == 2
    assert both.stderr.strip() == (
        "--gantt:1:1: --report - and --gantt -: one output only on standard output"
    )
