"""The README's "Interrupting and resuming a run" prints what it shows (issue 12).

``tests/test_readme.py`` runs each README command on its own; this block is one session --
a run killed by the crash hook, ``symbiont runs``, ``symbiont resume`` of its journal -- so it
is run here in one folder, in order, and compared the same way (``matches``). The shell's
``Killed`` line stands for an exit by SIGKILL."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

from test_readme import matches

from conftest import REPO

_SECTION = "## Interrupting and resuming a run"
_STEM = re.compile(r"\d{8}T\d{6}Z-[\w.-]+?(?=\s|\.jsonl|$)")


def _session() -> list[tuple[str, list[str]]]:
    text = (REPO / "README.md").read_text(encoding="utf-8")
    section = text[text.index(_SECTION) :]
    block = section[section.index("```console\n") + 11 : section.index("```\n", 20)]
    out: list[tuple[str, list[str]]] = []
    for line in block.splitlines():
        if line.startswith("$ "):
            out.append((line[2:], []))
        else:
            out[-1][1].append(line)
    return out


def test_the_readme_resume_session(tmp_path: Path) -> None:
    session = _session()
    assert [c.split()[1 if "=" in c.split()[0] else 0] for c, _ in session][:1] == [
        ".venv/bin/symbiont"
    ]
    runs = tmp_path / "runs"
    for command, expected in session:
        words = shlex.split(command)
        env = dict(os.environ)
        while "=" in words[0]:
            name, value = words.pop(0).split("=", 1)
            env[name] = value
        argv = [sys.executable, "-m", "symbiont", *words[1:]]
        if words[1] == "run":
            argv += ["--runs", str(runs)]
        elif words[1] == "runs":
            argv += [str(runs)]
        else:
            argv = [str(runs / a[len("runs/") :]) if a.startswith("runs/") else a for a in argv]
            argv = [_real_log(runs) if _STEM.search(a) else a for a in argv]
        done = subprocess.run(
            argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=REPO,
            env=env, stdin=subprocess.DEVNULL,
        )  # fmt: skip
        shown = done.stdout.replace(str(runs) + "/", "runs/").splitlines()
        if done.returncode == -9:
            shown.append("Killed")
        shown = [_STEM.sub("<RUN>", x) for x in shown]
        wanted = [_STEM.sub("<RUN>", x) for x in expected]
        assert matches(wanted, shown), f"{command}\n" + "\n".join(shown)


def _real_log(runs: Path) -> str:
    (log,) = runs.glob("*.jsonl")
    return str(log)
