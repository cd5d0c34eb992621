"""The seeded 1,000-case sample of the mutation fuzzer (``make fuzz`` runs 10,000).

Every mutated input, through every command, ends within its time bound (5 s of CPU) without
a traceback, and every rejection is one placed line with exit status 2. A failing case is
saved under ``runs/fuzz-sample-failures/`` and named in the failure message;
``python tests/fuzz/fuzzer.py --replay FOLDER`` runs it again.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_a_seeded_sample_of_mutated_inputs_neither_crashes_nor_hangs(tmp_path: Path) -> None:
    failures = REPO / "runs" / "fuzz-sample-failures"
    report = tmp_path / "fuzz.json"
    done = subprocess.run(
        [
            sys.executable,
            str(REPO / "tests" / "fuzz" / "fuzzer.py"),
            "--cases",
            "1000",
            "--seed",
            "1",
            "--jobs",
            "2",
            "--failures",
            str(failures),
            "--json",
            str(report),
        ],
        capture_output=True,
        text=True,
        timeout=1800,
    )
    result = json.loads(report.read_text())
    assert result["cases"] == 1000
    assert result["by_status"] == {"ok": 1000}, (
        f"failing cases saved in {failures}:\n{done.stdout[-4000:]}"
    )
    assert done.returncode == 0
