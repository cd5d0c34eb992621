"""Resuming from a checkpoint: only the journal's tail is replayed (issue 12).

The uninterrupted runs keep every checkpoint they take (``SYMBIONT_KEEP_CHECKPOINTS``), so
that ``killed_at`` leaves, beside the journal's first k lines, the checkpoint files a kill
after line k leaves. A resume says how many lines it replayed; these tests bound that
count, never the time."""

from __future__ import annotations

import hashlib
import re
from pathlib import Path

import msgspec
import pytest
from journal_support import (
    DROP_LEVER,
    Finished,
    check_resumed,
    killed_at,
    run_args,
    run_whole,
    same_lines,
)

from symbiont.bus.log import read_events
from symbiont.bus.messages import (
    Checkpoint,
    FaultInjected,
    PlanRevised,
    WorldModelUpdated,
    to_json,
)
from symbiont.execution.checkpoint import MIN_LINES, checkpoints_of
from symbiont.interface.cli import main

_REPLAYED = re.compile(r"replayed the last (\d+) of (\d+) lines, from checkpoint (\S+)")


@pytest.fixture(scope="module")
def fault_free(tmp_path_factory: pytest.TempPathFactory) -> Finished:
    return run_whole(tmp_path_factory.mktemp("whole"))


@pytest.fixture(scope="module")
def dropped_often(tmp_path_factory: pytest.TempPathFactory) -> Finished:
    """The dropped-lever run with a checkpoint at every safe point."""
    return run_whole(tmp_path_factory.mktemp("whole-drop"), DROP_LEVER, every=1)


def _records(whole: Finished) -> list[tuple[int, Checkpoint]]:
    """Each checkpoint record with its line number."""
    return [
        (i, m) for i, m in enumerate(read_events(whole.log), start=1) if isinstance(m, Checkpoint)
    ]


def _resume(log: Path, capsys: pytest.CaptureFixture[str]) -> tuple[str, str]:
    capsys.readouterr()
    assert main(["resume", str(log)]) == 0
    out = capsys.readouterr()
    return out.out, out.err


def test_the_run_checkpoints_every_hundred_lines_or_so(fault_free: Finished) -> None:
    records = _records(fault_free)
    assert len(records) >= 2
    gaps = [b[1].lines - a[0] for a, b in zip(records, records[1:], strict=False)]
    assert all(g >= MIN_LINES for g in gaps), gaps
    # only the latest is kept, but for the test hook; each is the user's own, 0600
    for _, m in records:
        assert (fault_free.log.parent / m.file).stat().st_mode & 0o777 == 0o600


