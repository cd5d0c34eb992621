"""Symbiont's planners against Fast Downward, whole process, paired in one run.

Three sections, each planner run as its own process with a timeout, on the same machine:

* ``cranfield``: ``search`` against Fast Downward lama-first at Cranfield-N (``cranfield_n.py``)
  from 17 to 200 parts -- each pair run ``--repeats`` times alternately, medians compared; the
  target is ``search`` at least 5x faster than FD with no longer plan;
* ``ipc``: ``optimal`` against FD's A* + LM-cut on every task of ``/work/shared/ipc`` (imported
  with ``symbiont import-pddl``; FD runs on the original PDDL), FD given up to
  ``--fd-timeout`` (600 s) -- the target is within 10x of FD where FD needs under 1 s, with the
  same optimal length; where FD does not finish the ratio is a bound;
* ``examples``: every planner (``goalstack``, ``search``, ``optimal``, FD lama-first and
  A* + LM-cut on the export, ``pyperplan -s gbf -H hff``) on the example jobs.

``symbiont`` runs as a user runs it, the console script ``symbiont plan JOB --planner NAME
--format json`` (``python -m symbiont`` where there is none: ``runpy`` adds to its start); FD as its
driver script with ``--alias lama-first`` or ``--search "astar(lmcut())"``. Time is wall time of
the whole process (start-up included), with the peak memory (max RSS) and the plan length.
Tables are printed; ``benchmarks/results/planners.json`` gets every run and the machine.

    .venv/bin/python benchmarks/planners.py                  # everything (FD up to 600 s a task)
    .venv/bin/python benchmarks/planners.py --quick          # a few minutes: fewer sizes, tasks
    .venv/bin/python benchmarks/planners.py --sections ipc --ipc-tasks gripper/task01
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

import cranfield_n
from _common import machine, symbiont_command, write_results

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
CRANFIELD_SIZES = (17, 34, 50, 100, 150, 200)
QUICK_SIZES = (17, 50)
EXAMPLES = ("pin-kitting", "sussman", "gripper", "blocksworld")
OURS = ("goalstack", "search", "optimal")
IPC = Path("/work/shared/ipc")
SECTIONS = ("cranfield", "ipc", "examples")
OUTPUT = HERE / "results" / "planners.json"
CHILD_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
"""Every process runs with bytecode caches written and used, as after an ordinary install
(Fast Downward's translator has its caches from its install)."""


@dataclass
class Run:
    instance: str
    planner: str
    status: str
    seconds: float
    peak_mb: float
    length: int | None
    note: str = ""


def run_process(
    cmd: Sequence[str], timeout: float, cwd: Path | None = None, stdout: Path | None = None
) -> tuple[int | None, float, float, str]:
    """Exit status (None on timeout), wall seconds, peak RSS in MB, and stderr's last line;
    standard output goes to ``stdout`` if given."""
    start = time.perf_counter()
    with tempfile.TemporaryFile() as err, open(stdout or os.devnull, "wb") as out:
        # a session of its own, so that a timeout ends Fast Downward's search process too
        # (the driver script's child, which outlives a killed driver)
        proc = subprocess.Popen(
            cmd, stdout=out, stderr=err, cwd=cwd, env=CHILD_ENV, start_new_session=True
        )
        status: int | None = None
        # woken when the child ends (a pidfd is readable then), not by polling: a 5 ms poll
        # added up to 5 ms to each run, 4 % of ours at Cranfield-17 and nothing of FD's
        with _ended(proc.pid) as ended:
            if select.select([ended], [], [], timeout)[0]:
                _, code, rusage = os.wait4(proc.pid, 0)
                status = os.waitstatus_to_exitcode(code)
            else:
                os.killpg(proc.pid, signal.SIGKILL)
                _, _, rusage = os.wait4(proc.pid, 0)
        proc.returncode = status if status is not None else -9
        seconds = time.perf_counter() - start
        err.seek(0)
        lines = err.read().decode(errors="replace").strip().splitlines()
    peak = rusage.ru_maxrss / 1024 if rusage else 0.0
    return status, seconds, peak, lines[-1] if lines else ""


@contextlib.contextmanager
def _ended(pid: int) -> Iterator[int]:
    """A file descriptor that becomes readable when process ``pid`` ends (Linux's pidfd)."""
    fd = os.pidfd_open(pid)
    try:
        yield fd
    finally:
        os.close(fd)


def fast_downward() -> Path | None:
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        return None
    script = Path(next(iter(spec.submodule_search_locations))) / "downward" / "fast-downward.py"
    return script if script.is_file() else None


def plan_lines(path: Path) -> int | None:
    if not path.is_file():
        return None
    return sum(1 for line in path.read_text().splitlines() if line.startswith("("))


def run_ours(job: Path, planner: str, timeout: float, work: Path) -> Run:
    out = work / f"{planner}.json"
    cmd = [*symbiont_command(), "plan", str(job), "--planner", planner]  # as a user runs it
    cmd += ["--format", "json", "--time-limit", str(timeout)]  # the JSON on standard output
    status, seconds, peak, last = run_process(cmd, timeout + 5, stdout=out)
    length = len(json.loads(out.read_text())["plan"]) if status == 0 and out.is_file() else None
    timed_out = status is None or "gave up after" in last  # our own --time-limit
    state = "solved" if length is not None else ("timeout" if timed_out else "failed")
    return Run(job.name, planner, state, seconds, peak, length, "" if length else last[:120])


def run_fd(name: str, domain: Path, problem: Path, config: list[str], timeout: float,
           work: Path) -> Run:  # fmt: skip
    script = fast_downward()
    if script is None:
        return Run("", name, "missing", 0.0, 0.0, None, "pip install 'symbiont[fd]'")
    plan = work / f"{name}.plan"
    # driver options (--alias) come before the input files, component options after them
    driver = config if config[:1] == ["--alias"] else []
    component = [] if driver else config
    cmd = [sys.executable, str(script), "--plan-file", str(plan), *driver]
    cmd += [str(domain), str(problem), *component]
    status, seconds, peak, last = run_process(cmd, timeout, cwd=work)
    length = plan_lines(plan) if status == 0 else None
    state = "solved" if length is not None else ("timeout" if status is None else f"exit {status}")
    return Run("", name, state, seconds, peak, length, "" if length else last[:120])


def run_pyperplan(domain: Path, problem: Path, timeout: float, work: Path) -> Run:
    exe = shutil.which("pyperplan") or str(Path(sys.executable).with_name("pyperplan"))
    if not Path(exe).is_file():
        return Run("", "pyperplan", "missing", 0.0, 0.0, None, "pip install pyperplan")
    local = work / "pp-problem.pddl"
    shutil.copy(problem, local)
    status, seconds, peak, last = run_process(
        [exe, "-s", "gbf", "-H", "hff", str(domain), str(local)], timeout, cwd=work
    )  # noqa: E501
    length = plan_lines(local.with_suffix(".pddl.soln")) if status == 0 else None
    state = "solved" if length is not None else ("timeout" if status is None else f"exit {status}")
    return Run("", "pyperplan", state, seconds, peak, length, "" if length else last[:120])


def export(job: Path, work: Path) -> tuple[Path, Path]:
    outdir = work / "pddl"
    cmd = [sys.executable, "-m", "symbiont", "export-pddl", str(job), str(outdir)]
    subprocess.run(cmd, check=True, capture_output=True)
    return outdir / "domain.pddl", outdir / "problem.pddl"


def bench_instance(job: Path, label: str, timeout: float, skip: set[str]) -> list[Run]:
    runs: list[Run] = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for planner in OURS:
            if planner not in skip:
                runs.append(run_ours(job, planner, timeout, work))
        domain, problem = export(job, work)
        if "fd-lama" not in skip:
            runs.append(
                run_fd("fd-lama", domain, problem, ["--alias", "lama-first"], timeout, work)
            )
        if "fd-lmcut" not in skip:
            search = ["--search", "astar(lmcut())"]
            runs.append(run_fd("fd-lmcut", domain, problem, search, timeout, work))
        if "pyperplan" not in skip:
            runs.append(run_pyperplan(domain, problem, timeout, work))
    for r in runs:
        r.instance = label
    return runs


def render(console: Console, runs: list[Run]) -> None:
    table = Table(title="Planners, whole process (wall s, peak MB, plan length; ratios to fd-lama)")
    for col in (
        "instance",
        "planner",
        "status",
        "wall s",
        "peak MB",
        "length",
        "time ÷ fd",
        "length ÷ fd",
    ):  # noqa: E501
        table.add_column(
            col, justify="left" if col in ("instance", "planner", "status") else "right"
        )
    by_instance: dict[str, list[Run]] = {}
    for r in runs:
        by_instance.setdefault(r.instance, []).append(r)
    for instance, group in by_instance.items():
        fd = next((r for r in group if r.planner == "fd-lama" and r.status == "solved"), None)
        for r in group:
            t_ratio = f"{r.seconds / fd.seconds:.2f}" if fd and r.status == "solved" else ""
            l_ratio = (
                f"{r.length / fd.length:.2f}" if fd and fd.length and r.length is not None else ""
            )
            table.add_row(
                instance, r.planner, r.status, f"{r.seconds:.2f}", f"{r.peak_mb:.0f}",
                "" if r.length is None else str(r.length), t_ratio, l_ratio,
            )  # fmt: skip
        table.add_section()
    console.print(table)


def _median_run(runs: list[Run]) -> Run:
    """The run of median time (the solved ones if any), standing for the repeats."""
    solved = [r for r in runs if r.status == "solved"] or runs
    return sorted(solved, key=lambda r: r.seconds)[len(solved) // 2]


def pair_cranfield(sizes: Sequence[int], repeats: int, timeout: float, fd_timeout: float,
                   console: Console, work: Path) -> list[dict[str, Any]]:  # fmt: skip
    """``search`` and FD lama-first at each Cranfield-N, alternately, ``repeats`` times each
    (FD once only where it does not finish within ``fd_timeout``: the bound is the same)."""
    pairs = []
    for n in sizes:
        job = cranfield_n.write_job(work / f"cranfield-{n}", n)
        domain, problem = export(job, work / f"cranfield-{n}")
        ours: list[Run] = []
        fd: list[Run] = []
        load = os.getloadavg()
        for _ in range(repeats):
            ours.append(run_ours(job, "search", timeout, work))
            if not fd or fd[-1].status != "timeout":
                lama = ["--alias", "lama-first"]
                fd.append(run_fd("fd-lama", domain, problem, lama, fd_timeout, work))
        a, b = _median_run(ours), _median_run(fd)
        if a.status == "solved" and b.status == "timeout":
            speedup, bound = b.seconds / a.seconds, ">"
        elif a.status == b.status == "solved":
            speedup, bound = b.seconds / a.seconds, ""
        else:
            speedup, bound = None, ""
        pair = {
            "instance": f"cranfield-{n}",
            "search": asdict(a),
            "fd_lama": asdict(b),
            "search_runs_s": [r.seconds for r in ours],
            "fd_runs_s": [r.seconds for r in fd],
            "speedup": speedup,
            "speedup_bound": bound,
            "no_longer": a.length is not None and (b.length is None or a.length <= b.length),
            "load_average": [load, os.getloadavg()],
        }
        console.print(
            f"cranfield-{n}: search {a.seconds:.2f} s ({a.length}), fd-lama {b.seconds:.2f} s"
            f" ({b.length})"
        )
        pairs.append(pair)
    return pairs


def ipc_tasks(selected: Sequence[str] | None) -> list[tuple[str, Path, Path]]:
    tasks = []
    for domain in sorted(p for p in IPC.iterdir() if (p / "domain.pddl").is_file()):
        for task in sorted(domain.glob("task*.pddl")):
            name = f"{domain.name}/{task.stem}"
            if not selected or name in selected or domain.name in selected:
                tasks.append((name, domain / "domain.pddl", task))
    return tasks


def pair_ipc(tasks: list[tuple[str, Path, Path]], timeout: float, fd_timeout: float,
             console: Console, work: Path) -> list[dict[str, Any]]:  # fmt: skip
    """``optimal`` on the imported task against FD A* + LM-cut on the original PDDL."""
    pairs = []
    for name, domain, problem in tasks:
        folder = work / name.replace("/", "-")
        cmd = [sys.executable, "-m", "symbiont", "import-pddl", str(domain), str(problem)]
        subprocess.run([*cmd, str(folder)], check=True, capture_output=True)
        fd = run_fd("fd-lmcut", domain, problem, ["--search", "astar(lmcut())"], fd_timeout, work)
        ours = run_ours(folder, "optimal", timeout, work)
        if ours.length and 'goal = "Goal_reached(' in (folder / "job.toml").read_text():
            ours.length -= 1  # the import's goal operator Reach_goal (a conjunctive goal)
            ours.note = "length without Reach_goal"
        ratio = None
        bound = ""
        if ours.status == "solved" and fd.status == "solved":
            ratio = ours.seconds / fd.seconds
        elif ours.status == "solved" and fd.status == "timeout":
            ratio, bound = ours.seconds / fd_timeout, "<"
        elif fd.status == "solved" and ours.status == "timeout":
            ratio, bound = timeout / fd.seconds, ">"
        pairs.append(
            {
                "instance": name,
                "optimal": asdict(ours),
                "fd_lmcut": asdict(fd),
                "ratio": ratio,
                "ratio_bound": bound,
                "same_length": ours.length is not None and ours.length == fd.length,
                "load_average": os.getloadavg(),
            }
        )
        console.print(
            f"{name}: optimal {ours.status} {ours.seconds:.2f} s ({ours.length}), fd-lmcut"
            f" {fd.status} {fd.seconds:.2f} s ({fd.length})"
        )
    return pairs


def render_cranfield(console: Console, pairs: list[dict[str, Any]]) -> None:
    table = Table(title="search vs Fast Downward lama-first, whole process (median of repeats)")
    for col in ("instance", "search s", "fd-lama s", "speed-up", "search len", "fd len", "≥ 5×",
                "load"):  # fmt: skip
        table.add_column(col, justify="left" if col == "instance" else "right", no_wrap=True)
    for p in pairs:
        a, b, x = p["search"], p["fd_lama"], p["speedup"]
        bound = p.get("speedup_bound", "")
        met = "" if x is None else ("yes" if x >= 5 and p["no_longer"] else "NO")
        fd = f"{b['seconds']:.3f}" if b["status"] == "solved" else f"> {b['seconds']:.0f}"
        load = p.get("load_average", [[0.0]])[0][0]
        table.add_row(
            p["instance"], f"{a['seconds']:.3f}", fd,
            "" if x is None else f"{bound}{x:.2f}", str(a["length"]), str(b["length"]), met,
            f"{load:.2f}",
        )  # fmt: skip
    console.print(table)


def render_ipc(console: Console, pairs: list[dict[str, Any]], fd_timeout: float) -> None:
    table = Table(title="optimal vs Fast Downward A* + LM-cut, whole process")
    for col in ("task", "optimal s", "fd-lmcut s", "ratio", "optimal len", "fd len", "target"):
        table.add_column(col, justify="left" if col == "task" else "right", no_wrap=True)
    for p in pairs:
        a, b, r = p["optimal"], p["fd_lmcut"], p["ratio"]
        ours = f"{a['seconds']:.2f}" if a["status"] == "solved" else a["status"]
        fd = f"{b['seconds']:.2f}" if b["status"] == "solved" else (
            f"> {fd_timeout:g}" if b["status"] == "timeout" else b["status"])  # fmt: skip
        target = ""
        if b["status"] == "solved" and b["seconds"] < 1.0:
            target = "yes" if r is not None and not p["ratio_bound"] and r <= 10 and (
                p["same_length"]) else "NO"  # fmt: skip
        table.add_row(
            p["instance"], ours, fd, "" if r is None else f"{p['ratio_bound']}{r:.1f}",
            str(a["length"]), str(b["length"]), target,
        )  # fmt: skip
    console.print(table)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sections", nargs="*", choices=SECTIONS, default=list(SECTIONS))
    ap.add_argument("--sizes", type=int, nargs="*", default=list(CRANFIELD_SIZES))
    ap.add_argument("--repeats", type=int, default=5, help="paired runs per Cranfield-N")
    ap.add_argument("--ipc-tasks", nargs="*", help="domain or domain/taskNN (default: all)")
    ap.add_argument("--examples", nargs="*", default=list(EXAMPLES))
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds for our planners")
    ap.add_argument("--fd-timeout", type=float, default=600.0, help="seconds for Fast Downward")
    ap.add_argument("--skip", nargs="*", default=[], help="planners to leave out (examples)")
    ap.add_argument("--quick", action="store_true",
                    help="N = 17 and 50 twice each, the first two tasks of each IPC domain,"
                    " 60 s timeouts, no examples")  # fmt: skip
    ap.add_argument("--output", type=Path, default=OUTPUT)
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes, args.repeats = list(QUICK_SIZES), 2
        args.timeout = args.fd_timeout = 60.0
        args.sections = [s for s in args.sections if s != "examples"]
        if not args.ipc_tasks:
            args.ipc_tasks = [f"{d.name}/task0{i}" for d in IPC.iterdir() if d.is_dir()
                              for i in (1, 2)]  # fmt: skip
    console = Console()
    record: dict[str, Any] = {"timeout_s": args.timeout, "fd_timeout_s": args.fd_timeout,
                              "quick": args.quick}  # fmt: skip
    record["load_average_start"] = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        if "cranfield" in args.sections:
            pairs = pair_cranfield(args.sizes, args.repeats, args.timeout, args.fd_timeout,
                                   console, work)  # fmt: skip
            render_cranfield(console, pairs)
            record["cranfield"] = pairs
        if "ipc" in args.sections and IPC.is_dir():
            pairs = pair_ipc(ipc_tasks(args.ipc_tasks), args.timeout, args.fd_timeout, console,
                             work)  # fmt: skip
            render_ipc(console, pairs, args.fd_timeout)
            record["ipc"] = pairs
        if "examples" in args.sections:
            runs: list[Run] = []
            for name in args.examples:
                job = REPO / "examples" / name
                if (job / "job.toml").is_file():
                    console.print(f"{name} …")
                    runs += bench_instance(job, name, args.timeout, set(args.skip))
            render(console, runs)
            record["runs"] = [asdict(r) for r in runs]
    m = machine()
    write_results(args.output, {"date": m["date"], "machine": m, **record})
    console.print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
