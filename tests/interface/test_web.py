"""The web page as the human interface, driven in Debian's Chromium (Playwright).

Each test runs ``symbiont run --web`` as a real process, drives the page by its test ids
and saves a screenshot under its temporary folder.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any, NamedTuple

import pytest

from symbiont.bus.log import read_events
from symbiont.bus.messages import (
    Dispatch,
    HumanDecisionRequested,
    OperatorAction,
    PlanRevised,
    SubtaskCompleted,
    SubtaskFailed,
)

from webrun import DROP_LEVER, WebRun, chromium_browser  # noqa: F401 (the browser fixture)

pytestmark = pytest.mark.slow


@pytest.fixture
def web_run(tmp_path: Path) -> Iterator[Any]:
    runs: list[WebRun] = []

    def start(*args: str) -> WebRun:
        runs.append(WebRun(tmp_path, *args))
        return runs[-1]

    yield start
    for c in CONTEXTS:  # the pages first: a server stopping under them is no page error
        c.close()
    CONTEXTS.clear()
    for r in runs:
        r.stop()


ERRORS: list[str] = []
"""What the pages reported as errors (a script exception, a console error)."""


CONTEXTS: list[Any] = []


@pytest.fixture(autouse=True)
def no_page_errors() -> Iterator[None]:
    ERRORS.clear()
    yield
    assert ERRORS == []


def _page(browser: Any, url: str, errors: bool = True) -> Any:
    context = browser.new_context(viewport={"width": 1280, "height": 900})
    CONTEXTS.append(context)
    page = context.new_page()
    if errors:
        page.on("pageerror", lambda e: ERRORS.append(str(e)))
        page.on("console", lambda m: m.type == "error" and ERRORS.append(m.text))
    page.goto(url)
    return page


_CONTROLS = """() => {
  const all = [...document.querySelectorAll(
    'a[href], button, input, select, textarea, summary, [tabindex]')];
  const shown = all.filter(e => e.tabIndex >= 0 && !e.disabled
    && e.getClientRects().length > 0 && getComputedStyle(e).visibility !== 'hidden');
  shown.forEach((e, i) => { e.dataset.tabProbe = String(i); });
  const clickable = [...document.querySelectorAll('*')].filter(e => e.onclick);
  const mouseOnly = clickable.filter(e => e.tabIndex < 0 || e.disabled === undefined
    && !e.matches('a[href], [tabindex]'));
  return [shown.map(e => e.dataset.testid || e.id || e.tagName),
          mouseOnly.map(e => e.dataset.testid || e.id || e.tagName)];
}"""

_FOCUSED = """() => { const e = document.activeElement;
  return [e.dataset.tabProbe ?? null, e.dataset.testid || e.id || e.tagName,
          getComputedStyle(e).outlineStyle]; }"""


class TabRound(NamedTuple):
    controls: list[str]
    """Every control shown."""
    order: list[str]
    """The controls in the order Tab reached them."""
    missed: list[str]
    """Those focus never reached."""
    unringed: list[str]
    """Those it reached with no visible focus ring."""


def _tab_round(page: Any) -> TabRound:
    """Tab once round the page from the top. A click handler on something Tab cannot reach
    (a clickable ``div``) fails at once."""
    controls, mouse_only = page.evaluate(_CONTROLS)
    assert mouse_only == [], f"clickable but not reachable by keyboard: {mouse_only}"
    page.locator("body").focus()
    reached: dict[int, tuple[str, str]] = {}
    for _ in range(len(controls) + 1):
        page.keyboard.press("Tab")
        probe, name, outline = page.evaluate(_FOCUSED)
        if probe is not None:
            reached.setdefault(int(probe), (name, outline))
    return TabRound(
        controls,
        [name for name, _ in reached.values()],
        [c for i, c in enumerate(controls) if i not in reached],
        [f"{name} ({outline})" for name, outline in reached.values() if outline == "none"],
    )


def test_drop_lever_driven_entirely_from_the_page(
    browser: Any, web_run: Any, tmp_path: Path
) -> None:
    from playwright.sync_api import expect

    run = web_run("--scenario", str(DROP_LEVER))
    page = _page(browser, run.url)
    state = page.get_by_test_id("job-state")
    expect(state).to_have_text("awaiting approval")
    # every control can be reached with Tab, and shows where the focus is
    controls, order, missed, unringed = _tab_round(page)  # all 85 overrides, Approve, ...
    order = order[:4]
    assert order == ["override-1", "override-2", "override-3", "override-4"], order
    assert len(controls) > 85 and "approve" in controls, controls
    assert missed == [] and unringed == [], (missed, unringed)
    override = page.get_by_test_id("override-2")  # Grasp(Casing1): to the other resource
    proposed = override.input_value()
    other = next(v for v in override.locator("option").evaluate_all("os => os.map(o => o.value)")
                 if v != proposed)  # fmt: skip
    override.select_option(other)
    expect(page.locator("tr.overridden")).to_contain_text("overridden")
    page.screenshot(path=tmp_path / "approval.png")
    page.get_by_test_id("approve").click()
    # the override is applied and the plan it gives asked again (3.3: approval with content)
    expect(page.locator("#approval-note")).to_contain_text("subtasks")
    expect(page.get_by_test_id("approve")).to_be_visible()
    page.get_by_test_id("approve").click()

    replan = page.get_by_test_id("decision-replan")
    expect(replan).to_be_visible()
    expect(state).to_have_text("waiting for the human")
    expect(page.locator("#question")).to_contain_text("Grasped(Lever)")
    expect(page.locator("#question")).to_contain_text("tactile")  # the readings
    expect(page.locator("#question-readings")).to_contain_text("disagrees")  # not colour alone
    shown_without_button = page.evaluate(
        "() => [...document.querySelectorAll('#question li')]"
        ".filter(li => li.querySelector('button').hidden && li.offsetParent !== null).length"
    )
    assert shown_without_button == 0  # only the choices that can act are offered (issue 10)
    page.screenshot(path=tmp_path / "question.png")
    controls, _, missed, unringed = _tab_round(page)  # the choices can be reached by keyboard
    assert "decision-replan" in controls and missed == [] and unringed == [], (missed, unringed)
    replan.click()
    # the revised plan is approved in the page too (3.3)
    expect(page.locator("#approval-note")).to_contain_text("the revised plan")
    page.get_by_test_id("approve").click()

    expect(state).to_have_text("completed")
    expect(page.get_by_test_id("incident")).to_have_count(1)
    expect(page.locator("#revision-diff")).to_contain_text("+ Find(Lever)")
    expect(page.get_by_test_id("plan-step-12")).to_contain_text("12.")
    expect(page.locator("#summary")).to_contain_text("Completed in")
    page.screenshot(path=tmp_path / "completed.png", full_page=True)
    page.get_by_test_id("finish").click()
    assert run.wait() == 0, run.lines

    events = read_events(run.log())
    actions = [m for m in events if isinstance(m, OperatorAction)]
    assert [(a.action, a.detail) for a in actions] == [
        ("approve", f"2={other}"),
        ("approve", ""),  # the plan the override gives, approved as it stands
        ("decide", "replan"),
        ("approve", ""),
    ]
    assert all(a.source.startswith("web:") for a in actions)
    assert {a.source for a in actions} == {actions[0].source}
    (second,) = [m for m in events if isinstance(m, Dispatch) and m.subtask_id == 2]
    assert second.resource == other  # the override was executed
    (revised,) = [m for m in events if isinstance(m, PlanRevised)]
    assert revised.kind == "fix"


def test_a_person_performs_the_human_subtasks_at_the_page(
    browser: Any, web_run: Any, tmp_path: Path
) -> None:
    """``--human web`` with the drop-lever scenario, driven entirely from the page: one
    override and Approve, every human subtask's Done clicked by the person, one Failed that
    the Monitor asks about (answered reallocate), the drop's question answered replan and the
    revised plan approved; the job completes."""
    from playwright.sync_api import expect

    run = web_run("--human", "web", "--realtime", "1000", "--scenario", str(DROP_LEVER))
    page = _page(browser, run.url)
    state = page.get_by_test_id("job-state")
    expect(state).to_have_text("awaiting approval")
    # the carry of the Lever (subtask 8: steps 11-12, where the scenario drops it) to the
    # robot: a person's subtask is what the person does, and no simulated drop befalls it
    override = page.get_by_test_id("override-8")
    assert override.input_value() == "human"
    override.select_option("robot")
    expect(page.locator("tr.overridden")).to_contain_text("Jig_axis")
    done: list[int] = []
    failed: list[int] = []
    questions: list[str] = []
    approvals = 0
    work = page.locator("#work")
    for _ in range(3000):  # bounded by steps, not by time
        text = state.inner_text()
        if text in ("completed", "aborted"):
            break
        if page.get_by_test_id("approve").is_visible():
            note = page.locator("#approval-note").inner_text()
            page.get_by_test_id("approve").click()
            approvals += 1  # the override's revised allocation is asked again (issue 10)
            page.wait_for_function(
                "note => document.getElementById('approve').offsetParent === null"
                " || document.getElementById('approval-note').innerText != note",
                arg=note,
            )
        elif page.get_by_test_id("decision-replan").is_visible():
            question = page.locator("#question").inner_text()
            questions.append(question)
            answer = "reallocate" if "failed on human" in question else "replan"
            page.screenshot(path=tmp_path / f"question-{len(questions)}.png")
            page.get_by_test_id(f"decision-{answer}").click()
            expect(page.get_by_test_id(f"decision-{answer}")).to_be_hidden()
        elif work.is_visible():
            sid = int(page.get_by_test_id("human-done").get_attribute("data-subtask"))
            if not failed and done:
                page.get_by_test_id("human-failed").click()
                failed.append(sid)
            else:
                if len(done) == 3:
                    page.screenshot(path=tmp_path / "work.png")
                page.get_by_test_id("human-done").click()
                done.append(sid)
            page.wait_for_function(
                "sid => document.querySelector('#work').hidden"
                " || document.getElementById('human-done').dataset.subtask != String(sid)",
                arg=sid,
            )
        else:
            page.wait_for_timeout(20)
    expect(state).to_have_text("completed")
    page.screenshot(path=tmp_path / "completed.png", full_page=True)
    page.get_by_test_id("finish").click()
    assert run.wait() == 0, run.lines

    events = read_events(run.log())
    by_person = [m for m in events if isinstance(m, SubtaskCompleted) and m.sender == "human"]
    assert sorted(m.subtask_id for m in by_person) == sorted(done)
    assert len(done) > 40  # Cranfield gives the human some 50 subtasks
    (gave_up,) = [m for m in events if isinstance(m, SubtaskFailed)]
    assert [gave_up.subtask_id] == failed
    asked = [m for m in events if isinstance(m, HumanDecisionRequested)]
    assert [m.problem.startswith(f"subtask {failed[0]} failed on human") for m in asked].count(
        True
    ) == 1
    assert any("Grasped(Lever)" in q for q in questions), questions  # the drop, 3.3
    assert len(asked) == len(questions) == 2
    redone = [m for m in events if isinstance(m, SubtaskCompleted) and m.subtask_id == failed[0]]
    assert [m.resource for m in redone] == ["robot"]  # reallocated
    assert any(isinstance(m, PlanRevised) for m in events)  # the replan's plan fix
    actions = [(m.action, m.subtask_id) for m in events if isinstance(m, OperatorAction)]
    assert actions.count(("failed", failed[0])) == 1
    assert sum(1 for a, _ in actions if a == "done") == len(done)
    assert [a for a, _ in actions].count("approve") == approvals >= 3  # override, as is, revised


def test_a_second_browser_is_read_only_until_it_takes_control(
    browser: Any, web_run: Any, tmp_path: Path
) -> None:
    from playwright.sync_api import expect

    run = web_run()
    first = _page(browser, run.url)
    expect(first.get_by_test_id("job-state")).to_have_text("awaiting approval")
    first.reload()  # the session cookie keeps control
    expect(first.locator("#control")).to_contain_text("You control this run")
    second = _page(browser, run.url)  # another browser: a context of its own, no cookie
    expect(second.get_by_test_id("job-state")).to_have_text("awaiting approval")
    expect(second.locator("#control")).to_contain_text("Read-only")
    expect(second.get_by_test_id("approve")).to_be_disabled()
    expect(second.get_by_test_id("override-1")).to_be_disabled()
    # what the page would not let it do, the server refuses as well
    second.evaluate("ws.send(JSON.stringify({action: 'approve'}))")
    expect(second.locator("#notice")).to_contain_text("read-only")
    second.screenshot(path=tmp_path / "read-only.png")
    expect(first.get_by_test_id("job-state")).to_have_text("awaiting approval")

    second.get_by_test_id("take-control").click()
    expect(first.locator("#control")).to_contain_text("Read-only")
    expect(first.locator("#notice")).to_contain_text("another browser took control")
    expect(first.get_by_test_id("approve")).to_be_disabled()
    expect(second.get_by_test_id("approve")).to_be_enabled()
    second.get_by_test_id("approve").click()
    expect(first.get_by_test_id("job-state")).to_have_text("completed")
    first.screenshot(path=tmp_path / "first-after-takeover.png", full_page=True)
    second.get_by_test_id("finish").click()
    assert run.wait() == 0, run.lines
    actions = [m for m in read_events(run.log()) if isinstance(m, OperatorAction)]
    assert [a.action for a in actions] == ["take-control", "approve"]
    assert actions[0].source == actions[1].source


def test_a_non_loopback_bind_needs_the_token(browser: Any, web_run: Any, tmp_path: Path) -> None:
    import urllib.error
    import urllib.request

    from playwright.sync_api import expect
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect

    run = web_run("--host", "0.0.0.0")
    assert "?token=" in run.url  # generated and printed
    token = run.url.split("?token=")[1]
    base = f"http://127.0.0.1:{run.port}"
    for path in ("/", "/static/app.js", "/files/log"):
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(base + path, timeout=10)
        assert refused.value.code == 401
    with pytest.raises(urllib.error.HTTPError) as wrong:
        urllib.request.urlopen(base + "/?token=" + token[:-1] + "x", timeout=10)
    assert wrong.value.code == 401
    origin = {"Origin": base}
    with pytest.raises(InvalidStatus):
        connect(f"ws://127.0.0.1:{run.port}/ws", additional_headers=origin, open_timeout=10)
    with pytest.raises(InvalidStatus):  # the token, but from another site
        connect(
            f"ws://127.0.0.1:{run.port}/ws?token={token}",
            additional_headers={"Origin": "http://example.invalid"},
            open_timeout=10,
        )
    with connect(
        f"ws://127.0.0.1:{run.port}/ws?token={token}", additional_headers=origin, open_timeout=10
    ) as ws:
        assert '"ui": "hello"' in ws.recv(timeout=10)

    page = _page(browser, base + "/", errors=False)  # the 401 is a console error
    expect(page.locator("body")).to_contain_text("401")
    page.screenshot(path=tmp_path / "refused.png")
    page = _page(browser, f"{base}/?token={token}")
    expect(page.get_by_test_id("job-state")).to_have_text("awaiting approval")
    page.screenshot(path=tmp_path / "with-token.png")
