"""Control of a run from browsers (the hub, without a server): the first session controls,
others are read-only until they take control, and only the controller's actions go on."""

from __future__ import annotations

import asyncio
import json

import pytest

pytest.importorskip("starlette", reason="the web extra is not installed")

from symbiont.interface.web.hub import Hub  # noqa: E402


def frames(loop: asyncio.AbstractEventLoop, q: asyncio.Queue[str]) -> list[dict[str, object]]:
    loop.run_until_complete(asyncio.sleep(0))
    out = []
    while not q.empty():
        out.append(json.loads(q.get_nowait()))
    return out


def test_the_first_session_controls_and_another_takes_over_explicitly() -> None:
    loop = asyncio.new_event_loop()
    try:
        hub = Hub({"job": "j"})
        acted: list[tuple[str, object]] = []
        hub.on_action = lambda session, action: acted.append((session, action["action"]))
        _, qa = hub.connect("aaaa1111", loop)
        _, qb = hub.connect("bbbb2222", loop)
        assert frames(loop, qa)[0]["control"] == {"you": True, "session": "aaaa1111"}
        assert frames(loop, qb)[0]["control"] == {"you": False, "session": "bbbb2222"}
        _, qa2 = hub.connect("aaaa1111", loop)  # a reload: the same cookie
        assert frames(loop, qa2)[0]["control"]["you"] is True

        hub.act("bbbb2222", {"action": "approve"})
        assert acted == []
        assert frames(loop, qb) == [
            {"ui": "notice", "text": "this browser is read-only: another one controls the run"}
        ]
        hub.act("bbbb2222", {"action": "take-control"})
        assert acted == [("bbbb2222", "take-control")]
        assert frames(loop, qa)[-1] == {
            "ui": "control", "control": {"you": False, "session": "aaaa1111"}
        }  # fmt: skip
        hub.act("bbbb2222", {"action": "approve"})
        hub.act("aaaa1111", {"action": "approve"})
        assert acted[1:] == [("bbbb2222", "approve")]
    finally:
        loop.close()


def test_the_run_closes_only_after_it_ended() -> None:
    loop = asyncio.new_event_loop()
    try:
        hub = Hub({})
        _, q = hub.connect("s", loop)
        hub.act("s", {"action": "close"})
        assert not hub.closed.is_set()
        hub.finish({"completed": True})
        hub.act("s", {"action": "close"})
        assert hub.closed.is_set()
        assert frames(loop, q)[-1]["ui"] == "summary"
    finally:
        loop.close()


@pytest.mark.parametrize(
    ("flags", "said"),
    [
        (["--human", "web"], "--human web needs --web"),
        (["--decide", "web"], "--decide web needs --web"),
    ],
)
def test_web_flags_without_web_are_bad_input(
    flags: list[str], said: str, capsys: pytest.CaptureFixture[str]
) -> None:
    from symbiont.interface.cli import main

    from conftest import EXAMPLES

    assert main(["run", str(EXAMPLES / "cranfield"), "--approve", *flags]) == 2
    assert said in capsys.readouterr().err
