"""A mutation fuzzer over every input kind and every command of ``symbiont`` (issue 15).

Each case copies one example input set -- a job folder (rules, state, goal, types,
difficulties, job.toml, resources.toml, sensors.toml, recovery.toml, a scenario, a plan
file) or a PDDL domain and problem -- into a folder of its own, mutates one or two of its
files, and runs one command on it through ``symbiont.interface.cli.main(argv)`` in a forked
worker with a kill timeout (a Python signal cannot interrupt a long C-level string
operation, a fork and SIGKILL can). A case fails when

* ``crash``: an exception escapes ``main`` or a traceback is printed;
* ``hang``: the worker is still running after the timeout (5 s by default);
* ``unplaced``: it exits 2 (bad input) but its standard error is not one
  ``FILE:LINE:COL: message`` line (placed warnings may come before it), nor argparse's
  usage and ``symbiont CMD: error: ...``.

A failing case is saved as a folder (its files, ``argv.json``, the worker's output) so that
``python tests/fuzz/fuzzer.py --replay FOLDER`` runs it again. Cases are numbered and each is
generated from ``random.Random(f"{seed}:{number}")``: the same seed and number give the same
case::

    python tests/fuzz/fuzzer.py --cases 10000 --jobs 2 --seed 15 --json benchmarks/results/fuzz.json

Mutations: characters and tokens deleted, duplicated, swapped and inserted; TOML keys
renamed, retyped, duplicated and deleted; numbers made huge, tiny, negative, zero, NaN or
infinite; NUL bytes, invalid UTF-8, UTF-16; very long lines, deep nesting; a directory, a
dangling symlink or a symlink loop in place of a file; and bad command-line values.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import re
import shutil
import signal
import sys
import tempfile
import time
import tomllib
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
PDDL_SETS = (
    (REPO / "tests/fixtures/ipc/gripper", "domain.pddl", "task01.pddl"),
    (REPO / "tests/fixtures/ipc/miconic", "domain.pddl", "task01.pddl"),
    (REPO / "tests/fixtures/pddl/quirks", "domain.pddl", "problem.pddl"),
)
# Jobs small enough to plan, allocate and run in a fraction of a second; Cranfield has the
# resources, sensors, recovery and scenario files.
JOBS = ("cranfield", "pin-kitting", "sussman", "blocksworld", "gripper", "cranfield-disassembly")
PLACED = re.compile(r"^[^\n]*?:\d+:\d+: \S")
INFO = re.compile(r"^capabilities: ")  # which capabilities a run uses (issue 14)
ARGPARSE = re.compile(r"^symbiont( [a-z-]+)?: error: ")
TIMEOUT_S = 5.0  # CPU seconds after which a worker is a hang, and killed
WALL_LIMIT_S = 300.0  # wall seconds after which a worker is killed whatever its CPU time
HANG_CPU_S = TIMEOUT_S


@dataclass(frozen=True)
class Case:
    """One generated case: the files of its folder, the argv, what was mutated."""

    number: int
    files: dict[str, bytes]
    argv: tuple[str, ...]
    mutations: tuple[str, ...]
    specials: tuple[tuple[str, str], ...] = ()  # (relative path, "dir"|"dangling"|"loop")


@dataclass
class Outcome:
    case: Case
    status: str  # ok, crash, hang, unplaced
    exit_code: int | None
    seconds: float
    stderr: str = ""
    detail: str = ""
    cpu: float = 0.0


# -- the corpus ---------------------------------------------------------------------------


@dataclass
class Corpus:
    jobs: dict[str, dict[str, bytes]] = field(default_factory=dict)
    plans: dict[str, bytes] = field(default_factory=dict)
    pddl: list[dict[str, bytes]] = field(default_factory=list)


def load_corpus() -> Corpus:
    """The example inputs, and a plan file for each job the report's planner solves."""
    from symbiont.job import load_job, read_job_file
    from symbiont.planners import PLANNERS
    from symbiont.planning.problem import Limits

    corpus = Corpus()
    for name in JOBS:
        folder = EXAMPLES / name
        files: dict[str, bytes] = {}
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                files[str(path.relative_to(folder))] = path.read_bytes()
        # cranfield-disassembly's job.toml names the cranfield rules by a relative path
        text = files["job.toml"].decode()
        for ref in re.findall(r'"\.\./cranfield/([^"]+)"', text):
            files[ref] = (EXAMPLES / "cranfield" / ref).read_bytes()
        files["job.toml"] = text.replace("../cranfield/", "").encode()
        corpus.jobs[name] = files
        job = load_job(read_job_file(folder))
        for planner in ("goalstack", "search"):
            result = PLANNERS[planner].plan(job.problem, Limits(max_seconds=10))
            if result.solved:
                corpus.plans[name] = "".join(f"{s}\n" for s in result.steps).encode()
                break
    for folder, domain, problem in PDDL_SETS:
        corpus.pddl.append(
            {
                "domain.pddl": (folder / domain).read_bytes(),
                "problem.pddl": (folder / problem).read_bytes(),
            }
        )
    return corpus


