"""The learned capabilities' record (3.1): an append-only observation log, folded on read,
and the TOML summary derived from it."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from symbiont.allocation.learning import Observation
from symbiont.allocation.learning_store import (
    append_observation,
    log_path,
    open_learning,
    read_log,
    rewrite_summary,
)
from symbiont.allocation.learning_summary import format_summary
from symbiont.allocation.resources import Resources, read_resources
from symbiont.errors import LearnedCapabilitiesError

from conftest import EXAMPLES


@pytest.fixture
def job(tmp_path: Path) -> tuple[Path, Resources]:
    path = tmp_path / "resources.toml"
    path.write_bytes((EXAMPLES / "cranfield" / "resources.toml").read_bytes())
    return path, read_resources(path)


def obs(run: str, message: int, seconds: float = 7.0, attempts: int = 2) -> Observation:
    return Observation("robot", ("Insert",), seconds, attempts, True, run, message)


def test_the_log_is_started_with_its_prior_and_appended_to(
    tmp_path: Path, job: tuple[Path, Resources]
) -> None:
    path, resources = job
    summary = tmp_path / "learned.toml"
    state = open_learning(summary, resources, path)
    assert state.log == tmp_path / "learned.observations.jsonl" == log_path(summary)
    assert state.observations == () and state.since is None
    assert state.describe().endswith("(no observations yet) over " + f"{path} at prior strength 10")
    learner = state.learner(resources, record=lambda o: append_observation(state.log, o))
    learner.observe(obs("r1", 12))
    learner.observe(obs("r1", 12))  # the same observation again: not recorded again
    learner.observe(obs("r1", 30, 5.0, 1))
    records = [json.loads(line) for line in state.log.read_text().splitlines()]
    assert [r["record"] for r in records] == ["prior", "observation", "observation"]
    assert records[0]["resources"] == "resources.toml" and len(records[0]["resources_sha256"]) == 64
    assert records[1] | {"time": ""} == {
        "record": "observation", "run": "r1", "message": 12, "resource": "robot",
        "actions": ["Insert"], "seconds": 7.0, "attempts": 2, "success": True, "time": "",
    }  # fmt: skip
    again = open_learning(summary, resources, path)
    assert again.observations == (obs("r1", 12), obs("r1", 30, 5.0, 1)) and again.runs == 1
    assert again.learner(resources).posteriors == learner.posteriors


def test_the_fold_is_in_run_and_message_order_and_idempotent(
    tmp_path: Path, job: tuple[Path, Resources]
) -> None:
    path, resources = job
    summary = tmp_path / "learned.toml"
    state = open_learning(summary, resources, path)
    for o in (obs("r2", 5), obs("r1", 9), obs("r1", 3), obs("r2", 5)):  # r2/5 merged twice
        append_observation(state.log, o)
    folded = open_learning(summary, resources, path)
    assert folded.observations == (obs("r1", 3), obs("r1", 9), obs("r2", 5), obs("r2", 5))
    learner = folded.learner(resources)
    assert len(learner.observations) == 3 and folded.runs == 2


def test_an_edited_resources_file_is_refused_unless_forced(
    tmp_path: Path, job: tuple[Path, Resources]
) -> None:
    path, resources = job
    summary = tmp_path / "learned.toml"
    state = open_learning(summary, resources, path)
    append_observation(state.log, obs("r1", 3))
    path.write_text(path.read_text().replace("Insert = { mean_s = 6.0", "Insert = { mean_s = 9.0"))
    edited = read_resources(path)
    refused = (
        r"learned.observations.jsonl:1:1: learned against resources.toml with sha256 \w{12},"
        " which has changed since"
    )
    with pytest.raises(LearnedCapabilitiesError, match=refused):
        open_learning(summary, edited, path)
    with pytest.raises(LearnedCapabilitiesError, match="pass --force to fold the 1 observations"):
        open_learning(summary, edited, path, write=False)
    forced = open_learning(summary, edited, path, force=True)
    assert forced.rebased and forced.observations == (obs("r1", 3),)
    # the observations are folded over the new figures, and the log says so: no refusal now
    assert forced.learner(edited).posterior("robot", "Insert").mean_s == pytest.approx(
        (10 * 9.0 + 2 * 3.5) / 12
    )
    records = [json.loads(line)["record"] for line in forced.log.read_text().splitlines()]
    assert records == ["prior", "observation", "prior"]
    assert not open_learning(summary, edited, path).rebased


def test_a_summary_without_its_log_is_refused(tmp_path: Path, job: tuple[Path, Resources]) -> None:
    path, resources = job
    (tmp_path / "learned.toml").write_text("# learned elsewhere\n")
    with pytest.raises(
        LearnedCapabilitiesError, match="learned.toml:1:1: expected its observation"
    ):
        open_learning(tmp_path / "learned.toml", resources, path)


def test_a_torn_last_line_is_ignored_with_a_warning(
    tmp_path: Path, job: tuple[Path, Resources]
) -> None:
    path, resources = job
    state = open_learning(tmp_path / "learned.toml", resources, path)
    append_observation(state.log, obs("r1", 3))
    with state.log.open("a") as f:
        f.write('{"record": "observation", "run": "r1", "mess')
    again = open_learning(tmp_path / "learned.toml", resources, path)
    assert again.observations == (obs("r1", 3),)
    assert again.warnings == (
        f"{state.log}:3: ignored a last line without its newline (a write cut off)",
    )


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("{not json}\n", ":2:2: malformed JSON"),
        ("[1, 2]\n", ":2:1: expected a JSON object"),
        (
            '{"record": "guess"}\n',
            ":2:1: expected a 'prior' or 'observation' record, found 'guess'",
        ),
        ('{"record": "observation", "run": "r"}\n', ":2:1: expected 'message', found none"),
        (
            '{"record": "observation", "run": "r", "message": 1, "resource": "robot", "actions":'
            ' ["Insert"], "seconds": -1, "attempts": 1, "success": true}\n',
            ":2:1: observation of robot: seconds must be at least 0",
        ),
    ],
)
def test_a_malformed_log_line_is_an_error_at_its_place(
    tmp_path: Path, job: tuple[Path, Resources], line: str, message: str
) -> None:
    path, resources = job
    state = open_learning(tmp_path / "learned.toml", resources, path)
    with state.log.open("a") as f:
        f.write(line)
    with pytest.raises(LearnedCapabilitiesError, match=message):
        read_log(state.log)


def test_the_summary_is_toml_that_says_what_each_number_is(
    tmp_path: Path, job: tuple[Path, Resources]
) -> None:
    path, resources = job
    state = open_learning(tmp_path / "learned.toml", resources, path)
    for i in range(5):
        append_observation(state.log, obs("r1", i + 1, 5.0 + i, 1 + i % 2))
    append_observation(
        state.log, Observation("human", ("Find", "Move_Arm"), 14.0, 2, True, "r1", 99)
    )
    folded = rewrite_summary(state, resources, format_summary)
    text = state.summary.read_text()
    data = tomllib.loads(text)
    assert data["observations"] == 6 and data["runs"] == 1 and data["prior_strength"] == 10
    assert data["resources_sha256"] == folded.sha256
    insert = data["resources"]["robot"]["actions"]["Insert"]
    posterior = folded.learner(resources).posterior("robot", "Insert")
    assert insert["p_success"] == pytest.approx(posterior.p_success, rel=1e-5)
    assert insert["mean_s"] == pytest.approx(posterior.mean_s, rel=1e-5)
    assert insert["mean_s_95"][0] < insert["mean_s"] < insert["mean_s_95"][1]
    assert (insert["observations"], insert["attempts"], insert["successes"]) == (5, 7, 5)
    assert set(data["resources"]["human"]["actions"]) == {"Find", "Move_Arm"}
    for line in text.splitlines():  # every number says what it is
        if "=" in line and not line.startswith("#"):
            assert "#" in line or line.startswith("resources_sha256"), line
    assert not list(tmp_path.glob(".learned.toml.*"))  # no temporary file left behind
