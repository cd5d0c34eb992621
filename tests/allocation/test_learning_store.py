"""Learned capabilities saved with the job's state and loaded by the next run (3.1)."""

from __future__ import annotations

import random
import re
from pathlib import Path

import pytest
from allocation_examples import cap, resource, resources
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.allocation.learning import CapabilityEstimate, Learner, Observation
from symbiont.allocation.learning_store import format_learned, load_learned, save_learned
from symbiont.errors import InputError, LearnedCapabilitiesError

RESOURCES = resources(
    resource("human", {"Find": cap(4.0, 0.99, 1.5), "Move_Arm": cap(9.0, 0.98, 3.0)}),
    resource("robot", {"Insert": cap(6.0, 0.7, 2.0)}, default=cap(5.0, 0.9, 1.0)),
    handover_s=4.0,
)


def learner_after(seed: int, count: int = 30, prior_weight: float = 5.0) -> Learner:
    rng = random.Random(seed)
    learner = Learner(RESOURCES, prior_weight)
    choices = [("human", ("Find", "Move_Arm")), ("human", ("Move_Arm",)), ("robot", ("Insert",))]
    choices.append(("robot", ("Weld-2:x",)))  # not listed (the default), and a quoted key
    for _ in range(count):
        name, actions = rng.choice(choices)
        attempts = len(actions) + rng.choice([0, 0, 0, 1, 2])
        learner.observe(
            Observation(name, actions, rng.uniform(0, 60), attempts, rng.random() < 0.9)
        )
    return learner


def test_a_missing_file_is_no_learning_yet(tmp_path: Path) -> None:
    learner = load_learned(RESOURCES, tmp_path / "runs" / "job.capabilities.toml")
    assert learner.estimates == {} and learner.resources() == RESOURCES
    assert learner.prior_weight == 5.0
    assert load_learned(RESOURCES, tmp_path / "none.toml", prior_weight=2.0).prior_weight == 2.0


@settings(max_examples=50, deadline=None)
@given(
    seed=st.integers(0, 2**32),
    count=st.integers(0, 60),
    prior_weight=st.floats(0.1, 50.0),
)
def test_save_then_load_gives_identical_estimates(
    tmp_path_factory: pytest.TempPathFactory, seed: int, count: int, prior_weight: float
) -> None:
    learner = learner_after(seed, count, prior_weight)
    path = tmp_path_factory.mktemp("runs") / "job.capabilities.toml"
    save_learned(learner, path)
    loaded = load_learned(RESOURCES, path)
    assert dict(loaded.estimates) == dict(learner.estimates)
    assert list(loaded.estimates) == list(learner.estimates)
    assert loaded.prior_weight == learner.prior_weight
    assert loaded.resources() == learner.resources()
    assert loaded.changes() == []  # the next run starts from what was learned
    save_learned(loaded.estimates, path)  # estimates alone: no prior_weight written
    again = load_learned(RESOURCES, path)
    assert dict(again.estimates) == dict(learner.estimates) and again.prior_weight == 5.0


def test_the_file_format(tmp_path: Path) -> None:
    learner = Learner(RESOURCES)
    learner.observe(Observation("robot", ("Insert",), 36.0, 3, True))
    learner.observe(Observation("human", ("Find",), 5.0, 1, True))
    learner.observe(Observation("robot", ("Weld:x",), 5.0, 1, True))
    path = tmp_path / "runs" / "job.capabilities.toml"
    save_learned(learner, path)
    text = path.read_text()
    assert text == format_learned(learner)
    assert text.startswith("# Capability parameters learned by symbiont from observed runs")
    body = [line for line in text.splitlines() if line and not line.startswith("#")]
    assert body == [
        "prior_weight = 5.0",
        "[resources.human.actions]",
        "Find = { n = 6.0, mean_s = 4.166666666666667, spread_s = 1.4191155304938667,"
        " attempts = 6.0, successes = 5.95 }",
        "[resources.robot.actions]",
        "Insert = { n = 6.0, mean_s = 8.25, spread_s = 3.8188130791298667,"
        " attempts = 8.0, successes = 4.5 }",
        '"Weld:x" = { n = 6.0, mean_s = 5.0, spread_s = 0.9128709291752769,'
        " attempts = 6.0, successes = 5.5 }",
    ]
    assert [p.name for p in path.parent.iterdir()] == ["job.capabilities.toml"]  # no .partial


def test_what_was_learned_goes_on_being_learned(tmp_path: Path) -> None:
    path = tmp_path / "job.capabilities.toml"
    first = Learner(RESOURCES)
    first.observe(Observation("robot", ("Insert",), 36.0, 3, True))
    save_learned(first, path)
    second = load_learned(RESOURCES, path)
    second.observe(Observation("robot", ("Insert",), 20.0, 2, True))
    one_go = Learner(RESOURCES)
    one_go.observe(Observation("robot", ("Insert",), 36.0, 3, True))
    one_go.observe(Observation("robot", ("Insert",), 20.0, 2, True))
    assert second.estimate("robot", "Insert") == one_go.estimate("robot", "Insert")
    (change,) = second.changes()  # this run's change: from what the first run learned
    assert change.before == first.estimate("robot", "Insert").capability()
    assert change.observations == 1


