"""Every planner on every example: each plan it returns passes ``validate``.

Where a planner cannot finish an example that is said explicitly: the faithful goal stack stops
where 2.3.4 would backtrack (Sussman, blocksworld), and optimal A* cannot prove a 119-step
Cranfield plan optimal within a few expansions (issue 3 calls that a stretch goal).
"""

from __future__ import annotations

import pytest

from symbiont.planners import PLANNERS
from symbiont.planning.problem import Limits, PlanStatus
from symbiont.planning.validate import validate_plan

from conftest import EXAMPLES, load_example

EXAMPLE_NAMES = sorted(p.name for p in EXAMPLES.iterdir() if (p / "job.toml").is_file())
EXPECTED_FAILURES = {
    ("goalstack", "sussman"): PlanStatus.NEEDS_BACKTRACKING,
    ("goalstack", "blocksworld"): PlanStatus.NEEDS_BACKTRACKING,
    ("optimal", "cranfield"): PlanStatus.LIMIT,
    ("optimal", "cranfield-disassembly"): PlanStatus.LIMIT,
}
LOCAL = ("goalstack", "backtrack", "search", "optimal")


def test_the_examples_are_all_here() -> None:
    assert set(EXAMPLE_NAMES) >= {
        "cranfield",
        "cranfield-disassembly",
        "pin-kitting",
        "sussman",
        "gripper",
        "blocksworld",
    }


@pytest.mark.slow
@pytest.mark.parametrize("example", EXAMPLE_NAMES)
@pytest.mark.parametrize("planner", LOCAL)
def test_every_plan_validates(planner: str, example: str) -> None:
    job = load_example(example)
    # bounded by expansions, never by the clock (a loaded machine must not fail it)
    expected = EXPECTED_FAILURES.get((planner, example))
    expansions = 3 if expected is PlanStatus.LIMIT else 200_000
    result = PLANNERS[planner].plan(job.problem, Limits(max_iterations=expansions))
    if expected is not None:
        assert result.status is expected, result.reason
        return
    assert result.solved, result.reason
    validation = validate_plan(job.problem, [s.name for s in result.steps])
    assert validation.ok, validation.reason
