"""Fast Downward's processes never outlive ``symbiont``: Ctrl-C, SIGTERM and the time limit
each kill the driver, the translator and the ``downward`` search (real processes, Linux /proc)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from symbiont.pddl.fast_downward import fast_downward_available

from conftest import REPO

pytestmark = [
    pytest.mark.skipif(not fast_downward_available(), reason="Fast Downward not installed"),
    pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc"),
]


def _marked(mark: str) -> list[int]:
    """The live processes whose environment holds ``mark``: a run's own and its children's,
    even after a parent's death re-parents them (other runs on the machine have other marks)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and int(entry.name) != os.getpid():
            try:
                if mark.encode() in (entry / "environ").read_bytes() and _alive(int(entry.name)):
                    found.append(int(entry.name))
            except OSError:
                continue
    return found


def _name(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _plan(seconds: int) -> tuple[list[str], dict[str, str], str]:
    """``plan cranfield --planner fd-optimal`` (it runs for minutes), marked."""
    mark = f"symbiont-test-{uuid.uuid4()}"
    argv = [sys.executable, "-m", "symbiont", "plan", "examples/cranfield", "--planner",
            "fd-optimal", "--time-limit", str(seconds)]  # fmt: skip
    return argv, {**os.environ, "SYMBIONT_TEST_MARK": mark}, mark


def _search_started(mark: str) -> bool:
    return any(
        "downward" in _name(p).split(" ")[0] and not _name(p).startswith(sys.executable)
        for p in _marked(mark)
    )


def _gone(mark: str) -> list[int]:
    for _ in range(100):
        left = _marked(mark)
        if not left:
            return []
        time.sleep(0.1)
    return left


def _signals_as_at_a_terminal() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@pytest.mark.slow
@pytest.mark.parametrize(("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_to_symbiont_kills_fast_downward(signum: int, status: int) -> None:
    argv, env, mark = _plan(600)
    # as at a terminal: a shell runs a background job (``make test &``) with SIGINT ignored,
    # which the child would inherit and never see Ctrl-C
    with subprocess.Popen(
        argv, cwd=REPO, env=env, stdout=subprocess.DEVNULL, preexec_fn=_signals_as_at_a_terminal
    ) as proc:
        for _ in range(1200):  # the export and the translator come first: up to 2 minutes
            if _search_started(mark) or proc.poll() is not None:
                break
            time.sleep(0.1)
        assert _search_started(mark), "Fast Downward's search did not start"
        os.kill(proc.pid, signum)
        assert proc.wait(timeout=60) == status
    assert _gone(mark) == []


@pytest.mark.slow
def test_the_time_limit_kills_fast_downward() -> None:
    argv, env, mark = _plan(3)
    done = subprocess.run(argv, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 1
    assert "gave up after 3 s (timeout)" in done.stderr
    assert _gone(mark) == []
