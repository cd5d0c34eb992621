"""Capability learning (3.1): running estimates move toward what the resources are seen to do."""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from pathlib import Path

import pytest
from allocation_examples import cap, resource, resources
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.allocation.allocator import Allocation, allocate
from symbiont.allocation.estimates import actions_of
from symbiont.allocation.learning import (
    Change,
    Learner,
    Observation,
    observation_of,
    split_observation,
)
from symbiont.allocation.learning_store import append_observation, log_path, open_learning
from symbiont.allocation.posterior import CapabilityPosterior
from symbiont.allocation.resources import Capability, Resource, Resources, read_resources
from symbiont.bus.messages import EXECUTIVE, Dispatch, SubtaskCompleted
from symbiont.errors import CapabilityError
from symbiont.execution.cell import draw_attempts
from symbiont.planning.goalstack import GoalStackPlanner
from symbiont.planning.task_tree import TaskTree, build_task_tree

from conftest import load_example

PRIOR = cap(10.0, 0.9, 2.0)  # mean_s 10, p_success 0.9, spread_s 2
ONE = resources(resource("robot", {"Insert": PRIOR}, default=cap(5.0, 0.8, 1.0)))


def observe(
    learner: Learner, truth: Sequence[Capability], rng: random.Random, actions: Sequence[str]
) -> None:
    """One subtask by the simulated cell's draw of attempts, as the Monitor observes it."""
    attempts = draw_attempts(truth, rng)
    learner.observe(
        Observation(
            "robot",
            tuple(actions),
            sum(a.seconds for element in attempts for a in element),
            sum(len(element) for element in attempts),
            all(element[-1].success for element in attempts),
        )
    )


# -- the prior and its strength -------------------------------------------------------------


def test_before_any_observation_the_resources_are_the_priors() -> None:
    learner = Learner(ONE)
    assert learner.resources() == ONE
    assert learner.changes() == []
    assert learner.posteriors == {}
    assert learner.posterior("robot", "Insert") == CapabilityPosterior.prior(PRIOR, 10.0)
    assert learner.posterior("robot", "Insert").capability() == PRIOR


def test_one_observation_is_the_conjugate_update() -> None:
    learner = Learner(ONE, prior_strength=10.0)
    learner.observe(Observation("robot", ("Insert",), 16.0, 1, True))
    e = learner.posterior("robot", "Insert")
    assert (e.observations, e.attempts, e.successes) == (1, 1.0, 1.0)
    assert e.mean_s == pytest.approx((10 * 10.0 + 16.0) / 11)
    assert e.p_success == pytest.approx(10.0 / 11)  # Beta(9 + 1, 1)
    # beta: the prior's 2² · (5 - 1), plus kappa·(16 - 10)² / (2·11)
    assert e.spread_s == pytest.approx(math.sqrt((16.0 + 10 * 36 / 22) / 4.5))


def test_retries_count_as_attempts_and_failures() -> None:
    learner = Learner(ONE, prior_strength=10.0)
    learner.observe(Observation("robot", ("Insert",), 36.0, 3, True))  # 12 s per attempt
    e = learner.posterior("robot", "Insert")
    assert (e.observations, e.attempts, e.successes) == (1, 3.0, 1.0)
    assert e.mean_s == pytest.approx((10 * 10.0 + 3 * 12.0) / 13)
    assert (e.success.alpha, e.success.beta) == pytest.approx((10.0, 3.0))
    learner.observe(Observation("robot", ("Insert",), 20.0, 2, False))  # gave up
    e = learner.posterior("robot", "Insert")
    assert (e.observations, e.attempts, e.successes) == (2, 5.0, 1.0)


def test_a_few_runs_move_the_figures_but_do_not_overturn_them() -> None:
    # Three observations of an Insert that takes 3x as long and needs 3 attempts a time.
    moved = []
    for strength in (3.0, 10.0, 40.0):
        learner = Learner(ONE, prior_strength=strength)
        for _ in range(3):
            learner.observe(Observation("robot", ("Insert",), 90.0, 3, True))
        c = learner.resources().get("robot").capability("Insert")  # type: ignore[union-attr]
        assert PRIOR.mean_s < c.mean_s < 30.0 and 1 / 3 < c.p_success < PRIOR.p_success
        moved.append(c.mean_s)
    assert moved[0] > moved[1] > moved[2]  # the stronger the prior, the less it moves


