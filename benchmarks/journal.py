"""The cost of durability: the Cranfield run with each --sync policy, JSON Lines against
SQLite, and resume time against run length (issue 12).

    .venv/bin/python benchmarks/journal.py [--repeats 3] [--resume-repeats 1] [--sizes 17 100 500]

Not a test. It measures, with ``time.perf_counter`` (medians of ``--repeats``):

1. the whole monitored Cranfield run in virtual time through ``symbiont run`` in process,
   with ``--sync none``, ``dispatch`` (the default: fsync at each Dispatch), ``batch:5``
   and ``every``, and the ratio of each to ``none`` (target: dispatch <= 2x none);
2. the same run's journal written as JSON Lines (one ``write`` a message, fsync at each
   Dispatch) and into SQLite in WAL mode (``synchronous=FULL``, one insert a message, a
   commit at each Dispatch), and read back whole -- the measured reason for the choice in
   ``docs/decisions.md``;
3. ``symbiont resume`` of a Cranfield-N run (``cranfield_n.py``'s generator, with the
   Cranfield resources and sensors) killed 3 messages before its end, for each N, beside
   the checkpoint file such a kill leaves: loading it, replaying the journal after it and
   the end of the run (target: under 1 s at N=500); with ``--full-replay`` also without the
   checkpoint (the whole journal replayed). The uninterrupted run's checkpoints are counted
   (how many, their bytes in all, the largest).

It prints a table and writes ``benchmarks/results/journal.json`` with the machine.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import itertools
import os
import shutil
import sqlite3
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from symbiont.bus.log import read_events, read_journal
from symbiont.bus.messages import Checkpoint, Dispatch, from_json
from symbiont.execution.checkpoint import EVERY_ENV, KEEP_ENV
from symbiont.interface.cli import main as symbiont

from _common import machine, stats, write_results
from cranfield_n import job_toml, write_job

HERE = Path(__file__).resolve().parent
CRANFIELD = HERE.parent / "examples" / "cranfield"
POLICIES = ("none", "dispatch", "batch:5", "every")
_SERIAL = itertools.count()  # a fresh folder for every run


def quiet(argv: list[str]) -> int:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        return symbiont(argv)


def timed(run: Callable[[], object], repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        run()
        out.append(time.perf_counter() - t)
    return out


def run_argv(job: Path, runs: Path, sync: str) -> list[str]:
    return ["run", str(job), "--approve", "--no-learning", "--runs", str(runs), "--sync", sync]


def sync_policies(tmp: Path, repeats: int) -> dict[str, Any]:
    quiet(run_argv(CRANFIELD, tmp / "warm", "none"))
    out: dict[str, Any] = {}
    for policy in POLICIES:

        def run(policy: str = policy) -> None:
            assert quiet(run_argv(CRANFIELD, tmp / f"{policy}-{next(_SERIAL)}", policy)) == 0

        out[policy] = stats(timed(run, repeats))
    return out


def jsonl_vs_sqlite(tmp: Path, repeats: int) -> dict[str, Any]:
    quiet(run_argv(CRANFIELD, tmp / "source", "none"))
    (log,) = (tmp / "source").glob("*.jsonl")
    lines = log.read_text(encoding="utf-8").splitlines()
    dispatch = [from_json(line).__class__ is Dispatch for line in lines]
    written: list[Path] = []

    def jsonl() -> None:
        path = tmp / f"j{next(_SERIAL)}.jsonl"
        written.append(path)
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        for line, d in zip(lines, dispatch, strict=True):
            os.write(fd, (line + "\n").encode())
            if d:
                os.fsync(fd)
        os.fsync(fd)
        os.close(fd)

    def sqlite() -> None:
        path = tmp / f"s{next(_SERIAL)}.db"
        written.append(path)
        db = sqlite3.connect(path, isolation_level=None)
        db.execute("PRAGMA journal_mode=WAL")
        db.execute("PRAGMA synchronous=FULL")
        db.execute("CREATE TABLE m (seq INTEGER PRIMARY KEY, body TEXT)")
        db.execute("BEGIN")
        for i, (line, d) in enumerate(zip(lines, dispatch, strict=True)):
            db.execute("INSERT INTO m VALUES (?, ?)", (i, line))
            if d:
                db.execute("COMMIT")
                db.execute("BEGIN")
        db.execute("COMMIT")
        db.close()

    out = {"messages": len(lines), "dispatches": sum(dispatch)}
    out["jsonl_write"] = stats(timed(jsonl, repeats))
    out["sqlite_write"] = stats(timed(sqlite, repeats))
    first_jsonl, first_db = written[0], written[repeats]
    out["jsonl_read"] = stats(timed(lambda: read_journal(first_jsonl), repeats))
    db = first_db

    def sqlite_read() -> None:
        with contextlib.closing(sqlite3.connect(db)) as c:
            [from_json(body) for (body,) in c.execute("SELECT body FROM m ORDER BY seq")]

    out["sqlite_read"] = stats(timed(sqlite_read, repeats))
    out["jsonl_bytes"] = first_jsonl.stat().st_size
    out["sqlite_bytes"] = sum(p.stat().st_size for p in tmp.glob(f"{first_db.name}*"))
    return out


def job_of(n: int, tmp: Path) -> Path:
    if n == 17:
        return CRANFIELD
    folder = write_job(tmp / f"job{n}", n)
    goal = 'goal = "Assembled(Benchmark)"\n'
    text = job_toml(n).replace(
        goal,
        goal + f'resources = "{CRANFIELD / "resources.toml"}"\n'
        f'sensors = "{CRANFIELD / "sensors.toml"}"\n',
    )
    (folder / "job.toml").write_text(text, encoding="utf-8")
    return folder


def timed_run(job: Path, runs: Path, env: str, value: str) -> float:
    """Seconds of one ``--sync dispatch`` run of ``job`` with ``env`` set to ``value``."""
    os.environ[env] = value
    t = time.perf_counter()
    try:
        assert quiet(run_argv(job, runs, "dispatch")) == 0, job
    finally:
        del os.environ[env]
    return time.perf_counter() - t


def resume_times(tmp: Path, sizes: list[int], repeats: int, full: bool) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for n in sizes:
        job = job_of(n, tmp)
        # the run without checkpoints, for their cost; then with every checkpoint kept, to
        # count them (a run keeps only its latest)
        plain = timed_run(job, tmp / f"plain{n}", EVERY_ENV, str(10**9))
        whole = timed_run(job, tmp / f"whole{n}", KEEP_ENV, "1")
        (log,) = (tmp / f"whole{n}").glob("*.jsonl")
        lines = log.read_bytes().splitlines(keepends=True)
        events = read_events(log)
        records = [(i, m.file) for i, m in enumerate(events) if isinstance(m, Checkpoint)]
        sizes_b = [(log.parent / name).stat().st_size for _, name in records]

        def resume(
            cut_at: int,
            with_file: bool = True,
            lines: list[bytes] = lines,
            log: Path = log,
            records: list[tuple[int, str]] = records,
        ) -> int:
            """Resume the journal's first ``cut_at`` lines beside the checkpoint of the last
            record among them; the lines it replays."""
            folder = tmp / f"cut{next(_SERIAL)}"
            folder.mkdir()
            cut = folder / log.name
            cut.write_bytes(b"".join(lines[:cut_at]))
            before = [(i, name) for i, name in records if i < cut_at]
            if with_file and before:
                shutil.copyfile(log.parent / before[-1][1], folder / before[-1][1])
            assert quiet(["resume", str(cut)]) == 0
            assert len(read_events(cut)) >= len(lines) - 1
            return cut_at - (before[-1][0] + 1 if with_file and before else 0)

        end, worst = len(lines) - 3, records[-1][0] if records else len(lines) - 3
        out[str(n)] = {
            "messages": len(lines),
            "run_s": whole,
            "run_without_checkpoints_s": plain,
            "checkpoints": len(records),
            "checkpoint_bytes": sum(sizes_b),
            "largest_checkpoint_bytes": max(sizes_b, default=0),
            "replayed_lines": resume(end),
            "resume": stats(timed(lambda e=end: resume(e), repeats)),  # type: ignore[misc]
            "worst_replayed_lines": resume(worst),
            "worst_then_run_lines": len(lines) - worst,
            "worst_resume": stats(timed(lambda w=worst: resume(w), repeats)),  # type: ignore[misc]
        }
        if full:
            out[str(n)]["full_replay"] = stats(
                timed(lambda e=end: resume(e, with_file=False), repeats)  # type: ignore[misc]
            )
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--resume-repeats", type=int, default=1, help="resumes of each N (N=500: minutes each)"
    )
    ap.add_argument("--sizes", type=int, nargs="+", default=[17, 100, 500])
    ap.add_argument("--full-replay", action="store_true", help="also resume without the checkpoint")
    ap.add_argument("--output", type=Path, default=HERE / "results" / "journal.json")
    args = ap.parse_args()
    console = Console(highlight=False, width=140)
    load = os.getloadavg()
    with tempfile.TemporaryDirectory(dir=HERE.parent) as name:  # on the disk the runs use
        tmp = Path(name)
        policies = sync_policies(tmp / "sync", args.repeats)
        formats = jsonl_vs_sqlite(tmp / "formats", args.repeats)
        resumes = resume_times(tmp / "resume", args.sizes, args.resume_repeats, args.full_replay)
    none = policies["none"]["median_ms"]
    t = Table(title="Cranfield run, virtual time, by --sync", title_justify="left")
    for col in ("--sync", "median s", "x none"):
        t.add_column(col, justify="right")
    for p, s in policies.items():
        t.add_row(p, f"{s['median_ms'] / 1000:.3f}", f"{s['median_ms'] / none:.2f}")
    console.print(t)
    f = formats
    console.print(
        f"journal of {f['messages']} messages, {f['dispatches']} commits:"
        f" JSON Lines write {f['jsonl_write']['median_ms']:.1f} ms,"
        f" read {f['jsonl_read']['median_ms']:.1f} ms, {f['jsonl_bytes']} bytes;"
        f" SQLite WAL write {f['sqlite_write']['median_ms']:.1f} ms,"
        f" read {f['sqlite_read']['median_ms']:.1f} ms, {f['sqlite_bytes']} bytes"
    )
    r = Table(title="symbiont resume, killed 3 messages before the end", title_justify="left")
    for col in (
        "N", "messages", "run s", "no ckpt s", "ckpts", "MB", "max MB",
        "replayed", "resume s", "worst replayed", "then run", "worst s", "whole replay s",
    ):  # fmt: skip
        r.add_column(col, justify="right")
    for n, row in resumes.items():
        full = row.get("full_replay")
        r.add_row(
            n,
            str(row["messages"]),
            f"{row['run_s']:.2f}",
            f"{row['run_without_checkpoints_s']:.2f}",
            str(row["checkpoints"]),
            f"{row['checkpoint_bytes'] / 1e6:.1f}",
            f"{row['largest_checkpoint_bytes'] / 1e6:.2f}",
            str(row["replayed_lines"]),
            f"{row['resume']['median_ms'] / 1000:.2f}",
            str(row["worst_replayed_lines"]),
            str(row["worst_then_run_lines"]),
            f"{row['worst_resume']['median_ms'] / 1000:.2f}",
            f"{full['median_ms'] / 1000:.2f}" if full else "",
        )
    console.print(r)
    console.print(f"load average at the start {load[0]:.1f}, at the end {os.getloadavg()[0]:.1f}")
    write_results(
        args.output,
        {
            "machine": machine(),
            "load_average_at_start": load,
            "sync": policies,
            "formats": formats,
            "resume": resumes,
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
