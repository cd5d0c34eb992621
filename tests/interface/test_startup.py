"""Start-up: ``symbiont`` imports only what the command run needs (``benchmarks/startup.py``
measures the time; this checks the modules, in a fresh interpreter each)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import REPO

HEAVY = ("symbiont.allocation", "symbiont.search", "symbiont.planning.search", "symbiont.pddl",
         "symbiont.monitoring", "symbiont.execution", "symbiont.bus", "rich", "matplotlib",
         "pddl", "lark")  # fmt: skip

NOT_ON_THE_PLAN_PATH = {"dataclasses", "inspect", "shutil", "typing", "tomllib", "datetime"}
"""Modules ``symbiont plan`` does without: its values are made by ``symbiont.values``, not
dataclasses (with inspect, ast, dis...); job.toml is read by ``symbiont.plaintoml``, not tomllib
(with typing, datetime, string); exit statuses need no ``signal``, JSON no ``json`` package,
and no shared library is loaded for a number check or a bisection (``math``, ``_bisect``)."""
NOT_ON_THE_PLAN_PATH |= {"signal", "json", "math", "_bisect", "importlib"}
NOT_ON_THE_PLAN_PATH |= {"pathlib", "urllib", "ipaddress", "fnmatch", "ntpath"}
"""Nor ``pathlib`` (with what it imports): the job's paths are text (``symbiont.paths``)."""
NOT_ON_THE_PLAN_PATH |= {"argparse", "gettext", "locale", "re"}
"""Nor ``argparse`` (with the translations it asks for): a plain ``plan`` line is read by
``symbiont.interface.plainargs``; nor ``re``, which argparse imported."""


def _loaded(code: str) -> set[str]:
    probe = f"{code}\nimport sys\nprint('\\n'.join(sys.modules))"
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, cwd=REPO
    )
    assert done.returncode == 0, done.stderr
    return set(done.stdout.split())


def _heavy(modules: set[str]) -> set[str]:
    return {m for m in modules if any(m == h or m.startswith(h + ".") for h in HEAVY)}


def test_importing_the_cli_imports_no_subsystem() -> None:
    assert not _heavy(_loaded("import symbiont.interface.cli"))


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "examples/cranfield"],
        ["plan", "examples/cranfield", "--emt", "--format", "json"],
        ["plan", "examples/cranfield", "--tree"],  # drawn as rich's Tree draws it, without rich
        ["validate", "examples/cranfield", "tests/fixtures/cranfield/expected-plan-assembled.txt"],
        # check reads every file a job names (resources, sensors, ...): given the planning
        # inputs alone, it loads only what planning needs
        [
            "check",
            "--rules",
            "examples/cranfield/rules.txt",
            "--state",
            "examples/cranfield/initial-disassembled.txt",
            "--goal",
            "Assembled(Benchmark)",
            "--coverage",
            "none",
        ],
    ],
)
def test_planning_commands_load_no_subsystem_they_do_not_use(argv: list[str]) -> None:
    code = (
        "import contextlib, io\nfrom symbiont.interface.cli import main\n"
        f"with contextlib.redirect_stdout(io.StringIO()):\n    assert main({argv!r}) == 0"
    )
    loaded = _loaded(code)
    assert not _heavy(loaded)
    if argv[0] == "plan":  # nor another command's module, nor the schema's suggestions
        others = ("allocate_command", "run_command", "capabilities_command", "bus_commands")
        assert not {m for m in loaded if m.rsplit(".", 1)[-1] in others}
        assert "symbiont.schema" not in loaded and "difflib" not in loaded
        assert not NOT_ON_THE_PLAN_PATH & loaded


def test_the_search_planner_loads_no_other_subsystem_nor_dataclasses() -> None:
    code = (
        "import contextlib, io\nfrom symbiont.interface.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert main(['plan', 'examples/cranfield', '--planner', 'search']) == 0"
    )
    loaded = _loaded(code)
    assert _heavy(loaded) == {"symbiont.planning.search"}
    assert not NOT_ON_THE_PLAN_PATH & loaded
    # the optimal planner's symmetry, and the plan improvement a long plan alone needs
    assert not {"symbiont.planning.symmetry", "symbiont.planning.improve"} & loaded


def test_reading_a_job_and_planning_it_imports_no_regular_expressions() -> None:
    """The job's files are read, a plan made and rendered without ``re`` (and ``enum``'s
    share of it): the lexer splits on whitespace, the rarer scans import ``re`` when run."""
    loaded = _loaded(
        "import symbiont.job, symbiont.interface.render, symbiont.planning.search\n"
        "from symbiont.job import load_job, read_job_file\n"
        "load_job(read_job_file('examples/cranfield'))"
    )
    assert "re" not in loaded
    assert not NOT_ON_THE_PLAN_PATH & loaded


@pytest.mark.parametrize("flag", ["--help", "--version"])
def test_help_and_version_load_no_command_module(flag: str) -> None:
    code = (
        "import contextlib, io\nfrom symbiont.interface.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.suppress(SystemExit):\n"
        f"    main([{flag!r}])"
    )
    loaded = _loaded(code)
    assert not _heavy(loaded)
    assert not {m for m in loaded if m.startswith(("symbiont.planning", "symbiont.language"))}
    interface = {m for m in loaded if m.startswith("symbiont.interface.")}
    assert interface <= {"symbiont.interface.cli", "symbiont.interface.arguments"}
    assert "shutil" not in loaded  # the help's width without it (``interface.arguments``)
    if flag == "--version":  # printed before any parser is made
        assert not {"argparse", "typing", "pathlib", "symbiont.exitcodes"} & loaded


def test_a_command_built_alone_parses_as_in_the_whole_parser() -> None:
    from symbiont.interface.cli import COMMANDS, build_parser

    whole = build_parser()
    assert set(COMMANDS) <= set(whole._subparsers._group_actions[0].choices)  # type: ignore[union-attr]
    for command in COMMANDS:
        alone = build_parser(command)
        sub_whole = whole._subparsers._group_actions[0].choices[command]  # type: ignore[union-attr]
        sub_alone = alone._subparsers._group_actions[0].choices[command]  # type: ignore[union-attr]
        assert sub_alone.format_help() == sub_whole.format_help(), command


def test_the_listing_says_what_each_command_module_says() -> None:
    """``symbiont --help`` lists the commands from ``cli.COMMANDS`` without importing their
    modules: the same text as the whole parser, whose commands their modules add."""
    from symbiont.interface.cli import build_parser

    assert build_parser("").format_help() == build_parser().format_help()
    assert build_parser("no-such-command").format_help() == build_parser().format_help()


def test_the_version_is_the_installed_package_version() -> None:
    """``--version`` prints ``symbiont.__version__`` (no ``importlib.metadata`` at start-up):
    the version pip installed, as pyproject.toml takes it from there."""
    from importlib.metadata import version

    import symbiont

    assert version("symbiont") == symbiont.__version__


def test_version_prints_the_version() -> None:
    import symbiont

    done = subprocess.run(
        [sys.executable, "-m", "symbiont", "--version"], capture_output=True, text=True, cwd=REPO
    )
    assert (done.returncode, done.stdout) == (0, f"symbiont {symbiont.__version__}\n")


def test_plan_called_in_a_process_that_goes_on_leaves_the_collector_as_it_was() -> None:
    """``symbiont plan`` freezes the collector's objects only as the process's own command."""
    import contextlib
    import gc
    import io

    from symbiont.interface.cli import main

    before = gc.get_freeze_count()
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["plan", "examples/cranfield"]) == 0
    assert gc.get_freeze_count() == before
