"""Start-up of the ``symbiont`` command, whole process, as a ratio to ``python -c pass``.

For each command (``--version``, ``--help``, ``plan examples/cranfield`` and a few more) it

1. runs the installed ``symbiont`` console script (``python -m symbiont`` where there is none) as
   a whole process, round robin with ``python -c pass`` so that load on the machine falls on all
   of them alike, after one untimed warm-up run each, and takes the median wall time;
2. runs it once more under ``python -X importtime`` and lists the modules that cost the most
   (self time per module, and summed per package: ``symbiont.planning``, ``rich``, ``re``...);
3. prints a table (median ms, ratio to ``python -c pass``, the target) and writes
   ``benchmarks/results/startup.json``.

Bytecode is written and used as after an ordinary install (``PYTHONDONTWRITEBYTECODE`` is
removed from the children's environment; the warm-up run writes the caches), since a user's
second run never compiles.

    .venv/bin/python benchmarks/startup.py            # 21 runs of each command
    .venv/bin/python benchmarks/startup.py --quick    # 7 runs, no importtime listing
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from _common import ROOT, machine, write_results

OUTPUT = ROOT / "benchmarks" / "results" / "startup.json"
COMMANDS: dict[str, tuple[tuple[str, ...], float]] = {
    "version": (("--version",), 50.0),
    "help": (("--help",), 50.0),
    "plan cranfield": (("plan", "examples/cranfield"), 3.5),
    "plan cranfield --format json": (("plan", "examples/cranfield", "--format", "json"), 3.5),
    "plan cranfield --emt": (("plan", "examples/cranfield", "--emt"), 0.0),
    "plan cranfield --tree": (("plan", "examples/cranfield", "--tree"), 0.0),
    "plan cranfield --planner search": (("plan", "examples/cranfield", "--planner", "search"), 0.0),
    "validate cranfield": (
        ("validate", "examples/cranfield", "tests/fixtures/cranfield/expected-plan-assembled.txt"),
        0.0,
    ),
    "check cranfield": (("check", "examples/cranfield", "--coverage", "none"), 0.0),
    "allocate cranfield": (("allocate", "examples/cranfield"), 0.0),
}
"""Name -> (arguments, target). A target above 10 is milliseconds; else a ratio to
``python -c pass``; 0 means measured, no target (the issue sets none). ``symbiont --version``
is ``version`` (``--commands version help`` on this script's command line)."""
REFERENCES = {"import cli": "import symbiont.interface.cli"}
"""Measured beside ``python -c pass``: what importing the console script's module costs."""


@dataclass
class Timing:
    command: str
    argv: tuple[str, ...]
    median_ms: float
    p25_ms: float
    p75_ms: float
    ratio: float
    target: str
    met: bool | None
    exit_status: int
    top_self: list[tuple[str, float]]
    top_packages: list[tuple[str, float]]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env.setdefault("COLUMNS", "100")
    return env


def symbiont_command() -> list[str]:
    script = Path(sys.executable).with_name("symbiont")
    if script.is_file():
        return [str(script)]
    found = shutil.which("symbiont")
    return [found] if found else [sys.executable, "-m", "symbiont"]


def _once(cmd: Sequence[str], env: dict[str, str]) -> tuple[float, int]:
    start = time.perf_counter()
    done = subprocess.run(
        cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False
    )
    return time.perf_counter() - start, done.returncode


def import_times(argv: Sequence[str], env: dict[str, str]) -> list[tuple[str, int, int, int]]:
    """(module, self us, cumulative us, depth) of each import of one run of the command."""
    code = (
        "import sys\nfrom symbiont.interface.cli import main\n"
        f"sys.argv = ['symbiont', *{list(argv)!r}]\n"
        "try:\n    code = main(sys.argv[1:])\nexcept SystemExit as e:\n    code = e.code\n"
        "sys.exit(code)"
    )
    done = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", code],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    rows = []
    for line in done.stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        own, cumulative, name = line.removeprefix("import time:").split("|")
        depth = (len(name) - len(name.lstrip())) // 2
        rows.append((name.strip(), int(own), int(cumulative), depth))
    return rows


def _group(module: str) -> str:
    """``symbiont.planning.search`` -> ``symbiont.planning``; ``rich.console`` -> ``rich``."""
    parts = module.split(".")
    return ".".join(parts[:2]) if parts[0] == "symbiont" and len(parts) > 1 else parts[0]


def _tops(rows: list[tuple[str, int, int, int]], n: int) -> tuple[list[Any], list[Any]]:
    """The ``n`` modules of most self time, and the ``n`` packages of most self time summed."""
    by_self = sorted(rows, key=lambda r: -r[1])[:n]
    groups: dict[str, int] = {}
    for name, own, _, _ in rows:
        groups[_group(name)] = groups.get(_group(name), 0) + own
    by_group = sorted(groups.items(), key=lambda g: -g[1])[:n]
    return (
        [(name, own / 1e3) for name, own, _, _ in by_self],
        [(name, own / 1e3) for name, own in by_group],
    )


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--quick", action="store_true", help="7 runs each, no importtime listing")
    ap.add_argument("--commands", nargs="*", default=list(COMMANDS), choices=list(COMMANDS))
    ap.add_argument("--top", type=int, default=8, help="modules listed per command")
    ap.add_argument("--output", type=Path, default=OUTPUT)
    args = ap.parse_args(argv)
    repeats = 7 if args.quick else args.repeats
    env = _env()
    symbiont = symbiont_command()
    baseline_cmd = [sys.executable, "-c", "pass"]
    cmds = {"python -c pass": baseline_cmd}
    cmds |= {name: [sys.executable, "-c", code] for name, code in REFERENCES.items()}
    cmds |= {name: [*symbiont, *COMMANDS[name][0]] for name in args.commands}
    samples: dict[str, list[float]] = {name: [] for name in cmds}
    status: dict[str, int] = {}
    for name, cmd in cmds.items():  # warm-up: writes the bytecode caches
        status[name] = _once(cmd, env)[1]
    load_before = os.getloadavg()
    for _ in range(repeats):
        for name, cmd in cmds.items():
            samples[name].append(_once(cmd, env)[0])
    load_after = os.getloadavg()
    base = statistics.median(samples["python -c pass"]) * 1e3
    timings: list[Timing] = []
    for name, cmd in cmds.items():
        ms = sorted(s * 1e3 for s in samples[name])
        q = statistics.quantiles(ms, n=4) if len(ms) > 1 else [ms[0]] * 3
        median = statistics.median(ms)
        target_value = COMMANDS[name][1] if name in COMMANDS else 0.0
        if target_value > 10:
            target, met = f"≤ {target_value:g} ms", median <= target_value
        elif target_value > 0:
            target, met = f"≤ {target_value:g}×", median / base <= target_value
        else:
            target, met = "", None
        tops: tuple[list[Any], list[Any]] = ([], [])
        if name in COMMANDS and not args.quick:
            tops = _tops(import_times(COMMANDS[name][0], env), args.top)
        timings.append(
            Timing(name, tuple(cmd[len(symbiont) :] if name in COMMANDS else cmd), median,
                   q[0], q[2], median / base, target, met, status[name], *tops)
        )  # fmt: skip
    _print(timings, base, (load_before, load_after))
    m = machine()
    write_results(
        args.output,
        {
            "date": m["date"],
            "machine": m,
            "repeats": repeats,
            "python_c_pass_ms": base,
            "load_average_before_after": [load_before, load_after],
            "command": symbiont,
            "timings": [t.__dict__ for t in timings],
        },
    )
    print(f"wrote {args.output}")
    return 0


def _print(timings: list[Timing], base: float, loads: tuple[Any, Any]) -> None:
    print(f"Start-up, whole process, median of runs (python -c pass = {base:.1f} ms)")
    before, after = (" ".join(f"{x:.2f}" for x in load) for load in loads)
    print(f"load average (1, 5, 15 min): {before} before the timed runs, {after} after")
    print(f"{'command':<30} {'median ms':>9} {'p25-p75':>13} {'× pass':>7}  {'target':<9} met")
    for t in timings:
        met = "" if t.met is None else ("yes" if t.met else "NO")
        spread = f"{t.p25_ms:.0f}-{t.p75_ms:.0f}"
        print(
            f"{t.command:<30} {t.median_ms:>9.1f} {spread:>13} {t.ratio:>7.2f}  {t.target:<9} {met}"
        )
    for t in timings:
        if not t.top_self:
            continue
        print(f"\n{t.command}: most self time (ms, × pass)")
        for name, ms in t.top_self:
            print(f"  {name:<44} {ms:>6.1f} {ms / base:>6.2f}")
        print("  by package (self ms summed, × pass):")
        for name, ms in t.top_packages:
            print(f"  {name:<44} {ms:>6.1f} {ms / base:>6.2f}")


if __name__ == "__main__":
    sys.exit(main())