@pytest.mark.parametrize("strength", [0.0, 2.0, -1.0, math.inf, math.nan])
def test_the_prior_strength_is_a_number_of_attempts_above_two(strength: float) -> None:
    with pytest.raises(CapabilityError, match="prior_strength must be a number of attempts"):
        Learner(ONE, prior_strength=strength)


def test_an_observation_with_a_run_id_counts_once() -> None:
    learner = Learner(ONE)
    o = Observation("robot", ("Insert",), 16.0, 1, True, run="r1", message=40)
    assert learner.observe(o) and not learner.observe(o)
    assert learner.posterior("robot", "Insert").observations == 1
    assert learner.observe(Observation("robot", ("Insert",), 16.0, 1, True, "r1", 41))
    anonymous = Observation("robot", ("Insert",), 16.0, 1, True)
    assert learner.observe(anonymous) and learner.observe(anonymous)  # no id: cannot tell
    assert learner.posterior("robot", "Insert").observations == 4


# -- toward the truth -------------------------------------------------------------------------

means = st.floats(0.5, 60.0)
factors = st.floats(1.2, 5.0)


@settings(max_examples=60, deadline=None)
@given(
    prior_mean=means,
    prior_p=st.floats(0.6, 1.0),
    slower=factors,
    tries=st.integers(1, 5),
    strength=st.floats(2.5, 40.0),
)
def test_expected_observations_move_monotonically_to_the_truth(
    prior_mean: float, prior_p: float, slower: float, tries: int, strength: float
) -> None:
    """Observations at their expectation (each attempt the true mean, ``tries`` attempts per
    success, so p = 1/tries) bring the estimates closer at every step, and to the truth."""
    learner = Learner(resources(resource("robot", {"Insert": cap(prior_mean, prior_p)})), strength)
    true_mean, true_p = prior_mean * slower, 1 / tries
    errors = []
    for _ in range(1000):
        learner.observe(Observation("robot", ("Insert",), true_mean * tries, tries, True))
        e = learner.posterior("robot", "Insert")
        errors.append((abs(e.mean_s - true_mean), abs(e.p_success - true_p)))
    for (mean_before, p_before), (mean_after, p_after) in zip(errors, errors[1:], strict=False):
        assert mean_after <= mean_before * (1 + 1e-12) and p_after <= p_before + 1e-12
    assert errors[-1][0] < 0.05 * true_mean and errors[-1][1] < 0.04


@settings(max_examples=25, deadline=None)
@given(
    prior_mean=means,
    slower=factors,
    true_p=st.floats(0.3, 0.85),
    relative_spread=st.floats(0.0, 0.3),
    seed=st.integers(0, 2**32),
)
def test_drawn_observations_of_a_slower_less_reliable_resource_approach_the_truth(
    prior_mean: float, slower: float, true_p: float, relative_spread: float, seed: int
) -> None:
    truth = cap(prior_mean * slower, true_p, prior_mean * slower * relative_spread)
    learner = Learner(
        resources(resource("robot", {"Insert": cap(prior_mean, 0.95, 0.2 * prior_mean)}))
    )
    rng = random.Random(seed)
    for _ in range(4000):
        observe(learner, [truth], rng, ["Insert"])
    c = learner.posterior("robot", "Insert").capability()
    assert c.mean_s == pytest.approx(truth.mean_s, rel=0.03)
    assert c.p_success == pytest.approx(truth.p_success, abs=0.03)
    assert c.spread_s == pytest.approx(truth.spread_s, rel=0.1, abs=0.05 * truth.mean_s)


def test_the_average_estimate_moves_toward_the_truth_run_after_run() -> None:
    """In expectation (the mean over 200 seeded learners) every run of 10 subtasks brings
    the estimate of a slower, less reliable resource closer."""
    truth = cap(25.0, 0.5, 4.0)
    learners = [Learner(ONE) for _ in range(200)]
    rngs = [random.Random(seed) for seed in range(200)]
    errors = []
    for _ in range(6):
        for learner, rng in zip(learners, rngs, strict=True):
            for _ in range(10):
                observe(learner, [truth], rng, ["Insert"])
        es = [learner.posterior("robot", "Insert") for learner in learners]
        mean = sum(e.mean_s for e in es) / len(es)
        p = sum(e.p_success for e in es) / len(es)
        errors.append((abs(mean - truth.mean_s), abs(p - truth.p_success)))
    assert errors == sorted(errors, reverse=True)
    assert [p for _, p in errors] == sorted((p for _, p in errors), reverse=True)


