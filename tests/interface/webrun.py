"""Running ``symbiont run --web`` as a real subprocess for the browser tests, and Chromium."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from conftest import EXAMPLES, REPO

CRANFIELD = EXAMPLES / "cranfield"
DROP_LEVER = CRANFIELD / "scenarios" / "drop-lever.toml"


class WebRun:
    """One ``symbiont run JOB --web ...`` process: its URL, its output, its exit status."""

    def __init__(self, tmp_path: Path, *args: str, job: Path = CRANFIELD) -> None:
        self.runs = tmp_path / "runs"
        cmd = [sys.executable, "-m", "symbiont", "run", str(job), "--web", "--port", "0",
               "--runs", str(self.runs), "--no-learning", *args]  # fmt: skip
        env = {**os.environ, "COLUMNS": "120"}
        env.pop("SYMBIONT_TOKEN", None)
        self.proc = subprocess.Popen(
            cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
        )
        self.lines: list[str] = []
        self._url = threading.Event()
        self.url = ""
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        if not self._url.wait(60):
            self.stop()
            raise AssertionError(f"no URL printed: {self.lines}")

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line.rstrip("\n"))
            found = re.search(r"web: (http\S+)", line)
            if found and not self.url:
                self.url = found.group(1)
                self._url.set()
        self._url.set()
        if not self.url:  # it ended before serving: say why
            assert self.proc.stderr is not None
            self.lines.append(self.proc.stderr.read())

    @property
    def port(self) -> int:
        return int(re.search(r":(\d+)/", self.url).group(1))  # type: ignore[union-attr]

    def wait(self, timeout: float = 60) -> int:
        return self.proc.wait(timeout)

    def log(self) -> Path:
        (log,) = self.runs.glob("*.jsonl")
        return log

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._reader.join(10)
        for stream in (self.proc.stdout, self.proc.stderr):
            if stream is not None:
                stream.close()


def chromium() -> str:
    """Debian's Chromium, or skip with the reason (never a browser build of Playwright's)."""
    pytest.importorskip("starlette", reason="the web extra is not installed")
    pytest.importorskip("playwright.sync_api", reason="playwright (the dev extra) is not installed")
    path = shutil.which("chromium")
    if path is None:
        pytest.skip(
            "Debian's chromium is not installed (make test installs it as root:"
            " apt-get install -y chromium)"
        )
    return path


def launch(playwright: Any) -> Any:
    return playwright.chromium.launch(executable_path=chromium(), args=["--no-sandbox"])


@pytest.fixture(scope="module", name="browser")
def chromium_browser() -> Iterator[Any]:
    """The ``browser`` fixture: Debian's Chromium for a test module (imported there)."""
    chromium()
    from playwright.sync_api import expect, sync_playwright

    expect.set_options(timeout=30_000)  # a loaded machine is slow; nothing here is timed

    with sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()