def test_a_kill_after_a_checkpoint_replays_only_the_tail(
    fault_free: Finished, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line, record = _records(fault_free)[1]
    k = line + 30
    log = killed_at(fault_free, k, tmp_path / "k")
    out, err = _resume(log, capsys)
    found = _REPLAYED.search(out)
    assert found is not None, out
    assert (int(found[1]), int(found[2]), found[3]) == (k - line, k, record.file)
    assert "warning" not in err
    check_resumed(log, fault_free)
    # the resumed run went on checkpointing, and once the job completed removed its last
    assert any(isinstance(m, Checkpoint) for m in read_events(log)[k:])
    assert not checkpoints_of(log)


def test_a_completed_run_leaves_no_checkpoint_file(tmp_path: Path) -> None:
    assert main(run_args(tmp_path)) == 0
    (log,) = tmp_path.glob("*.jsonl")
    assert sum(isinstance(m, Checkpoint) for m in read_events(log)) >= 2
    assert not checkpoints_of(log)


def _full_resume(
    whole: Finished, k: int, tmp: Path, capsys: pytest.CaptureFixture[str]
) -> list[bytes]:
    log = killed_at(whole, k, tmp)
    _resume(log, capsys)
    return log.read_bytes().splitlines(keepends=True)


@pytest.mark.parametrize("damage", ["corrupted", "missing", "another", "truncated"])
def test_a_damaged_checkpoint_warns_and_replays_the_whole_journal(
    damage: str, fault_free: Finished, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (first, _), (line, record) = _records(fault_free)[:2]
    k = line + 30
    intact = _full_resume(fault_free, k, tmp_path / "intact", capsys)
    log = killed_at(fault_free, k, tmp_path / "damaged")
    path = log.parent / record.file
    data = path.read_bytes()
    if damage == "corrupted":
        path.write_bytes(data[:1000] + bytes([data[1000] ^ 0xFF]) + data[1001:])
    elif damage == "missing":
        path.unlink()
    elif damage == "another":  # a valid checkpoint, of another point of the run
        other = next(p for n, p in fault_free.checkpoints if n + 1 == first)
        path.write_bytes(other.read_bytes())
    else:
        path.write_bytes(data[: len(data) // 2])
    out, err = _resume(log, capsys)
    assert err.count("\n") == 1 and err.startswith(f"{path}: warning: "), err
    assert "replaying the whole journal" in err
    assert _REPLAYED.search(out) is None
    check_resumed(log, fault_free)
    assert same_lines(log.read_bytes().splitlines(keepends=True)[k:], intact[k:])


def test_a_checkpoint_that_loads_but_does_not_replay_falls_back_to_the_whole_journal(
    fault_free: Finished, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An earlier point's state under a later record, rewritten to match it: it loads,
    and its run parts from the journal's tail; the resume says so and replays whole."""
    (first, _), (line, record) = _records(fault_free)[:2]
    k = line + 30
    log = killed_at(fault_free, k, tmp_path / "k")
    other = next(p for n, p in fault_free.checkpoints if n + 1 == first).read_bytes()
    (log.parent / record.file).write_bytes(other)
    lines = log.read_bytes().splitlines(keepends=True)
    forged = msgspec.structs.replace(
        record, sha256=hashlib.sha256(other).hexdigest(), lines=first - 1
    )
    lines[line - 1] = (to_json(forged) + "\n").encode()
    log.write_bytes(b"".join(lines))
    out, err = _resume(log, capsys)
    assert err.count("\n") == 1 and "does not replay" in err, err
    assert err.startswith(f"{log.parent / record.file}: warning: ")
    assert _REPLAYED.search(out) is None
    check_resumed(log, fault_free)


def test_a_checkpoint_others_may_write_is_not_loaded(
    fault_free: Finished, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line, record = _records(fault_free)[0]
    log = killed_at(fault_free, line + 5, tmp_path / "k")
    (log.parent / record.file).chmod(0o666)
    out, err = _resume(log, capsys)
    assert "others may write to it" in err and _REPLAYED.search(out) is None
    check_resumed(log, fault_free)


def test_killed_in_the_middle_of_the_drop_lever_recovery(
    dropped_often: Finished, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """From the dropped lever to the last subtask of its plan fix, with a checkpoint at
    every safe point: each kill resumes from the checkpoint just before it."""
    events = read_events(dropped_often.log)
    fault = next(i for i, m in enumerate(events, 1) if isinstance(m, FaultInjected))
    revised = next(i for i, m in enumerate(events, 1) if isinstance(m, PlanRevised))
    fix = {s.id for s in events[revised - 1].task_tree.subtasks if s.label}
    assert fix, "the plan fix adds subtasks"
    last = max(
        i
        for i, m in enumerate(events, 1)
        if isinstance(m, WorldModelUpdated) and m.subtask_id in fix
    )
    records = [n for n, _ in _records(dropped_often) if fault <= n <= last]
    assert len(records) >= 5
    for k in sorted({fault, *records, last, *range(revised, last, 4)}):
        log = killed_at(dropped_often, k, tmp_path / f"k{k}")
        out, err = _resume(log, capsys)
        found = _REPLAYED.search(out)
        assert found is not None and "warning" not in err, (k, out, err)
        assert int(found[1]) < 15, (k, found[0])
        check_resumed(log, dropped_often)


def test_a_read_only_mapping_is_saved_and_rebuilt() -> None:
    """A learning run's ``--truth`` resources hold read-only mappings; pickle cannot name the
    ``mappingproxy`` type, so a checkpoint rebuilds them (the README's ``--truth`` run crashed
    at its first checkpoint before)."""
    import io
    import types

    from symbiont.execution import checkpoint

    f = io.BytesIO()
    checkpoint._Pickler(f, {}).dump({"actions": types.MappingProxyType({"Grasp": 1})})
    back = checkpoint._Unpickler(io.BytesIO(f.getvalue()), {}).load()
    assert isinstance(back["actions"], types.MappingProxyType)
    assert dict(back["actions"]) == {"Grasp": 1}


def test_checkpoint_records_change_nothing_runs_and_log_show(
    fault_free: Finished, capsys: pytest.CaptureFixture[str]
) -> None:
    """``symbiont runs`` counts messages, not the journal's checkpoint records, and ``symbiont
    log`` does not show them."""
    events = read_events(fault_free.log)
    records = sum(isinstance(m, Checkpoint) for m in events)
    assert records >= 2
    capsys.readouterr()
    assert main(["runs", str(fault_free.log.parent)]) == 0
    listed = capsys.readouterr().out
    assert f" {len(events) - records} " in listed and f" {len(events)} " not in listed
    assert main(["log", str(fault_free.log)]) == 0
    assert "heckpoint" not in capsys.readouterr().out
