"""Every broken input gives one ``FILE:LINE:COL: expected ..., found ...`` line (2.2).

The corpus is ``tests/fixtures/broken/``: one file per mistake, each the good job of
``tests/fixtures/minimal/`` with one thing wrong. ``CASES`` says, for each, which input it
is given as, and the error it must raise: class, place, and what was expected and found.
The same cases are then run through the real ``symbiont`` command in subprocesses.
"""

from __future__ import annotations

import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from symbiont.errors import (
    ConditionSyntaxError,
    DifficultiesSyntaxError,
    InputError,
    JobFileError,
    RuleSyntaxError,
    TypesSyntaxError,
)
from symbiont.job import JobInputs, load_job, read_job_file
from symbiont.language.lexer import Source
from symbiont.language.parser import parse_rules, parse_types

FIXTURES = Path(__file__).resolve().parent.parent / "fixtures"
BROKEN = FIXTURES / "broken"
MINIMAL = FIXTURES / "minimal"
GOAL = "Inserted(Pin_1,Hole_1)"
NO_FILE = "(none)"
"""``Case.given`` for an input that is not given at all."""


@dataclass(frozen=True, slots=True)
class Case:
    """One broken input and the error it must give."""

    given: str
    """The fixture's name in ``broken/``, the goal text for ``kind="goal"``, or ``NO_FILE``."""
    kind: str
    """Which input it is: rules, state, goal, goal_file, types, difficulties, or job."""
    error: type[InputError]
    line: int
    col: int
    expected: str
    """Text that must follow 'expected ' in the message."""
    found: str
    """Text that must come after that: what was found."""
    types: str | None = "minimal"
    """The types input: the minimal job's, none, or a fixture's name."""
    file: str | None = None
    """Where the error is, if not in ``given`` itself (a fixture's name or a flag)."""

    @property
    def id(self) -> str:
        if self.kind == "goal":
            return f"goal:{self.given!r}"
        return self.given if self.given != NO_FILE else f"no-{self.kind}"

    @property
    def path(self) -> Path:
        return BROKEN / self.given

    @property
    def error_file(self) -> str:
        if self.file is not None:
            return self.file if self.file.startswith("--") else str(BROKEN / self.file)
        if self.kind == "goal":
            return "--goal"
        if self.given == NO_FILE:
            return f"--{self.kind}"
        return str(self.path)

    def types_path(self) -> Path | None:
        if self.types is None:
            return None
        return MINIMAL / "types.txt" if self.types == "minimal" else BROKEN / self.types

    def inputs(self) -> JobInputs:
        """The minimal job's inputs with this case's broken one in place."""
        if self.kind == "job":
            return read_job_file(self.path)
        given: dict[str, object] = {
            "rules": MINIMAL / "rules.txt",
            "state": MINIMAL / "state.txt",
            "goal": GOAL,
            "types": self.types_path(),
        }
        if self.kind == "goal":
            given["goal"] = self.given
        elif self.given == NO_FILE:
            given[self.kind] = None
        else:
            given[self.kind] = self.path
            if self.kind == "goal_file":
                given["goal"] = None
        return JobInputs(**given)  # type: ignore[arg-type]

    def argv(self) -> list[str]:
        """The ``symbiont`` command that reads this case."""
        if self.kind == "job":
            return ["check", str(self.path)]
        flags = {
            "rules": str(MINIMAL / "rules.txt"),
            "state": str(MINIMAL / "state.txt"),
            "goal": GOAL,
        }
        types = self.types_path()
        if types is not None:
            flags["types"] = str(types)
        if self.kind == "goal":
            flags["goal"] = self.given
        elif self.given == NO_FILE:
            del flags[self.kind]
        else:
            flags[self.kind] = str(self.path)
            if self.kind == "goal_file":
                del flags["goal"]
        argv = ["plan"]
        for flag, value in flags.items():
            argv += [f"--{flag.replace('_', '-')}", value]
        return argv


R, C, T, D, J = (
    RuleSyntaxError,
    ConditionSyntaxError,
    TypesSyntaxError,
    DifficultiesSyntaxError,
    JobFileError,
)
INSERT = "of Insert(#Pin,*hole)"

