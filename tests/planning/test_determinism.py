"""Every planner gives the same plan whatever the interpreter's string hashing (PYTHONHASHSEED).

A run is replayed against its journal and compared with others by its seed; a planner whose
choice among equal plans follows set iteration order would make neither possible. The CI run
that found this: search replanned pin-kitting's dropped pin with Find(Small_pin_2) under one
hash seed and Grasp(Small_pin_1) under another (the free ``*object`` of Find ranged over a
frozenset).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _plan(job: str, planner: str, seed: str) -> str:
    env = {**os.environ, "PYTHONHASHSEED": seed}
    out = subprocess.run(
        [sys.executable, "-m", "symbiont", "plan", str(EXAMPLES / job), "--planner", planner],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.mark.parametrize(
    ("job", "planner"),
    [("pin-kitting", "search"), ("pin-kitting", "backtrack"), ("sussman", "optimal")],
)
def test_the_plan_does_not_depend_on_the_hash_seed(job: str, planner: str) -> None:
    plans = {_plan(job, planner, seed) for seed in ("1", "2", "3")}
    assert len(plans) == 1, plans
