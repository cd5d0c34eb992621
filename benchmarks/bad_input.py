"""How long rejecting an oversized input takes (issue 15): a 9 MiB one-line file of each
kind -- rules, state, job.toml, resources.toml, a scenario, PDDL -- through the command that
reads it, in-process (``symbiont.interface.cli.main``). Each must be one placed line and
exit 2; the time is measured, not asserted. ``results/bad_input.json``.

    .venv/bin/python benchmarks/bad_input.py
"""

from __future__ import annotations

import contextlib
import io
import shutil
import tempfile
from pathlib import Path

from symbiont.interface.cli import main

from _common import ROOT, machine, measure, stats, write_results

CRANFIELD = ROOT / "examples" / "cranfield"
SIZE = 9 << 20


def _cases(tmp: Path) -> dict[str, tuple[list[str], Path]]:
    job = tmp / "job"
    shutil.copytree(CRANFIELD, job)
    line = b"A" * SIZE + b"\n"
    rules, pddl, scenario = tmp / "rules.txt", tmp / "domain.pddl", tmp / "scenario.toml"
    for path in (rules, pddl, scenario):
        path.write_bytes(line)
    resources = tmp / "resources.toml"
    resources.write_bytes(b"# " + line)
    state = tmp / "state.txt"
    state.write_bytes(line)
    return {
        "rules": (["plan", str(job), "--rules", str(rules)], rules),
        "state": (["plan", str(job), "--state", str(state)], state),
        "resources.toml": (["allocate", str(job), "--resources", str(resources)], resources),
        "scenario": (
            [
                "run",
                str(job),
                "--approve",
                "--runs",
                str(tmp / "runs"),
                "--scenario",
                str(scenario),
            ],
            scenario,
        ),
        "pddl domain": (["import-pddl", str(pddl), str(pddl), str(tmp / "out")], pddl),
    }


def main_() -> None:
    results = {}
    with tempfile.TemporaryDirectory() as t:
        for name, (argv, path) in _cases(Path(t)).items():
            err = io.StringIO()

            def run(argv: list[str] = argv, err: io.StringIO = err) -> None:
                err.seek(0)
                err.truncate()
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                    assert main(argv) == 2

            samples = measure(run, repeats=5)
            line = err.getvalue().strip()
            assert line.startswith(f"{path}:1:") and "expected a line of at most" in line, line
            results[name] = stats(samples) | {"message": line.replace(str(path), path.name)}
            print(f"{name:16} median {results[name]['median_ms']:8.1f} ms   {line[-90:]}")
    write_results(
        ROOT / "benchmarks" / "results" / "bad_input.json",
        {"machine": machine(), "file_bytes": SIZE + 1, "cases": results},
    )


if __name__ == "__main__":
    main_()