# -- grouped subtasks -------------------------------------------------------------------------

HUMAN = resources(
    resource(
        "human",
        {"Find": cap(4.0, 0.99, 1.5), "Move_Arm": cap(9.0, 0.98, 3.0)},
        kind="teleoperated",
    )
)


def test_a_grouped_subtask_splits_its_seconds_by_the_current_means() -> None:
    learner = Learner(HUMAN)
    learner.observe(Observation("human", ("Find", "Move_Arm"), 26.0, 2, True))
    # predicted 4 + 9 = 13 s, seen 26 s: each action's attempt took twice its mean
    find, move = learner.posterior("human", "Find"), learner.posterior("human", "Move_Arm")
    assert find.mean_s == pytest.approx((10 * 4.0 + 8.0) / 11)
    assert move.mean_s == pytest.approx((10 * 9.0 + 18.0) / 11)
    assert (find.attempts, find.successes) == (1.0, 1.0)
    # the squared deviation (26 - 13)² goes by variance: 1.5² : 3² of it
    deviation2 = 13.0**2
    share = 1.5**2 / (1.5**2 + 3.0**2)
    assert find.duration.beta == pytest.approx(1.5**2 * 4 + 10 * share * deviation2 / 22)
    assert move.duration.beta == pytest.approx(3.0**2 * 4 + 10 * (1 - share) * deviation2 / 22)


def test_a_grouped_subtasks_retries_go_by_the_expected_failures() -> None:
    (est_find, est_move) = (
        CapabilityPosterior.prior(cap(4.0, 0.99, 1.5), 10.0),
        CapabilityPosterior.prior(cap(9.0, 0.98, 3.0), 10.0),
    )
    find, move = split_observation(
        Observation("human", ("Find", "Move_Arm"), 30.0, 3, True), [est_find, est_move]
    )
    # (1-p)/p: Find 0.0101, Move_Arm 0.0204 -> the one failure is 1/3 Find's, 2/3 Move_Arm's
    r_find, r_move = 0.01 / 0.99, 0.02 / 0.98
    assert find.attempts == pytest.approx(1 + r_find / (r_find + r_move))
    assert move.attempts == pytest.approx(1 + r_move / (r_find + r_move))
    assert (find.successes, move.successes) == (1.0, 1.0)
    assert find.seconds_per_attempt * find.attempts + move.seconds_per_attempt * (
        move.attempts
    ) == pytest.approx(30.0)
    assert find.seconds_per_attempt / move.seconds_per_attempt == pytest.approx(4.0 / 9.0)


def test_a_failed_grouped_subtask_had_one_action_never_succeed() -> None:
    shares = split_observation(
        Observation("human", ("Find", "Move_Arm"), 30.0, 4, False),
        [CapabilityPosterior.prior(cap(4.0, 0.5), 10.0)] * 2,
    )
    assert [s.successes for s in shares] == [0.5, 0.5]  # 1 success of 2 actions, shared
    assert sum(s.attempts for s in shares) == pytest.approx(4.0)


estimates = st.builds(
    CapabilityPosterior.prior,
    st.builds(cap, st.floats(0.1, 100.0), st.floats(0.05, 1.0), st.floats(0.0, 20.0)),
    st.floats(2.5, 40.0),
)


@settings(max_examples=200, deadline=None)
@given(
    current=st.lists(estimates, min_size=1, max_size=4),
    seconds=st.floats(0.0, 1000.0),
    extra=st.integers(0, 10),
    success=st.booleans(),
)
def test_a_split_keeps_the_seconds_the_attempts_and_the_successes(
    current: list[CapabilityPosterior], seconds: float, extra: int, success: bool
) -> None:
    k = len(current)
    actions = tuple(f"A{i}" for i in range(k))
    obs = Observation("r", actions, seconds, k + extra, success)
    shares = split_observation(obs, current)
    assert sum(s.seconds_per_attempt * s.attempts for s in shares) == pytest.approx(seconds)
    assert sum(s.attempts for s in shares) == pytest.approx(k + extra)
    assert sum(s.successes for s in shares) == pytest.approx(k if success else k - 1)
    assert all(0 <= s.successes <= s.attempts and s.squared_deviation >= 0 for s in shares)