# -- mutations of text --------------------------------------------------------------------

TOKEN = re.compile(rb"[A-Za-z0-9_*#.+-]+|\s+|.", re.S)
NUMBER = re.compile(rb"(?<![A-Za-z_])-?\d+(\.\d+)?([eE][+-]?\d+)?")
ODD_NUMBERS = (
    b"1e308",
    b"1e309",
    b"-1e308",
    b"1e-21",
    b"1e-320",
    b"0",
    b"-0.0",
    b"-5",
    b"-1",
    b"nan",
    b"inf",
    b"-inf",
    b"99999999999999999999999999",
    b"1.5",
    b"500",
    b"12.5",
    b"0.000000001",
    b"2147483648",
    b"-9223372036854775809",
    b"9" * 5000,
)
ODD_STRINGS = (
    b"",
    b"\x00",
    b"\xff\xfe",
    b"\xc3\x28",
    b"\xed\xa0\x80",
    b"*",
    b"(",
    b")",
    b",",
    b"#",
    b"\\",
    b'"',
    b"'",
    b"[",
    b"]",
    b"{",
    b"}",
    b"=",
    b"\t",
    b"\r",
    b"\n\n",
    b"\xe2\x80\x8b",
    b"END",
    b"PRECONDITIONS:",
    b"ADD:",
    b"-",
    b">",
    b":",
    b"Handemtpy",
    b"*object",
    b"Grasped(*object)",
    b"width(*object)",
    b"Move_Arm",
    b"\xf0\x9f\xa4\x96",
)


def _spans(data: bytes, rng: random.Random) -> tuple[int, int]:
    """A random span of ``data``: a character, a token, or a run of tokens."""
    if not data:
        return 0, 0
    kind = rng.random()
    if kind < 0.35:
        i = rng.randrange(len(data))
        return i, i + 1
    tokens = [m.span() for m in TOKEN.finditer(data)]
    a = rng.randrange(len(tokens))
    b = a if kind < 0.75 else min(len(tokens) - 1, a + rng.randrange(1, 8))
    return tokens[a][0], tokens[b][1]


def m_delete(data: bytes, rng: random.Random) -> bytes:
    a, b = _spans(data, rng)
    return data[:a] + data[b:]


def m_duplicate(data: bytes, rng: random.Random) -> bytes:
    a, b = _spans(data, rng)
    return data[:b] + data[a:b] + data[b:]


def m_swap(data: bytes, rng: random.Random) -> bytes:
    a, b = _spans(data, rng)
    c, d = _spans(data, rng)
    if c < a:
        a, b, c, d = c, d, a, b
    if c < b:
        return data
    return data[:a] + data[c:d] + data[b:c] + data[a:b] + data[d:]


def m_insert(data: bytes, rng: random.Random) -> bytes:
    i = rng.randrange(len(data) + 1)
    return data[:i] + rng.choice(ODD_STRINGS) + data[i:]


def m_number(data: bytes, rng: random.Random) -> bytes:
    numbers = list(NUMBER.finditer(data))
    if not numbers:
        return m_insert(data, rng)
    m = rng.choice(numbers)
    return data[: m.start()] + rng.choice(ODD_NUMBERS) + data[m.end() :]


def m_line_dup(data: bytes, rng: random.Random) -> bytes:
    lines = data.splitlines(keepends=True)
    if not lines:
        return data
    i = rng.randrange(len(lines))
    return b"".join(lines[: i + 1] + [lines[i]] + lines[i + 1 :])


