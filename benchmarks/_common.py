"""What every benchmark shares: the machine it ran on, the timing loop, the statistics, the JSON.

The scripts are run as ``.venv/bin/python benchmarks/X.py``, which puts this folder first on
``sys.path``, so they import it as ``from _common import ...``.
"""

from __future__ import annotations

import datetime as dt
import gc
import json
import os
import platform
import statistics
import subprocess
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def _git(*args: str) -> str:
    try:
        r = subprocess.run(
            ["git", *args], cwd=ROOT, capture_output=True, text=True, timeout=10, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return ""
    return r.stdout.strip() if r.returncode == 0 else ""


def machine() -> dict[str, Any]:
    """Where and when the figures were taken: Python, platform, CPUs, load, git revision."""
    return {
        "date": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor(),
        "cpu_count": os.cpu_count(),
        "load_average": os.getloadavg() if hasattr(os, "getloadavg") else None,
        "git_revision": _git("rev-parse", "HEAD"),
        "git_dirty": bool(_git("status", "--porcelain", "--", "src")),
    }


def measure(run: Callable[[], object], repeats: int, keep_gc: bool = False) -> list[float]:
    """Seconds of each of ``repeats`` timed calls of ``run``, after one untimed warm-up call.

    ``gc.collect()`` runs before each call, outside the timing; the collector is disabled
    during the call unless ``keep_gc``.
    """
    run()  # warm-up
    samples = []
    was_enabled = gc.isenabled()
    for _ in range(repeats):
        gc.collect()
        if not keep_gc:
            gc.disable()
        try:
            start = time.perf_counter()
            run()
            samples.append(time.perf_counter() - start)
        finally:
            if was_enabled:
                gc.enable()
    return samples


def stats(samples: Sequence[float]) -> dict[str, Any]:
    """Repeats, median, quartiles and extremes of samples in seconds, reported in ms."""
    ms = [s * 1e3 for s in samples]
    q = statistics.quantiles(ms, n=4) if len(ms) > 1 else [ms[0]] * 3
    return {
        "repeats": len(ms),
        "median_ms": statistics.median(ms),
        "p25_ms": q[0],
        "p75_ms": q[2],
        "min_ms": min(ms),
        "max_ms": max(ms),
    }


def write_results(path: Path, payload: dict[str, Any]) -> None:
    """Write ``payload`` as indented JSON with a trailing newline, creating the folder."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(payload, indent=2) + "\n", encoding="utf-8")


def symbiont_command() -> list[str]:
    """How a user runs Symbiont: the ``symbiont`` console script beside this Python (what
    ``pip install`` makes), else on ``PATH``, else ``python -m symbiont`` (slower to start:
    ``runpy`` and its imports)."""
    import shutil
    import sys

    script = Path(sys.executable).with_name("symbiont")
    if script.is_file():
        return [str(script)]
    found = shutil.which("symbiont")
    return [found] if found else [sys.executable, "-m", "symbiont"]