def test_grouped_subtasks_learn_the_whole_when_the_parts_scale_alike() -> None:
    # Both actions twice as slow and twice as spread as their priors: the split finds it.
    truth = [cap(8.0, 0.99, 3.0), cap(18.0, 0.98, 6.0)]
    learner = Learner(resources(resource("robot", HUMAN.resources[0].actions)))
    rng = random.Random(5)
    for _ in range(3000):
        observe(learner, truth, rng, ["Find", "Move_Arm"])
    for action, true in zip(("Find", "Move_Arm"), truth, strict=True):
        c = learner.posterior("robot", action).capability()
        assert c.mean_s == pytest.approx(true.mean_s, rel=0.03)
        assert c.spread_s == pytest.approx(true.spread_s, rel=0.1)
        assert c.p_success == pytest.approx(true.p_success, abs=0.01)


# -- the learner's outputs --------------------------------------------------------------------


def test_the_learned_resources_keep_everything_but_the_capabilities() -> None:
    rs = resources(
        resource("human", {"Find": cap(4.0)}, must=["Check"], kind="teleoperated"),
        resource("robot", {"Find": cap(15.0, 0.75)}, default=cap(5.0, 0.9), cannot=["Check"]),
        handover_s=4.0,
    )
    learner = Learner(rs)
    learner.observe(Observation("robot", ("Find",), 30.0, 1, True))
    learner.observe(Observation("robot", ("Weld",), 50.0, 1, True))  # not listed: the default
    learned = learner.resources()
    assert (learned.names, learned.handover_s, learned.source) == (rs.names, 4.0, rs.source)
    assert learned.resources[0] == rs.resources[0]
    robot, before = learned.resources[1], rs.resources[1]
    assert (robot.kind, robot.default, robot.cannot, robot.must) == (
        before.kind,
        before.default,
        before.cannot,
        before.must,
    )
    assert robot.capability("Find").mean_s == pytest.approx((10 * 15.0 + 30.0) / 11)
    assert robot.capability("Weld").mean_s == pytest.approx((10 * 5.0 + 50.0) / 11)
    assert robot.capability("Grasp") == before.default  # never observed


def test_changes_say_what_moved_and_how_often_it_was_seen() -> None:
    learner = Learner(HUMAN)
    assert learner.changes() == []
    learner.observe(Observation("human", ("Find", "Move_Arm"), 26.0, 2, True))
    learner.observe(Observation("human", ("Move_Arm",), 18.0, 1, True))
    changes = learner.changes()
    assert [(c.resource, c.action, c.observations) for c in changes] == [
        ("human", "Find", 1),
        ("human", "Move_Arm", 2),
    ]
    (find, move) = changes
    assert find.before == cap(4.0, 0.99, 1.5)
    assert find.after == learner.posterior("human", "Find").capability()
    assert move.after.mean_s > move.before.mean_s
    assert isinstance(find, Change)


def test_an_observation_of_an_unknown_resource_is_refused() -> None:
    with pytest.raises(CapabilityError, match="expected a resource of robot, found 'crane'"):
        Learner(ONE).observe(Observation("crane", ("Insert",), 5.0, 1, True))


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        (("", ("Insert",), 1.0, 1, True), "expected a resource name"),
        (("robot", (), 1.0, 1, True), "expected the subtask's action names"),
        (("robot", ("Insert(Pin)",), 1.0, 1, True), "expected an operator name"),
        (("robot", ("Insert",), -1.0, 1, True), "seconds must be at least 0"),
        (("robot", ("Insert",), math.inf, 1, True), "seconds must be at least 0"),
        (("robot", ("Insert",), 1.0, 0, False), "expected at least 1 attempts"),
        (("robot", ("Find", "Move_Arm"), 1.0, 1, True), "expected at least 2 attempts"),
        (("robot", ("Insert",), 1.0, 1.5, True), "expected a whole number of attempts"),
    ],
)
def test_an_impossible_observation_is_refused(fields: tuple[object, ...], message: str) -> None:
    with pytest.raises(CapabilityError, match=message):
        Observation(*fields)  # type: ignore[arg-type]


def dispatch_and_completion(outcome: str) -> tuple[Dispatch, SubtaskCompleted]:
    d = Dispatch(
        time_s=0.0,
        sender=EXECUTIVE,
        subtask_id=3,
        elements=("Find(Nut)", "Move_Arm(Curr_Loc,Nut)"),
        resource="human",
        expected_s=13.0,
    )
    done = SubtaskCompleted(
        time_s=20.0, sender="human", subtask_id=3, resource="human", actual_s=20.0, outcome=outcome
    )
    return d, done