NUMBERS = "n = 6.0, mean_s = 4.0, spread_s = 1.0, attempts = 6.0"


@pytest.mark.parametrize(
    ("text", "place", "message"),
    [
        ("[resources.robot.actions\n", "1:25", "expected valid TOML: "),
        ("prior = 5.0\n", "1:1", "expected one of prior_weight, resources, found the key 'prior'"),
        ("prior_weight = 0\n", "1:16", "expected a positive number for prior_weight, found 0"),
        ("prior_weight = true\n", "1:16", "expected a positive number for prior_weight"),
        ("resources = 3\n", "1:13", "expected [resources.NAME.actions] tables, found an integer"),
        (
            f"[resources.crane.actions]\nLift = {{ {NUMBERS}, successes = 5.0 }}\n",
            "1:12",
            "expected a resource of test (human, robot), found 'crane'"
            " (delete this file to start learning afresh)",
        ),
        (
            "[resources.crane]\nactions = {}\n",
            "1:12",
            "expected a resource of test (human, robot), found 'crane'",
        ),
        ("[resources]\nrobot = 3\n", "2:9", "expected a [resources.robot.actions] table"),
        ("[resources.robot]\nskills = {}\n", "2:1", "expected one of actions, found the key"),
        ("[resources.robot]\nactions = 3\n", "2:11", "expected a [resources.robot.actions] table"),
        ("[resources.robot.actions]\nInsert = 3\n", "2:10", "expected { n = ..., mean_s = ..."),
        (
            f"[resources.robot.actions]\nInsert = {{ {NUMBERS} }}\n",
            "2:10",
            "expected successes in the learned estimate, found none",
        ),
        (
            f"[resources.robot.actions]\nInsert = {{ {NUMBERS}, successes = 5.0, p = 1 }}\n",
            "2:84",
            "expected one of n, mean_s, spread_s, attempts, successes, found the key 'p'",
        ),
        (
            '[resources.robot.actions]\nInsert = { n = 6.0, mean_s = "fast", spread_s = 1.0,'
            " attempts = 6.0, successes = 5.0 }\n",
            "2:30",
            "expected a number for mean_s, found 'fast'",
        ),
        (
            "[resources.robot.actions]\nInsert = { n = 6.0, mean_s = nan, spread_s = 1.0,"
            " attempts = 6.0, successes = 5.0 }\n",
            "2:30",
            "expected a number for mean_s, found nan",
        ),
        (
            "[resources.robot.actions]\nInsert = { n = true, mean_s = 4.0, spread_s = 1.0,"
            " attempts = 6.0, successes = 5.0 }\n",
            "2:16",
            "expected a number for n, found True",
        ),
        (
            "[resources.robot.actions]\nInsert = { n = 0, mean_s = 4.0, spread_s = 1.0,"
            " attempts = 6.0, successes = 5.0 }\n",
            "2:16",
            "expected a positive count for n, found 0",
        ),
        (
            "[resources.robot.actions]\nInsert = { n = 6.0, mean_s = 4.0, spread_s = -1.0,"
            " attempts = 6.0, successes = 5.0 }\n",
            "2:46",
            "expected a non-negative number of seconds for spread_s, found -1.0",
        ),
        (
            f"[resources.robot.actions]\nInsert = {{ {NUMBERS}, successes = 7.0 }}\n",
            "2:79",
            "expected a count in (0, attempts = 6.0] for successes, found 7.0",
        ),
        (
            f"[resources.robot.actions]\nInsert = {{ {NUMBERS}, successes = 0 }}\n",
            "2:79",
            "expected a count in (0, attempts = 6.0] for successes, found 0",
        ),
    ],
)
def test_a_malformed_file_gives_one_placed_line(
    tmp_path: Path, text: str, place: str, message: str
) -> None:
    path = tmp_path / "job.capabilities.toml"
    path.write_text(text)
    with pytest.raises(
        LearnedCapabilitiesError, match=re.escape(f"{path}:{place}: {message}")
    ) as e:
        load_learned(RESOURCES, path)
    assert isinstance(e.value, InputError) and "\n" not in str(e.value)


def test_a_folder_or_binary_file_in_its_place_is_an_error(tmp_path: Path) -> None:
    (tmp_path / "folder.toml").mkdir()
    with pytest.raises(LearnedCapabilitiesError, match="folder.toml:1:1: expected a file"):
        load_learned(RESOURCES, tmp_path / "folder.toml")
    (tmp_path / "binary.toml").write_bytes(b"\x00\x01")
    with pytest.raises(LearnedCapabilitiesError, match="binary.toml:1:1: "):
        load_learned(RESOURCES, tmp_path / "binary.toml")


def test_an_estimate_built_in_code_checks_itself() -> None:
    from symbiont.errors import CapabilityError

    with pytest.raises(CapabilityError, match="successes must be above 0 and at most"):
        CapabilityEstimate(5.0, 4.0, 1.0, 5.0, 6.0)
    with pytest.raises(CapabilityError, match="mean_s must be a positive number"):
        CapabilityEstimate(5.0, 0.0, 1.0, 5.0, 4.0)
