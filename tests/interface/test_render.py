"""``plan --tree`` draws the task tree as rich's ``Tree`` does, without importing rich for it
(start-up, issue 9): the same text on every example job and on random trees; ``plan --format
json`` writes what ``json.dumps(..., indent=1)`` writes, without the json package."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from symbiont.interface import render
from symbiont.job import load_job, read_job_file
from symbiont.planners import PLANNERS
from symbiont.planning.emt import build_emt
from symbiont.planning.task_tree import build_task_tree

from conftest import REPO

JOBS = sorted(p.parent for p in (REPO / "examples").glob("*/job.toml"))


@pytest.mark.parametrize("folder", JOBS, ids=lambda p: p.name)
def test_the_tree_of_each_example_is_rich_s(folder: Path) -> None:
    job = load_job(read_job_file(folder))
    result = PLANNERS["goalstack"].plan(job.problem)
    if not result.solved:
        pytest.skip(f"goalstack finds no plan for {folder.name}")
    tree = build_task_tree(job.name, result.steps, job.groupings)
    root = ("Job: " + tree.job, [render._subtask_branch(s) for s in tree.subtasks])
    assert render.tree_text(tree) == render._rich_tree_text(root, 100)


LABEL = st.text(st.characters(min_codepoint=33, max_codepoint=126), min_size=1, max_size=40)
BRANCH = st.recursive(
    st.tuples(LABEL, st.just([])),
    lambda children: st.tuples(LABEL, st.lists(children, max_size=4)),
    max_leaves=12,
)


@settings(max_examples=300, deadline=None)
@given(BRANCH, st.integers(20, 120))
def test_a_tree_that_needs_no_wrapping_is_drawn_as_rich_draws_it(
    root: tuple[str, list[object]], width: int
) -> None:
    lines = render._tree_lines(root)
    if all(len(line) <= width and line.count(":") < 2 for line in lines):
        assert "".join(line + "\n" for line in lines) == render._rich_tree_text(root, width)


JSON_LEAVES = st.one_of(
    st.none(), st.booleans(), st.integers(), st.text(), st.floats(allow_nan=True)
)
JSON_VALUES = st.recursive(
    JSON_LEAVES,
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.lists(inner, max_size=3).map(tuple),
        st.dictionaries(st.text(max_size=5), inner, max_size=4),
        st.dictionaries(st.integers(), inner, min_size=1, max_size=2),
    ),
    max_leaves=20,
)


@settings(max_examples=500, deadline=None)
@given(JSON_VALUES)
def test_json_text_is_json_dumps_indented(value: object) -> None:
    assert render.json_text(value) == json.dumps(value, indent=1)


def test_the_plan_json_is_json_dumps_indented() -> None:
    job = load_job(read_job_file(REPO / "examples" / "cranfield"))
    result = PLANNERS["goalstack"].plan(job.problem)
    emt = build_emt(result.steps)
    data = render.plan_json(result, emt, build_task_tree(job.name, result.steps, job.groupings))
    assert render.json_text(data) == json.dumps(data, indent=1)
