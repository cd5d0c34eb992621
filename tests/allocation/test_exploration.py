"""Exploration within a budget (3.1): Thompson draws from the posteriors, the exploring
allocation's expected cost under the posterior means at most the budget."""

from __future__ import annotations

import random

import pytest

from symbiont.allocation.allocator import allocate
from symbiont.allocation.estimates import actions_of
from symbiont.allocation.exploration import (
    Budget,
    Explorer,
    expected_makespan,
    parse_budget,
    regret,
)
from symbiont.allocation.learning import Learner
from symbiont.allocation.resources import Resources, read_resources
from symbiont.errors import CapabilityError
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.task_tree import TaskTree, build_task_tree

from conftest import REPO, load_example

UNDERRATED = REPO / "benchmarks" / "learning" / "robot-underrated.toml"


@pytest.fixture(scope="module")
def cranfield() -> tuple[TaskTree, Resources]:
    job = load_example("cranfield")
    steps = GoalStackPlanner().plan(job.problem).steps
    return build_task_tree(job.name, steps, job.groupings), read_resources(UNDERRATED)


@pytest.mark.parametrize(
    ("text", "budget"),
    [("0.02", Budget(0.02)), ("15s", Budget(15.0, True)), (" .5 ", Budget(0.5)), ("0", Budget(0))],
)
def test_a_budget_is_a_fraction_or_seconds(text: str, budget: Budget) -> None:
    assert parse_budget(text) == budget
    assert Budget(0.02).seconds(800.0) == pytest.approx(16.0)
    assert Budget(15.0, True).seconds(800.0) == 15.0


@pytest.mark.parametrize(
    ("text", "message"),
    [("lots", "expected a fraction"), ("-1", "expected a fraction"), ("2", "must be below 1")],
)
def test_a_bad_budget_is_refused(text: str, message: str) -> None:
    with pytest.raises(CapabilityError, match=message):
        parse_budget(text)


def test_exploration_stays_within_its_budget_and_marks_what_it_explores(
    cranfield: tuple[TaskTree, Resources],
) -> None:
    tree, resources = cranfield
    learner = Learner(resources)
    means = learner.resources()
    exploiting = allocate(tree, means)
    explored_any = 0
    for seed in range(8):
        for budget in (Budget(0.02), Budget(5.0, True)):
            e = Explorer(learner, budget, random.Random(seed))
            allocation = e(tree)
            assert e.last is not None and e.last.exploiting == exploiting
            cost = expected_makespan(allocation, tree, means) - exploiting.expected_makespan_s
            assert cost == pytest.approx(e.last.cost_s)
            assert cost <= budget.seconds(exploiting.expected_makespan_s) + 1e-9
            for a, b in zip(allocation.assignments, exploiting.assignments, strict=True):
                if a.learning:
                    assert a.resource != b.resource and a.reason.startswith("to learn: ")
            explored_any += bool(e.last.learning)
    assert explored_any > 0  # the draws do favour the underrated robot now and then


def test_no_budget_no_exploration_and_the_same_draw_under_overrides(
    cranfield: tuple[TaskTree, Resources],
) -> None:
    tree, resources = cranfield
    learner = Learner(resources)
    assert Explorer(learner, Budget(0.0), random.Random(1))(tree) == allocate(
        tree, learner.resources()
    )
    e = Explorer(learner, Budget(0.05), random.Random(3))
    first = e(tree)
    drawn = e.drawn
    again = e(tree, overrides={1: "human"})
    assert e.drawn is drawn and again.assignment(1).resource == "human"
    assert not again.assignment(1).learning and first.policy == again.policy


def test_regret_is_zero_for_the_truth_and_positive_for_a_wrong_belief(
    cranfield: tuple[TaskTree, Resources],
) -> None:
    tree, underrated = cranfield
    truth = read_resources(REPO / "benchmarks" / "learning" / "truth-robot-better.toml")
    assert regret(tree, truth, truth).fraction == pytest.approx(0.0)
    wrong = regret(tree, underrated, truth)
    assert wrong.fraction > 0.05 and wrong.makespan_s > wrong.best_s
    inserts = [s for s in tree.subtasks if actions_of(s) == ("Insert",)]
    assert all(allocate(tree, underrated).assignment(s.id).resource == "human" for s in inserts)