@pytest.mark.parametrize(
    ("outcome", "attempts", "success"),
    [("success", 2, True), ("success after 5 attempts", 5, True), ("failure", 2, False)],
)
def test_an_observation_from_the_messages_that_end_a_subtask(
    outcome: str, attempts: int, success: bool
) -> None:
    assert observation_of(*dispatch_and_completion(outcome)) == Observation(
        "human", ("Find", "Move_Arm"), 20.0, attempts, success
    )


def test_an_unknown_outcome_is_refused() -> None:
    with pytest.raises(CapabilityError, match="subtask 3: expected the outcome 'success'"):
        observation_of(*dispatch_and_completion("mostly"))


# -- end to end: the DTA on what was learned ----------------------------------------------------


@pytest.fixture(scope="module")
def cranfield() -> tuple[TaskTree, Resources]:
    job = load_example("cranfield")
    assert job.inputs.resources is not None
    steps = GoalStackPlanner().plan(job.problem).steps
    return build_task_tree(job.name, steps, job.groupings), read_resources(job.inputs.resources)


def run(
    tree: TaskTree, allocation: Allocation, truth: Resources, learner: Learner, seed: int
) -> None:
    """One simulated run of the allocation, every subtask done as ``truth`` says."""
    rng = random.Random(seed)
    for subtask, a in zip(tree.subtasks, allocation.assignments, strict=True):
        actions = actions_of(subtask)
        true = truth.get(a.resource)
        assert true is not None
        attempts = draw_attempts([true.capability(x) for x in actions], rng)
        learner.observe(
            Observation(
                a.resource,
                actions,
                sum(t.seconds for element in attempts for t in element),
                sum(len(element) for element in attempts),
                all(element[-1].success for element in attempts),
                run=f"run-{seed}",
                message=subtask.id,
            )
        )


def inserts(tree: TaskTree, allocation: Allocation) -> set[str]:
    return {
        a.resource
        for s, a in zip(tree.subtasks, allocation.assignments, strict=True)
        if actions_of(s) == ("Insert",)
    }


def test_the_next_runs_allocation_gives_up_a_resource_that_turned_out_much_worse(
    cranfield: tuple[TaskTree, Resources], tmp_path: Path
) -> None:
    tree, prior = cranfield
    before = allocate(tree, prior)
    assert sum(1 for s in tree.subtasks if actions_of(s) == ("Insert",)) == 13
    robot_inserts = [
        a.subtask_id
        for s, a in zip(tree.subtasks, before.assignments, strict=True)
        if actions_of(s) == ("Insert",) and a.resource == "robot"
    ]
    assert len(robot_inserts) >= 10  # the prior: the robot is fast at Insert, if jam-prone
    # The truth: the robot's Insert takes 20 s an attempt and jams 3 times in 5.
    robot = prior.resources[1]
    worse = dict(robot.actions) | {"Insert": Capability(20.0, 4.0, 0.4)}
    truth = Resources(
        (prior.resources[0], Resource(robot.name, robot.kind, robot.default, worse)),
        prior.handover_s,
    )
    resources_file = tmp_path / "resources.toml"
    resources_file.write_text("the bytes of the prior, hashed")
    saved = tmp_path / "learned.toml"
    state = open_learning(saved, prior, resources_file)  # no file yet: nothing learned
    first = state.learner(prior, record=lambda o: append_observation(log_path(saved), o))
    assert first.resources() == prior
    run(tree, before, truth, first, seed=1)

    second = open_learning(saved, prior, resources_file).learner(prior)  # the next run
    learned = second.resources()
    assert learned == first.resources()
    insert = learned.get("robot").capability("Insert")  # type: ignore[union-attr]
    assert insert.mean_s > 15.0 and insert.p_success < 0.5
    after = allocate(tree, learned)
    assert inserts(tree, after) == {"human"}
    assert after.expected_makespan_s > before.expected_makespan_s  # the truth costs time
    (change,) = [c for c in first.changes() if (c.resource, c.action) == ("robot", "Insert")]
    assert change.before == robot.capability("Insert")
    assert change.after == insert and change.observations == len(robot_inserts)