# fmt: off
CASES = [
    # 2.2.1 action operator rules
    Case("rules-empty.txt", "rules", R, 1, 1, "an operator declaration", "found end of file"),
    Case("rules-missing-end.txt", "rules", R, 11, 1,
         f"'END' to close the PRECONDITIONS list {INSERT}", "found 'DELETE_LIST:'"),
    Case("rules-missing-end-at-eof.txt", "rules", R, 15, 1,
         f"'END' to close the ADD_LIST {INSERT}", "found end of file"),
    Case("rules-extra-end.txt", "rules", R, 8, 5, "an operator name", "found 'END'"),
    Case("rules-missing-keyword.txt", "rules", R, 12, 1,
         f"'DELETE_LIST:' after the PRECONDITIONS {INSERT}", "found 'ADD_LIST:'"),
    Case("rules-keyword-without-colon.txt", "rules", R, 12, 1,
         f"'DELETE_LIST:' after the PRECONDITIONS {INSERT}", "found 'DELETE_LIST'"),
    Case("rules-keyword-lowercase.txt", "rules", R, 9, 21,
         "'PRECONDITIONS:' after the operator name Insert(#Pin,*hole)",
         "found 'preconditions:'"),
    Case("rules-space-in-name.txt", "rules", R, 9, 8,
         "'PRECONDITIONS:' after the operator name Insert", "found 'Pin'"),
    Case("rules-unbalanced-open.txt", "rules", R, 11, 5,
         "',' or ')' in the parameters of Grasped", "found 'END'"),
    Case("rules-open-before-end.txt", "rules", R, 11, 5,
         "a parameter of Grasped", "found the keyword 'END'"),
    Case("rules-unbalanced-close.txt", "rules", R, 10, 18,
         f"a condition or 'END' in the PRECONDITIONS list {INSERT}", "found ')'"),
    Case("rules-two-parameter-lists.txt", "rules", R, 10, 18,
         "the end of Grasped(...)", "found '('"),
    Case("rules-comma-between-conditions.txt", "rules", R, 2, 14,
         "a condition or 'END' in the PRECONDITIONS list of Grasp(*object)", "found ','"),
    Case("rules-empty-params.txt", "rules", R, 11, 10, "a parameter of Free", "found ')'"),
    Case("rules-trailing-comma.txt", "rules", R, 14, 35,
         "a parameter of Inserted", "found ')'"),
    Case("rules-leading-comma.txt", "rules", R, 14, 24, "a parameter of Inserted", "found ','"),
    Case("rules-forbidden-char.txt", "rules", R, 1, 3,
         "an operator name", "found the character '*' in 'Gr*asp'"),
    Case("rules-bom-forbidden-char.txt", "rules", R, 1, 3,  # the byte-order mark is no column
         "an operator name", "found the character '*' in 'Gr*asp'"),
    Case("rules-non-ascii.txt", "rules", R, 14, 29,
         "a parameter", "found the character U+00A0 (no-break space)"),
    Case("rules-bare-star.txt", "rules", R, 1, 7, "a name after '*'", "found nothing"),
    Case("rules-hash-alone.txt", "rules", R, 12, 23, "a name after '#'", "found nothing"),
    Case("rules-unknown-type.txt", "rules", R, 9, 8,
         "a known object type after '#'", "found 'Foo' (types: Pin)"),
    Case("rules-hash-without-types.txt", "rules", R, 9, 8, "a constant or '*' variable",
         "found '#Pin': '#' parameters need an object types input (2.2.4), and none was given",
         types=None),
    Case("rules-hash-empty-types.txt", "rules", R, 9, 8, "a constant or '*' variable",
         "found '#Pin': '#' parameters need an object types input (2.2.4), and it names no types",
         types="types-empty.txt"),
    Case("rules-binary.bin", "rules", R, 1, 6, "UTF-8 text", "found binary data (byte 0x00)"),
    Case("rules-utf16.txt", "rules", R, 1, 1, "UTF-8 text", "found UTF-16"),
    Case("rules-does-not-exist.txt", "rules", J, 1, 1, "a file", "found none at this path"),
    Case(NO_FILE, "rules", J, 1, 1, "a rules file", "found none"),
    # 2.2.3 environmental state
    Case("state-empty.txt", "state", C, 3, 1, "a condition", "found end of file"),
    Case("state-variable.txt", "state", C, 2, 10,
         "a constant in the environmental state", "found '*loc'"),
    Case("state-placeholder.txt", "state", C, 2, 10,
         "a constant in the environmental state", "found '-'"),
    Case("state-unbalanced.txt", "state", C, 2, 1,
         "',' or ')' in the parameters of At", "found 'Handempty'"),
    Case("state-keyword.txt", "state", C, 3, 1, "a condition", "found 'END'"),
    Case("state-comma-separated.txt", "state", C, 1, 10, "a condition", "found ','"),
    Case("state-latin1.txt", "state", C, 2, 13,
         "UTF-8 text", "found a byte that is not UTF-8 (byte 0xe9)"),
    Case(NO_FILE, "state", J, 1, 1, "a state file", "found none"),
    # 2.2.2 goal condition: exactly one condition
    Case("Assembled(", "goal", C, 1, 11, "a parameter of Assembled", "found end of file"),
    Case("A B", "goal", C, 1, 3, "the end of the goal (a goal is one condition)", "found 'B'"),
    Case("(x)", "goal", C, 1, 1, "a goal condition", "found '('"),
    Case("", "goal", C, 1, 1, "a goal condition", "found end of file"),
    Case("A(b))", "goal", C, 1, 5, "the end of the goal (a goal is one condition)", "found ')'"),
    Case(f"{GOAL},", "goal", C, 1, 23, "the end of the goal", "found ','"),
    Case("Inserted(#Foo,Hole_1)", "goal", C, 1, 10,
         "a known object type after '#'", "found 'Foo'"),
    Case("goal-empty.txt", "goal_file", C, 1, 1, "a goal condition", "found end of file"),
    Case("goal-two-lines.txt", "goal_file", C, 2, 1,
         "the end of the goal (a goal is one condition)", "found 'Handempty'"),
    # 2.2.4 object types and 2.2.5 condition difficulties
    Case("types-three-words.txt", "types", T, 2, 1,
         "'OBJECT TYPE' (two identifiers)", "found 3 words"),
    Case("types-one-word.txt", "types", T, 2, 1,
         "'OBJECT TYPE' (two identifiers)", "found 1 word"),
    Case("types-forbidden-char.txt", "types", T, 2, 4,
         "an identifier", "found the character '(' in 'Pin(2)'"),
    Case("difficulties-parenthesis.txt", "difficulties", D, 2, 8,
         "the name of a difficult condition (no parameters)", "found '('"),
    Case("difficulties-comma.txt", "difficulties", D, 1, 10,
         "the name of a difficult condition", "found ','"),
    # job.toml
    Case("job-does-not-exist.toml", "job", J, 1, 1, "a file", "found none at this path"),
    Case("job-invalid-toml.toml", "job", J, 2, 30, "valid TOML", "Illegal character"),
    Case("job-unknown-key.toml", "job", J, 5, 1,
         "one of difficulties, durations, goal, goal_file, learned, name, planner, recovery,"
         " resources, rules, sensors, state, task_tree, types",
         "found the key 'difficulty'"),
    Case("job-missing-rules-key.toml", "job", J, 1, 1, "a 'rules' key", "found none"),
    Case("job-rules-not-a-string.toml", "job", J, 1, 9, "a string for 'rules'", "found an array"),
    Case("job-rules-not-found.toml", "job", J, 1, 9,
         "the rules file 'rules.txt'", "found no such file"),
    Case("job-goal-and-goal-file.toml", "job", J, 4, 1,
         "exactly one of 'goal' and 'goal_file'", "found both"),
    Case("job-no-goal.toml", "job", J, 1, 1,
         "exactly one of 'goal' and 'goal_file'", "found neither"),
    Case("job-goal-file-not-found.toml", "job", J, 3, 13,
         "the goal_file file 'goal.txt'", "found no such file"),
    Case("job-goal-not-one-condition.toml", "job", C, 3, 36,
         "the end of the goal (a goal is one condition)", "found 'Handempty'"),
    Case("job-goal-multiline.toml", "job", C, 3, 8,  # its places are not the file's: at the value
         "',' or ')' in the parameters of Inserted", "found end of file (at 2:11 of the goal"),
    Case("job-rules-binary.toml", "job", R, 1, 6, "UTF-8 text", "found binary data",
         file="rules-binary.bin"),
    Case("job-task-tree-unknown-key.toml", "job", J, 6, 13,
         "'groups' in [task_tree]", "found the key 'group'"),
    Case("job-group-unknown-key.toml", "job", J, 10, 1,
         "'actions' in a group", "found the key 'action'"),
    Case("job-group-empty-actions.toml", "job", J, 7, 11,
         'actions = ["Name", ...] in each group', "found []"),
]
# fmt: on
CASE_IDS = [c.id for c in CASES]
BY_ID = dict(zip(CASE_IDS, CASES, strict=True))