def m_line_delete(data: bytes, rng: random.Random) -> bytes:
    lines = data.splitlines(keepends=True)
    if not lines:
        return data
    del lines[rng.randrange(len(lines))]
    return b"".join(lines)


def m_long_line(data: bytes, rng: random.Random) -> bytes:
    """A very long line: a token or a character repeated up to ~2 MB."""
    a, b = _spans(data, rng)
    piece = data[a:b] or b"x"
    size = rng.choice((10_000, 100_000, 400_000, 2_000_000))
    unit = rng.choice((piece, b"a", b" ", b"A_", b"*x,", b"(", b"\\", piece.strip() or b"z"))
    return data[:a] + unit * max(1, size // max(1, len(unit))) + data[a:]


def m_nesting(data: bytes, rng: random.Random) -> bytes:
    i = rng.randrange(len(data) + 1)
    depth = rng.choice((100, 1000, 50_000))
    opener, closer = rng.choice(((b"(", b")"), (b"[", b"]"), (b"{", b"}"), (b"[[", b"]]")))
    inner = opener * depth + (closer * depth if rng.random() < 0.5 else b"")
    return data[:i] + inner + data[i:]


def m_encoding(data: bytes, rng: random.Random) -> bytes:
    kind = rng.randrange(4)
    text = data.decode("utf-8", "replace")
    if kind == 0:
        return text.encode("utf-16")
    if kind == 1:
        return b"\xef\xbb\xbf" + data
    if kind == 2:
        return data.replace(b"\n", b"\r\n")
    i = rng.randrange(len(data) + 1)
    return data[:i] + bytes([rng.randrange(0x80, 0x100)]) + data[i:]


def m_truncate(data: bytes, rng: random.Random) -> bytes:
    return data[: rng.randrange(len(data) + 1)]


TEXT_MUTATIONS: dict[str, Callable[[bytes, random.Random], bytes]] = {
    "delete": m_delete,
    "duplicate": m_duplicate,
    "swap": m_swap,
    "insert": m_insert,
    "number": m_number,
    "line-dup": m_line_dup,
    "line-delete": m_line_delete,
    "long-line": m_long_line,
    "nesting": m_nesting,
    "encoding": m_encoding,
    "truncate": m_truncate,
}
WEIGHTS = {"long-line": 0.4, "nesting": 0.4, "encoding": 0.5, "truncate": 0.5}


# -- mutations of TOML data ---------------------------------------------------------------

ODD_VALUES: tuple[object, ...] = (
    0,
    -1,
    -5,
    1e308,
    -1e308,
    1e-21,
    float("nan"),
    float("inf"),
    10**30,
    1.5,
    500,
    12.5,
    True,
    "",
    "x",
    "0",
    "nan",
    "Handemtpy",
    "Move_Arm",
    "Grasped(*object)",
    "width(*object)",
    [],
    [1],
    ["a"],
    [[]],
    {},
    {"x": 1},
    {"when": 1},
)


def _walk(data: object, path: tuple[object, ...] = ()) -> Iterator[tuple[object, ...]]:
    yield path
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _walk(v, (*path, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _walk(v, (*path, i))


def _get(data: object, path: tuple[object, ...]) -> object:
    for p in path:
        data = data[p]  # type: ignore[index]
    return data


def m_toml(data: bytes, rng: random.Random) -> bytes:
    """Rename, retype, delete or add a key of the parsed file; write it back as TOML."""
    try:
        doc = tomllib.loads(data.decode())
    except (ValueError, RecursionError):  # not UTF-8, not TOML, a number past the limits
        return m_delete(data, rng)
    paths = [p for p in _walk(doc) if p]
    if not paths:
        return data
    path = rng.choice(paths)
    parent = _get(doc, path[:-1])
    key = path[-1]
    action = rng.randrange(4)
    if action == 0 and isinstance(parent, dict):  # rename
        value = parent.pop(key)
        parent[rng.choice((f"{key}s", str(key).upper(), f"{key}_", "x", "name"))] = value
    elif action == 1 and isinstance(parent, dict):  # delete
        del parent[key]
    elif action == 2 and isinstance(parent, dict):  # add an unknown or odd key
        parent[rng.choice(("extra", "when", "mean_s", "p_success", str(key)))] = rng.choice(
            ODD_VALUES
        )
    else:  # retype
        parent[key] = rng.choice(ODD_VALUES)  # type: ignore[index]
    return dump_toml(doc).encode()


def _toml_key(k: object) -> str:
    s = str(k)
    return s if re.fullmatch(r"[A-Za-z0-9_-]+", s) else json.dumps(s)


def _toml_value(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    return json.dumps(str(v))


def dump_toml(doc: dict[str, object], prefix: str = "") -> str:
    """TOML for ``doc``: scalars and inline values first, then tables and arrays of tables."""
    out: list[str] = []
    later: list[str] = []
    for k, v in doc.items():
        name = f"{prefix}{_toml_key(k)}"
        if isinstance(v, dict) and v and not prefix.count(".") > 3:
            later.append(f"\n[{name}]\n" + dump_toml(v, f"{name}."))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for x in v:
                later.append(f"\n[[{name}]]\n" + dump_toml(x, f"{name}."))  # type: ignore[arg-type]
        else:
            out.append(f"{_toml_key(k)} = {_toml_value(v)}\n")
    return "".join(out) + "".join(later)


# -- cases --------------------------------------------------------------------------------

COMMANDS = ("check", "plan", "allocate", "run", "validate", "import-pddl", "flags")
COMMAND_WEIGHTS = (2, 2, 2, 2, 1.5, 1.5, 0.5)


def _mutate(data: bytes, rng: random.Random, toml: bool) -> tuple[bytes, list[str]]:
    names: list[str] = []
    for _ in range(rng.choice((1, 1, 1, 2, 3))):
        if toml and rng.random() < 0.4:
            data, name = m_toml(data, rng), "toml"
        else:
            kinds = list(TEXT_MUTATIONS)
            name = rng.choices(kinds, [WEIGHTS.get(k, 1.0) for k in kinds])[0]
            data = TEXT_MUTATIONS[name](data, rng)
        names.append(name)
    return data, names


def make_case(corpus: Corpus, seed: int, number: int) -> Case:
    rng = random.Random(f"{seed}:{number}")
    command = rng.choices(COMMANDS, COMMAND_WEIGHTS)[0]
    if command == "import-pddl":
        files = dict(rng.choice(corpus.pddl))
        argv: tuple[str, ...] = ("import-pddl", "domain.pddl", "problem.pddl", "out")
    else:
        job = "cranfield" if command in ("run", "allocate") else rng.choice(JOBS)
        if command == "run" and rng.random() < 0.3:
            job = rng.choice(("pin-kitting", "sussman", "gripper"))
        files = dict(corpus.jobs[job])
        if job != "cranfield" and command in ("run", "allocate"):
            files["resources.toml"] = corpus.jobs["cranfield"]["resources.toml"]
            files["job.toml"] += b'\nresources = "resources.toml"\n'
        argv = _argv(command, job, corpus, files, rng)
    targets = sorted(files)
    if command == "validate":
        targets += ["plan.txt"] * 3
    if "scenario.toml" in files:
        targets += ["scenario.toml"] * 4
    mutations: list[str] = []
    specials: list[tuple[str, str]] = []
    if command == "flags":
        mutations.append("flags")
    else:
        for _ in range(1 if rng.random() < 0.8 else 2):
            target = rng.choice(targets)
            if rng.random() < 0.03:
                specials.append((target, rng.choice(("dir", "dangling", "loop"))))
                mutations.append(f"{target}:{specials[-1][1]}")
                continue
            data, names = _mutate(files[target], rng, target.endswith(".toml"))
            files[target] = data
            mutations.append(f"{target}:{'+'.join(names)}")
    return Case(number, files, argv, tuple(mutations), tuple(specials))


def _argv(
    command: str, job: str, corpus: Corpus, files: dict[str, bytes], rng: random.Random
) -> tuple[str, ...]:
    limit = ("--time-limit", "3")
    if command == "check":
        return ("check", ".", "--coverage", rng.choice(("summary", "rows", "none")))
    if command == "plan":
        planners = ["goalstack", "goalstack", "backtrack", "search"]
        if not job.startswith("cranfield"):  # A* + LM-cut on Cranfield takes its time limit
            planners.append("optimal")
        planner = rng.choice(planners)
        extra = rng.choice(((), ("--emt",), ("--tree",), ("--format", "json")))
        return ("plan", ".", "--planner", planner, *limit, *extra)
    if command == "allocate":
        return ("allocate", ".", *rng.choice(((), ("--format", "json"))))
    if command == "validate":
        files["plan.txt"] = corpus.plans.get(job, corpus.plans["cranfield"])
        return ("validate", ".", "plan.txt")
    if command == "run":
        argv = ["run", ".", "--approve", "--runs", "runs", "--decide", "script"]
        if job == "cranfield":
            if rng.random() < 0.6:
                files["scenario.toml"] = files.pop("scenarios/drop-lever.toml")
                argv += ["--scenario", "scenario.toml"]
            if rng.random() < 0.2:
                argv.append("--no-monitor")
        return tuple(argv)
    # flags: bad command-line values on a good job
    files.update(corpus.jobs["cranfield"])
    flag, values = rng.choice(
        (
            ("--realtime", ("0", "-5", "nan", "inf", "-inf", "x", "1e400")),
            ("--max-iterations", ("0", "-5", "x", "1e3", "99999999999999999999")),
            ("--time-limit", ("-1", "nan", "0", "inf", "x", "-inf")),
            ("--seed", ("-1", "x", "1e3", "99999999999999999999999")),
        )
    )
    value = rng.choice(values)
    if flag in ("--time-limit", "--max-iterations"):
        return ("plan", ".", flag, value)
    return ("run", ".", "--approve", "--runs", "runs", flag, value)


# -- running a case -----------------------------------------------------------------------


def write_case(case: Case, folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in case.files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    for name, kind in case.specials:
        path = folder / name
        path.unlink(missing_ok=True)
        if kind == "dir":
            path.mkdir()
        elif kind == "dangling":
            path.symlink_to(folder / "no-such-file")
        else:
            path.symlink_to(path.name)
    (folder / "argv.json").write_text(
        json.dumps({"number": case.number, "argv": list(case.argv), "mutations": case.mutations})
        + "\n"
    )


def _child(argv: Sequence[str], folder: Path) -> None:
    """In the forked worker: run the command in ``folder``, output to files; never return."""
    code = 99
    try:
        os.setpgid(0, 0)
        os.chdir(folder)
        out = os.open("stdout.txt", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        err = os.open("stderr.txt", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.dup2(out, 1)
        os.dup2(err, 2)
        sys.stdin = open(0, closefd=False)  # noqa: SIM115
        sys.stdout = open(1, "w", closefd=False)  # noqa: SIM115
        sys.stderr = open(2, "w", closefd=False)  # noqa: SIM115
        from symbiont.interface.cli import main

        try:
            code = main(list(argv))
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
        except BaseException:  # noqa: BLE001 - the crash being looked for
            with open("traceback.txt", "w") as f:
                f.write(traceback.format_exc())
            code = 70
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(code if isinstance(code, int) and 0 <= code < 256 else 98)


def _judge(case: Case, folder: Path, code: int | None, seconds: float, cpu: float) -> Outcome:
    """The outcome of a finished (``code``) or killed (``None``) worker. A worker that used
    more than ``HANG_CPU_S`` of CPU is a hang too: the machine may be shared, so the wall
    time of a case that did finish says little."""

    def read(name: str) -> str:
        try:
            return (folder / name).read_text(errors="replace")
        except OSError:
            return ""

    stderr = read("stderr.txt")
    if code is None or cpu > HANG_CPU_S:
        return Outcome(case, "hang", code, seconds, stderr[-2000:], f"{cpu:.1f} s of CPU", cpu)
    tb = read("traceback.txt")
    if tb or "Traceback (most recent call last)" in stderr or code in (70, 98, 99):
        return Outcome(case, "crash", code, seconds, stderr[-2000:], tb or stderr[-4000:], cpu)
    if code == 2:
        lines = [line for line in stderr.splitlines() if line.strip() and not INFO.match(line)]
        errors = [line for line in lines if ": warning: " not in line]
        last = lines[-1] if lines else ""
        argparse_error = ARGPARSE.match(last) is not None  # after its usage lines
        placed = all(PLACED.match(line) for line in lines) and len(errors) == 1
        if not (placed or argparse_error):
            return Outcome(case, "unplaced", code, seconds, stderr[-2000:], last, cpu)
    return Outcome(case, "ok", code, seconds, stderr[-500:], "", cpu)


def _cpu(pid: int) -> float:
    """The CPU seconds process ``pid`` has used so far (0 when it cannot be read)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_cases(
    cases: Iterator[Case],
    jobs: int,
    timeout: float,
    workdir: Path,
    failures: Path | None,
    on_outcome: Callable[[Outcome], None] = lambda o: None,
) -> list[Outcome]:
    """Run ``cases``, up to ``jobs`` at a time, each forked with a kill ``timeout``."""
    running: dict[int, tuple[Case, Path, float]] = {}
    outcomes: list[Outcome] = []
    pending = iter(cases)
    exhausted = False

    def finish(pid: int, code: int | None, cpu: float) -> None:
        case, folder, start = running.pop(pid)
        outcome = _judge(case, folder, code, time.monotonic() - start, cpu)
        outcomes.append(outcome)
        on_outcome(outcome)
        if outcome.status != "ok" and failures is not None:
            saved = failures / f"{outcome.status}-{case.number:06d}"
            shutil.rmtree(saved, ignore_errors=True)
            shutil.copytree(folder, saved, symlinks=True)
            (saved / "outcome.txt").write_text(
                f"{outcome.status} exit={outcome.exit_code} {outcome.seconds:.2f}s\n"
                f"{outcome.detail}\n"
            )
        shutil.rmtree(folder, ignore_errors=True)

    while running or not exhausted:
        while not exhausted and len(running) < jobs:
            try:
                case = next(pending)
            except StopIteration:
                exhausted = True
                break
            folder = workdir / f"case-{case.number:06d}"
            write_case(case, folder)
            sys.stdout.flush()
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                _child(case.argv, folder)
            running[pid] = (case, folder, time.monotonic())
        if not running:
            break
        pid, status, usage = os.wait4(-1, os.WNOHANG)
        if pid in running:
            finish(pid, os.waitstatus_to_exitcode(status), usage.ru_utime + usage.ru_stime)
            continue
        now = time.monotonic()
        for pid, (_case, _folder, start) in list(running.items()):
            if now - start > WALL_LIMIT_S or (now - start > timeout and _cpu(pid) > timeout):
                try:
                    os.killpg(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                _, _, usage = os.wait4(pid, 0)
                finish(pid, None, usage.ru_utime + usage.ru_stime)
        time.sleep(0.002)
    return outcomes


def preload() -> None:
    """Import what the commands use once, in the parent, so that each fork starts warm."""
    import symbiont.allocation.allocator  # noqa: F401
    import symbiont.execution.monitor  # noqa: F401
    import symbiont.execution.run  # noqa: F401
    import symbiont.execution.scenario  # noqa: F401
    import symbiont.interface.cli  # noqa: F401
    import symbiont.monitoring.sensors  # noqa: F401
    import symbiont.pddl.files  # noqa: F401
    import symbiont.pddl.importer  # noqa: F401
    import symbiont.recovery.fixes  # noqa: F401


def fuzz(
    cases: int,
    seed: int = 15,
    jobs: int = 2,
    timeout: float = TIMEOUT_S,
    failures: Path | None = None,
    start: int = 0,
    on_outcome: Callable[[Outcome], None] = lambda o: None,
) -> list[Outcome]:
    preload()
    corpus = load_corpus()
    with tempfile.TemporaryDirectory(prefix="symbiont-fuzz-") as tmp:
        generated = (make_case(corpus, seed, n) for n in range(start, start + cases))
        return run_cases(generated, jobs, timeout, Path(tmp), failures, on_outcome)


def summary(outcomes: list[Outcome]) -> dict[str, object]:
    by_status: dict[str, int] = {}
    by_command: dict[str, dict[str, int]] = {}
    exits: dict[str, int] = {}
    for o in outcomes:
        by_status[o.status] = by_status.get(o.status, 0) + 1
        cmd = by_command.setdefault(o.case.argv[0], {})
        cmd[o.status] = cmd.get(o.status, 0) + 1
        exits[str(o.exit_code)] = exits.get(str(o.exit_code), 0) + 1
    seconds = sorted(o.seconds for o in outcomes)
    cpu = sorted(o.cpu for o in outcomes)
    return {
        "cases": len(outcomes),
        "by_status": by_status,
        "by_command": by_command,
        "exit_codes": exits,
        "over_5s_wall": sum(1 for s in seconds if s > 5.0),
        "over_5s_cpu": sum(1 for s in cpu if s > 5.0),
        "median_wall_s": round(seconds[len(seconds) // 2], 3) if seconds else 0.0,
        "max_wall_s": round(seconds[-1], 3) if seconds else 0.0,
        "max_cpu_s": round(cpu[-1], 3) if cpu else 0.0,
        "total_cpu_s": round(sum(cpu), 1),
        "slowest": [
            {
                "number": o.case.number,
                "cpu_s": round(o.cpu, 2),
                "argv": " ".join(o.case.argv),
                "mutations": list(o.case.mutations),
            }
            for o in sorted(outcomes, key=lambda o: -o.cpu)[:5]
        ],
    }


def replay(folder: Path, timeout: float) -> Outcome:
    """Run a saved case again (its files copied to a folder of its own)."""
    meta = json.loads((folder / "argv.json").read_text())
    outputs = {"argv.json", "stdout.txt", "stderr.txt", "traceback.txt", "outcome.txt"}
    files: dict[str, bytes] = {}
    specials: list[tuple[str, str]] = []
    for path in sorted(folder.rglob("*")):
        name = str(path.relative_to(folder))
        if name in outputs or name.startswith("runs/") or name.startswith("out/"):
            continue
        if path.is_symlink():
            target = os.readlink(path)
            specials.append((name, "loop" if target == path.name else "dangling"))
        elif path.is_dir():
            if not any(path.iterdir()):
                specials.append((name, "dir"))
        else:
            files[name] = path.read_bytes()
    case = Case(
        meta["number"], files, tuple(meta["argv"]), tuple(meta["mutations"]), tuple(specials)
    )
    preload()
    with tempfile.TemporaryDirectory(prefix="symbiont-replay-") as tmp:
        return run_cases(iter([case]), 1, timeout, Path(tmp), None)[0]


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=10_000)
    p.add_argument("--start", type=int, default=0, help="number of the first case")
    p.add_argument("--seed", type=int, default=15)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--timeout", type=float, default=TIMEOUT_S)
    p.add_argument("--failures", type=Path, default=Path("runs/fuzz-failures"))
    p.add_argument("--json", type=Path, help="write the summary here")
    p.add_argument("--replay", type=Path, help="run one saved case again")
    args = p.parse_args(argv)
    if args.replay:
        o = replay(args.replay, args.timeout)
        print(f"{o.status} exit={o.exit_code} {o.seconds:.2f}s\n{o.detail}\n{o.stderr}")
        return 0 if o.status == "ok" else 1
    started = time.monotonic()
    done = [0]
    tally: dict[str, int] = {}

    def progress(o: Outcome) -> None:
        done[0] += 1
        if o.status != "ok":
            print(f"{o.status}: case {o.case.number} {' '.join(o.case.argv)} {o.case.mutations}")
            last = ((o.detail or o.stderr).strip().splitlines() or [""])[-1]
            print("   ", last[:300], flush=True)
        tally[o.status] = tally.get(o.status, 0) + 1
        if done[0] % 500 == 0:
            print(f"... {done[0]} cases, {time.monotonic() - started:.0f} s, {tally}", flush=True)

    outcomes = fuzz(
        args.cases, args.seed, args.jobs, args.timeout, args.failures, args.start, progress
    )
    result = summary(outcomes) | {
        "seed": args.seed,
        "jobs": args.jobs,
        "timeout_s": args.timeout,
        "wall_s": round(time.monotonic() - started, 1),
    }
    print(json.dumps(result, indent=1))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=1) + "\n")
    bad = sum(v for k, v in result["by_status"].items() if k != "ok")  # type: ignore[union-attr]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.path.insert(0, str(REPO / "src"))
    sys.exit(main())
