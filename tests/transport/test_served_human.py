"""The human interface as a process: ``symbiont serve human`` beside the run (issue 11).

Settled: "``serve human`` is the human interface (terminal, or the browser when that
exists); the simulated human resource belongs to ``serve cell``". The served human answers
``ApprovalRequested`` and ``HumanDecisionRequested`` as request/reply messages matched by
correlation id -- by the scenario's script, or a person at the terminal -- while the
simulated human still performs its subtasks in the run's process. With the same job,
scenario and seed the drop-lever run ends as the in-process run: the same decisions, world
model and subtasks. Real subprocesses on loopback Zenoh; the terminal is a pty, the browser a
websocket client.
"""

from __future__ import annotations

import json
import os
import pty
import select
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from test_external_robot import JOB, RESOURCES, SEED, beside, monitoring, serve, wait_present
from test_same_run import DROP, outcome
from test_served_cell import AGREE

from symbiont.bus.log import read_events
from symbiont.bus.messages import AllocationApproved, HumanDecision, RunStarted
from symbiont.bus.zenoh import ZenohBus, free_endpoint
from symbiont.execution.run import RunSummary, run_job
from symbiont.execution.scenario import read_scenario

from conftest import EXAMPLES


def _compare(s: RunSummary, tmp_path: Path) -> list[HumanDecision]:
    """The run agrees with the in-process one; its decisions, as the log has them."""
    chosen = read_scenario(DROP)
    local = run_job(JOB, RESOURCES, seed=SEED, runs=tmp_path / "in", monitoring=monitoring(chosen))
    assert s.completed, s.reason
    mine, theirs = outcome(s), outcome(local)
    for key in AGREE:
        assert mine[key] == theirs[key], key
    assert [i.decision for i in s.incidents] == [i.decision for i in local.incidents]
    assert s.log is not None
    events = read_events(s.log)
    header = events[0]
    assert isinstance(header, RunStarted)
    assert "human" not in header.processes[0].modules  # the interface is elsewhere
    assert local.log is not None  # approved there as here: the plan's, the plan fix's
    approved = [
        type(m).__name__ for m in read_events(local.log) if isinstance(m, AllocationApproved)
    ]
    assert [type(m).__name__ for m in events if isinstance(m, AllocationApproved)] == approved
    return [m for m in events if isinstance(m, HumanDecision)]


@pytest.mark.parametrize("external", [("human",), ("cell", "human")], ids=["human", "cell"])
def test_the_run_with_a_served_human_answering_by_script_is_the_in_process_run(
    external: tuple[str, ...], tmp_path: Path
) -> None:
    """With the cell served too, the cell plays the simulated human: the ``human`` token is
    the interface's, not the resource's."""
    endpoint = free_endpoint()
    with ZenohBus("cranfield", listen=[endpoint]) as bus:
        started = [serve(m, endpoint, "--scenario", str(DROP)) for m in external]
        s, outs = beside(
            bus, started, external, seed=SEED, runs=tmp_path / "out",
            monitoring=monitoring(read_scenario(DROP)),
        )  # fmt: skip
    decisions = _compare(s, tmp_path)
    assert [(m.decision, m.decided_by) for m in decisions] == [("replan", "script")]
    assert "human: job completed at" in outs[-1], outs
    if "cell" in external:
        assert "cell: playing human" in outs[0], outs


def test_the_served_human_asks_at_its_terminal(tmp_path: Path) -> None:
    """``serve human --decide ask`` in a pty: it shows the allocation and asks for approval,
    then puts the Monitor's question, then the plan fix's allocation; the answers typed
    there decide the run."""
    endpoint = free_endpoint()
    main, side = pty.openpty()
    command = [
        sys.executable, "-m", "symbiont.interface.cli", "serve", "human",
        str(EXAMPLES / "cranfield"), "--connect", endpoint, "--cell", "cranfield",
        "--decide", "ask",
    ]  # fmt: skip
    env = {**os.environ, "COLUMNS": "100", "TERM": "dumb"}
    person = subprocess.Popen(command, stdin=side, stdout=side, stderr=side, env=env)
    os.close(side)
    typed = Terminal(main, {"Approve?": "y", "What now?": "replan"})
    reader = threading.Thread(target=typed.follow, daemon=True)
    reader.start()
    try:
        with ZenohBus("cranfield", listen=[endpoint]) as bus:
            wait_present(bus, ("human",))
            s = run_job(
                JOB, RESOURCES, bus=bus, external=("human",), seed=SEED, runs=tmp_path / "out",
                monitoring=monitoring(read_scenario(DROP)),
            )  # fmt: skip
        person.wait(timeout=60)
    finally:
        if person.poll() is None:
            person.kill()
        person.wait(timeout=30)
        reader.join(timeout=30)
        os.close(main)
    decisions = _compare(s, tmp_path)
    assert [(m.decision, m.decided_by) for m in decisions] == [("replan", "human")]
    assert typed.asked == ["Approve?", "What now?", "Approve?"], typed.text  # the fix too
    assert "human: job completed at" in typed.text