def test_every_fixture_is_a_case() -> None:
    named = {c.given for c in CASES} | {c.types for c in CASES} | {c.file for c in CASES}
    assert sorted(p.name for p in BROKEN.iterdir() if p.name not in named) == []


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_broken_input_raises_its_error_at_its_place(case: Case) -> None:
    place = f"{case.error_file}:{case.line}:{case.col}: "
    with pytest.raises(InputError, match=f"^{re.escape(place)}") as caught:
        load_job(case.inputs())
    e = caught.value
    assert type(e) is case.error
    assert (e.file, e.line, e.col) == (case.error_file, case.line, case.col)
    assert e.message.startswith(f"expected {case.expected}")
    assert case.found in e.message[len(f"expected {case.expected}") :]
    assert "\n" not in str(e)


def _run(argv: list[str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "symbiont", *argv], capture_output=True, text=True, timeout=60
    )


@pytest.fixture(scope="module")
def cli_results() -> dict[str, subprocess.CompletedProcess[str]]:
    """Every case through the real command, run side by side to keep the suite fast."""
    with ThreadPoolExecutor(max_workers=8) as pool:
        return dict(zip(BY_ID, pool.map(lambda c: _run(c.argv()), CASES), strict=True))


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_cli_prints_one_line_and_exits_2(
    case: Case, cli_results: dict[str, subprocess.CompletedProcess[str]]
) -> None:
    done = cli_results[case.id]
    assert "Traceback" not in done.stderr
    assert done.returncode == 2, done.stderr
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"{case.error_file}:{case.line}:{case.col}: expected ")


def test_the_minimal_job_is_good() -> None:
    """The corpus breaks this job one thing at a time: it must plan as it stands."""
    done = _run(["plan", str(MINIMAL)])
    assert (done.returncode, done.stderr) == (0, "")
    assert "Insert(Pin_1,Hole_1)" in done.stdout


def test_broken_input_with_output_file_loses_nothing_already_saved(tmp_path: Path) -> None:
    saved = tmp_path / "plan.txt"
    saved.write_text("the plan saved yesterday\n")
    done = _run([*BY_ID["rules-missing-end.txt"].argv(), "-o", str(saved)])
    assert done.returncode == 2
    assert saved.read_text() == "the plan saved yesterday\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.txt"]


def test_output_into_a_missing_folder_names_the_output(tmp_path: Path) -> None:
    output = tmp_path / "no-such-folder" / "plan.txt"
    done = _run(["plan", str(MINIMAL), "-o", str(output)])
    assert done.returncode == 3  # the environment failed, not the input (exitcodes.py)
    assert done.stderr.startswith(f"{output}:1:1: ")
    assert len(done.stderr.splitlines()) == 1


def test_a_utf8_byte_order_mark_is_not_part_of_the_text(tmp_path: Path) -> None:
    rules = (MINIMAL / "rules.txt").read_bytes()
    with_bom = tmp_path / "rules.txt"
    with_bom.write_bytes(b"\xef\xbb\xbf" + rules)
    types = parse_types(Source.read(MINIMAL / "types.txt"))
    assert parse_rules(Source.read(with_bom), types) == parse_rules(
        Source.decode("rules.txt", rules), types
    )