class Terminal:
    """The person at the pty: reads what the served human shows and types each answer
    once its prompt appears."""

    def __init__(self, fd: int, answers: dict[str, str]) -> None:
        self.fd = fd
        self.answers = answers
        self.text = ""
        self.asked: list[str] = []

    def follow(self) -> None:
        """Until the process closes its side of the pty (on a thread of its own: the run
        waits for the answers)."""
        while True:
            if not select.select([self.fd], [], [], 1.0)[0]:
                continue
            try:
                chunk = os.read(self.fd, 4096)
            except OSError:  # the process has gone: its side of the pty is closed
                return
            if not chunk:
                return
            self.text += chunk.decode("utf-8", "replace")
            for prompt, reply in self.answers.items():
                if self.text.count(prompt) > self.asked.count(prompt):
                    self.asked.append(prompt)
                    os.write(self.fd, f"{reply}\n".encode())


def test_the_served_human_s_flags_are_refused_where_they_cannot_act(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """With the human interface served, the run's own approval and decision flags have no
    effect; the served human's flags are its own. One line each, exit 2."""
    from symbiont.interface.cli import main

    job = str(EXAMPLES / "cranfield")
    assert main(["run", job, "--bus", "zenoh", "--external", "human", "--approve"]) == 2
    assert capsys.readouterr().err.splitlines() == [
        "--approve:1:1: --approve has no effect: the human interface is served elsewhere"
        " (--external human); give it to symbiont serve human"
    ]
    assert main(["serve", "human", job, "--decide", "web"]) == 2
    assert capsys.readouterr().err.splitlines() == ["--decide:1:1: --decide web needs --web"]
    assert main(["serve", "robot", job, "--approve"]) == 2
    assert capsys.readouterr().err.splitlines() == ["symbiont: --approve is for serve human"]


def test_the_served_human_answers_at_its_web_page(tmp_path: Path) -> None:
    """``serve human --web``: the page (loopback, any free port) approves and answers the
    Monitor; here a websocket client plays the browser, as the page's script does."""
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    asked = {
        "ApprovalRequested": {"action": "approve"},
        "HumanDecisionRequested": {"action": "decide", "decision": "replan"},
    }
    endpoint = free_endpoint()
    command = [
        sys.executable, "-m", "symbiont.interface.cli", "serve", "human",
        str(EXAMPLES / "cranfield"), "--connect", endpoint, "--cell", "cranfield",
        "--web", "--port", "0",
    ]  # fmt: skip
    env = {k: v for k, v in os.environ.items() if k != "SYMBIONT_TOKEN"}
    person = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True, env=env)  # fmt: skip
    answered: list[str] = []
    try:
        with ZenohBus("cranfield", listen=[endpoint]) as bus:
            assert person.stdout is not None
            url = person.stdout.readline().strip().removeprefix("web: ")
            assert url.startswith("http://127.0.0.1:"), url
            host = url.removeprefix("http://").rstrip("/")

            def browse() -> None:
                seen: set[str] = set()
                try:
                    with connect(f"ws://{host}/ws", origin=f"http://{host}") as page:
                        for text in page:
                            for frame in json.loads(text):
                                kind, cid = frame.get("type"), frame.get("correlation_id")
                                if cid in seen or kind not in asked:
                                    continue
                                seen.add(cid)
                                answered.append(kind)
                                page.send(json.dumps(asked[kind]))
                except ConnectionClosed:  # the page is closed at the job's end
                    return

            browser = threading.Thread(target=browse, daemon=True)
            browser.start()
            wait_present(bus, ("human",))
            s = run_job(
                JOB, RESOURCES, bus=bus, external=("human",), seed=SEED, runs=tmp_path / "out",
                monitoring=monitoring(read_scenario(DROP)),
            )  # fmt: skip
        out = person.communicate(timeout=60)[0]
        browser.join(timeout=30)
    finally:
        if person.poll() is None:
            person.kill()
        person.wait(timeout=30)
    decisions = _compare(s, tmp_path)
    assert [(m.decision, m.decided_by) for m in decisions] == [("replan", "human")]
    assert answered == ["ApprovalRequested", "HumanDecisionRequested", "ApprovalRequested"]
    assert "human: job completed at" in out, out
